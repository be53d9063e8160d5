#include <algorithm>
#include <set>

#include "gazebake_io/file_io.h"
#include "gazebake_io/rig.h"
#include "gltf/character_support.h"
#include "support/json_fields.h"

namespace gazebake::io {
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
  if (character.nodes[size_t(node.value())].skinned) {
    return Status::Error(source + ": " + field + ".node: " + NodeLabel(character, node.value()) +
                         " is a skinned mesh, which glTF places by its joints (its own "
                         "transform moves nothing): map the joint (bone) instead");
  }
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

// A list of morph binds ("blink", "lid_up", "lid_down"): node, target (index or name), weight.
Status ParseMorphBinds(const JsonObject& root, const char* key, const GltfCharacter& character,
                       std::vector<BlinkBind>& out) {
  const std::string& source = root.source();
  const nlohmann::json* blinks = nullptr;
  if (Status s = root.Array(key, blinks, false); !s.ok()) return s;
  if (blinks != nullptr) {
    for (size_t i = 0; i < blinks->size(); ++i) {
      const std::string field = std::string(key) + "[" + std::to_string(i) + "]";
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
      out.push_back(bind);
    }
  }
  return Status::Ok();
}

}  // namespace

Result<Rig> ParseRigJson(const std::string& text, const std::string& source,
                         const GltfCharacter& character) {
  Result<nlohmann::json> parsed = ParseJsonText(text, source);
  if (!parsed.ok()) return parsed.status();
  const nlohmann::json& document = parsed.value();
  if (Status s = ExpectObject(document, source, ""); !s.ok()) return s;
  const JsonObject root(document, source, "");
  if (Status s =
          root.OnlyFields({"format", "version", "left_eye", "right_eye", "head", "neck", "torso",
                           "blink", "lid_up", "lid_down", "lid_range_deg", "body_forward"});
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
  if (root.Has("torso")) {
    Result<RigNode> node = ParseRigNode(document["torso"], "torso", source, character, nullptr);
    if (!node.ok()) return node.status();
    rig.torso = node.value();
  }
  if (root.Has("body_forward")) {
    if (Status s = root.Vector3("body_forward", rig.body_forward, true); !s.ok()) return s;
    const Vec3 horizontal(rig.body_forward.x(), 0.0, rig.body_forward.z());
    if (horizontal.norm() < 1e-6) return root.Error("body_forward", "must not be vertical");
    rig.body_forward = horizontal.normalized();
  }
  for (auto [key, out] : {std::pair<const char*, std::vector<BlinkBind>*>{"blink", &rig.blinks},
                          {"lid_up", &rig.lid_up},
                          {"lid_down", &rig.lid_down}}) {
    if (Status s = ParseMorphBinds(root, key, character, *out); !s.ok()) return s;
  }
  if (Status s = root.NumberIn("lid_range_deg", rig.lid_range_deg, 1.0, 90.0, false); !s.ok())
    return s;
  return rig;
}

Result<Rig> LoadRig(const std::string& path, const GltfCharacter& character) {
  Result<std::string> text = ReadTextFile(path);
  if (!text.ok()) return text.status();
  return ParseRigJson(text.value(), path, character);
}

}  // namespace gazebake::io
