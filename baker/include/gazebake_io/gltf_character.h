#pragma once
// Characters from glTF 2.0 files (.gltf, .glb, .vrm): loading, the rest pose,
// the rig (detected or from a rig file) and baking a gaze animation into a copy.
//
// The file is read twice: by tinygltf, which validates it and gives the typed
// scene, and as plain JSON, which is what gets written back. The output is the
// input's JSON with one animation (and its accessors, buffer views and data)
// appended, so everything else (other animations, images, extensions such as
// VRMC_vrm, extras, node order) is preserved exactly, and the input's binary
// bytes are kept as they were.
#include <cstdint>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "gazebake/character.h"
#include "gazebake/status.h"
#include "gazebake/track.h"

namespace gazebake::io {

struct GltfNodeInfo {
  std::string name;
  int parent = -1;
  int mesh = -1;
  Vec3 rest_position;           // world
  Quat rest_rotation;           // world, rotation part
  std::vector<double> weights;  // the node's own morph weights (empty: the mesh's)
};

struct GltfMeshInfo {
  std::string name;
  int target_count = 0;
  std::vector<std::string> target_names;  // from extras.targetNames, may be empty
  std::vector<double> default_weights;    // mesh.weights, or zeros
};

// A loaded character file.
struct GltfCharacter {
  std::string path;
  std::string file_hash;  // FNV-1a 64 of the file's bytes
  bool is_glb = false;
  nlohmann::ordered_json json;  // the document as read
  std::vector<uint8_t> bin;     // the GLB BIN chunk, whole (empty for .gltf)
  bool has_bin_chunk = false;
  std::vector<GltfNodeInfo> nodes;
  std::vector<GltfMeshInfo> meshes;
  std::vector<std::string> animation_names;
};

Result<GltfCharacter> LoadGltfCharacter(const std::string& path);
// The same from the file's bytes; `path` names it in messages and places a
// .gltf's external buffers. Every index and size is checked (ValidateTinyGltf).
Result<GltfCharacter> ParseGltfCharacter(const std::string& bytes, const std::string& path);

// One animated node of the rig: its local forward and up axes (in its own space)
// default to the body's forward and up at rest.
struct RigNode {
  int node = -1;
  std::optional<Vec3> forward;
  std::optional<Vec3> up;
};

struct BlinkBind {
  int node = -1;    // a node with a mesh
  int target = -1;  // morph target index
  double weight = 1.0;
};

struct Rig {
  std::string source;  // how it was found: "VRM 1.0", "VRM 0.x", "node names", or the rig file
  RigNode left_eye;
  RigNode right_eye;
  RigNode head;
  std::optional<RigNode> neck;
  double neck_share = 0.0;  // of the head's rotation
  std::vector<BlinkBind> blinks;
  Vec3 body_forward = Vec3::UnitZ();  // world; up is +Y
};

// What detection found, and what it could not; for `gazebake inspect`.
struct RigDetection {
  Rig rig;
  std::vector<std::string> missing;  // e.g. "left eye"; empty when the rig is complete
  std::vector<std::string> notes;
  // Parts of the file that say something impossible (e.g. a VRM blink bound to
  // a morph target the mesh does not have): the rig cannot be used.
  std::vector<std::string> problems;
};

RigDetection DetectRig(const GltfCharacter& character);
// The rig file format "gazebake-rig" (docs/characters.md).
Result<Rig> ParseRigJson(const std::string& text, const std::string& source,
                         const GltfCharacter& character);
Result<Rig> LoadRig(const std::string& path, const GltfCharacter& character);
// A human-readable report of the file and its rig.
std::string InspectReport(const GltfCharacter& character, const RigDetection& detection);

// The character's head for the simulation, from the rest pose.
CharacterHead CharacterHeadFromRig(const GltfCharacter& character, const Rig& rig);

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

// Relative URIs (buffers, images) a .gltf file needs beside it.
std::vector<std::string> ExternalResourceUris(const GltfCharacter& character);

}  // namespace gazebake::io
