#pragma once
// tinygltf as gazebake uses it (private to baker/): loading from memory without
// decoding images, and a node's local transform.
#define TINYGLTF_NO_STB_IMAGE
#define TINYGLTF_NO_STB_IMAGE_WRITE
#define TINYGLTF_NO_EXTERNAL_IMAGE
#include <tiny_gltf.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "gazebake/gaze_math.h"
#include "gazebake/status.h"
#include "gazebake_io/outside_uris.h"

namespace gazebake::io {

// A .gltf (JSON) or GLB file's bytes; `path` names it in errors and places its
// external buffers. Images are kept as bytes, never decoded. External files
// are read only inside the file's folder (CheckUrisContained) unless
// `outside` allows them anywhere.
Result<tinygltf::Model> LoadTinyGltf(const std::string& bytes, const std::string& path,
                                     OutsideUris outside = OutsideUris::kRefused);

// A buffer's or image's URI that names a file (not a data: URI), and where
// it stands ("buffers" or "images", and the index).
struct ExternalUri {
  const char* array;
  size_t index;
  std::string uri;
};
// Every such URI of a glTF document, buffers first, each array in order.
std::vector<ExternalUri> ExternalUrisOf(const nlohmann::ordered_json& document);
// The folder a glTF file's relative URIs resolve in ("." for a bare name).
std::filesystem::path ResourceFolderOf(const std::string& path);
// Every external URI of buffers and images (percent-decoded, as tinygltf
// opens them) names a file in the folder of `path` or below it: no scheme, no
// absolute path, no "..", no symbolic link out. An error names the field.
// With OutsideUris::kAllowed only a scheme and a NUL byte are refused.
Status CheckUrisContained(const nlohmann::ordered_json& document, const std::string& path,
                          OutsideUris outside = OutsideUris::kRefused);

// Every index, count and size in `model` is in range (messages name the field).
// LoadTinyGltf runs it; readers may then follow indices without checks.
// The hierarchy is a forest (one parent at most, no cycles).
// `fallback_lengths` (per buffer, 0 for most) gives the byteLength of each
// EXT_meshopt_compression fallback buffer, which has no bytes: views on it are
// checked against that length, and their data must be read by decoding the
// view's extension (ViewHasBytes says whether a view can be read directly).
Status ValidateTinyGltf(const tinygltf::Model& model, const std::string& path,
                        const std::vector<size_t>& fallback_lengths = {});
// Whether buffer view `view`'s bytes are in its buffer (not compressed into an
// extension's). Precondition: ValidateTinyGltf passed.
bool ViewHasBytes(const tinygltf::Model& model, int view);
// Each node's parent, -1 for roots. Precondition: ValidateTinyGltf passed.
std::vector<int> NodeParents(const tinygltf::Model& model);

// A node's translation, rotation and scale (identity where absent).
struct NodeTrs {
  Vec3 translation = Vec3::Zero();
  Quat rotation = Quat::Identity();
  Vec3 scale = Vec3::Ones();
};
// The node's local transform: its matrix, or its TRS (`trs` overrides it when given).
Eigen::Affine3d NodeLocalTransform(const tinygltf::Node& node, const NodeTrs* trs = nullptr);
NodeTrs NodeRestTrs(const tinygltf::Node& node);

}  // namespace gazebake::io
