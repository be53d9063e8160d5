#pragma once
// The `gazebake bake` job: read inputs, validate once, run the model, write the
// track atomically. Shared by the CLI and the tests.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "gazebake/status.h"
#include "gazebake_io/viewer_io.h"

namespace gazebake::io {

struct BakeOptions {
  std::string viewer_path;
  ViewerSource viewer;           // how to read it (its path is viewer_path)
  std::string model = "paper";   // preset name or model file
  std::string face_layout_path;  // empty: the default layout
  uint64_t seed = 0;
  double fps = 30.0;
  std::optional<double> start_s;     // default: the trajectory's start
  std::optional<double> duration_s;  // default: to the trajectory's end
  // A character (.glb, .gltf, .vrm): its rest pose places the head and eyes, and
  // an --out of the same kind gets the gaze animation.
  std::string character_path;
  std::string rig_path;  // empty: detect the rig
  std::string animation_name = "gaze";
  bool replace = false;
  std::string out_path;  // .json: a track; .glb/.vrm/.gltf: the character with the animation
};

struct BakeSummary {
  size_t frames = 0;
  size_t fixations = 0;
  size_t blinks = 0;
  size_t head_shifts = 0;
  double duration_s = 0.0;
  std::vector<std::string> warnings;  // for the user; the bake succeeded
};

// On error nothing is written and an existing output is unchanged.
Result<BakeSummary> RunBakeJob(const BakeOptions& options);

}  // namespace gazebake::io
