#include "gazebake_io/gltf_character.h"

#include "tinygltf_support.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <functional>
#include <map>
#include <set>
#include <sstream>

#include "gazebake_io/file_io.h"
#include "gazebake_io/json_fields.h"
#include "gazebake_io/model_io.h"
#include "gazebake_io/text_fields.h"

namespace gazebake::io {
namespace {

using nlohmann::ordered_json;

constexpr uint32_t kGlbMagic = 0x46546C67;  // "glTF"
constexpr uint32_t kChunkJson = 0x4E4F534A;
constexpr uint32_t kChunkBin = 0x004E4942;

uint32_t ReadU32(const uint8_t* p) {
  return uint32_t(p[0]) | (uint32_t(p[1]) << 8) | (uint32_t(p[2]) << 16) | (uint32_t(p[3]) << 24);
}

void AppendU32(std::string& out, uint32_t value) {
  for (int i = 0; i < 4; ++i) out.push_back(static_cast<char>((value >> (8 * i)) & 0xFF));
}

// Lower case, letters and digits only, after any "prefix:" (e.g. mixamorig:).
std::string NormalisedName(const std::string& name) {
  const size_t colon = name.rfind(':');
  const std::string tail = colon == std::string::npos ? name : name.substr(colon + 1);
  std::string out;
  for (char c : tail) {
    if (std::isalnum(static_cast<unsigned char>(c))) {
      out.push_back(static_cast<char>(std::tolower(static_cast<unsigned char>(c))));
    }
  }
  return out;
}

// Orthonormal frame with +Z along `forward` and +Y toward `up`.
Eigen::Matrix3d LookFrame(const Vec3& forward, const Vec3& up) {
  const Vec3 z = forward.normalized();
  Vec3 x = up.cross(z);
  if (x.norm() < 1e-9) x = Vec3::UnitX().cross(z);
  x.normalize();
  const Vec3 y = z.cross(x);
  Eigen::Matrix3d m;
  m.col(0) = x;
  m.col(1) = y;
  m.col(2) = z;
  return m;
}

// Rotation taking the body frame (+Z forward, +Y up) to the world.
Quat BodyRotation(const Vec3& body_forward) { return Quat(LookFrame(body_forward, Vec3::UnitY())); }

std::string NodeLabel(const GltfCharacter& character, int node) {
  const std::string& name = character.nodes[size_t(node)].name;
  return "node " + std::to_string(node) + (name.empty() ? "" : " '" + name + "'");
}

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

}  // namespace

Result<GltfCharacter> LoadGltfCharacter(const std::string& path) {
  const std::string extension = LowerAscii(std::filesystem::path(path).extension().string());
  if (extension != ".glb" && extension != ".vrm" && extension != ".gltf") {
    return Status::Error(path + ": unknown character format '" + extension +
                         "' (use .glb, .vrm or .gltf)");
  }
  Result<std::string> bytes = ReadTextFile(path);
  if (!bytes.ok()) return bytes.status();
  return ParseGltfCharacter(bytes.value(), path);
}

Result<GltfCharacter> ParseGltfCharacter(const std::string& data, const std::string& path) {
  const std::string extension = LowerAscii(std::filesystem::path(path).extension().string());

  GltfCharacter character;
  character.path = path;
  character.file_hash = Fnv1aHex(data);
  character.is_glb = extension != ".gltf";
  std::string json_text;
  if (character.is_glb) {
    const auto* p = reinterpret_cast<const uint8_t*>(data.data());
    if (data.size() < 20 || ReadU32(p) != kGlbMagic) {
      return Status::Error(path + ": not a GLB file (no glTF binary header)");
    }
    if (ReadU32(p + 4) != 2) return Status::Error(path + ": GLB version is not 2");
    const uint32_t total = ReadU32(p + 8);
    if (total > data.size()) {
      return Status::Error(path + ": truncated: the header says " + std::to_string(total) +
                           " bytes, the file has " + std::to_string(data.size()));
    }
    size_t offset = 12;
    bool first = true;
    while (offset + 8 <= total) {
      const uint32_t length = ReadU32(p + offset);
      const uint32_t type = ReadU32(p + offset + 4);
      if (offset + 8 + size_t(length) > total) {
        return Status::Error(path + ": truncated chunk at byte " + std::to_string(offset));
      }
      if (first && type != kChunkJson) {
        return Status::Error(path + ": the first GLB chunk is not JSON");
      }
      if (type == kChunkJson && first) {
        json_text.assign(data.data() + offset + 8, length);
      } else if (type == kChunkBin && !character.has_bin_chunk) {
        character.bin.assign(p + offset + 8, p + offset + 8 + length);
        character.has_bin_chunk = true;
      }
      first = false;
      offset += 8 + size_t(length);
    }
    if (first) return Status::Error(path + ": the GLB has no JSON chunk");
  } else {
    json_text = data;
  }
  Result<ordered_json> document = ParseOrderedJsonText(json_text, path);
  if (!document.ok()) return document.status();
  character.json = std::move(document).value();
  if (!character.json.is_object()) return Status::Error(path + ": the glTF JSON is not an object");
  if (Status s = CheckNodeJson(character.json, path); !s.ok()) return s;

  // tinygltf checks the rest: structure, indices, buffers present and long enough.
  Result<tinygltf::Model> loaded = LoadTinyGltf(data, path);
  if (!loaded.ok()) return loaded.status();
  const tinygltf::Model& model = loaded.value();

  // LoadTinyGltf checked the hierarchy: every index in range, one parent at
  // most, no cycles.
  const std::vector<int> parents = NodeParents(model);
  character.nodes.resize(model.nodes.size());
  for (size_t i = 0; i < model.nodes.size(); ++i) {
    character.nodes[i].name = model.nodes[i].name;
    character.nodes[i].mesh = model.nodes[i].mesh;
    character.nodes[i].weights = model.nodes[i].weights;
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
  return character;
}

namespace {

// Nodes with a mesh whose morph target `name` (normalised) matches.
struct MorphMatch {
  int node;
  int target;
};

std::vector<MorphMatch> FindMorphs(const GltfCharacter& character,
                                   const std::set<std::string>& names) {
  std::vector<MorphMatch> matches;
  for (size_t n = 0; n < character.nodes.size(); ++n) {
    const int mesh = character.nodes[n].mesh;
    if (mesh < 0) continue;
    const GltfMeshInfo& info = character.meshes[size_t(mesh)];
    for (size_t t = 0; t < info.target_names.size(); ++t) {
      if (names.contains(NormalisedName(info.target_names[t]))) {
        matches.push_back({static_cast<int>(n), static_cast<int>(t)});
      }
    }
  }
  return matches;
}

int FindNodeByNames(const GltfCharacter& character, const std::set<std::string>& names) {
  for (size_t n = 0; n < character.nodes.size(); ++n) {
    if (names.contains(NormalisedName(character.nodes[n].name))) return static_cast<int>(n);
  }
  return -1;
}

int JsonNodeIndex(const ordered_json& value, const GltfCharacter& character) {
  if (!value.is_number_integer()) return -1;
  const int index = value.get<int>();
  return index >= 0 && size_t(index) < character.nodes.size() ? index : -1;
}

// A JSON integer within [0, 65536), else false.
bool SmallIndex(const ordered_json& value) {
  return value.is_number_integer() && value.get<int64_t>() >= 0 && value.get<int64_t>() < 65536;
}

// A blink bound to a morph target that exists, with a usable weight.
Status CheckBlinkBind(const GltfCharacter& character, int node, int target, double weight,
                      const std::string& field) {
  const int mesh = character.nodes[size_t(node)].mesh;
  if (mesh < 0) {
    return Status::Error(character.path + ": " + field + ": " + NodeLabel(character, node) +
                         " has no mesh");
  }
  const int count = character.meshes[size_t(mesh)].target_count;
  if (target < 0 || target >= count) {
    return Status::Error(character.path + ": " + field + ": morph target " +
                         std::to_string(target) + " is out of range (the mesh of " +
                         NodeLabel(character, node) + " has " + std::to_string(count) + ")");
  }
  // Real VRM files carry negative weights too (a morph that opens rather than closes).
  if (!std::isfinite(weight) || std::fabs(weight) > 10.0) {
    return Status::Error(character.path + ": " + field + ": weight outside [-10, 10]");
  }
  return Status::Ok();
}

bool DetectVrm1(const GltfCharacter& character, RigDetection& detection) {
  const auto extensions = character.json.find("extensions");
  if (extensions == character.json.end() || !extensions->contains("VRMC_vrm")) return false;
  const ordered_json& vrm = (*extensions)["VRMC_vrm"];
  Rig& rig = detection.rig;
  rig.source = "VRM 1.0 (VRMC_vrm)";
  rig.body_forward = Vec3::UnitZ();  // VRM 1.0 characters face +Z
  auto bone = [&](const char* name) -> int {
    const ordered_json* bones = nullptr;
    if (vrm.contains("humanoid") && vrm["humanoid"].contains("humanBones")) {
      bones = &vrm["humanoid"]["humanBones"];
    }
    if (bones == nullptr || !bones->contains(name) || !(*bones)[name].contains("node")) return -1;
    return JsonNodeIndex((*bones)[name]["node"], character);
  };
  rig.left_eye.node = bone("leftEye");
  rig.right_eye.node = bone("rightEye");
  rig.head.node = bone("head");
  if (const int neck = bone("neck"); neck >= 0) rig.neck = RigNode{neck, {}, {}};
  if (vrm.contains("expressions") && vrm["expressions"].contains("preset") &&
      vrm["expressions"]["preset"].contains("blink")) {
    const ordered_json& blink = vrm["expressions"]["preset"]["blink"];
    if (blink.contains("morphTargetBinds") && blink["morphTargetBinds"].is_array()) {
      for (const ordered_json& bind : blink["morphTargetBinds"]) {
        const int node = bind.contains("node") ? JsonNodeIndex(bind["node"], character) : -1;
        if (node < 0 || !bind.contains("index") || !bind["index"].is_number_integer()) continue;
        const double weight = bind.contains("weight") && bind["weight"].is_number()
                                  ? bind["weight"].get<double>()
                                  : 1.0;
        const int index = SmallIndex(bind["index"]) ? bind["index"].get<int>() : -1;
        const std::string field = "extensions.VRMC_vrm.expressions.preset.blink.morphTargetBinds";
        if (Status s = CheckBlinkBind(character, node, index, weight, field); !s.ok()) {
          detection.problems.push_back(s.message());
          continue;
        }
        rig.blinks.push_back({node, index, weight});
      }
    }
  }
  return true;
}

bool DetectVrm0(const GltfCharacter& character, RigDetection& detection) {
  const auto extensions = character.json.find("extensions");
  if (extensions == character.json.end() || !extensions->contains("VRM")) return false;
  const ordered_json& vrm = (*extensions)["VRM"];
  Rig& rig = detection.rig;
  rig.source = "VRM 0.x (VRM)";
  rig.body_forward = -Vec3::UnitZ();  // VRM 0.x characters face -Z
  if (vrm.contains("humanoid") && vrm["humanoid"].contains("humanBones") &&
      vrm["humanoid"]["humanBones"].is_array()) {
    for (const ordered_json& bone : vrm["humanoid"]["humanBones"]) {
      if (!bone.contains("bone") || !bone["bone"].is_string() || !bone.contains("node")) continue;
      const std::string name = bone["bone"].get<std::string>();
      const int node = JsonNodeIndex(bone["node"], character);
      if (name == "leftEye") rig.left_eye.node = node;
      if (name == "rightEye") rig.right_eye.node = node;
      if (name == "head") rig.head.node = node;
      if (name == "neck" && node >= 0) rig.neck = RigNode{node, {}, {}};
    }
  }
  if (vrm.contains("blendShapeMaster") && vrm["blendShapeMaster"].contains("blendShapeGroups")) {
    for (const ordered_json& group : vrm["blendShapeMaster"]["blendShapeGroups"]) {
      if (!group.contains("presetName") || group["presetName"] != "blink") continue;
      if (!group.contains("binds") || !group["binds"].is_array()) continue;
      for (const ordered_json& bind : group["binds"]) {
        if (!bind.contains("mesh") || !bind.contains("index")) continue;
        if (!bind["mesh"].is_number_integer() || !bind["index"].is_number_integer()) continue;
        // VRM 0.x weights are 0-100 and bind meshes, not nodes: every node using the mesh.
        const double weight = bind.contains("weight") && bind["weight"].is_number()
                                  ? bind["weight"].get<double>() / 100.0
                                  : 1.0;
        const int mesh = SmallIndex(bind["mesh"]) ? bind["mesh"].get<int>() : -1;
        const int index = SmallIndex(bind["index"]) ? bind["index"].get<int>() : -1;
        const std::string field = "extensions.VRM.blendShapeMaster.blendShapeGroups (blink)";
        if (mesh < 0 || size_t(mesh) >= character.meshes.size()) {
          detection.problems.push_back(character.path + ": " + field + ": mesh " +
                                       bind["mesh"].dump() + " is out of range");
          continue;
        }
        for (size_t n = 0; n < character.nodes.size(); ++n) {
          if (character.nodes[n].mesh != mesh) continue;
          if (Status s = CheckBlinkBind(character, int(n), index, weight, field); !s.ok()) {
            detection.problems.push_back(s.message());
            continue;
          }
          rig.blinks.push_back({static_cast<int>(n), index, weight});
        }
      }
    }
  }
  return true;
}

void DetectByNames(const GltfCharacter& character, RigDetection& detection) {
  Rig& rig = detection.rig;
  if (rig.source.empty()) rig.source = "node and morph target names";
  if (rig.left_eye.node < 0) {
    rig.left_eye.node = FindNodeByNames(character, {"lefteye", "eyel", "leye", "eyeleft",
                                                    "lefteyeball", "eyeballl", "eyeballleft"});
  }
  if (rig.right_eye.node < 0) {
    rig.right_eye.node = FindNodeByNames(character, {"righteye", "eyer", "reye", "eyeright",
                                                     "righteyeball", "eyeballr", "eyeballright"});
  }
  if (rig.head.node < 0) rig.head.node = FindNodeByNames(character, {"head"});
  if (!rig.neck) {
    if (const int neck = FindNodeByNames(character, {"neck"}); neck >= 0) {
      rig.neck = RigNode{neck, {}, {}};
    }
  }
  if (rig.blinks.empty()) {
    std::vector<MorphMatch> both =
        FindMorphs(character, {"blink", "eyeblink", "eyesclosed", "eyeclose", "fcleyeclose",
                               "blinkboth", "eyesblink", "blinkeyes"});
    if (both.empty()) {
      both = FindMorphs(character,
                        {"eyeblinkl", "eyeblinkleft", "blinkl", "blinkleft", "eyeblinkr",
                         "eyeblinkright", "blinkr", "blinkright", "fcleyeclosel", "fcleyecloser"});
    }
    for (const MorphMatch& match : both) rig.blinks.push_back({match.node, match.target, 1.0});
  }
}

}  // namespace

RigDetection DetectRig(const GltfCharacter& character) {
  RigDetection detection;
  if (!DetectVrm1(character, detection)) DetectVrm0(character, detection);
  const bool from_vrm = !detection.rig.source.empty();
  DetectByNames(character, detection);  // fills what VRM left out
  Rig& rig = detection.rig;
  if (rig.neck) rig.neck_share = 0.3;
  if (rig.left_eye.node < 0) detection.missing.push_back("left eye");
  if (rig.right_eye.node < 0) detection.missing.push_back("right eye");
  if (rig.head.node < 0) detection.missing.push_back("head");
  if (rig.blinks.empty()) {
    detection.notes.push_back("no blink morph target found: the bake will have no blinks");
  }
  if (from_vrm) {
    detection.notes.push_back(
        "VRM runtimes may drive the eyes (lookAt) and blink expression themselves at run time");
  }
  return detection;
}

namespace {

Result<int> ResolveNode(const nlohmann::json& value, const std::string& field,
                        const std::string& source, const GltfCharacter& character) {
  if (value.is_number_integer()) {
    const int index = value.get<int>();
    if (index < 0 || size_t(index) >= character.nodes.size()) {
      return Status::Error(source + ": " + field + ": node index " + std::to_string(index) +
                           " is out of range (the file has " +
                           std::to_string(character.nodes.size()) + " nodes)");
    }
    return index;
  }
  if (value.is_string()) {
    const std::string name = value.get<std::string>();
    for (size_t n = 0; n < character.nodes.size(); ++n) {
      if (character.nodes[n].name == name) return static_cast<int>(n);
    }
    return Status::Error(source + ": " + field + ": no node named '" + name + "' in " +
                         character.path);
  }
  return Status::Error(source + ": " + field + ": expected a node name or index");
}

Result<RigNode> ParseRigNode(const nlohmann::json& value, const std::string& field,
                             const std::string& source, const GltfCharacter& character,
                             double* share) {
  if (Status s = ExpectObject(value, source, field); !s.ok()) return s;
  const JsonObject object(value, source, field);
  std::set<std::string> known = {"node", "forward", "up"};
  if (share != nullptr) known.insert("share");
  if (Status s = object.OnlyFields(known); !s.ok()) return s;
  if (!object.Has("node")) return object.Error("node", "missing");
  Result<int> node = ResolveNode(value["node"], field + ".node", source, character);
  if (!node.ok()) return node.status();
  RigNode rig_node;
  rig_node.node = node.value();
  Vec3 axis;
  if (object.Has("forward")) {
    if (Status s = object.Vector3("forward", axis, true); !s.ok()) return s;
    if (axis.norm() < 1e-9) return object.Error("forward", "a zero vector has no direction");
    rig_node.forward = axis.normalized();
  }
  if (object.Has("up")) {
    if (Status s = object.Vector3("up", axis, true); !s.ok()) return s;
    if (axis.norm() < 1e-9) return object.Error("up", "a zero vector has no direction");
    rig_node.up = axis.normalized();
  }
  if (rig_node.forward && rig_node.up && rig_node.forward->cross(*rig_node.up).norm() < 1e-6) {
    return object.Error("up", "parallel to forward");
  }
  if (share != nullptr && object.Has("share")) {
    if (Status s = object.Number("share", *share, true); !s.ok()) return s;
    if (*share < 0.0 || *share > 1.0) return object.Error("share", "must be within [0, 1]");
  }
  return rig_node;
}

}  // namespace

Result<Rig> ParseRigJson(const std::string& text, const std::string& source,
                         const GltfCharacter& character) {
  Result<nlohmann::json> parsed = ParseJsonText(text, source);
  if (!parsed.ok()) return parsed.status();
  const nlohmann::json& document = parsed.value();
  if (Status s = ExpectObject(document, source, ""); !s.ok()) return s;
  const JsonObject root(document, source, "");
  if (Status s = root.OnlyFields(
          {"format", "version", "left_eye", "right_eye", "head", "neck", "blink", "body_forward"});
      !s.ok()) {
    return s;
  }
  std::string format;
  if (Status s = root.String("format", format, true); !s.ok()) return s;
  if (format != "gazebake-rig") return root.Error("format", "expected \"gazebake-rig\"");
  double version = 0;
  if (Status s = root.Number("version", version, true); !s.ok()) return s;
  if (version != 1) return root.Error("version", "this gazebake reads rig files of version 1");
  Rig rig;
  rig.source = source;
  for (auto [key, target] : {std::pair<const char*, RigNode*>{"left_eye", &rig.left_eye},
                             {"right_eye", &rig.right_eye},
                             {"head", &rig.head}}) {
    if (!root.Has(key)) return root.Error(key, "missing");
    Result<RigNode> node = ParseRigNode(document[key], key, source, character, nullptr);
    if (!node.ok()) return node.status();
    *target = node.value();
  }
  if (root.Has("neck")) {
    rig.neck_share = 0.3;
    Result<RigNode> node =
        ParseRigNode(document["neck"], "neck", source, character, &rig.neck_share);
    if (!node.ok()) return node.status();
    rig.neck = node.value();
  }
  if (root.Has("body_forward")) {
    if (Status s = root.Vector3("body_forward", rig.body_forward, true); !s.ok()) return s;
    const Vec3 horizontal(rig.body_forward.x(), 0.0, rig.body_forward.z());
    if (horizontal.norm() < 1e-6) return root.Error("body_forward", "must not be vertical");
    rig.body_forward = horizontal.normalized();
  }
  const nlohmann::json* blinks = nullptr;
  if (Status s = root.Array("blink", blinks, false); !s.ok()) return s;
  if (blinks != nullptr) {
    for (size_t i = 0; i < blinks->size(); ++i) {
      const std::string field = "blink[" + std::to_string(i) + "]";
      const nlohmann::json& value = (*blinks)[i];
      if (Status s = ExpectObject(value, source, field); !s.ok()) return s;
      const JsonObject object(value, source, field);
      if (Status s = object.OnlyFields({"node", "target", "weight"}); !s.ok()) return s;
      if (!object.Has("node")) return object.Error("node", "missing");
      Result<int> node = ResolveNode(value["node"], field + ".node", source, character);
      if (!node.ok()) return node.status();
      const int mesh = character.nodes[size_t(node.value())].mesh;
      if (mesh < 0) {
        return object.Error("node", NodeLabel(character, node.value()) + " has no mesh");
      }
      const GltfMeshInfo& info = character.meshes[size_t(mesh)];
      BlinkBind bind;
      bind.node = node.value();
      if (!object.Has("target")) return object.Error("target", "missing");
      const nlohmann::json& target = value["target"];
      if (target.is_number_integer()) {
        bind.target = target.get<int>();
        if (bind.target < 0 || bind.target >= info.target_count) {
          return object.Error("target", "morph target " + std::to_string(bind.target) +
                                            " is out of range (the mesh of " +
                                            NodeLabel(character, bind.node) + " has " +
                                            std::to_string(info.target_count) + ")");
        }
      } else if (target.is_string()) {
        const auto it = std::find(info.target_names.begin(), info.target_names.end(),
                                  target.get<std::string>());
        if (it == info.target_names.end()) {
          return object.Error("target", "no morph target named '" + target.get<std::string>() +
                                            "' on " + NodeLabel(character, bind.node));
        }
        bind.target = static_cast<int>(it - info.target_names.begin());
      } else {
        return object.Error("target", "expected a morph target index or name");
      }
      if (Status s = object.Number("weight", bind.weight, false); !s.ok()) return s;
      rig.blinks.push_back(bind);
    }
  }
  return rig;
}

Result<Rig> LoadRig(const std::string& path, const GltfCharacter& character) {
  Result<std::string> text = ReadTextFile(path);
  if (!text.ok()) return text.status();
  return ParseRigJson(text.value(), path, character);
}

CharacterHead CharacterHeadFromRig(const GltfCharacter& character, const Rig& rig) {
  CharacterHead head;
  head.body_rotation = BodyRotation(rig.body_forward);
  const Quat to_body = head.body_rotation.conjugate();
  head.head_pivot = character.nodes[size_t(rig.head.node)].rest_position;
  head.left_eye_offset =
      to_body * (character.nodes[size_t(rig.left_eye.node)].rest_position - head.head_pivot);
  head.right_eye_offset =
      to_body * (character.nodes[size_t(rig.right_eye.node)].rest_position - head.head_pivot);
  if (rig.neck) {
    head.neck_pivot = character.nodes[size_t(rig.neck->node)].rest_position;
    head.neck_share = rig.neck_share;
  }
  return head;
}

std::string InspectReport(const GltfCharacter& character, const RigDetection& detection) {
  std::ostringstream out;
  const Rig& rig = detection.rig;
  out << character.path << ": " << (character.is_glb ? "GLB" : "glTF") << ", "
      << character.nodes.size() << " nodes, " << character.meshes.size() << " meshes, "
      << character.animation_names.size() << " animations\n";
  for (const std::string& name : character.animation_names) out << "  animation: " << name << "\n";
  out << "rig found from: " << rig.source << "\n";
  auto describe = [&](const char* what, int node) {
    out << "  " << what << ": ";
    if (node < 0) {
      out << "MISSING\n";
      return;
    }
    const Vec3& p = character.nodes[size_t(node)].rest_position;
    out << NodeLabel(character, node) << " at (" << p.x() << ", " << p.y() << ", " << p.z()
        << ")\n";
  };
  describe("left eye", rig.left_eye.node);
  describe("right eye", rig.right_eye.node);
  describe("head", rig.head.node);
  if (rig.neck) {
    describe("neck", rig.neck->node);
    out << "    takes " << rig.neck_share << " of the head's rotation\n";
  }
  out << "  body forward: (" << rig.body_forward.x() << ", " << rig.body_forward.y() << ", "
      << rig.body_forward.z() << ")\n";
  for (const BlinkBind& bind : rig.blinks) {
    const GltfMeshInfo& mesh = character.meshes[size_t(character.nodes[size_t(bind.node)].mesh)];
    const std::string target_name = size_t(bind.target) < mesh.target_names.size()
                                        ? " '" + mesh.target_names[size_t(bind.target)] + "'"
                                        : "";
    out << "  blink: " << NodeLabel(character, bind.node) << " morph target " << bind.target
        << target_name << " weight " << bind.weight << "\n";
  }
  for (const std::string& note : detection.notes) out << "note: " << note << "\n";
  if (!detection.missing.empty()) {
    out << "missing: ";
    for (size_t i = 0; i < detection.missing.size(); ++i) {
      out << (i ? ", " : "") << detection.missing[i];
    }
    out << ". Map them in a rig file (--rig; see docs/characters.md).\n";
  }
  return out.str();
}

std::vector<std::string> ExternalResourceUris(const GltfCharacter& character) {
  std::vector<std::string> uris;
  for (const char* array : {"buffers", "images"}) {
    const auto it = character.json.find(array);
    if (it == character.json.end() || !it->is_array()) continue;
    for (const ordered_json& item : *it) {
      if (!item.contains("uri") || !item["uri"].is_string()) continue;
      const std::string uri = item["uri"].get<std::string>();
      if (uri.rfind("data:", 0) == 0) continue;
      uris.push_back(uri);
    }
  }
  return uris;
}

namespace {

std::string Base64(const std::string& bytes) {
  static const char* kAlphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  size_t i = 0;
  for (; i + 2 < bytes.size(); i += 3) {
    const uint32_t v = (uint32_t(uint8_t(bytes[i])) << 16) |
                       (uint32_t(uint8_t(bytes[i + 1])) << 8) | uint32_t(uint8_t(bytes[i + 2]));
    for (int k = 3; k >= 0; --k) out.push_back(kAlphabet[(v >> (6 * k)) & 63]);
  }
  if (i < bytes.size()) {
    uint32_t v = uint32_t(uint8_t(bytes[i])) << 16;
    if (i + 1 < bytes.size()) v |= uint32_t(uint8_t(bytes[i + 1])) << 8;
    out.push_back(kAlphabet[(v >> 18) & 63]);
    out.push_back(kAlphabet[(v >> 12) & 63]);
    out.push_back(i + 1 < bytes.size() ? kAlphabet[(v >> 6) & 63] : '=');
    out.push_back('=');
  }
  return out;
}

// Collects the new binary data and the JSON objects that describe it.
class AnimationData {
 public:
  explicit AnimationData(size_t base_offset) : base_offset_(base_offset) {}

  // Appends float data as one buffer view and accessor; returns the accessor index.
  int AddFloats(ordered_json& document, int buffer, const std::vector<float>& values,
                const char* type, int components, bool with_min_max) {
    while ((base_offset_ + data_.size()) % 4 != 0) data_.push_back('\0');
    const size_t offset = base_offset_ + data_.size();
    data_.append(reinterpret_cast<const char*>(values.data()), values.size() * sizeof(float));
    ordered_json view;
    view["buffer"] = buffer;
    view["byteOffset"] = offset;
    view["byteLength"] = values.size() * sizeof(float);
    document["bufferViews"].push_back(view);
    ordered_json accessor;
    accessor["bufferView"] = document["bufferViews"].size() - 1;
    accessor["componentType"] = 5126;  // FLOAT
    accessor["count"] = values.size() / size_t(components);
    accessor["type"] = type;
    if (with_min_max) {
      // Exact float32 extremes: the validator compares them with the data.
      const auto [low, high] = std::minmax_element(values.begin(), values.end());
      accessor["min"] = ordered_json::array({static_cast<double>(*low)});
      accessor["max"] = ordered_json::array({static_cast<double>(*high)});
    }
    document["accessors"].push_back(accessor);
    return static_cast<int>(document["accessors"].size() - 1);
  }

  const std::string& bytes() const { return data_; }
  size_t end() const { return base_offset_ + data_.size(); }

 private:
  size_t base_offset_;
  std::string data_;
};

struct AnimatedNode {
  int node;
  // World rotation wanted at frame i, for the node's forward and up axes.
  std::function<Eigen::Matrix3d(size_t)> look;
};

}  // namespace

struct GazeAnimationWriter::State {
  explicit State(const GltfCharacter& c)
      : character(c),
        document(c.json),
        names(c.animation_names),
        append_to_bin(c.is_glb && c.has_bin_chunk),
        data(append_to_bin ? c.bin.size() : 0) {
    // Buffer: the GLB's BIN chunk grows; otherwise a new buffer with a data URI.
    if (!document.contains("buffers")) document["buffers"] = ordered_json::array();
    if (!document.contains("bufferViews")) document["bufferViews"] = ordered_json::array();
    if (!document.contains("accessors")) document["accessors"] = ordered_json::array();
    buffer = append_to_bin ? 0 : static_cast<int>(document["buffers"].size());
  }
  const GltfCharacter& character;
  ordered_json document;
  std::vector<std::string> names;
  bool append_to_bin;
  int buffer = 0;
  AnimationData data;
};

GazeAnimationWriter::GazeAnimationWriter(const GltfCharacter& character)
    : state_(std::make_unique<State>(character)) {}
GazeAnimationWriter::~GazeAnimationWriter() = default;

Status GazeAnimationWriter::Add(const Rig& rig, const TrackFrames& frames,
                                const GazeAnimationOptions& options) {
  const GltfCharacter& character = state_->character;
  ordered_json& document = state_->document;
  std::vector<std::string>& names = state_->names;
  AnimationData& data = state_->data;
  const int buffer = state_->buffer;
  int replace_index = -1;
  for (size_t i = 0; i < names.size(); ++i) {
    if (names[i] != options.name) continue;
    if (!options.replace) {
      return Status::Error(character.path + ": already has an animation named '" + options.name +
                           "' (use --replace to replace it, or --animation-name)");
    }
    replace_index = static_cast<int>(i);
  }
  const size_t n = frames.size();
  const Quat body = BodyRotation(rig.body_forward);

  // Each animated node's world look frame per output frame, in the body's terms.
  std::vector<AnimatedNode> animated;
  auto head_rotation = [&](size_t i) { return body * frames.head_rotation[i]; };
  if (rig.neck && rig.neck_share > 0.0) {
    animated.push_back({rig.neck->node, [&, share = rig.neck_share](size_t i) {
                          const Quat neck =
                              body * Quat::Identity().slerp(share, frames.head_rotation[i]);
                          return LookFrame(neck * Vec3::UnitZ(), neck * Vec3::UnitY());
                        }});
  }
  animated.push_back({rig.head.node, [&](size_t i) {
                        const Quat q = head_rotation(i);
                        return LookFrame(q * Vec3::UnitZ(), q * Vec3::UnitY());
                      }});
  animated.push_back({rig.left_eye.node, [&](size_t i) {
                        const Quat q = head_rotation(i) * frames.left_eye_rotation[i];
                        return LookFrame(q * Vec3::UnitZ(), q * Vec3::UnitY());
                      }});
  animated.push_back({rig.right_eye.node, [&](size_t i) {
                        const Quat q = head_rotation(i) * frames.right_eye_rotation[i];
                        return LookFrame(q * Vec3::UnitZ(), q * Vec3::UnitY());
                      }});
  auto rig_node_of = [&](int node) -> const RigNode* {
    if (rig.neck && rig.neck->node == node) return &*rig.neck;
    if (rig.head.node == node) return &rig.head;
    if (rig.left_eye.node == node) return &rig.left_eye;
    return &rig.right_eye;
  };

  // Local rotations: each node's wanted world rotation under its parent's new one.
  // A parent that is not animated moves with its nearest animated ancestor.
  std::map<int, std::vector<Quat>> world_rotations;  // ordered by node index: deterministic
  std::map<int, std::vector<Quat>> local_rotations;
  for (const AnimatedNode& item : animated) {
    const GltfNodeInfo& info = character.nodes[size_t(item.node)];
    const RigNode& rig_node = *rig_node_of(item.node);
    const Quat rest_to_local = info.rest_rotation.conjugate();
    const Vec3 forward = rig_node.forward.value_or(rest_to_local * (body * Vec3::UnitZ()));
    const Vec3 up = rig_node.up.value_or(rest_to_local * (body * Vec3::UnitY()));
    const Eigen::Matrix3d axes_inverse = LookFrame(forward, up).transpose();
    // Nearest animated ancestor, and the parent's rest rotation relative to it.
    int ancestor = info.parent;
    while (ancestor >= 0 && !world_rotations.contains(ancestor)) {
      ancestor = character.nodes[size_t(ancestor)].parent;
    }
    const Quat parent_rest =
        info.parent >= 0 ? character.nodes[size_t(info.parent)].rest_rotation : Quat::Identity();
    std::vector<Quat>& world = world_rotations[item.node];
    std::vector<Quat>& local = local_rotations[item.node];
    world.resize(n);
    local.resize(n);
    for (size_t i = 0; i < n; ++i) {
      world[i] = Quat(item.look(i) * axes_inverse).normalized();
      Quat parent_world = parent_rest;
      if (ancestor >= 0) {
        const Quat& ancestor_rest = character.nodes[size_t(ancestor)].rest_rotation;
        parent_world = world_rotations[ancestor][i] * ancestor_rest.conjugate() * parent_rest;
      }
      Quat q = (parent_world.conjugate() * world[i]).normalized();
      // One hemisphere throughout: no sign flips between keys.
      if (i > 0 ? q.dot(local[i - 1]) < 0.0 : q.w() < 0.0) q.coeffs() = -q.coeffs();
      local[i] = q;
    }
  }

  std::vector<float> times(n);
  for (size_t i = 0; i < n; ++i) times[i] = static_cast<float>(frames.t[i] - options.start_s);
  const int time_accessor = data.AddFloats(document, buffer, times, "SCALAR", 1, true);

  ordered_json animation;
  animation["name"] = options.name;
  animation["channels"] = ordered_json::array();
  animation["samplers"] = ordered_json::array();
  auto add_channel = [&](int node, const char* path, int output) {
    ordered_json sampler;
    sampler["input"] = time_accessor;
    sampler["interpolation"] = "LINEAR";
    sampler["output"] = output;
    animation["samplers"].push_back(sampler);
    ordered_json channel;
    channel["sampler"] = animation["samplers"].size() - 1;
    channel["target"] = {{"node", node}, {"path", path}};
    animation["channels"].push_back(channel);
  };
  for (const auto& [node, rotations] : local_rotations) {
    std::vector<float> values;
    values.reserve(n * 4);
    for (const Quat& q : rotations) {
      // float32 components renormalised so the stored quaternion is unit.
      Eigen::Vector4f v(float(q.x()), float(q.y()), float(q.z()), float(q.w()));
      v.normalize();
      values.insert(values.end(), {v[0], v[1], v[2], v[3]});
    }
    add_channel(node, "rotation", data.AddFloats(document, buffer, values, "VEC4", 4, false));
  }
  // Blink: one weights channel per mesh node, other targets at their defaults.
  std::map<int, std::vector<const BlinkBind*>> binds_by_node;
  for (const BlinkBind& bind : rig.blinks) binds_by_node[bind.node].push_back(&bind);
  for (const auto& [node, binds] : binds_by_node) {
    const GltfMeshInfo& mesh = character.meshes[size_t(character.nodes[size_t(node)].mesh)];
    // The node's own weights override the mesh's (both checked against the
    // target count when the file was loaded).
    const std::vector<double>& node_weights = character.nodes[size_t(node)].weights;
    const std::vector<double> defaults = node_weights.empty() ? mesh.default_weights : node_weights;
    std::vector<float> values;
    values.reserve(n * defaults.size());
    for (size_t i = 0; i < n; ++i) {
      std::vector<double> weights = defaults;
      for (const BlinkBind* bind : binds) {
        weights[size_t(bind->target)] += frames.blink[i] * bind->weight;
      }
      for (double w : weights) values.push_back(static_cast<float>(w));
    }
    add_channel(node, "weights", data.AddFloats(document, buffer, values, "SCALAR", 1, false));
  }
  if (!options.provenance.is_null()) animation["extras"] = {{"gazebake", options.provenance}};

  if (replace_index >= 0) {
    document["animations"][size_t(replace_index)] = animation;
  } else {
    if (!document.contains("animations")) document["animations"] = ordered_json::array();
    document["animations"].push_back(animation);
    names.push_back(options.name);
  }
  return Status::Ok();
}

Result<std::string> GazeAnimationWriter::Serialise() const {
  const GltfCharacter& character = state_->character;
  ordered_json document = state_->document;
  const AnimationData& data = state_->data;
  const bool append_to_bin = state_->append_to_bin;
  if (append_to_bin) {
    document["buffers"][0]["byteLength"] = data.end();
  } else {
    ordered_json new_buffer;
    new_buffer["byteLength"] = data.bytes().size();
    new_buffer["uri"] = "data:application/octet-stream;base64," + Base64(data.bytes());
    document["buffers"].push_back(new_buffer);
  }

  if (!character.is_glb) return document.dump(2) + "\n";

  // GLB: header, JSON chunk padded with spaces, BIN chunk padded with zeros.
  std::string json_chunk = document.dump();
  while (json_chunk.size() % 4 != 0) json_chunk.push_back(' ');
  std::string bin_chunk;
  if (append_to_bin) {
    bin_chunk.assign(character.bin.begin(), character.bin.end());
    bin_chunk += data.bytes();
  } else if (character.has_bin_chunk) {
    bin_chunk.assign(character.bin.begin(), character.bin.end());
  }
  while (bin_chunk.size() % 4 != 0) bin_chunk.push_back('\0');
  const bool write_bin = append_to_bin || character.has_bin_chunk;
  std::string out;
  const size_t total = 12 + 8 + json_chunk.size() + (write_bin ? 8 + bin_chunk.size() : 0);
  if (total > 0xFFFFFFFFull) {
    return Status::Error(character.path + ": the output would be " + std::to_string(total) +
                         " bytes, more than a GLB can hold (4 GiB)");
  }
  AppendU32(out, kGlbMagic);
  AppendU32(out, 2);
  AppendU32(out, static_cast<uint32_t>(total));
  AppendU32(out, static_cast<uint32_t>(json_chunk.size()));
  AppendU32(out, kChunkJson);
  out += json_chunk;
  if (write_bin) {
    AppendU32(out, static_cast<uint32_t>(bin_chunk.size()));
    AppendU32(out, kChunkBin);
    out += bin_chunk;
  }
  return out;
}

Result<std::string> BakeGazeAnimation(const GltfCharacter& character, const Rig& rig,
                                      const TrackFrames& frames,
                                      const GazeAnimationOptions& options) {
  GazeAnimationWriter writer(character);
  if (Status s = writer.Add(rig, frames, options); !s.ok()) return s;
  return writer.Serialise();
}

}  // namespace gazebake::io
