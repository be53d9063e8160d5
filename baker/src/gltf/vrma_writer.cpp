#include "gazebake_io/vrma_writer.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <optional>

#include "gltf/animation_data.h"
#include "gltf/blink_keys.h"
#include "gltf/character_support.h"
#include "gltf/glb_container.h"
#include "gltf/keyed_windows.h"

namespace gazebake::io {
namespace {

using nlohmann::ordered_json;

struct HumanBone {
  const char* name;
  const char* parent;  // nullptr: a root (hips)
};

// VRM 1.0 humanoid bones (eyes excluded: VRM Animation drives them through
// lookAt), parents before children. A missing parent means the nearest
// present ancestor, as the VRM humanoid defines.
constexpr HumanBone kHumanBones[] = {
    {"hips", nullptr},
    {"spine", "hips"},
    {"chest", "spine"},
    {"upperChest", "chest"},
    {"neck", "upperChest"},
    {"head", "neck"},
    {"jaw", "head"},
    {"leftUpperLeg", "hips"},
    {"leftLowerLeg", "leftUpperLeg"},
    {"leftFoot", "leftLowerLeg"},
    {"leftToes", "leftFoot"},
    {"rightUpperLeg", "hips"},
    {"rightLowerLeg", "rightUpperLeg"},
    {"rightFoot", "rightLowerLeg"},
    {"rightToes", "rightFoot"},
    {"leftShoulder", "upperChest"},
    {"leftUpperArm", "leftShoulder"},
    {"leftLowerArm", "leftUpperArm"},
    {"leftHand", "leftLowerArm"},
    {"rightShoulder", "upperChest"},
    {"rightUpperArm", "rightShoulder"},
    {"rightLowerArm", "rightUpperArm"},
    {"rightHand", "rightLowerArm"},
    {"leftThumbMetacarpal", "leftHand"},
    {"leftThumbProximal", "leftThumbMetacarpal"},
    {"leftThumbDistal", "leftThumbProximal"},
    {"leftIndexProximal", "leftHand"},
    {"leftIndexIntermediate", "leftIndexProximal"},
    {"leftIndexDistal", "leftIndexIntermediate"},
    {"leftMiddleProximal", "leftHand"},
    {"leftMiddleIntermediate", "leftMiddleProximal"},
    {"leftMiddleDistal", "leftMiddleIntermediate"},
    {"leftRingProximal", "leftHand"},
    {"leftRingIntermediate", "leftRingProximal"},
    {"leftRingDistal", "leftRingIntermediate"},
    {"leftLittleProximal", "leftHand"},
    {"leftLittleIntermediate", "leftLittleProximal"},
    {"leftLittleDistal", "leftLittleIntermediate"},
    {"rightThumbMetacarpal", "rightHand"},
    {"rightThumbProximal", "rightThumbMetacarpal"},
    {"rightThumbDistal", "rightThumbProximal"},
    {"rightIndexProximal", "rightHand"},
    {"rightIndexIntermediate", "rightIndexProximal"},
    {"rightIndexDistal", "rightIndexIntermediate"},
    {"rightMiddleProximal", "rightHand"},
    {"rightMiddleIntermediate", "rightMiddleProximal"},
    {"rightMiddleDistal", "rightMiddleIntermediate"},
    {"rightRingProximal", "rightHand"},
    {"rightRingIntermediate", "rightRingProximal"},
    {"rightRingDistal", "rightRingIntermediate"},
    {"rightLittleProximal", "rightHand"},
    {"rightLittleIntermediate", "rightLittleProximal"},
    {"rightLittleDistal", "rightLittleIntermediate"},
};

// The bones VRMC_vrm requires, so a .vrma must have them too.
constexpr const char* kRequiredBones[] = {
    "hips",         "spine",         "head",          "leftUpperLeg",  "leftLowerLeg",
    "leftFoot",     "rightUpperLeg", "rightLowerLeg", "rightFoot",     "leftUpperArm",
    "leftLowerArm", "leftHand",      "rightUpperArm", "rightLowerArm", "rightHand"};

// A default humanoid for a head pivot 1.52 m up (DefaultCharacterHead), the
// character's left at +X.
constexpr struct {
  const char* name;
  double x, y, z;
} kDefaultBones[] = {
    {"hips", 0, 0.95, 0},
    {"spine", 0, 1.05, 0},
    {"chest", 0, 1.20, 0},
    {"upperChest", 0, 1.32, 0},
    {"neck", 0, 1.45, 0},
    {"head", 0, 1.52, 0},
    {"leftUpperLeg", 0.09, 0.90, 0},
    {"leftLowerLeg", 0.09, 0.50, 0},
    {"leftFoot", 0.09, 0.08, 0},
    {"rightUpperLeg", -0.09, 0.90, 0},
    {"rightLowerLeg", -0.09, 0.50, 0},
    {"rightFoot", -0.09, 0.08, 0},
    {"leftShoulder", 0.05, 1.40, 0},
    {"leftUpperArm", 0.17, 1.40, 0},
    {"leftLowerArm", 0.45, 1.40, 0},
    {"leftHand", 0.70, 1.40, 0},
    {"rightShoulder", -0.05, 1.40, 0},
    {"rightUpperArm", -0.17, 1.40, 0},
    {"rightLowerArm", -0.45, 1.40, 0},
    {"rightHand", -0.70, 1.40, 0},
};
constexpr double kDefaultHeadHeight = 1.52;

// Default bones under a head pivot and an optional neck pivot (body frame).
std::vector<std::pair<std::string, Vec3>> DefaultBones(const Vec3& head_pivot,
                                                       const std::optional<Vec3>& neck_pivot) {
  // Scaled to the head's height; a head near the ground keeps the default size.
  const double scale = head_pivot.y() > 0.2 ? head_pivot.y() / kDefaultHeadHeight : 1.0;
  std::vector<std::pair<std::string, Vec3>> bones;
  for (const auto& bone : kDefaultBones) {
    Vec3 position = head_pivot + scale * Vec3(bone.x, bone.y - kDefaultHeadHeight, bone.z);
    if (neck_pivot && std::string(bone.name) == "neck") position = *neck_pivot;
    bones.emplace_back(bone.name, position);
  }
  return bones;
}

// VRM 0.x names the thumb bones one step further out than VRM 1.0.
std::string Vrm1BoneName(const std::string& vrm0_name) {
  for (const char* side : {"left", "right"}) {
    const std::string prefix = std::string(side) + "Thumb";
    if (vrm0_name == prefix + "Proximal") return prefix + "Metacarpal";
    if (vrm0_name == prefix + "Intermediate") return prefix + "Proximal";
  }
  return vrm0_name;
}

// The character's VRM humanoid bones (name to node), VRM 1.0 names.
std::map<std::string, int> VrmHumanBones(const GltfCharacter& character) {
  std::map<std::string, int> bones;
  const auto extensions = character.json.find("extensions");
  if (extensions == character.json.end() || !extensions->is_object()) return bones;
  auto valid = [&](const ordered_json& node) {
    return node.is_number_integer() && node.get<int64_t>() >= 0 &&
           size_t(node.get<int64_t>()) < character.nodes.size();
  };
  if (const auto vrm = extensions->find("VRMC_vrm"); vrm != extensions->end()) {
    const ordered_json* human_bones = nullptr;
    if (vrm->is_object() && vrm->contains("humanoid") && (*vrm)["humanoid"].is_object() &&
        (*vrm)["humanoid"].contains("humanBones")) {
      human_bones = &(*vrm)["humanoid"]["humanBones"];
    }
    if (human_bones != nullptr && human_bones->is_object()) {
      for (const auto& [name, bone] : human_bones->items()) {
        if (bone.is_object() && bone.contains("node") && valid(bone["node"])) {
          bones[name] = bone["node"].get<int>();
        }
      }
    }
  } else if (const auto vrm0 = extensions->find("VRM"); vrm0 != extensions->end()) {
    const ordered_json* human_bones = nullptr;
    if (vrm0->is_object() && vrm0->contains("humanoid") && (*vrm0)["humanoid"].is_object() &&
        (*vrm0)["humanoid"].contains("humanBones")) {
      human_bones = &(*vrm0)["humanoid"]["humanBones"];
    }
    if (human_bones != nullptr && human_bones->is_array()) {
      for (const ordered_json& bone : *human_bones) {
        if (bone.is_object() && bone.contains("bone") && bone["bone"].is_string() &&
            bone.contains("node") && valid(bone["node"])) {
          bones[Vrm1BoneName(bone["bone"].get<std::string>())] = bone["node"].get<int>();
        }
      }
    }
  }
  return bones;
}

// The skeleton's bones in kHumanBones order, with each one's nearest present ancestor.
struct PlacedBone {
  std::string name;
  Vec3 position;    // body frame
  int parent = -1;  // index into the placed bones
};

std::vector<PlacedBone> PlaceBones(const VrmaSkeleton& skeleton) {
  std::map<std::string, Vec3> given(skeleton.bones.begin(), skeleton.bones.end());
  std::map<std::string, const char*> parent_of;
  for (const HumanBone& bone : kHumanBones) parent_of[bone.name] = bone.parent;
  std::vector<PlacedBone> placed;
  std::map<std::string, int> index;
  for (const HumanBone& bone : kHumanBones) {
    const auto it = given.find(bone.name);
    if (it == given.end()) continue;
    PlacedBone out{bone.name, it->second, -1};
    for (const char* parent = bone.parent; parent != nullptr; parent = parent_of[parent]) {
      if (const auto found = index.find(parent); found != index.end()) {
        out.parent = found->second;
        break;
      }
    }
    index[bone.name] = static_cast<int>(placed.size());
    placed.push_back(out);
  }
  return placed;
}

ordered_json Vec3Json(const Vec3& v) { return ordered_json::array({v.x(), v.y(), v.z()}); }

// float32 quaternion keys, renormalised, in one hemisphere throughout.
}  // namespace

VrmaSkeleton VrmaSkeletonFromHead(const CharacterHead& head) {
  const Quat to_body = head.body_rotation.conjugate();
  VrmaSkeleton skeleton;
  const Vec3 pivot = to_body * head.head_pivot;
  std::optional<Vec3> neck;
  if (head.neck_share > 0.0) neck = to_body * head.neck_pivot;
  skeleton.bones = DefaultBones(pivot, neck);
  skeleton.look_at_offset = 0.5 * (head.left_eye_offset + head.right_eye_offset);
  skeleton.neck_share = head.neck_share;
  return skeleton;
}

VrmaSkeleton VrmaSkeletonFromCharacter(const GltfCharacter& character, const Rig& rig,
                                       const CharacterHead& head) {
  VrmaSkeleton skeleton = VrmaSkeletonFromHead(head);
  const std::map<std::string, int> vrm_bones = VrmHumanBones(character);
  bool complete = true;
  for (const char* required : kRequiredBones) complete &= vrm_bones.contains(required);
  if (!complete) return skeleton;
  // The avatar's own proportions: its humanoid bones' rest positions.
  const Quat to_body = head.body_rotation.conjugate();
  skeleton.bones.clear();
  for (const HumanBone& bone : kHumanBones) {
    const auto it = vrm_bones.find(bone.name);
    if (it == vrm_bones.end()) continue;
    skeleton.bones.emplace_back(bone.name,
                                to_body * character.nodes[size_t(it->second)].rest_position);
  }
  // The neck bone takes the rig's share when the rig's neck is the VRM neck.
  const auto neck = vrm_bones.find("neck");
  skeleton.neck_share =
      rig.neck && neck != vrm_bones.end() && rig.neck->node == neck->second ? rig.neck_share : 0.0;
  // The head bone is the rig's head for a VRM (DetectRig reads the same humanoid).
  return skeleton;
}

struct VrmaWriter::State {
  VrmaSkeleton skeleton;
  VrmaOptions options;
  std::string out_path;
  std::string spill_beside;
  ordered_json document;
  ordered_json animation;
  AnimationData data{0};
  // Set up from the first frames (which say whether the torso and lids move).
  std::unique_ptr<KeyedWindows> windows;
  bool neck_turns = false, torso_turns = false;
  std::vector<Quat> previous;  // per chain joint: its last rotation's hemisphere
  std::vector<ClosedBlinkKey> closed_before_frames;
  bool ended = false;
};

VrmaWriter::VrmaWriter(const VrmaSkeleton& skeleton, const VrmaOptions& options,
                       const std::string& out_path, const std::string& spill_beside)
    : state_(std::make_unique<State>()) {
  state_->skeleton = skeleton;
  state_->options = options;
  state_->out_path = out_path;
  state_->spill_beside = spill_beside;
}
VrmaWriter::~VrmaWriter() = default;

namespace {

// The document's skeleton, expressions and samplers, from the first frames.
Status SetUpVrma(VrmaWriter::State& state, const TrackFrames& frames);

}  // namespace

Status VrmaWriter::Append(const TrackFrames& baked, const std::vector<ClosedBlinkKey>& closed,
                          double closed_known_through) {
  State& state = *state_;
  const std::optional<TrackFrames> carried =
      state.skeleton.head_carries_gaze ? std::optional(WithGazeOnHead(baked)) : std::nullopt;
  const TrackFrames& frames = carried ? *carried : baked;
  assert(!state.ended);
  // Closed keys given before any frame wait for the windows the frames make.
  state.closed_before_frames.insert(state.closed_before_frames.end(), closed.begin(), closed.end());
  if (frames.size() > 0) {
    if (!state.windows) {
      if (Status s = SetUpVrma(state, frames); !s.ok()) return s;
    }
    const size_t n = frames.size();
    // The humanoid's rest rotations are all identity, so a bone's local rotation
    // is its rotation relative to its parent in the body frame.
    std::vector<std::vector<float>> chain(state.previous.size());
    for (std::vector<float>& values : chain) values.reserve(n * 4);
    auto add = [&](size_t joint, const Quat& rotation) {
      Quat q = rotation.normalized();
      if (q.dot(state.previous[joint]) < 0.0) q.coeffs() = -q.coeffs();
      state.previous[joint] = q;
      Eigen::Vector4f v(float(q.x()), float(q.y()), float(q.z()), float(q.w()));
      v.normalize();
      chain[joint].insert(chain[joint].end(), {v[0], v[1], v[2], v[3]});
    };
    for (size_t i = 0; i < n; ++i) {
      // In the body frame: the torso's turn, the neck's share of the head's
      // rotation relative to it, then the head; each bone keyed relative to the
      // one above (the bones in between stay at rest).
      const Quat torso = state.torso_turns ? frames.torso_rotation[i] : Quat::Identity();
      const Quat head_in_torso = torso.conjugate() * frames.head_rotation[i];
      const Quat neck = state.neck_turns
                            ? Quat::Identity().slerp(state.skeleton.neck_share, head_in_torso)
                            : Quat::Identity();
      size_t joint = 0;
      if (state.torso_turns) add(joint++, torso);
      if (state.neck_turns) add(joint++, neck);
      add(joint++, neck.conjugate() * head_in_torso);
      // The cyclopean gaze relative to the head: VRM reads it as yaw (about +Y)
      // and pitch (about +X, positive down), extrinsic Z-X-Y.
      add(joint,
          YawPitchRotation({DegToRad(frames.eye_yaw_deg[i]), DegToRad(frames.eye_pitch_deg[i])}));
    }
    state.windows->AddFrames(frames.t, frames.blink, frames.lid_pitch_deg, {}, chain);
  }
  if (!state.windows) return Status::Ok();
  state.windows->AddClosedKeys(state.closed_before_frames);
  state.closed_before_frames.clear();
  return state.windows->Advance(closed_known_through);
}

Status VrmaWriter::End() {
  State& state = *state_;
  if (!state.windows) return Status::Error(state.out_path + ": the bake has no frames");
  if (Status s = state.windows->Finish(); !s.ok()) return s;
  state.windows->Describe(state.document, 0, state.data, state.animation);
  if (!state.options.provenance.is_null()) {
    state.animation["extras"] = {{"gazebake", state.options.provenance}};
  }
  state.document["animations"] = ordered_json::array({state.animation});
  state.document["buffers"].push_back({{"byteLength", state.data.end()}});
  state.ended = true;
  return Status::Ok();
}

Result<std::string> VrmaWriter::Bytes() const {
  assert(state_->ended);
  return WriteGlb(state_->document.dump(), state_->data.bytes(), state_->out_path);
}

Status VrmaWriter::WriteTo(OutputFile& out) const {
  assert(state_->ended);
  return WriteGlbPieces(
      out, state_->document.dump(), state_->data.end(),
      [&](OutputFile& file) { return state_->data.CopyTo(file); }, state_->out_path);
}

namespace {

Status SetUpVrma(VrmaWriter::State& state, const TrackFrames& frames) {
  const VrmaSkeleton& skeleton = state.skeleton;
  const std::string& out_path = state.out_path;
  const std::vector<PlacedBone> bones = PlaceBones(skeleton);
  int head_bone = -1;
  int neck_bone = -1;
  std::map<std::string, int> bone_index;
  for (size_t i = 0; i < bones.size(); ++i) {
    if (bones[i].name == "head") head_bone = static_cast<int>(i);
    if (bones[i].name == "neck") neck_bone = static_cast<int>(i);
    bone_index[bones[i].name] = static_cast<int>(i);
  }
  // A turning torso turns the spine: the one bone below the neck every VRM
  // avatar has (chest and upperChest are optional, and a runtime drops the
  // tracks of bones its avatar lacks).
  const int torso_bone =
      !frames.torso_rotation.empty() && bone_index.contains("spine") ? bone_index["spine"] : -1;
  const bool lids = !frames.lid_pitch_deg.empty();
  // Skeletons come from VrmaSkeletonFrom*, which always have a head.
  if (head_bone < 0) return Status::Error(out_path + ": the skeleton has no head bone");

  ordered_json& document = state.document;
  document["asset"] = {{"version", "2.0"}, {"generator", "gazebake " GAZEBAKE_VERSION}};
  document["extensionsUsed"] = ordered_json::array({"VRMC_vrm_animation"});
  // Nodes: the humanoid bones (in the VRM T-pose: no rotations, no scales),
  // then the lookAt node under the head, then the blink expression node.
  ordered_json nodes = ordered_json::array();
  ordered_json human_bones = ordered_json::object();
  std::vector<std::vector<int>> children(bones.size());
  for (size_t i = 0; i < bones.size(); ++i) {
    if (bones[i].parent >= 0) children[size_t(bones[i].parent)].push_back(static_cast<int>(i));
  }
  const int look_at_node = static_cast<int>(bones.size());
  const int blink_node = look_at_node + 1;
  // With lid follow, the lookUp and lookDown expressions' nodes follow.
  const int look_up_node = blink_node + 1;
  const int look_down_node = blink_node + 2;
  children[size_t(head_bone)].push_back(look_at_node);
  std::vector<int> roots;
  for (size_t i = 0; i < bones.size(); ++i) {
    const PlacedBone& bone = bones[i];
    const Vec3 local = bone.parent >= 0 ? Vec3(bone.position - bones[size_t(bone.parent)].position)
                                        : bone.position;
    ordered_json node = {{"name", bone.name}, {"translation", Vec3Json(local)}};
    if (!children[i].empty()) node["children"] = children[i];
    nodes.push_back(node);
    human_bones[bone.name] = {{"node", i}};
    if (bone.parent < 0) roots.push_back(static_cast<int>(i));
  }
  nodes.push_back({{"name", "lookAt"}, {"translation", Vec3Json(skeleton.look_at_offset)}});
  nodes.push_back({{"name", "blink"}});
  roots.push_back(blink_node);
  ordered_json expressions = {{"blink", {{"node", blink_node}}}};
  if (lids) {
    nodes.push_back({{"name", "lookUp"}});
    nodes.push_back({{"name", "lookDown"}});
    roots.push_back(look_up_node);
    roots.push_back(look_down_node);
    expressions["lookUp"] = {{"node", look_up_node}};
    expressions["lookDown"] = {{"node", look_down_node}};
  }
  document["scene"] = 0;
  document["scenes"] = ordered_json::array({{{"nodes", roots}}});
  document["nodes"] = nodes;
  document["extensions"]["VRMC_vrm_animation"] = {
      {"specVersion", "1.0"},
      {"humanoid", {{"humanBones", human_bones}}},
      {"expressions", {{"preset", expressions}}},
      {"lookAt",
       {{"node", look_at_node}, {"offsetFromHeadBone", Vec3Json(skeleton.look_at_offset)}}}};
  document["buffers"] = ordered_json::array();
  document["bufferViews"] = ordered_json::array();
  document["accessors"] = ordered_json::array();

  state.animation = {{"name", state.options.name},
                     {"channels", ordered_json::array()},
                     {"samplers", ordered_json::array()}};
  state.neck_turns = neck_bone >= 0 && skeleton.neck_share > 0.0;
  state.torso_turns = torso_bone >= 0;
  // The chain torso, neck, head, lookAt, each keyed as the one above leaves
  // room (all keys without reduction): the gaze's world direction stays
  // within the error.
  std::vector<int> chain_nodes;
  if (state.torso_turns) chain_nodes.push_back(torso_bone);
  if (state.neck_turns) chain_nodes.push_back(neck_bone);
  chain_nodes.push_back(head_bone);
  chain_nodes.push_back(look_at_node);
  std::vector<WindowSampler> samplers;
  std::vector<int> parents;
  for (size_t j = 0; j < chain_nodes.size(); ++j) {
    WindowSampler sampler;
    sampler.node = chain_nodes[j];
    sampler.joint = j;
    samplers.push_back(sampler);
    parents.push_back(int(j) - 1);
  }
  state.previous.assign(chain_nodes.size(), Quat::Identity());
  // An expression's weight is its node's translation x.
  auto expression = [](int node, bool at_blink_keys,
                       const std::function<double(double blink, double lid_deg)>& weight) {
    WindowSampler sampler;
    sampler.node = node;
    sampler.path = "translation";
    sampler.rotation = false;
    sampler.at_blink_keys = at_blink_keys;
    sampler.written_width = 3;
    sampler.written_type = "VEC3";
    sampler.weights = [weight](const MorphInputs& inputs, std::vector<float>& out) {
      out.push_back(static_cast<float>(weight(inputs.blink, inputs.lid_deg)));
    };
    return sampler;
  };
  samplers.push_back(expression(blink_node, true, [](double blink, double) { return blink; }));
  if (lids) {
    // Full at the eyes' 20° range.
    samplers.push_back(expression(look_up_node, false, [](double, double lid) {
      return LidShapes(lid, kDefaultLidRangeDeg).up;
    }));
    samplers.push_back(expression(look_down_node, false, [](double, double lid) {
      return LidShapes(lid, kDefaultLidRangeDeg).down;
    }));
  }
  state.windows =
      std::make_unique<KeyedWindows>(std::move(samplers), std::move(parents), lids, false,
                                     state.options.keys, state.options.start_s, state.spill_beside);
  return Status::Ok();
}

}  // namespace

Result<std::string> WriteVrma(const VrmaSkeleton& skeleton, const GazeTrack& track,
                              const BlinkModel& blink_model, const VrmaOptions& options,
                              const std::string& out_path) {
  VrmaWriter writer(skeleton, options, out_path, "");
  if (Status s = writer.Append(track.frames, BlinkClosedTimes(track, blink_model),
                               std::numeric_limits<double>::infinity());
      !s.ok()) {
    return s;
  }
  if (Status s = writer.End(); !s.ok()) return s;
  return writer.Bytes();
}

}  // namespace gazebake::io
