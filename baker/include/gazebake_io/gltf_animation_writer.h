#pragma once
// Bakes gaze animations into a copy of a glTF character.
//
// The output is the input's JSON with one animation (and its accessors, buffer
// views and data) appended, so everything else (other animations, images,
// extensions such as VRMC_vrm, extras, node order) is preserved exactly, and
// the input's binary bytes are kept as they were.
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "gazebake/status.h"
#include "gazebake/track.h"
#include "gazebake_io/gltf_character.h"
#include "gazebake_io/rig.h"

namespace gazebake::io {

struct GazeAnimationOptions {
  std::string name = "gaze";
  bool replace = false;
  double start_s = 0.0;               // trajectory time of the animation's time 0
  nlohmann::ordered_json provenance;  // written to the animation's extras.gazebake
};

// Adds gaze animations to a copy of a character, then gives the file's bytes.
class GazeAnimationWriter {
 public:
  explicit GazeAnimationWriter(const GltfCharacter& character);
  ~GazeAnimationWriter();
  // Errors: an animation of that name exists (in the file or added) and !replace.
  Status Add(const Rig& rig, const TrackFrames& frames, const GazeAnimationOptions& options);
  // GLB or glTF JSON, as the input was. Errors: a GLB over 4 GiB (its 32-bit
  // length cannot describe it).
  Result<std::string> Serialise() const;

 private:
  struct State;
  std::unique_ptr<State> state_;
};

// The character's file bytes with the gaze animation added: GLB or glTF JSON,
// as the input was. Errors: an animation of that name exists and !replace.
Result<std::string> BakeGazeAnimation(const GltfCharacter& character, const Rig& rig,
                                      const TrackFrames& frames,
                                      const GazeAnimationOptions& options);

}  // namespace gazebake::io
