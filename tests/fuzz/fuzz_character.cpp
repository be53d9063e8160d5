// libFuzzer target: a glTF/GLB/VRM character: loading, rig detection, the
// inspect report, and (when a rig is found) baking a short animation into it,
// in its own container and the other one, and as a VRM Animation.
#include <cstddef>
#include <cstdint>
#include <string>

#include "gazebake_io/gltf_animation_writer.h"
#include "gazebake_io/vrma_writer.h"

namespace {

// Three frames of a gaze that looks a little left, blinks, and comes back.
gazebake::TrackFrames ShortFrames() {
  gazebake::TrackFrames frames;
  for (int i = 0; i < 3; ++i) {
    const gazebake::Quat turn(Eigen::AngleAxisd(0.1 * i, gazebake::Vec3::UnitY()));
    frames.t.push_back(i / 30.0);
    frames.blink.push_back(i == 1 ? 1.0 : 0.0);
    frames.left_eye_rotation.push_back(turn);
    frames.right_eye_rotation.push_back(turn);
    frames.head_rotation.push_back(turn.conjugate());
    frames.eye_yaw_deg.push_back(5.7 * i);
    frames.eye_pitch_deg.push_back(0.0);
  }
  return frames;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  const bool glb = bytes.rfind("glTF", 0) == 0;
  const auto character = gazebake::io::ParseGltfCharacter(
      bytes, glb ? "/nonexistent/fuzz.glb" : "/nonexistent/fuzz.gltf");
  if (!character.ok()) return 0;
  const gazebake::io::RigDetection detection = gazebake::io::DetectRig(character.value());
  if (!detection.problems.empty()) return 0;
  (void)gazebake::io::InspectReport(character.value(), detection);
  if (!detection.missing.empty()) return 0;
  const gazebake::CharacterHead head =
      gazebake::io::CharacterHeadFromRig(character.value(), detection.rig);
  (void)gazebake::io::BakeGazeAnimation(character.value(), detection.rig, ShortFrames(), {});
  // The other container (a .gltf as GLB, a GLB as .gltf), and a VRM Animation.
  if (gazebake::io::CheckAnimatedNodes(character.value(), detection.rig).ok()) {
    gazebake::io::GltfOutputOptions other;
    other.glb = !character.value().is_glb;
    other.bin_uri = "fuzz.bin";
    gazebake::io::GazeAnimationWriter writer(character.value(), other);
    if (writer.Add(detection.rig, ShortFrames(), {}).ok()) (void)writer.Serialise();
  }
  gazebake::GazeTrack track;
  track.frames = ShortFrames();
  (void)gazebake::io::WriteVrma(
      gazebake::io::VrmaSkeletonFromCharacter(character.value(), detection.rig, head), track,
      gazebake::BlinkModel{}, {}, "/nonexistent/fuzz.vrma");
  return 0;
}
