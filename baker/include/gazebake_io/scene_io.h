#pragma once
// Scene files "gazebake-scene" version 1 (docs/scene-format.md): the people and
// things a character may look at, each with its trajectory, and who speaks when.
#include <string>
#include <vector>

#include "gazebake/scene.h"
#include "gazebake/status.h"
#include "gazebake/trajectory.h"
#include "gazebake_io/outside_uris.h"
#include "gazebake_io/speech.h"

namespace gazebake::io {

struct LoadedScene {
  Scene scene;
  std::string file_hash;  // FNV-1a 64 of the scene file's bytes
  // Per target, in the scene's order: its keyframes (a fixed target holds its
  // pose over all time), the FNV-1a hash of its file's bytes (of the position
  // for a fixed target), and that file's path as resolved (empty for a fixed
  // target: only targets with a path move).
  std::vector<RawTrajectory> trajectories;
  std::vector<std::string> trajectory_hashes;
  std::vector<std::string> trajectory_paths;
  // "speech": each speaker's recording (resolved against the scene's
  // folder), from which the conversation is detected (docs/speech.md).
  std::vector<SpeechSource> speech;
};

// `source` names the file in messages; trajectory paths are relative to
// `folder`. Persons without their own face layout get `default_layout`.
// Reads each target's trajectory file (any viewer format).
// `outside` applies to glTF trajectories (docs/characters.md, "External files").
Result<LoadedScene> ParseSceneJson(const std::string& text, const std::string& source,
                                   const std::string& folder, const FaceLayout& default_layout,
                                   OutsideUris outside = OutsideUris::kRefused);
Result<LoadedScene> LoadScene(const std::string& path, const FaceLayout& default_layout,
                              OutsideUris outside = OutsideUris::kRefused);

}  // namespace gazebake::io
