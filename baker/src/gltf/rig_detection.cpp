#include <cmath>
#include <set>
#include <sstream>

#include "gazebake_io/gltf_animation_writer.h"
#include "gazebake_io/rig.h"
#include "gltf/character_support.h"
#include "gltf/rig_names.h"

namespace gazebake::io {
namespace {

using nlohmann::ordered_json;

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

// The first node whose whole name matches, else the first whose name after a
// prefix does ("mixamorig_Head"; PrefixFreeNames).
int FindNodeByNames(const GltfCharacter& character, const std::set<std::string>& names) {
  for (size_t n = 0; n < character.nodes.size(); ++n) {
    // A skinned mesh named "Head" is the mesh, not its bone (it can move nothing).
    if (character.nodes[n].skinned) continue;
    if (names.contains(NormalisedName(character.nodes[n].name))) return static_cast<int>(n);
  }
  for (size_t n = 0; n < character.nodes.size(); ++n) {
    if (character.nodes[n].skinned) continue;
    for (const std::string& name : PrefixFreeNames(character.nodes[n].name)) {
      if (names.contains(name)) return static_cast<int>(n);
    }
  }
  return -1;
}

int JsonNodeIndex(const ordered_json& value, const GltfCharacter& character) {
  return IndexBelow(value, character.nodes.size()).value_or(-1);
}

// A humanoid bone's node that is not one of the file's nodes: the VRM says
// something impossible (never read as another node, nor as "no bone").
std::string BadHumanoidIndex(const GltfCharacter& character, const std::string& field,
                             const ordered_json& value) {
  return character.path + ": " + field + ": " + value.dump() +
         " is not a node index (the file has " + std::to_string(character.nodes.size()) + " nodes)";
}

// A JSON integer within [0, 65536) (a mesh or morph-target index), else -1.
int SmallIndex(const ordered_json& value) { return IndexBelow(value, 65536).value_or(-1); }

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

// A VRM lookAt whose eyes are blend shapes: where it aims from, relative to
// the head bone (in its space), as runtimes read it.
struct ShapeLookAt {
  bool expression = false;  // VRM 1.0 "expression", VRM 0.x "BlendShape"
  Vec3 offset_from_head = Vec3(0.0, 0.06, 0.0);
  std::string field;          // the offset's field, for messages
  std::string source;         // where the shapes come from, for inspect
  std::string version;        // "VRM 1.0" or "VRM 0.x"
  bool offset_usable = true;  // false: the file's offset is malformed
  bool vrm = false;           // the character is a VRM (1.0 or 0.x)
};

// A range map (VRM 1.0 inputMaxValue/outputScale, VRM 0.x xRange/yRange):
// absent fields take the runtimes' defaults (90 degrees, scale 1).
Status ReadRangeMap(const ordered_json& parent, const char* key, const char* input_key,
                    const char* output_key, const std::string& field, double& input_max,
                    double& output_scale) {
  input_max = 90.0;
  output_scale = 1.0;
  const auto map = parent.find(key);
  if (map == parent.end()) return Status::Ok();
  if (!map->is_object()) return Status::Error(field + "." + key + ": expected a JSON object");
  const auto input = map->find(input_key);
  if (input != map->end()) {
    if (!input->is_number() || !(input->get<double>() > 0.0) || input->get<double>() > 360.0) {
      return Status::Error(field + "." + key + "." + input_key +
                           ": must be a number of degrees above 0, up to 360 (a range of " +
                           input->dump() + " maps no angle to a weight)");
    }
    input_max = input->get<double>();
  }
  const auto output = map->find(output_key);
  if (output != map->end()) {
    if (!output->is_number() || !std::isfinite(output->get<double>()) ||
        std::fabs(output->get<double>()) > 10.0) {
      return Status::Error(field + "." + key + "." + output_key + ": must be within [-10, 10]");
    }
    output_scale = output->get<double>();
  }
  return Status::Ok();
}

// The lookAt offset from the head, checked where it is used (eyes without bones).
Status CheckLookAtOffset(const ShapeLookAt& look_at, const std::string& path) {
  if (!look_at.offset_from_head.allFinite() || look_at.offset_from_head.norm() > 1.0) {
    return Status::Error(path + ": " + look_at.field +
                         ": farther than 1 m from the head (the point the eyes aim from)");
  }
  return Status::Ok();
}

// The one-line notice for a VRM whose lookAt origin stands `apart_m` from its
// eye bones' midpoint: what each choice of aim does to the gaze.
std::string LookAtOriginNotice(const std::string& field, double apart_m) {
  std::ostringstream notice;
  notice.precision(3);
  notice << "the VRM lookAt aims from the head + " << field.substr(field.rfind('.') + 1) << ", "
         << 100.0 * apart_m
         << " cm from the eye bones' midpoint: a .vrma is aimed from there, as VRM runtimes aim, "
            "so the eye bones miss by up to "
         << RadToDeg(std::atan(apart_m))
         << " degrees for a viewer 1 m away (--vrma-aim eyes aims from the eye bones)";
  return notice.str();
}

// The four look expressions' binds as shapes of the cyclopean gaze.
void AddLookShapes(const std::vector<BlinkBind>& binds, LookDirection direction, double input_max,
                   double output_scale, std::vector<LookShape>& out) {
  for (const BlinkBind& bind : binds) {
    out.push_back({bind, direction, LookEye::kBoth, input_max, output_scale});
  }
}

bool DetectVrm1(const GltfCharacter& character, RigDetection& detection, ShapeLookAt& look_at) {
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
    const int node = JsonNodeIndex((*bones)[name]["node"], character);
    if (node < 0) {
      detection.problems.push_back(BadHumanoidIndex(
          character, std::string("extensions.VRMC_vrm.humanoid.humanBones.") + name + ".node",
          (*bones)[name]["node"]));
    }
    return node;
  };
  rig.left_eye.node = bone("leftEye");
  rig.right_eye.node = bone("rightEye");
  rig.head.node = bone("head");
  if (const int neck = bone("neck"); neck >= 0) rig.neck = RigNode{neck, {}, {}};
  // The torso turns at the chest: upperChest where the avatar has one.
  for (const char* name : {"upperChest", "chest", "spine"}) {
    if (const int node = bone(name); node >= 0 && !rig.torso) rig.torso = RigNode{node, {}, {}};
  }
  // Each preset expression's morph binds (blink; lookUp and lookDown for the lids).
  auto binds = [&](const char* preset, std::vector<BlinkBind>& out) {
    if (!vrm.contains("expressions") || !vrm["expressions"].contains("preset") ||
        !vrm["expressions"]["preset"].contains(preset)) {
      return;
    }
    const ordered_json& expression = vrm["expressions"]["preset"][preset];
    if (!expression.contains("morphTargetBinds") || !expression["morphTargetBinds"].is_array()) {
      return;
    }
    for (const ordered_json& bind : expression["morphTargetBinds"]) {
      const int node = bind.contains("node") ? JsonNodeIndex(bind["node"], character) : -1;
      if (node < 0 || !bind.contains("index") || !bind["index"].is_number_integer()) continue;
      const double weight = bind.contains("weight") && bind["weight"].is_number()
                                ? bind["weight"].get<double>()
                                : 1.0;
      const int index = SmallIndex(bind["index"]);
      const std::string field =
          std::string("extensions.VRMC_vrm.expressions.preset.") + preset + ".morphTargetBinds";
      if (Status s = CheckBlinkBind(character, node, index, weight, field); !s.ok()) {
        detection.problems.push_back(s.message());
        continue;
      }
      out.push_back({node, index, weight});
    }
  };
  binds("blink", rig.blinks);
  binds("lookUp", rig.lid_up);
  binds("lookDown", rig.lid_down);
  // A lookAt of type expression moves the eyes by the look expressions'
  // morphs, through its range maps (VRM 1.0 lookAt.md; three-vrm's
  // VRMLookAtExpressionApplier: lookLeft/Right by the horizontal outer map).
  // Where the runtime's lookAt aims from, whatever its type: the head and
  // offsetFromHeadBone (three-vrm's default 0.06 m up).
  look_at.vrm = true;
  look_at.version = "VRM 1.0";
  const std::string look_at_field = "extensions.VRMC_vrm.lookAt";
  look_at.field = look_at_field + ".offsetFromHeadBone";
  bool offset_malformed = false;
  if (vrm.contains("lookAt") && vrm["lookAt"].is_object() &&
      vrm["lookAt"].contains("offsetFromHeadBone")) {
    const ordered_json& offset = vrm["lookAt"]["offsetFromHeadBone"];
    if (!offset.is_array() || offset.size() != 3 ||
        !std::all_of(offset.begin(), offset.end(),
                     [](const ordered_json& v) { return v.is_number(); })) {
      offset_malformed = true;
      look_at.offset_usable = false;
    } else {
      look_at.offset_from_head =
          Vec3(offset[0].get<double>(), offset[1].get<double>(), offset[2].get<double>());
    }
  }
  if (vrm.contains("lookAt") && vrm["lookAt"].is_object() &&
      vrm["lookAt"].value("type", ordered_json()) == "expression") {
    const ordered_json& json = vrm["lookAt"];
    const std::string& field = look_at_field;
    look_at.expression = true;
    look_at.source = "VRM 1.0 lookAt expressions";
    look_at.version = "VRM 1.0";
    if (offset_malformed) {
      detection.problems.push_back(character.path + ": " + look_at.field +
                                   ": expected three numbers");
    }
    std::vector<LookShape> shapes;
    for (auto [preset, map, direction] :
         {std::tuple{"lookLeft", "rangeMapHorizontalOuter", LookDirection::kLeft},
          std::tuple{"lookRight", "rangeMapHorizontalOuter", LookDirection::kRight},
          std::tuple{"lookUp", "rangeMapVerticalUp", LookDirection::kUp},
          std::tuple{"lookDown", "rangeMapVerticalDown", LookDirection::kDown}}) {
      double input_max = 90.0;
      double output_scale = 1.0;
      if (Status s = ReadRangeMap(json, map, "inputMaxValue", "outputScale",
                                  character.path + ": " + field, input_max, output_scale);
          !s.ok()) {
        detection.problems.push_back(s.message());
        continue;
      }
      std::vector<BlinkBind> look_binds;
      binds(preset, look_binds);
      AddLookShapes(look_binds, direction, input_max, output_scale, shapes);
    }
    rig.look_shapes = std::move(shapes);
    // lookUp and lookDown are the eyes' own shapes here, not lids that follow.
    rig.lid_up.clear();
    rig.lid_down.clear();
  }
  return true;
}

bool DetectVrm0(const GltfCharacter& character, RigDetection& detection, ShapeLookAt& look_at) {
  const auto extensions = character.json.find("extensions");
  if (extensions == character.json.end() || !extensions->contains("VRM")) return false;
  const ordered_json& vrm = (*extensions)["VRM"];
  Rig& rig = detection.rig;
  rig.source = "VRM 0.x (VRM)";
  rig.body_forward = -Vec3::UnitZ();  // VRM 0.x characters face -Z
  if (vrm.contains("humanoid") && vrm["humanoid"].contains("humanBones") &&
      vrm["humanoid"]["humanBones"].is_array()) {
    // The torso turns at the chest: upperChest, else chest, else spine.
    bool torso_from_spine = false;
    for (const ordered_json& bone : vrm["humanoid"]["humanBones"]) {
      if (!bone.contains("bone") || !bone["bone"].is_string() || !bone.contains("node")) continue;
      const std::string name = bone["bone"].get<std::string>();
      const int node = JsonNodeIndex(bone["node"], character);
      if (node < 0) {
        detection.problems.push_back(BadHumanoidIndex(
            character, "extensions.VRM.humanoid.humanBones (" + name + ").node", bone["node"]));
      }
      if (name == "leftEye") rig.left_eye.node = node;
      if (name == "rightEye") rig.right_eye.node = node;
      if (name == "head") rig.head.node = node;
      if (name == "neck" && node >= 0) rig.neck = RigNode{node, {}, {}};
      if (name == "upperChest" && node >= 0) {
        rig.torso = RigNode{node, {}, {}};
        torso_from_spine = false;
      }
      if (name == "chest" && node >= 0 && (!rig.torso || torso_from_spine)) {
        rig.torso = RigNode{node, {}, {}};
        torso_from_spine = false;
      }
      if (name == "spine" && node >= 0 && !rig.torso) {
        rig.torso = RigNode{node, {}, {}};
        torso_from_spine = true;
      }
    }
  }
  // The look groups' binds (lookup and lookdown also raise and lower the lids).
  std::vector<BlinkBind> look_left, look_right;
  if (vrm.contains("blendShapeMaster") && vrm["blendShapeMaster"].contains("blendShapeGroups")) {
    for (const ordered_json& group : vrm["blendShapeMaster"]["blendShapeGroups"]) {
      if (!group.contains("presetName") || !group["presetName"].is_string()) continue;
      const std::string preset = group["presetName"].get<std::string>();
      std::vector<BlinkBind>* out = preset == "blink"       ? &rig.blinks
                                    : preset == "lookup"    ? &rig.lid_up
                                    : preset == "lookdown"  ? &rig.lid_down
                                    : preset == "lookleft"  ? &look_left
                                    : preset == "lookright" ? &look_right
                                                            : nullptr;
      if (out == nullptr) continue;
      if (!group.contains("binds") || !group["binds"].is_array()) continue;
      for (const ordered_json& bind : group["binds"]) {
        if (!bind.contains("mesh") || !bind.contains("index")) continue;
        if (!bind["mesh"].is_number_integer() || !bind["index"].is_number_integer()) continue;
        // VRM 0.x weights are 0-100 and bind meshes, not nodes: every node using the mesh.
        const double weight = bind.contains("weight") && bind["weight"].is_number()
                                  ? bind["weight"].get<double>() / 100.0
                                  : 1.0;
        const int mesh = SmallIndex(bind["mesh"]);
        const int index = SmallIndex(bind["index"]);
        const std::string field =
            "extensions.VRM.blendShapeMaster.blendShapeGroups (" + preset + ")";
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
          out->push_back({static_cast<int>(n), index, weight});
        }
      }
    }
  }
  // A BlendShape lookAt moves the eyes by those groups through its degree
  // maps (their curves are not read, as three-vrm reads them: linear).
  look_at.vrm = true;
  look_at.version = "VRM 0.x";
  look_at.field = "extensions.VRM.firstPerson.firstPersonBoneOffset";
  const auto first_person = vrm.find("firstPerson");
  if (first_person != vrm.end() && first_person->is_object()) {
    if (first_person->contains("firstPersonBoneOffset")) {
      const ordered_json& offset = (*first_person)["firstPersonBoneOffset"];
      auto axis = [&](const char* key, double fallback) {
        return offset.is_object() && offset.contains(key) && offset[key].is_number()
                   ? offset[key].get<double>()
                   : fallback;
      };
      // VRM 0.x's offset is in Unity's axes: its z is glTF's -z (three-vrm reads it so).
      look_at.offset_from_head = Vec3(axis("x", 0.0), axis("y", 0.06), -axis("z", 0.0));
    }
  }
  if (first_person != vrm.end() && first_person->is_object() &&
      first_person->value("lookAtTypeName", ordered_json()) == "BlendShape") {
    const std::string field = "extensions.VRM.firstPerson";
    look_at.expression = true;
    look_at.source = "VRM 0.x lookAt blend shape groups";
    look_at.version = "VRM 0.x";
    std::vector<LookShape> shapes;
    for (auto [binds, map, direction] :
         {std::tuple{&look_left, "lookAtHorizontalOuter", LookDirection::kLeft},
          std::tuple{&look_right, "lookAtHorizontalOuter", LookDirection::kRight},
          std::tuple{&rig.lid_up, "lookAtVerticalUp", LookDirection::kUp},
          std::tuple{&rig.lid_down, "lookAtVerticalDown", LookDirection::kDown}}) {
      double input_max = 90.0;
      double output_scale = 1.0;
      if (Status s = ReadRangeMap(*first_person, map, "xRange", "yRange",
                                  character.path + ": " + field, input_max, output_scale);
          !s.ok()) {
        detection.problems.push_back(s.message());
        continue;
      }
      AddLookShapes(*binds, direction, input_max, output_scale, shapes);
    }
    rig.look_shapes = std::move(shapes);
    // The lookup and lookdown groups are the eyes' own shapes here, not lids.
    rig.lid_up.clear();
    rig.lid_down.clear();
  }
  return true;
}

// A profile's node: its name exactly, or as re-exports spell it (ProfileNameSpellings).
int FindNodeExactly(const GltfCharacter& character, const std::string& name) {
  if (name.empty()) return -1;
  for (const std::string& spelling : ProfileNameSpellings(name)) {
    for (size_t n = 0; n < character.nodes.size(); ++n) {
      if (character.nodes[n].name == spelling) return static_cast<int>(n);
    }
  }
  return -1;
}

// A known rig whose signature nodes are all in the file, or nullptr.
const RigProfile* MatchProfile(const GltfCharacter& character, const RigNames& names) {
  for (const RigProfile& profile : names.profiles) {
    bool all = !profile.when.empty();
    for (const std::string& name : profile.when) all &= FindNodeExactly(character, name) >= 0;
    if (all) return &profile;
  }
  return nullptr;
}

// ARKit's eye shapes (eyeLook{In,Out,Up,Down}{Left,Right}, as Ready Player Me,
// VRM "Perfect Sync" avatars and Live Link Face name them; camelCase,
// PascalCase and _L/_R spellings): each eye's own, full at kArkitEyeShapeRangeDeg.
// "Out" is away from the nose: the left eye's out is toward the character's left.
// Shapes on a mesh named as an eye (EyeLeft, Eye_R, ...) turn that eyeball
// itself: where eye bones turn it already, those are left at rest (driving
// both would turn it twice), and the skin's shapes (lids, brows) follow.
void DetectArkitEyeShapes(const GltfCharacter& character, const RigNames& names,
                          RigDetection& detection) {
  Rig& rig = detection.rig;
  const bool eye_bones = rig.left_eye.node >= 0 && rig.right_eye.node >= 0;
  std::set<std::string> eyeballs_at_rest;
  struct Eye {
    LookEye eye;
    const char* long_name;
    const char* short_name;
    LookDirection out;
    LookDirection in;
  };
  for (const Eye& eye :
       {Eye{LookEye::kLeft, "left", "l", LookDirection::kLeft, LookDirection::kRight},
        Eye{LookEye::kRight, "right", "r", LookDirection::kRight, LookDirection::kLeft}}) {
    for (auto [name, direction] :
         {std::pair{"out", eye.out}, std::pair{"in", eye.in}, std::pair{"up", LookDirection::kUp},
          std::pair{"down", LookDirection::kDown}}) {
      const std::string base = std::string("eyelook") + name;
      for (const MorphMatch& match :
           FindMorphs(character, {base + eye.long_name, base + eye.short_name})) {
        const std::string node_name = NormalisedName(character.nodes[size_t(match.node)].name);
        if (eye_bones &&
            (names.left_eye.contains(node_name) || names.right_eye.contains(node_name))) {
          eyeballs_at_rest.insert(NodeLabel(character, match.node));
          continue;
        }
        rig.look_shapes.push_back(
            {{match.node, match.target, 1.0}, direction, eye.eye, kArkitEyeShapeRangeDeg, 1.0});
      }
    }
  }
  if (!eyeballs_at_rest.empty()) {
    std::string list;
    for (const std::string& label : eyeballs_at_rest) list += (list.empty() ? "" : ", ") + label;
    detection.notes.push_back("the ARKit eye shapes of " + list +
                              " (the eyeballs' own) stay at rest: the eye bones turn the eyes");
  }
}

void DetectByNames(const GltfCharacter& character, RigDetection& detection) {
  Rig& rig = detection.rig;
  const RigNames names = KnownRigNames();
  const RigProfile* profile = MatchProfile(character, names);
  if (profile != nullptr && profile->aim) {
    // glTF has no constraints: keying the aim targets would move nothing, so
    // the eyes are the bones the targets turn in the rig.
    detection.notes.push_back("the node names are those of " + profile->name +
                              ", whose eyes follow aim targets through constraints that glTF does "
                              "not carry: the eyes are taken as " +
                              (profile->eye_bones.size() == 2
                                   ? profile->eye_bones[0] + " and " + profile->eye_bones[1]
                                   : std::string("unknown")) +
                              "; check them, or map the rig in a rig file (--rig)");
    if (profile->eye_bones.size() == 2) {
      if (rig.left_eye.node < 0)
        rig.left_eye.node = FindNodeExactly(character, profile->eye_bones[0]);
      if (rig.right_eye.node < 0) {
        rig.right_eye.node = FindNodeExactly(character, profile->eye_bones[1]);
      }
    }
  }
  if (rig.source.empty()) {
    rig.source =
        profile != nullptr ? "node names (" + profile->name + ")" : "node and morph target names";
  }
  if (profile != nullptr) {
    if (rig.left_eye.node < 0) rig.left_eye.node = FindNodeExactly(character, profile->left_eye);
    if (rig.right_eye.node < 0) rig.right_eye.node = FindNodeExactly(character, profile->right_eye);
    if (rig.head.node < 0) rig.head.node = FindNodeExactly(character, profile->head);
    if (!rig.neck) {
      int neck = FindNodeExactly(character, profile->neck);
      for (size_t i = 0; neck < 0 && i < profile->neck_alternatives.size(); ++i) {
        neck = FindNodeExactly(character, profile->neck_alternatives[i]);
      }
      if (neck >= 0) rig.neck = RigNode{neck, {}, {}};
    }
    if (!rig.torso) {
      if (const int torso = FindNodeExactly(character, profile->torso); torso >= 0) {
        rig.torso = RigNode{torso, {}, {}};
      }
    }
  }
  if (rig.left_eye.node < 0) rig.left_eye.node = FindNodeByNames(character, names.left_eye);
  if (rig.right_eye.node < 0) rig.right_eye.node = FindNodeByNames(character, names.right_eye);
  if (rig.head.node < 0) rig.head.node = FindNodeByNames(character, names.head);
  if (!rig.neck) {
    if (const int neck = FindNodeByNames(character, names.neck); neck >= 0) {
      rig.neck = RigNode{neck, {}, {}};
    }
  }
  if (!rig.torso) {
    if (const int torso = FindNodeByNames(character, names.torso); torso >= 0) {
      rig.torso = RigNode{torso, {}, {}};
    }
  }
  if (rig.blinks.empty()) {
    std::vector<MorphMatch> both;
    if (profile != nullptr && !profile->blink.empty()) {
      std::set<std::string> exact;
      for (const std::string& name : profile->blink) exact.insert(NormalisedName(name));
      both = FindMorphs(character, exact);
    }
    if (both.empty()) both = FindMorphs(character, names.blink);
    if (both.empty()) both = FindMorphs(character, names.blink_pair);
    for (const MorphMatch& match : both) rig.blinks.push_back({match.node, match.target, 1.0});
  }
  if (rig.look_shapes.empty()) DetectArkitEyeShapes(character, names, detection);
}

// Names the source of each part found since `before` (parts found earlier keep theirs).
void NameNewParts(const Rig& before, const std::string& bones, const std::string& morphs,
                  Rig& rig) {
  RigSources& from = rig.from;
  if (before.left_eye.node < 0 && rig.left_eye.node >= 0) from.left_eye = bones;
  if (before.right_eye.node < 0 && rig.right_eye.node >= 0) from.right_eye = bones;
  if (before.head.node < 0 && rig.head.node >= 0) from.head = bones;
  if (!before.neck && rig.neck) from.neck = bones;
  if (!before.torso && rig.torso) from.torso = bones;
  if (before.blinks.empty() && !rig.blinks.empty()) from.blink = morphs;
  if (before.lid_up.empty() && before.lid_down.empty() &&
      (!rig.lid_up.empty() || !rig.lid_down.empty())) {
    from.lids = morphs;
  }
}

}  // namespace

RigDetection DetectRig(const GltfCharacter& character) {
  RigDetection detection;
  ShapeLookAt look_at;
  if (DetectVrm1(character, detection, look_at)) {
    NameNewParts(Rig{}, "VRM 1.0 humanoid", "VRM 1.0 expressions", detection.rig);
    detection.rig.from.facing = "VRM 1.0 (faces +Z)";
  } else if (DetectVrm0(character, detection, look_at)) {
    NameNewParts(Rig{}, "VRM 0.x humanoid", "VRM 0.x blend shape groups", detection.rig);
    detection.rig.from.facing = "VRM 0.x (faces -Z)";
  }
  const bool from_vrm = !detection.rig.source.empty();
  const Rig before_names = detection.rig;
  DetectByNames(character, detection);  // fills what VRM left out
  // (Without VRM, the source names the known rig the names matched, if any.)
  const std::string& found_by = detection.rig.source;
  NameNewParts(before_names,
               from_vrm || found_by.rfind("node names", 0) != 0 ? "node names" : found_by,
               "morph target names", detection.rig);
  Rig& rig = detection.rig;
  if (rig.from.facing.empty()) rig.from.facing = "glTF (faces +Z)";
  if (rig.neck) rig.neck_share = 0.3;
  // A found chest that no rotation channel can drive is left out (it is
  // optional); a rig file that names one is refused instead.
  if (rig.torso && !character.nodes[size_t(rig.torso->node)].matrix.empty() &&
      !DecomposeNodeMatrix(character, rig.torso->node).ok()) {
    detection.notes.push_back(NodeLabel(character, rig.torso->node) +
                              " has a matrix with shear: the torso is not driven");
    rig.torso.reset();
    rig.from.torso.clear();
  }
  if (!rig.look_shapes.empty()) {
    rig.from.look_shapes = look_at.expression ? look_at.source : "ARKit shape names";
  }
  // A VRM whose lookAt is of type expression (BlendShape) moves its eyes by
  // those shapes, and runtimes leave its eye bones alone: a bake keys them
  // neither (turning both would turn the eyes twice).
  if (look_at.expression && (rig.left_eye.node >= 0 || rig.right_eye.node >= 0)) {
    detection.notes.push_back(
        "the VRM lookAt moves the eyes by expressions: the eye bones (" +
        NodeLabel(character, rig.left_eye.node >= 0 ? rig.left_eye.node : rig.right_eye.node) +
        (rig.left_eye.node >= 0 && rig.right_eye.node >= 0
             ? ", " + NodeLabel(character, rig.right_eye.node)
             : std::string()) +
        ") are not animated");
    rig.left_eye.node = rig.right_eye.node = -1;
    rig.from.left_eye.clear();
    rig.from.right_eye.clear();
  }
  // A VRM whose lookAt moves the eyes by blend shapes needs no eye bones: the
  // eyes aim from the runtime's lookAt origin (head + its offset), and the
  // shapes (if any) move them.
  if (look_at.expression && rig.left_eye.node < 0 && rig.right_eye.node < 0 && rig.head.node >= 0) {
    if (Status s = CheckLookAtOffset(look_at, character.path); !s.ok()) {
      detection.problems.push_back(s.message());
    } else {
      const GltfNodeInfo& head = character.nodes[size_t(rig.head.node)];
      rig.gaze_origin = head.rest_position + head.rest_rotation * look_at.offset_from_head;
      rig.eyes_by_look_at = true;
      rig.from.gaze_origin = look_at.version + " lookAt origin";
      rig.from.left_eye = rig.from.right_eye = "the VRM lookAt's origin (no eye bones)";
    }
  }
  // A VRM runtime aims its lookAt from the head + offset: a .vrma's gaze is
  // aimed from there, so it plays as the runtime aims; the eye bones, where
  // they stand apart from that point, then miss by the parallax.
  if (look_at.vrm && rig.left_eye.node >= 0 && rig.right_eye.node >= 0 && rig.head.node >= 0) {
    const std::string& field = look_at.field;
    if (!look_at.offset_usable) {
      detection.problems.push_back(character.path + ": " + field + ": expected three numbers");
    } else if (Status s = CheckLookAtOffset(look_at, character.path); !s.ok()) {
      detection.problems.push_back(s.message());
    } else {
      const GltfNodeInfo& head = character.nodes[size_t(rig.head.node)];
      rig.look_at_origin = head.rest_position + head.rest_rotation * look_at.offset_from_head;
      rig.from.look_at_origin = look_at.version + " " + field.substr(field.rfind('.') + 1);
      const Vec3 eyes = 0.5 * (character.nodes[size_t(rig.left_eye.node)].rest_position +
                               character.nodes[size_t(rig.right_eye.node)].rest_position);
      const double apart_m = (*rig.look_at_origin - eyes).norm();
      if (apart_m > kLookAtOriginNoticeM) {
        rig.look_at_origin_notice = LookAtOriginNotice(field, apart_m);
        detection.notes.push_back(rig.look_at_origin_notice);
      }
    }
  }
  // No eyes at all, but a head: the head carries the gaze from a face point.
  if (rig.left_eye.node < 0 && rig.right_eye.node < 0 && !rig.gaze_origin &&
      rig.look_shapes.empty() && rig.head.node >= 0 && detection.problems.empty()) {
    rig.head_carries_gaze = true;
    rig.gaze_origin = character.nodes[size_t(rig.head.node)].rest_position +
                      BodyRotation(rig.body_forward) * kFacePointFromHeadPivot;
    rig.from.left_eye = rig.from.right_eye = "none found: the head carries the gaze";
    rig.from.gaze_origin =
        "8 cm above and 7 cm in front of the head's pivot; a rig file's gaze_origin moves it";
  }
  // ARKit eye shapes without eye bones (a face rig such as Live Link Face's):
  // the shapes move the eyes, which aim from the same face point.
  if (rig.left_eye.node < 0 && rig.right_eye.node < 0 && !rig.gaze_origin &&
      !rig.look_shapes.empty() && rig.head.node >= 0) {
    rig.gaze_origin = character.nodes[size_t(rig.head.node)].rest_position +
                      BodyRotation(rig.body_forward) * kFacePointFromHeadPivot;
    rig.from.left_eye = rig.from.right_eye = "no eye bones: the eye shapes move them";
    rig.from.gaze_origin =
        "8 cm above and 7 cm in front of the head's pivot; a rig file's gaze_origin moves it";
  }
  if (rig.left_eye.node < 0 && !rig.gaze_origin) detection.missing.push_back("left eye");
  if (rig.right_eye.node < 0 && !rig.gaze_origin) detection.missing.push_back("right eye");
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

}  // namespace gazebake::io
