#include "gazebake_io/gltf_character.h"

#include <algorithm>
#include <cassert>
#include <filesystem>

#include "gazebake_io/file_io.h"
#include "gazebake_io/model_io.h"
#include "gazebake_io/rig.h"
#include "gazebake_io/text_fields.h"
#include "gltf/character_support.h"
#include "gltf/glb_container.h"
#include "support/gltf_version.h"
#include "support/json_fields.h"
#include "support/tinygltf_support.h"

namespace gazebake::io {
namespace {

using nlohmann::ordered_json;

// The node fields gazebake reads and writes back, typed as the glTF schema says:
// tinygltf skips a field of the wrong type, and the output would keep it.
Status CheckNodeJson(const ordered_json& document, const std::string& path) {
  const auto nodes = document.find("nodes");
  if (nodes == document.end()) return Status::Ok();
  if (!nodes->is_array()) return Status::Error(path + ": nodes: expected an array");
  for (size_t i = 0; i < nodes->size(); ++i) {
    const ordered_json& node = (*nodes)[i];
    const std::string field = path + ": nodes[" + std::to_string(i) + "]";
    if (!node.is_object()) return Status::Error(field + ": expected a JSON object");
    for (const char* key : {"translation", "rotation", "scale", "matrix", "weights"}) {
      const auto it = node.find(key);
      if (it == node.end()) continue;
      if (!it->is_array() || !std::all_of(it->begin(), it->end(),
                                          [](const ordered_json& v) { return v.is_number(); })) {
        return Status::Error(field + "." + key + ": expected an array of numbers");
      }
    }
    for (const char* key : {"mesh", "skin", "camera"}) {
      const auto it = node.find(key);
      if (it != node.end() && !it->is_number_integer()) {
        return Status::Error(field + "." + key + ": expected an index");
      }
    }
    const auto children = node.find("children");
    if (children != node.end() &&
        (!children->is_array() ||
         !std::all_of(children->begin(), children->end(),
                      [](const ordered_json& v) { return v.is_number_integer(); }))) {
      return Status::Error(field + ".children: expected an array of indices");
    }
  }
  return Status::Ok();
}

// Before the node checks: a glTF 1.0 file's nodes are an object, and "not
// glTF 2.0" says what is wrong where "nodes: expected an array" would not.
Status CheckAssetVersion(const ordered_json& document, const std::string& path) {
  const auto asset = document.find("asset");
  // Required by glTF 2.0 (tinygltf refuses a file without it too); glTF 1.0
  // files may lack it.
  if (asset == document.end() || !asset->is_object()) {
    return Status::Error(
        path + ": asset: " + (asset == document.end() ? "missing" : "expected a JSON object") +
        " (every glTF 2.0 file has one, with its version)");
  }
  std::string versions[2];
  const char* keys[2] = {"version", "minVersion"};
  for (int i = 0; i < 2; ++i) {
    const auto it = asset->find(keys[i]);
    if (it == asset->end()) continue;
    if (it->is_number()) {
      // Early glTF 1.0 files (collada2gltf's) wrote the version as a number.
      return Status::Error(path + ": asset." + keys[i] + " is the number " + it->dump() +
                           ", not a string like \"2.0\" (a glTF 1.0 file?): gazebake reads "
                           "glTF 2.0 files");
    }
    if (!it->is_string()) {
      return Status::Error(path + ": asset." + keys[i] + ": expected a string (e.g. \"2.0\")");
    }
    versions[i] = it->get<std::string>();
  }
  return CheckGltfVersion(versions[0], versions[1], path);
}

}  // namespace

Result<GltfCharacter> LoadGltfCharacter(const std::string& path, OutsideUris outside) {
  const std::string extension = LowerAscii(std::filesystem::path(path).extension().string());
  if (extension != ".glb" && extension != ".vrm" && extension != ".gltf") {
    return Status::Error(path + ": unknown character format '" + extension +
                         "' (use .glb, .vrm or .gltf)");
  }
  Result<std::string> bytes = ReadTextFile(path);
  if (!bytes.ok()) return bytes.status();
  return ParseGltfCharacter(bytes.value(), path, outside);
}

Result<GltfCharacter> ParseGltfCharacter(const std::string& data, const std::string& path,
                                         OutsideUris outside) {
  const std::string extension = LowerAscii(std::filesystem::path(path).extension().string());

  GltfCharacter character;
  character.path = path;
  character.file_hash = Fnv1aHex(data);
  character.is_glb = extension != ".gltf";
  std::string json_text;
  if (character.is_glb) {
    Result<GlbChunks> chunks = ReadGlb(data, path);
    if (!chunks.ok()) return chunks.status();
    GlbChunks glb = std::move(chunks).value();
    json_text = std::move(glb.json);
    if (glb.bin) {
      character.bin.assign(glb.bin->begin(), glb.bin->end());
      character.has_bin_chunk = true;
    }
  } else {
    json_text = data;
  }
  Result<ordered_json> document = ParseOrderedJsonText(json_text, path);
  if (!document.ok()) return document.status();
  character.json = std::move(document).value();
  if (!character.json.is_object()) return Status::Error(path + ": the glTF JSON is not an object");
  if (Status s = CheckAssetVersion(character.json, path); !s.ok()) return s;
  if (Status s = CheckNodeJson(character.json, path); !s.ok()) return s;

  // tinygltf checks the rest: structure, indices, buffers present and long enough.
  Result<tinygltf::Model> loaded = LoadTinyGltf(data, path, outside);
  if (!loaded.ok()) return loaded.status();
  const tinygltf::Model& model = loaded.value();

  // LoadTinyGltf checked the hierarchy: every index in range, one parent at
  // most, no cycles.
  const std::vector<int> parents = NodeParents(model);
  character.nodes.resize(model.nodes.size());
  for (size_t i = 0; i < model.nodes.size(); ++i) {
    character.nodes[i].name = model.nodes[i].name;
    character.nodes[i].mesh = model.nodes[i].mesh;
    character.nodes[i].skinned = model.nodes[i].skin >= 0 && model.nodes[i].mesh >= 0;
    character.nodes[i].weights = model.nodes[i].weights;
    character.nodes[i].matrix = model.nodes[i].matrix;
    character.nodes[i].parent = parents[i];
  }
  // World rest transforms, parents first; iterative, so any depth is fine.
  std::vector<Eigen::Affine3d> world(model.nodes.size(), Eigen::Affine3d::Identity());
  std::vector<char> resolved(model.nodes.size(), 0);
  std::vector<int> pending;
  for (size_t i = 0; i < model.nodes.size(); ++i) {
    for (int n = static_cast<int>(i); n >= 0 && !resolved[size_t(n)]; n = parents[size_t(n)]) {
      pending.push_back(n);
    }
    for (; !pending.empty(); pending.pop_back()) {
      const int n = pending.back();
      const int parent = parents[size_t(n)];
      const Eigen::Affine3d parent_world =
          parent >= 0 ? world[size_t(parent)] : Eigen::Affine3d::Identity();
      world[size_t(n)] = parent_world * NodeLocalTransform(model.nodes[size_t(n)]);
      resolved[size_t(n)] = 1;
    }
    character.nodes[i].rest_position = world[i].translation();
    character.nodes[i].rest_rotation = Quat(world[i].rotation());
  }
  for (const tinygltf::Mesh& mesh : model.meshes) {
    GltfMeshInfo info;
    info.name = mesh.name;
    for (const tinygltf::Primitive& primitive : mesh.primitives) {
      info.target_count = std::max(info.target_count, static_cast<int>(primitive.targets.size()));
    }
    info.default_weights.assign(size_t(info.target_count), 0.0);
    for (size_t i = 0; i < mesh.weights.size() && i < info.default_weights.size(); ++i) {
      info.default_weights[i] = mesh.weights[i];
    }
    if (mesh.extras.Has("targetNames") && mesh.extras.Get("targetNames").IsArray()) {
      const tinygltf::Value& names = mesh.extras.Get("targetNames");
      if (names.ArrayLen() > size_t(info.target_count)) {
        return Status::Error(path + ": meshes[" + std::to_string(character.meshes.size()) +
                             "].extras.targetNames: " + std::to_string(names.ArrayLen()) +
                             " names for " + std::to_string(info.target_count) + " morph targets");
      }
      for (size_t i = 0; i < names.ArrayLen(); ++i) {
        info.target_names.push_back(
            names.Get(int(i)).IsString() ? names.Get(int(i)).Get<std::string>() : "");
      }
    }
    character.meshes.push_back(info);
  }
  for (const tinygltf::Animation& animation : model.animations) {
    character.animation_names.push_back(animation.name);
  }
  character.buffer_bytes.resize(model.buffers.size());
  for (size_t i = 0; i < model.buffers.size(); ++i) {
    if (!model.buffers[i].uri.empty()) {
      character.buffer_bytes[i].assign(model.buffers[i].data.begin(), model.buffers[i].data.end());
    }
  }
  return character;
}

CharacterHead CharacterHeadFromRig(const GltfCharacter& character, const Rig& rig) {
  CharacterHead head;
  head.body_rotation = BodyRotation(rig.body_forward);
  const Quat to_body = head.body_rotation.conjugate();
  head.head_pivot = character.nodes[size_t(rig.head.node)].rest_position;
  if (rig.left_eye.node >= 0 && rig.right_eye.node >= 0) {
    head.left_eye_offset =
        to_body * (character.nodes[size_t(rig.left_eye.node)].rest_position - head.head_pivot);
    head.right_eye_offset =
        to_body * (character.nodes[size_t(rig.right_eye.node)].rest_position - head.head_pivot);
  } else {
    // Eyes without nodes aim from the gaze origin: two eyes kEyesWithoutNodesApartM
    // apart about it, level in the body (so their cyclopean gaze is the origin's).
    assert(rig.gaze_origin);
    const Vec3 origin = to_body * (*rig.gaze_origin - head.head_pivot);
    const Vec3 half(0.5 * kEyesWithoutNodesApartM, 0.0, 0.0);
    head.left_eye_offset = origin + half;
    head.right_eye_offset = origin - half;
  }
  if (rig.neck) {
    head.neck_pivot = character.nodes[size_t(rig.neck->node)].rest_position;
    head.neck_share = rig.neck_share;
  }
  head.torso_pivot = rig.torso ? character.nodes[size_t(rig.torso->node)].rest_position
                               : head.head_pivot - Vec3(0.0, kTorsoBelowHeadM, 0.0);
  return head;
}

CharacterHead WithEyesAbout(CharacterHead head, const Vec3& world_origin) {
  const Vec3 origin = head.body_rotation.conjugate() * (world_origin - head.head_pivot);
  const Vec3 shift = origin - 0.5 * (head.left_eye_offset + head.right_eye_offset);
  head.left_eye_offset += shift;
  head.right_eye_offset += shift;
  return head;
}

std::vector<std::string> ExternalResourceUris(const GltfCharacter& character) {
  std::vector<std::string> uris;
  for (ExternalUri& external : ExternalUrisOf(character.json))
    uris.push_back(std::move(external.uri));
  return uris;
}

}  // namespace gazebake::io
