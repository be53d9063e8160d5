// libFuzzer target: the rig file reader, against the bundled demo character,
// and baking a short animation with what it accepts.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "gazebake_io/gltf_animation_writer.h"

namespace {

const gazebake::io::GltfCharacter& DemoCharacter() {
  static const gazebake::io::GltfCharacter character = [] {
    auto loaded =
        gazebake::io::LoadGltfCharacter(GAZEBAKE_SOURCE_DIR "/examples/character/demo_head.glb");
    if (!loaded.ok()) std::abort();  // the fuzzer's own fixture is missing: a setup error
    return std::move(loaded).value();
  }();
  return character;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  const auto rig = gazebake::io::ParseRigJson(text, "fuzz.json", DemoCharacter());
  if (!rig.ok()) return 0;
  gazebake::TrackFrames frames;
  frames.t = {0.0, 0.5};
  frames.blink = {0.0, 1.0};
  // Every channel a track always has (a head that carries the gaze reads the
  // eyes' angles).
  frames.eye_yaw_deg = {0.0, 10.0};
  frames.eye_pitch_deg = {0.0, -5.0};
  frames.head_yaw_deg = {0.0, 20.0};
  frames.head_pitch_deg = {0.0, 0.0};
  frames.left_eye_rotation = frames.right_eye_rotation =
      frames.head_rotation = {gazebake::Quat::Identity(), gazebake::Quat::Identity()};
  (void)gazebake::io::CharacterHeadFromRig(DemoCharacter(), rig.value().rig);
  (void)gazebake::io::BakeGazeAnimation(DemoCharacter(), rig.value().rig, frames, {});
  return 0;
}
