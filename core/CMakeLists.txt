# The gaze model and kinematics. Pure: no file I/O, no clocks, no globals.
# It links Eigen only; format readers and the CLI live in baker/.
add_library(gazebake_core
  src/attention.cpp
  src/blink.cpp
  src/face_layout.cpp
  src/fixation_sequence.cpp
  src/gaze_math.cpp
  src/head_motion.cpp
  src/key_reduction.cpp
  src/model.cpp
  src/parts/eyes.cpp
  src/parts/fixational.cpp
  src/parts/frame_sampler.cpp
  src/parts/geometry.cpp
  src/parts/head.cpp
  src/parts/lids.cpp
  src/parts/torso.cpp
  src/parts/viewer_in_body.cpp
  src/random.cpp
  src/regions.cpp
  src/retarget.cpp
  src/scene.cpp
  src/simulation.cpp
  src/trajectory.cpp
  src/variation.cpp
)
target_include_directories(gazebake_core PUBLIC include PRIVATE src)
target_link_libraries(gazebake_core PUBLIC Eigen3::Eigen)
