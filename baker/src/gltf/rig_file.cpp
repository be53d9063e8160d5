#include <algorithm>
#include <set>
#include <sstream>

#include "gazebake_io/file_io.h"
#include "gazebake_io/rig.h"
#include "gltf/character_support.h"
#include "support/json_fields.h"

namespace gazebake::io {
namespace {

Result<int> ResolveNode(const nlohmann::json& value, const std::string& field,
                        const std::string& source, const GltfCharacter& character) {
  if (value.is_number_integer()) {
    // Checked as the integer it is (4294967299 is not node 3), shown as written.
    const std::optional<int> index = IndexBelow(value, character.nodes.size());
    if (!index) {
      return Status::Error(source + ": " + field + ": node index " + value.dump() +
                           " is out of range (the file has " +
                           std::to_string(character.nodes.size()) + " nodes)");
    }
    return *index;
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
        const std::optional<int> index =
            IndexBelow(target, static_cast<size_t>(std::max(info.target_count, 0)));
        bind.target = index.value_or(-1);
        if (!index) {
          return object.Error("target", "morph target " + target.dump() +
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

namespace {

// The parts that animate a node, by their rig-file key.
struct NodePart {
  const char* key;
  int* node;  // -1: the rig has none
};

std::vector<NodePart> NodeParts(Rig& rig) {
  return {{"left_eye", &rig.left_eye.node},
          {"right_eye", &rig.right_eye.node},
          {"head", &rig.head.node},
          {"neck", rig.neck ? &rig.neck->node : nullptr},
          {"torso", rig.torso ? &rig.torso->node : nullptr}};
}

std::string* PartSource(Rig& rig, const std::string& key) {
  if (key == "left_eye") return &rig.from.left_eye;
  if (key == "right_eye") return &rig.from.right_eye;
  if (key == "head") return &rig.from.head;
  if (key == "neck") return &rig.from.neck;
  return &rig.from.torso;
}

void DropPart(Rig& rig, const std::string& key) {
  if (key == "left_eye") rig.left_eye.node = -1;
  if (key == "right_eye") rig.right_eye.node = -1;
  if (key == "head") rig.head.node = -1;
  if (key == "neck") rig.neck.reset();
  if (key == "torso") rig.torso.reset();
  PartSource(rig, key)->clear();
}

// Each part drives its own node: two parts on one node would write two
// rotations to it, and the second would silently win. Two the file names are
// refused; a detected part on a node the file gave another part is dropped
// (the file is what the user said), with a note.
Status CheckDistinctNodes(Rig& rig, const std::set<std::string>& named, const std::string& source,
                          const GltfCharacter& character, std::vector<std::string>& notes) {
  for (bool again = true; again;) {
    again = false;
    const std::vector<NodePart> parts = NodeParts(rig);
    for (size_t i = 0; i < parts.size() && !again; ++i) {
      for (size_t j = i + 1; j < parts.size() && !again; ++j) {
        if (parts[i].node == nullptr || parts[j].node == nullptr || *parts[i].node < 0 ||
            *parts[i].node != *parts[j].node) {
          continue;
        }
        const bool named_i = named.contains(parts[i].key);
        const bool named_j = named.contains(parts[j].key);
        const std::string node = NodeLabel(character, *parts[i].node);
        if (named_i == named_j) {
          return Status::Error(source + ": " + parts[i].key + " and " + parts[j].key +
                               " both name " + node + " (each part needs a node of its own)");
        }
        const std::string dropped = named_i ? parts[j].key : parts[i].key;
        const std::string kept = named_i ? parts[i].key : parts[j].key;
        if (dropped != "neck" && dropped != "torso") {
          return Status::Error(source + ": " + kept + " names " + node +
                               ", which is the detected " + dropped + ": name the " + dropped +
                               "'s node too (each part needs a node of its own)");
        }
        notes.push_back("the detected " + dropped + " (" + node + ") is the rig file's " + kept +
                        ": the " + dropped + " is left out");
        DropPart(rig, dropped);
        again = true;
      }
    }
  }
  return Status::Ok();
}

// "gaze_origin": {"node": N, "offset": [x, y, z]}: where a character without
// eye nodes looks from, the node's rest position plus an offset in the body's
// frame (+Y up, +Z forward, metres). With no eyes and no eye shapes the head
// carries the gaze, from there or from kFacePointFromHeadPivot.
Status GazeOrigin(const JsonObject& root, const nlohmann::json& document,
                  const GltfCharacter& character, Rig& rig) {
  const bool eyes = rig.left_eye.node >= 0 || rig.right_eye.node >= 0;
  const Quat body = BodyRotation(rig.body_forward);
  if (root.Has("gaze_origin")) {
    if (eyes) {
      return root.Error("gaze_origin",
                        "the rig has eye nodes, which the gaze starts from: a gaze origin is for "
                        "characters without them");
    }
    const nlohmann::json& value = document["gaze_origin"];
    if (Status s = ExpectObject(value, root.source(), "gaze_origin"); !s.ok()) return s;
    const JsonObject object(value, root.source(), "gaze_origin");
    if (Status s = object.OnlyFields({"node", "offset"}); !s.ok()) return s;
    if (!object.Has("node")) return object.Error("node", "missing");
    Result<int> node = ResolveNode(value["node"], "gaze_origin.node", root.source(), character);
    if (!node.ok()) return node.status();
    Vec3 offset = Vec3::Zero();
    if (Status s = object.Vector3("offset", offset, false); !s.ok()) return s;
    if (offset.norm() > 1.0) return object.Error("offset", "farther than 1 m from the node");
    rig.gaze_origin = character.nodes[size_t(node.value())].rest_position + body * offset;
    rig.from.gaze_origin = "rig file " + root.source();
  }
  rig.head_carries_gaze = !eyes && !rig.eyes_by_look_at && rig.look_shapes.empty();
  if (rig.head_carries_gaze && rig.head.node >= 0 &&
      (!root.Has("gaze_origin") && (!rig.gaze_origin || root.Has("head")))) {
    rig.gaze_origin =
        character.nodes[size_t(rig.head.node)].rest_position + body * kFacePointFromHeadPivot;
    rig.from.gaze_origin = "8 cm above and 7 cm in front of the head's pivot";
  }
  return Status::Ok();
}

// What detection found that a version 1 file (which starts from nothing)
// leaves out, e.g. "the neck node 4 'neck' [VRM 0.x humanoid]".
std::vector<std::string> DisplacedParts(const Rig& detected, const Rig& rig,
                                        const GltfCharacter& character) {
  std::vector<std::string> parts;
  if (detected.neck && !rig.neck) {
    parts.push_back("the neck " + NodeLabel(character, detected.neck->node) +
                    SourceSuffix(detected.from.neck));
  }
  if (detected.torso && !rig.torso) {
    parts.push_back("the torso " + NodeLabel(character, detected.torso->node) +
                    SourceSuffix(detected.from.torso));
  }
  if (!detected.blinks.empty() && rig.blinks.empty()) {
    parts.push_back("the blink" + SourceSuffix(detected.from.blink));
  }
  if ((!detected.lid_up.empty() || !detected.lid_down.empty()) && rig.lid_up.empty() &&
      rig.lid_down.empty()) {
    parts.push_back("the lids" + SourceSuffix(detected.from.lids));
  }
  if (!detected.look_shapes.empty() && rig.look_shapes.empty()) {
    parts.push_back("the eye shapes" + SourceSuffix(detected.from.look_shapes));
  }
  if (detected.look_at_origin && !rig.look_at_origin) {
    parts.push_back("the lookAt origin a .vrma aims from" +
                    SourceSuffix(detected.from.look_at_origin));
  }
  if ((detected.body_forward - rig.body_forward).norm() > 1e-9) {
    const Vec3 f = detected.body_forward + Vec3::Zero();  // (-0 printed as 0)
    std::ostringstream facing;
    facing << "the facing (" << f.x() << ", " << f.y() << ", " << f.z() << ")"
           << SourceSuffix(detected.from.facing);
    parts.push_back(facing.str());
  }
  return parts;
}

}  // namespace

Result<RigDetection> ParseRigJson(const std::string& text, const std::string& source,
                                  const GltfCharacter& character) {
  Result<nlohmann::json> parsed = ParseJsonText(text, source);
  if (!parsed.ok()) return parsed.status();
  const nlohmann::json& document = parsed.value();
  if (Status s = ExpectObject(document, source, ""); !s.ok()) return s;
  const JsonObject root(document, source, "");
  if (Status s = root.OnlyFields({"format", "version", "left_eye", "right_eye", "head", "neck",
                                  "torso", "blink", "lid_up", "lid_down", "lid_range_deg",
                                  "body_forward", "gaze_origin"});
      !s.ok()) {
    return s;
  }
  std::string format;
  if (Status s = root.String("format", format, true); !s.ok()) return s;
  if (format != "gazebake-rig") return root.Error("format", "expected \"gazebake-rig\"");
  double version = 0;
  if (Status s = root.Number("version", version, true); !s.ok()) return s;
  if (version != 1 && version != 2) {
    return root.Error("version", "this gazebake reads rig files of version 1 and 2");
  }
  // Version 2 starts from what detection finds; version 1 from nothing (as it
  // always has, so that bakes with version 1 files keep their bytes).
  const bool adds_to_detection = version == 2;
  RigDetection result;
  if (adds_to_detection) {
    result = DetectRig(character);
    result.missing.clear();
    // A problem in what detection read matters only where the file leaves it.
    if (!result.problems.empty() &&
        !(root.Has("blink") && root.Has("lid_up") && root.Has("lid_down"))) {
      return Status::Error(result.problems.front());
    }
    result.problems.clear();
  }
  Rig& rig = result.rig;
  const std::string by_file = "rig file " + source;
  rig.source = adds_to_detection ? by_file + " over " + rig.source : source;
  std::set<std::string> named;
  // Without eye nodes a gaze origin says where the gaze starts (the head then
  // carries it, unless shapes move the eyes).
  const bool origin_named = root.Has("gaze_origin");
  for (auto [key, target] : {std::pair<const char*, RigNode*>{"left_eye", &rig.left_eye},
                             {"right_eye", &rig.right_eye},
                             {"head", &rig.head}}) {
    if (!root.Has(key)) {
      const bool eye = std::string(key) != "head";
      if (!adds_to_detection && !(eye && origin_named)) return root.Error(key, "missing");
      continue;
    }
    Result<RigNode> node = ParseRigNode(document[key], key, source, character, nullptr);
    if (!node.ok()) return node.status();
    *target = node.value();
    named.insert(key);
  }
  if (root.Has("neck")) {
    rig.neck_share = 0.3;
    Result<RigNode> node =
        ParseRigNode(document["neck"], "neck", source, character, &rig.neck_share);
    if (!node.ok()) return node.status();
    rig.neck = node.value();
    named.insert("neck");
  }
  if (root.Has("torso")) {
    Result<RigNode> node = ParseRigNode(document["torso"], "torso", source, character, nullptr);
    if (!node.ok()) return node.status();
    rig.torso = node.value();
    named.insert("torso");
  }
  for (const std::string& key : named) *PartSource(rig, key) = by_file;
  if (!adds_to_detection) rig.from.facing = by_file + " (default +Z)";
  if (root.Has("body_forward")) {
    if (Status s = root.Vector3("body_forward", rig.body_forward, true); !s.ok()) return s;
    const Vec3 horizontal(rig.body_forward.x(), 0.0, rig.body_forward.z());
    if (horizontal.norm() < 1e-6) return root.Error("body_forward", "must not be vertical");
    rig.body_forward = horizontal.normalized();
    rig.from.facing = by_file;
  }
  for (auto [key, out] : {std::pair<const char*, std::vector<BlinkBind>*>{"blink", &rig.blinks},
                          {"lid_up", &rig.lid_up},
                          {"lid_down", &rig.lid_down}}) {
    if (!root.Has(key)) continue;
    out->clear();
    if (Status s = ParseMorphBinds(root, key, character, *out); !s.ok()) return s;
    *(std::string(key) == "blink" ? &rig.from.blink : &rig.from.lids) = by_file;
  }
  if (root.Has("lid_range_deg")) {
    if (Status s = root.NumberIn("lid_range_deg", rig.lid_range_deg, 1.0, 90.0, true); !s.ok())
      return s;
  }
  if (Status s = CheckDistinctNodes(rig, named, source, character, result.notes); !s.ok()) {
    return s;
  }
  if (Status s = GazeOrigin(root, document, character, rig); !s.ok()) return s;
  if (rig.head.node < 0) {
    return root.Error(
        "head", "missing, and detection found none in " + character.path + " (name the node here)");
  }
  // Version 1 keeps its bytes, but says what it drops: a file naming two eyes
  // on a VRM silently lost its blink and turned it to face +Z.
  if (!adds_to_detection) {
    const std::vector<std::string> dropped =
        DisplacedParts(DetectRig(character).rig, rig, character);
    if (!dropped.empty()) {
      std::string notice =
          "rig file " + source + " is of version 1, which replaces detection: it leaves out ";
      for (size_t i = 0; i < dropped.size(); ++i) notice += (i ? ", " : "") + dropped[i];
      notice += " (a version 2 file adds to detection: docs/characters.md)";
      result.notes.push_back(notice);
      rig.notices.push_back(notice);
    }
  }
  const bool eyes = rig.left_eye.node >= 0 || rig.right_eye.node >= 0;
  if (eyes) {
    for (auto [key, node] : {std::pair<const char*, int>{"left_eye", rig.left_eye.node},
                             {"right_eye", rig.right_eye.node}}) {
      if (node < 0) {
        return root.Error(key, "missing, and detection found none in " + character.path +
                                   " (name the node here, or both eyes' nodes none and a "
                                   "gaze_origin)");
      }
    }
  }
  return result;
}

Result<RigDetection> LoadRig(const std::string& path, const GltfCharacter& character) {
  Result<std::string> text = ReadTextFile(path);
  if (!text.ok()) return text.status();
  return ParseRigJson(text.value(), path, character);
}

}  // namespace gazebake::io
