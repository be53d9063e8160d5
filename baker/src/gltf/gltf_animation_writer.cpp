#include "gazebake_io/gltf_animation_writer.h"

#include <algorithm>
#include <functional>
#include <map>

#include "gltf/animation_data.h"
#include "gltf/character_support.h"
#include "gltf/glb_container.h"

namespace gazebake::io {
namespace {

using nlohmann::ordered_json;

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

  std::optional<std::string> bin;
  if (append_to_bin || character.has_bin_chunk) {
    bin.emplace(character.bin.begin(), character.bin.end());
    if (append_to_bin) bin->append(data.bytes());
  }
  return WriteGlb(document.dump(), bin, character.path);
}

Result<std::string> BakeGazeAnimation(const GltfCharacter& character, const Rig& rig,
                                      const TrackFrames& frames,
                                      const GazeAnimationOptions& options) {
  GazeAnimationWriter writer(character);
  if (Status s = writer.Add(rig, frames, options); !s.ok()) return s;
  return writer.Serialise();
}

}  // namespace gazebake::io
