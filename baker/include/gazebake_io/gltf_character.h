#pragma once
// Characters from glTF 2.0 files (.gltf, .glb, .vrm): loading and the rest pose.
// The rig is in rig.h, the animation writer in gltf_animation_writer.h.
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
#include "gazebake_io/outside_uris.h"

namespace gazebake::io {

struct GltfNodeInfo {
  std::string name;
  int parent = -1;
  int mesh = -1;
  // A skinned mesh: its own transform moves nothing (glTF 2.0 "Skins": the
  // joints place the mesh), so it can drive no part of the gaze.
  bool skinned = false;
  Vec3 rest_position;           // world
  Quat rest_rotation;           // world, rotation part
  std::vector<double> weights;  // the node's own morph weights (empty: the mesh's)
  std::vector<double> matrix;   // the node's `matrix` (16, column-major), empty when it has TRS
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
  // The bytes of each buffer that has a `uri` (external file or data:), as
  // loaded; empty for the GLB's BIN-chunk buffer (that is `bin`).
  std::vector<std::string> buffer_bytes;
};

// `outside`: whether a .gltf's buffers and images may lie outside its folder.
Result<GltfCharacter> LoadGltfCharacter(const std::string& path,
                                        OutsideUris outside = OutsideUris::kRefused);
// The same from the file's bytes; `path` names it in messages and places a
// .gltf's external buffers. Every index and size is checked (ValidateTinyGltf).
Result<GltfCharacter> ParseGltfCharacter(const std::string& bytes, const std::string& path,
                                         OutsideUris outside = OutsideUris::kRefused);

// The external files (buffers, images) a glTF or GLB file at `path` names, as
// paths; none for other files, or a file that cannot be read or parsed (its
// loader reports that). Outputs are checked against them as inputs.
// (Defined beside the loader's URI checks, in support/tinygltf_support.cpp.)
std::vector<std::string> ExternalFilesOf(const std::string& path);

// Relative URIs (buffers, images) a .gltf file needs beside it.
std::vector<std::string> ExternalResourceUris(const GltfCharacter& character);

}  // namespace gazebake::io
