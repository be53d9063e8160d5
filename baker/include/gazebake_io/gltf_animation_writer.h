#pragma once
// Bakes gaze animations into a copy of a glTF character.
//
// The output is the input's JSON with one animation (and its accessors, buffer
// views and data) appended, so everything else (other animations, images,
// extensions such as VRMC_vrm, extras, node order) is preserved exactly, and
// the input's binary bytes are kept as they were.
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "gazebake/status.h"
#include "gazebake/track.h"
#include "gazebake_io/file_io.h"
#include "gazebake_io/gltf_character.h"
#include "gazebake_io/key_options.h"
#include "gazebake_io/rig.h"

namespace gazebake::io {

// A node's `matrix` as glTF's translation, rotation and scale (animation
// channels cannot target a node with a matrix, so the writer swaps them in).
struct NodeTrs {
  Vec3 translation;
  Quat rotation;
  Vec3 scale;
};
// Errors (naming the node): the matrix has shear, or a last row other than
// (0, 0, 0, 1), so no translation/rotation/scale gives it.
Result<NodeTrs> DecomposeNodeMatrix(const GltfCharacter& character, int node);

// The nodes the rig animates can carry a rotation channel (a matrix, if any,
// decomposes). Checked before a bake runs.
Status CheckAnimatedNodes(const GltfCharacter& character, const Rig& rig);

// A key where a blink is fully closed: its time and how far the lids close.
struct ClosedBlinkKey {
  double t = 0.0;
  double weight = 1.0;
};

struct GazeAnimationOptions {
  std::string name = "gaze";
  bool replace = false;
  double start_s = 0.0;               // trajectory time of the animation's time 0
  nlohmann::ordered_json provenance;  // written to the animation's extras.gazebake
  // Where blinks are fully closed (trajectory time): the blink channels get
  // keys there too, so the lids close at any frame rate. Empty: frames only.
  std::vector<ClosedBlinkKey> blink_closed_times;
  KeyOptions keys;
};

// The container of the written file, which may differ from the input's:
//  - GLB (.glb, .vrm) from a .gltf: buffer 0's bytes become the BIN chunk,
//    other external buffers become data: URIs, and the external images given
//    in `images` are embedded (buffer views in the BIN chunk), so the file
//    stands alone;
//  - .gltf from a GLB: the BIN chunk becomes the file `bin_uri` beside it.
// Images and buffer bytes are carried over byte for byte.
struct GltfOutputOptions {
  bool glb = true;
  std::string bin_uri;                        // .gltf from a GLB only
  std::map<std::string, std::string> images;  // GLB from a .gltf: image bytes by uri
};
GltfOutputOptions SameContainer(const GltfCharacter& character);

struct GltfFiles {
  std::string main;
  std::vector<std::pair<std::string, std::string>> beside;  // relative uri, bytes
};

// Adds gaze animations to a copy of a character, then gives the file's bytes.
class GazeAnimationWriter {
 public:
  explicit GazeAnimationWriter(const GltfCharacter& character);
  GazeAnimationWriter(const GltfCharacter& character, GltfOutputOptions output);
  ~GazeAnimationWriter();
  // Errors: an animation of that name exists (in the file or added) and !replace.
  Status Add(const Rig& rig, const TrackFrames& frames, const GazeAnimationOptions& options);
  // Add in pieces, for a bake too long to hold: Begin; Append each chunk of
  // frames in order, with the closed-blink keys learnt since the last call
  // and the time up to which every closed key has now been given
  // (options.blink_closed_times is not read); End. The same bytes as Add.
  // `spill_beside`: an output path beside which the animation's data is kept
  // in unnamed scratch files rather than in memory (empty: memory); then only
  // WriteGlbTo can write it. Errors: as Add; a scratch file cannot be written.
  Status Begin(const Rig& rig, const GazeAnimationOptions& options,
               const std::string& spill_beside);
  Status Append(const TrackFrames& frames, const std::vector<ClosedBlinkKey>& closed,
                double closed_known_through);
  Status End();
  // GLB or glTF JSON, as the output options say, and any files beside it.
  // Errors: a GLB over 4 GiB (its 32-bit length cannot describe it), an image
  // of unknown type to embed.
  Result<GltfFiles> Serialise() const;
  // Whether the output is a GLB whose BIN chunk holds the animation data:
  // then WriteGlbTo writes Serialise's main bytes piece by piece.
  bool StreamsGlb() const;
  Status WriteGlbTo(OutputFile& out) const;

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
