#pragma once
// An animation's samplers keyed a window of frames at a time, so a bake of any
// length holds one window of them (docs/key-reduction.md): frames come in
// chunks, wait until they span kKeyWindowFrames frames (and every blink key
// inside is known), then each sampler's keys are chosen in the window and
// kept, in memory or in scratch files, and the window's last frame starts the
// next (a key every sampler keeps). Shared by the glTF and VRMA writers.
#include <array>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "gazebake_io/gltf_animation_writer.h"
#include "gazebake_io/key_options.h"
#include "gltf/animation_data.h"

namespace gazebake::io {

// The eye angles a weights sampler may read: yaw and pitch of three gazes.
inline constexpr size_t kEyeAngles = 6;

// What a weights sampler computes its numbers from, at a key.
struct MorphInputs {
  double blink = 0.0;    // 0 open, 1 closed
  double lid_deg = 0.0;  // the upper lids' offset from rest, + up
  // The eyes relative to the head (degrees; yaw + toward the character's
  // left, pitch + up), each as yaw then pitch: the cyclopean gaze, the left
  // eye, the right eye.
  std::array<double, kEyeAngles> eye_deg{};
};

// What one sampler keys, and how its keys are written.
struct WindowSampler {
  int node = 0;
  const char* path = "rotation";  // the channel's target path
  // A rotation: the joint whose float32 x, y, z, w per frame it keys.
  bool rotation = true;
  size_t joint = 0;
  // Otherwise weights: `width` numbers per key, from the MorphInputs there,
  // appended to `out`; keyed at the blink's keys (the frames, and where each
  // blink is fully closed) or at the frames.
  size_t width = 1;
  bool at_blink_keys = true;
  std::function<void(const MorphInputs& inputs, std::vector<float>& out)> weights;
  // Each kept weight is written as `written_width` floats (the weight, then
  // zeros: a VRMA expression's translation) of accessor type `written_type`.
  size_t written_width = 1;
  const char* written_type = "SCALAR";
};

class KeyedWindows {
 public:
  // `parents`: per joint, the index of the driven joint it hangs from (-1:
  // none); `lids`, `eyes`: whether weights read the lids' offset and the
  // eyes' angles (else they read 0); `spill_beside`: an output path to keep
  // the kept keys beside in scratch files (empty: in memory).
  KeyedWindows(std::vector<WindowSampler> samplers, std::vector<int> parents, bool lids, bool eyes,
               KeyOptions keys, double start_s, const std::string& spill_beside);
  ~KeyedWindows();
  KeyedWindows(const KeyedWindows&) = delete;
  KeyedWindows& operator=(const KeyedWindows&) = delete;

  // A chunk of frames: times, blink weights, lid offsets (read with lids),
  // kEyeAngles eye angles per frame (read with eyes; see MorphInputs), and
  // per joint its float32 x, y, z, w per frame.
  void AddFrames(const std::vector<double>& t, const std::vector<double>& blink,
                 const std::vector<double>& lid_deg, const std::vector<double>& eye_deg,
                 const std::vector<std::vector<float>>& joint_values);
  void AddClosedKeys(const std::vector<ClosedBlinkKey>& closed);
  // Keys every whole window whose closed keys are all known (those at or
  // before `closed_known_through`). Errors: a scratch file cannot be written.
  [[nodiscard]] Status Advance(double closed_known_through);
  // After the last frames and closed keys: keys what is left.
  [[nodiscard]] Status Finish();
  // After Finish: the samplers and channels, in order, into `animation`; their
  // data into `data` (which then refers to this object's stores: keep it alive).
  // Samplers that kept the same times share one time accessor.
  void Describe(nlohmann::ordered_json& document, int buffer, AnimationData& data,
                nlohmann::ordered_json& animation);

 private:
  struct Kept;
  Status CloseWindow(size_t frames);

  std::vector<WindowSampler> samplers_;
  std::vector<std::unique_ptr<Kept>> kept_;  // per sampler
  std::vector<int> parents_;
  bool lids_;
  bool eyes_;
  KeyOptions keys_;
  double start_s_;
  // The window: frame times, blink weights, lid offsets, eye angles, joints' values.
  std::vector<double> t_, blink_, lid_deg_, eye_deg_;
  std::vector<std::vector<float>> joint_values_;
  std::vector<ClosedBlinkKey> closed_;
  bool first_window_ = true;
};

}  // namespace gazebake::io
