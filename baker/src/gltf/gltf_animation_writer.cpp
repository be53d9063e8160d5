#include "gazebake_io/gltf_animation_writer.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <string_view>

#include "gazebake_io/text_fields.h"
#include "gltf/animation_data.h"
#include "gltf/blink_keys.h"
#include "gltf/character_support.h"
#include "gltf/glb_container.h"

namespace gazebake::io {
namespace {

using nlohmann::ordered_json;

std::vector<int> RigNodes(const Rig& rig) {
  std::vector<int> nodes = {rig.left_eye.node, rig.right_eye.node, rig.head.node};
  if (rig.neck && rig.neck_share > 0.0) nodes.push_back(rig.neck->node);
  if (rig.torso) nodes.push_back(rig.torso->node);
  return nodes;
}

}  // namespace

Result<NodeTrs> DecomposeNodeMatrix(const GltfCharacter& character, int node) {
  const std::vector<double>& m = character.nodes[size_t(node)].matrix;
  const std::string where = character.path + ": nodes[" + std::to_string(node) + "]" +
                            (character.nodes[size_t(node)].name.empty()
                                 ? ""
                                 : " '" + character.nodes[size_t(node)].name + "'");
  if (m.size() != 16) return Status::Error(where + ".matrix: expected 16 numbers");
  constexpr double kTolerance = 1e-5;  // relative; float32 matrices are good to ~1e-7
  if (std::fabs(m[3]) > kTolerance || std::fabs(m[7]) > kTolerance ||
      std::fabs(m[11]) > kTolerance || std::fabs(m[15] - 1.0) > kTolerance) {
    return Status::Error(where +
                         ".matrix: its last row is not (0, 0, 0, 1), so it is not a "
                         "translation, rotation and scale; the node cannot be animated");
  }
  Eigen::Matrix3d linear;
  for (int column = 0; column < 3; ++column) {
    for (int row = 0; row < 3; ++row) linear(row, column) = m[size_t(column) * 4 + size_t(row)];
  }
  NodeTrs trs;
  trs.translation = Vec3(m[12], m[13], m[14]);
  trs.scale = Vec3(linear.col(0).norm(), linear.col(1).norm(), linear.col(2).norm());
  if (trs.scale.minCoeff() < 1e-12) {
    return Status::Error(where +
                         ".matrix: a zero scale has no rotation; the node cannot be animated");
  }
  // A reflection is a negative scale on x.
  if (linear.determinant() < 0.0) trs.scale.x() = -trs.scale.x();
  const Eigen::Matrix3d rotation = linear * trs.scale.cwiseInverse().asDiagonal();
  if ((rotation.transpose() * rotation - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() >
      kTolerance) {
    return Status::Error(where +
                         ".matrix: it has shear, which translation, rotation and scale cannot "
                         "express; the node cannot be animated (bake a copy without the shear)");
  }
  trs.rotation = Quat(rotation).normalized();
  return trs;
}

Status CheckAnimatedNodes(const GltfCharacter& character, const Rig& rig) {
  for (int node : RigNodes(rig)) {
    if (character.nodes[size_t(node)].matrix.empty()) continue;
    if (Result<NodeTrs> trs = DecomposeNodeMatrix(character, node); !trs.ok()) return trs.status();
  }
  return Status::Ok();
}

GltfOutputOptions SameContainer(const GltfCharacter& character) {
  GltfOutputOptions output;
  output.glb = character.is_glb;
  return output;
}

namespace {

std::string PaddedToFour(std::string bytes) {
  while (bytes.size() % 4 != 0) bytes.push_back('\0');
  return bytes;
}

// What the output container starts from: the BIN chunk's first bytes, which
// buffer the animation data goes to, and the document's buffers adjusted.
struct ContainerStart {
  std::optional<std::string> bin;  // GLB output with a BIN chunk
  bool append_to_bin = false;      // the animation data follows `bin` in buffer 0
};

ContainerStart StartContainer(const GltfCharacter& character, const GltfOutputOptions& output,
                              ordered_json& document) {
  ContainerStart start;
  ordered_json& buffers = document["buffers"];
  if (output.glb && character.is_glb) {
    if (character.has_bin_chunk) {
      start.bin.emplace(character.bin.begin(), character.bin.end());
      start.append_to_bin = true;
    }
  } else if (output.glb) {
    // From a .gltf: every buffer's bytes go into the BIN chunk, one after the
    // other, and the buffer views follow them (the validator warns of URIs in
    // a GLB, data: ones included), so the GLB needs nothing beside it.
    std::string merged;
    std::vector<size_t> offsets;
    for (size_t i = 0; i < buffers.size(); ++i) {
      merged = PaddedToFour(std::move(merged));
      offsets.push_back(merged.size());
      merged.append(character.buffer_bytes[i]);
    }
    auto repoint = [&](ordered_json& holder) {
      const auto buffer = holder.find("buffer");
      if (buffer == holder.end() || !buffer->is_number_unsigned()) return;
      const size_t index = buffer->get<size_t>();
      if (index >= offsets.size()) return;
      holder["buffer"] = 0;
      holder["byteOffset"] = holder.value("byteOffset", size_t{0}) + offsets[index];
    };
    for (ordered_json& view : document["bufferViews"]) {
      repoint(view);
      // EXT_meshopt_compression keeps its compressed bytes in a buffer of its own.
      if (view.contains("extensions") && view["extensions"].contains("EXT_meshopt_compression")) {
        repoint(view["extensions"]["EXT_meshopt_compression"]);
      }
    }
    ordered_json first = buffers.empty() ? ordered_json::object() : buffers[0];
    first.erase("uri");
    buffers = ordered_json::array({first});
    start.bin = std::move(merged);
    start.append_to_bin = true;
  } else if (character.is_glb && character.has_bin_chunk && !buffers.empty()) {
    // A .gltf from a GLB: the BIN chunk is written beside it.
    buffers[0]["uri"] = output.bin_uri;
  }
  return start;
}

std::optional<std::string> ImageMimeType(const std::string& uri) {
  const std::string lower = LowerAscii(uri);
  auto ends = [&](const char* suffix) {
    const std::string tail(suffix);
    return lower.size() >= tail.size() &&
           lower.compare(lower.size() - tail.size(), tail.size(), tail) == 0;
  };
  if (ends(".png")) return "image/png";
  if (ends(".jpg") || ends(".jpeg")) return "image/jpeg";
  if (ends(".webp")) return "image/webp";
  if (ends(".ktx2")) return "image/ktx2";
  return std::nullopt;
}

}  // namespace

namespace {

// Blink and lid follow drive a mesh node's morph targets.
struct MorphDrive {
  const BlinkBind* bind;
  enum class By { kBlink, kLidUp, kLidDown } by;
};
struct MeshDrive {
  int node = 0;
  std::vector<MorphDrive> binds;
  std::vector<double> defaults;  // the weights of the targets nothing drives
};

// One sampler of the animation being written: its target, the keys kept so
// far (float32 times and values), and which earlier samplers have kept the
// same times so far (they share one time accessor).
struct SamplerOut {
  SamplerOut(int n, const char* p, const std::string& spill_beside)
      : node(n), path(p), times(spill_beside), values(spill_beside) {}
  int node;
  const char* path;  // "rotation" or "weights"
  ByteStore times, values;
  float first_time = 0.0F, last_time = 0.0F;
  size_t keys = 0;
  std::vector<size_t> same_times_as;
  std::vector<float> window_times;  // the current window's, to compare
};

// An animation being added a chunk of frames at a time. The frames wait in a
// window until it spans kKeyWindowFrames frames (or the bake ends); then each
// channel's keys are chosen in it and written out, and its last frame starts
// the next window (a key every channel keeps).
struct PendingAnimation {
  GazeAnimationOptions options;
  Rig rig;
  int replace_index = -1;
  std::string spill_beside;
  bool set_up = false;
  Quat body = Quat::Identity();
  std::vector<RetargetJoint> joints;
  std::vector<int> parents;           // per joint: its driven ancestor's index, or -1
  std::vector<size_t> sampler_joint;  // per rotation sampler (node order): its joint
  std::vector<MeshDrive> meshes;      // per weights sampler, after the rotation ones
  std::vector<std::unique_ptr<SamplerOut>> samplers;
  bool lids = false;
  // The window: frame times, blink and lid values, each joint's float32 x, y, z, w.
  std::vector<double> t, blink, lid_deg;
  std::vector<std::vector<float>> joint_values;
  std::vector<Quat> last_local;  // each joint's last local rotation (its hemisphere)
  std::vector<ClosedBlinkKey> closed;
  bool first_window = true;
};

}  // namespace

struct GazeAnimationWriter::State {
  State(const GltfCharacter& c, GltfOutputOptions o)
      : character(c), output(std::move(o)), document(c.json), names(c.animation_names) {
    if (!document.contains("buffers")) document["buffers"] = ordered_json::array();
    if (!document.contains("bufferViews")) document["bufferViews"] = ordered_json::array();
    if (!document.contains("accessors")) document["accessors"] = ordered_json::array();
    start = StartContainer(character, output, document);
    // Buffer: the BIN chunk grows; otherwise a new buffer with a data URI.
    buffer = start.append_to_bin ? 0 : static_cast<int>(document["buffers"].size());
    data = AnimationData(start.append_to_bin ? start.bin->size() : 0);
  }
  const GltfCharacter& character;
  GltfOutputOptions output;
  ordered_json document;
  std::vector<std::string> names;
  ContainerStart start;
  int buffer = 0;
  AnimationData data{0};
  std::optional<PendingAnimation> pending;
  // The samplers of animations added: `data` may point into their stores.
  std::vector<std::unique_ptr<SamplerOut>> written;
};

GazeAnimationWriter::GazeAnimationWriter(const GltfCharacter& character)
    : GazeAnimationWriter(character, SameContainer(character)) {}
GazeAnimationWriter::GazeAnimationWriter(const GltfCharacter& character, GltfOutputOptions output)
    : state_(std::make_unique<State>(character, std::move(output))) {}
GazeAnimationWriter::~GazeAnimationWriter() = default;

Status GazeAnimationWriter::Add(const Rig& rig, const TrackFrames& frames,
                                const GazeAnimationOptions& options) {
  if (Status s = Begin(rig, options, ""); !s.ok()) return s;
  if (Status s =
          Append(frames, options.blink_closed_times, std::numeric_limits<double>::infinity());
      !s.ok()) {
    return s;
  }
  return End();
}

bool GazeAnimationWriter::StreamsGlb() const {
  return state_->output.glb && state_->start.append_to_bin;
}

Status GazeAnimationWriter::Begin(const Rig& rig, const GazeAnimationOptions& options,
                                  const std::string& spill_beside) {
  assert(!state_->pending);
  int replace_index = -1;
  for (size_t i = 0; i < state_->names.size(); ++i) {
    if (state_->names[i] != options.name) continue;
    if (!options.replace) {
      return Status::Error(state_->character.path + ": already has an animation named '" +
                           options.name + "' (use --replace to replace it, or --animation-name)");
    }
    replace_index = static_cast<int>(i);
  }
  PendingAnimation& pending = state_->pending.emplace();
  pending.options = options;
  pending.options.blink_closed_times.clear();
  pending.rig = rig;
  pending.replace_index = replace_index;
  pending.spill_beside = spill_beside;
  return Status::Ok();
}

namespace {

// The driven joints, samplers and morph drives, from the first frames (which
// say whether the track turns a torso and moves the lids).
Status SetUpAnimation(const GltfCharacter& character, ordered_json& document,
                      const TrackFrames& frames, PendingAnimation& pending) {
  const Rig& rig = pending.rig;
  pending.body = BodyRotation(rig.body_forward);
  // The driven nodes, parents before children as the rig lists them: neck,
  // head, eyes. A parent that is not driven moves with its nearest driven ancestor.
  std::vector<std::pair<const RigNode*, RigPart>> parts;
  // A torso node turns only for tracks that have the channel (without a torso
  // node, the head and neck carry its turn: the track's head is relative to the body).
  if (rig.torso && !frames.torso_rotation.empty()) parts.push_back({&*rig.torso, RigPart::kTorso});
  if (rig.neck && rig.neck_share > 0.0) parts.push_back({&*rig.neck, RigPart::kNeck});
  parts.push_back({&rig.head, RigPart::kHead});
  parts.push_back({&rig.left_eye, RigPart::kLeftEye});
  parts.push_back({&rig.right_eye, RigPart::kRightEye});
  std::vector<int> joint_nodes;
  for (const auto& [rig_node, part] : parts) {
    const GltfNodeInfo& info = character.nodes[size_t(rig_node->node)];
    RetargetJoint joint;
    joint.part = part;
    joint.rest_world = info.rest_rotation;
    if (info.parent >= 0)
      joint.parent_rest_world = character.nodes[size_t(info.parent)].rest_rotation;
    joint = WithRestAxes(joint, pending.body);
    if (rig_node->forward) joint.forward = *rig_node->forward;
    if (rig_node->up) joint.up = *rig_node->up;
    for (int ancestor = info.parent; ancestor >= 0 && joint.driven_ancestor < 0;
         ancestor = character.nodes[size_t(ancestor)].parent) {
      for (size_t k = 0; k < joint_nodes.size(); ++k) {
        if (joint_nodes[k] == ancestor) joint.driven_ancestor = static_cast<int>(k);
      }
    }
    pending.joints.push_back(joint);
    pending.parents.push_back(joint.driven_ancestor);
    joint_nodes.push_back(rig_node->node);
  }
  pending.joint_values.resize(pending.joints.size());
  std::map<int, size_t> joint_of_node;  // ordered by node index: deterministic
  for (size_t k = 0; k < pending.joints.size(); ++k) joint_of_node[joint_nodes[k]] = k;

  // Channels cannot target a node with a matrix: it becomes translation,
  // rotation and scale (the same transform).
  for (const auto& [node, joint] : joint_of_node) {
    if (character.nodes[size_t(node)].matrix.empty()) continue;
    Result<NodeTrs> trs = DecomposeNodeMatrix(character, node);
    if (!trs.ok()) return trs.status();
    ordered_json& json_node = document["nodes"][size_t(node)];
    if (!json_node.contains("matrix")) continue;  // already swapped by an earlier Add
    json_node.erase("matrix");
    const Vec3& t = trs.value().translation;
    const Quat& q = trs.value().rotation;
    const Vec3& scale = trs.value().scale;
    json_node["translation"] = {t.x(), t.y(), t.z()};
    json_node["rotation"] = {q.x(), q.y(), q.z(), q.w()};
    json_node["scale"] = {scale.x(), scale.y(), scale.z()};
  }
  for (const auto& [node, joint] : joint_of_node) {
    pending.samplers.push_back(
        std::make_unique<SamplerOut>(node, "rotation", pending.spill_beside));
    pending.sampler_joint.push_back(joint);
  }
  // Blink and lid follow: one weights channel per mesh node, other targets at
  // their defaults, keyed per frame and where each blink is fully closed.
  std::map<int, std::vector<MorphDrive>> binds_by_node;
  for (const BlinkBind& bind : rig.blinks) {
    binds_by_node[bind.node].push_back({&bind, MorphDrive::By::kBlink});
  }
  pending.lids = !frames.lid_pitch_deg.empty();
  if (pending.lids) {
    for (const BlinkBind& bind : rig.lid_up) {
      binds_by_node[bind.node].push_back({&bind, MorphDrive::By::kLidUp});
    }
    for (const BlinkBind& bind : rig.lid_down) {
      binds_by_node[bind.node].push_back({&bind, MorphDrive::By::kLidDown});
    }
  }
  for (auto& [node, binds] : binds_by_node) {
    const GltfMeshInfo& mesh = character.meshes[size_t(character.nodes[size_t(node)].mesh)];
    // The node's own weights override the mesh's (both checked against the
    // target count when the file was loaded).
    const std::vector<double>& node_weights = character.nodes[size_t(node)].weights;
    pending.meshes.push_back(
        {node, std::move(binds), node_weights.empty() ? mesh.default_weights : node_weights});
    pending.samplers.push_back(std::make_unique<SamplerOut>(node, "weights", pending.spill_beside));
  }
  for (size_t k = 0; k < pending.samplers.size(); ++k) {
    for (size_t earlier = 0; earlier < k; ++earlier) {
      pending.samplers[k]->same_times_as.push_back(earlier);
    }
  }
  pending.set_up = true;
  return Status::Ok();
}

// Writes the keys a window keeps to a sampler (a later window's first key is
// the last one's last, written already).
Status WriteKeys(SamplerOut& sampler, const std::vector<double>& t, const std::vector<size_t>& keys,
                 const std::vector<float>& values, size_t width, bool first_window,
                 double start_s) {
  std::string times_bytes, values_bytes;
  sampler.window_times.clear();
  for (size_t i = first_window ? 0 : 1; i < keys.size(); ++i) {
    const float time = static_cast<float>(t[keys[i]] - start_s);
    if (sampler.keys == 0) sampler.first_time = time;
    sampler.last_time = time;
    ++sampler.keys;
    sampler.window_times.push_back(time);
    times_bytes.append(reinterpret_cast<const char*>(&time), sizeof(float));
    values_bytes.append(reinterpret_cast<const char*>(&values[keys[i] * width]),
                        width * sizeof(float));
  }
  if (Status s = sampler.times.Append(times_bytes); !s.ok()) return s;
  return sampler.values.Append(values_bytes);
}

// The first `count` of a window's entries (`width` numbers each).
template <typename T>
std::vector<T> FirstOf(const std::vector<T>& values, size_t count, size_t width) {
  return std::vector<T>(values.begin(), values.begin() + ptrdiff_t(count * width));
}
// Drops the first `count` entries.
template <typename T>
void DropFirst(std::vector<T>& values, size_t count, size_t width) {
  values.erase(values.begin(), values.begin() + ptrdiff_t(count * width));
}

// Chooses and writes the keys of the window's first `frames` frames, then
// starts the next window from the last of them.
Status CloseWindow(PendingAnimation& pending, size_t frames) {
  const KeyOptions& key_options = pending.options.keys;
  const double start_s = pending.options.start_s;
  const bool whole = frames == pending.t.size();
  const std::vector<double> window_t =
      whole ? std::vector<double>() : FirstOf(pending.t, frames, 1);
  const std::vector<double>& t = whole ? pending.t : window_t;
  std::vector<std::vector<float>> window_joint_values;
  if (!whole) {
    for (const std::vector<float>& values : pending.joint_values) {
      window_joint_values.push_back(FirstOf(values, frames, 4));
    }
  }
  const std::vector<std::vector<size_t>> joint_keys = JointKeysToKeep(
      t, whole ? pending.joint_values : window_joint_values, pending.parents, key_options);
  const size_t rotation_samplers = pending.sampler_joint.size();
  for (size_t s = 0; s < rotation_samplers; ++s) {
    const size_t joint = pending.sampler_joint[s];
    if (Status status = WriteKeys(*pending.samplers[s], t, joint_keys[joint],
                                  pending.joint_values[joint], 4, pending.first_window, start_s);
        !status.ok()) {
      return status;
    }
  }
  if (!pending.meshes.empty()) {
    const BlinkKeys blink = MergeBlinkKeys(
        t, whole ? pending.blink : FirstOf(pending.blink, frames, 1), pending.closed, start_s);
    // The lids' offset at each blink key: the frames' values, linear between frames.
    std::vector<double> lid_deg;
    if (pending.lids) {
      const size_t n = t.size();
      lid_deg.reserve(blink.t.size());
      size_t frame = 0;
      for (double time : blink.t) {
        while (frame + 1 < n && t[frame + 1] <= time) ++frame;
        const double span = frame + 1 < n ? t[frame + 1] - t[frame] : 0.0;
        const double u = span > 0.0 ? std::clamp((time - t[frame]) / span, 0.0, 1.0) : 0.0;
        lid_deg.push_back(frame + 1 < n ? pending.lid_deg[frame] + u * (pending.lid_deg[frame + 1] -
                                                                        pending.lid_deg[frame])
                                        : pending.lid_deg[frame]);
      }
    }
    const double lid_range_deg = pending.rig.lid_range_deg;
    for (size_t m = 0; m < pending.meshes.size(); ++m) {
      const MeshDrive& mesh = pending.meshes[m];
      std::vector<float> values;
      values.reserve(blink.t.size() * mesh.defaults.size());
      std::vector<double> weights;
      for (size_t k = 0; k < blink.t.size(); ++k) {
        weights = mesh.defaults;
        const double up = pending.lids ? std::clamp(lid_deg[k] / lid_range_deg, 0.0, 1.0) : 0.0;
        const double down = pending.lids ? std::clamp(-lid_deg[k] / lid_range_deg, 0.0, 1.0) : 0.0;
        for (const MorphDrive& drive : mesh.binds) {
          const double amount = drive.by == MorphDrive::By::kBlink   ? blink.weight[k]
                                : drive.by == MorphDrive::By::kLidUp ? up
                                                                     : down;
          weights[size_t(drive.bind->target)] += amount * drive.bind->weight;
        }
        for (double w : weights) values.push_back(static_cast<float>(w));
      }
      const std::vector<size_t> keys =
          WeightKeysToKeep(blink.t, values, mesh.defaults.size(), key_options);
      if (Status status = WriteKeys(*pending.samplers[rotation_samplers + m], blink.t, keys, values,
                                    mesh.defaults.size(), pending.first_window, start_s);
          !status.ok()) {
        return status;
      }
    }
  }
  // Samplers share a time accessor only when every window kept the same times.
  for (const std::unique_ptr<SamplerOut>& sampler : pending.samplers) {
    std::vector<size_t>& same = sampler->same_times_as;
    same.erase(std::remove_if(same.begin(), same.end(),
                              [&](size_t earlier) {
                                return pending.samplers[earlier]->window_times !=
                                       sampler->window_times;
                              }),
               same.end());
  }
  const double last_t = t[frames - 1];
  pending.closed.erase(std::remove_if(pending.closed.begin(), pending.closed.end(),
                                      [&](const ClosedBlinkKey& key) { return key.t <= last_t; }),
                       pending.closed.end());
  DropFirst(pending.t, frames - 1, 1);
  DropFirst(pending.blink, frames - 1, 1);
  if (pending.lids) DropFirst(pending.lid_deg, frames - 1, 1);
  for (std::vector<float>& values : pending.joint_values) DropFirst(values, frames - 1, 4);
  pending.first_window = false;
  return Status::Ok();
}

// Retargets a chunk of frames onto the window.
Status AppendFrames(const GltfCharacter& character, ordered_json& document,
                    const TrackFrames& frames, PendingAnimation& pending) {
  if (!pending.set_up) {
    if (Status s = SetUpAnimation(character, document, frames, pending); !s.ok()) return s;
  }
  const std::vector<RetargetedJoint> retargeted =
      Retarget(pending.joints, pending.body, frames,
               pending.rig.neck ? pending.rig.neck_share : 0.0, pending.last_local);
  pending.last_local.resize(pending.joints.size());
  for (size_t j = 0; j < pending.joints.size(); ++j) {
    pending.last_local[j] = retargeted[j].local.back();
  }
  for (size_t i = 0; i < frames.size(); ++i) {
    pending.t.push_back(frames.t[i]);
    pending.blink.push_back(frames.blink[i]);
    if (pending.lids) pending.lid_deg.push_back(frames.lid_pitch_deg[i]);
    for (size_t j = 0; j < pending.joints.size(); ++j) {
      const Quat& q = retargeted[j].local[i];
      // float32 components renormalised so the stored quaternion is unit.
      Eigen::Vector4f v(float(q.x()), float(q.y()), float(q.z()), float(q.w()));
      v.normalize();
      pending.joint_values[j].insert(pending.joint_values[j].end(), {v[0], v[1], v[2], v[3]});
    }
  }
  return Status::Ok();
}

}  // namespace

Status GazeAnimationWriter::Append(const TrackFrames& frames,
                                   const std::vector<ClosedBlinkKey>& closed,
                                   double closed_known_through) {
  assert(state_->pending);
  PendingAnimation& pending = *state_->pending;
  pending.closed.insert(pending.closed.end(), closed.begin(), closed.end());
  if (frames.size() > 0) {
    if (Status s = AppendFrames(state_->character, state_->document, frames, pending); !s.ok())
      return s;
  }
  // A window closes once every closed key inside it is known.
  while (pending.t.size() > kKeyWindowFrames &&
         pending.t[kKeyWindowFrames] <= closed_known_through) {
    if (Status s = CloseWindow(pending, kKeyWindowFrames + 1); !s.ok()) return s;
  }
  return Status::Ok();
}

Status GazeAnimationWriter::End() {
  assert(state_->pending);
  PendingAnimation& pending = *state_->pending;
  if (!pending.set_up) return Status::Error(state_->character.path + ": the bake has no frames");
  // Every closed key is known now: the windows left, then the last one.
  while (pending.t.size() > kKeyWindowFrames) {
    if (Status s = CloseWindow(pending, kKeyWindowFrames + 1); !s.ok()) return s;
  }
  if (pending.first_window || pending.t.size() > 1) {
    if (Status s = CloseWindow(pending, pending.t.size()); !s.ok()) return s;
  }
  ordered_json& document = state_->document;
  AnimationData& data = state_->data;
  const int buffer = state_->buffer;
  ordered_json animation;
  animation["name"] = pending.options.name;
  animation["channels"] = ordered_json::array();
  animation["samplers"] = ordered_json::array();
  // Time accessors are written where a sampler first needs them, so with
  // every key kept the file is as it was before reduction existed.
  std::vector<int> time_accessor(pending.samplers.size());
  for (size_t k = 0; k < pending.samplers.size(); ++k) {
    SamplerOut& sampler = *pending.samplers[k];
    time_accessor[k] = sampler.same_times_as.empty()
                           ? data.AddStored(document, buffer, sampler.times, "SCALAR", 1,
                                            std::pair{sampler.first_time, sampler.last_time})
                           : time_accessor[sampler.same_times_as.front()];
    const bool rotation = std::string_view(sampler.path) == "rotation";
    const int output = data.AddStored(document, buffer, sampler.values,
                                      rotation ? "VEC4" : "SCALAR", rotation ? 4 : 1, std::nullopt);
    AddLinearChannel(animation, size_t(time_accessor[k]), size_t(output), sampler.node,
                     sampler.path);
  }
  if (!pending.options.provenance.is_null()) {
    animation["extras"] = {{"gazebake", pending.options.provenance}};
  }
  if (pending.replace_index >= 0) {
    document["animations"][size_t(pending.replace_index)] = animation;
  } else {
    if (!document.contains("animations")) document["animations"] = ordered_json::array();
    document["animations"].push_back(animation);
    state_->names.push_back(pending.options.name);
  }
  for (std::unique_ptr<SamplerOut>& sampler : pending.samplers) {
    state_->written.push_back(std::move(sampler));
  }
  state_->pending.reset();
  return Status::Ok();
}

namespace {

// An image embedded in a GLB from a .gltf: zeros to align it, then its bytes.
struct ImagePart {
  size_t padding = 0;
  const std::string* bytes = nullptr;
};

// Embeds the images of a .gltf written as a GLB: buffer views at the end of
// the BIN chunk, which is `bin_size` bytes long so far (and grows by them).
Result<std::vector<ImagePart>> EmbedImages(const GltfCharacter& character,
                                           const GltfOutputOptions& output, ordered_json& document,
                                           size_t& bin_size) {
  std::vector<ImagePart> parts;
  if (!output.glb || character.is_glb || !document.contains("images")) return parts;
  for (size_t i = 0; i < document["images"].size(); ++i) {
    ordered_json& image = document["images"][i];
    if (!image.contains("uri") || !image["uri"].is_string()) continue;
    const std::string uri = image["uri"].get<std::string>();
    const auto bytes = output.images.find(uri);
    if (bytes == output.images.end()) continue;  // kept as a reference (the job warned)
    const std::optional<std::string> mime = ImageMimeType(uri);
    if (!mime) {
      return Status::Error(character.path + ": images[" + std::to_string(i) + "]: cannot embed '" +
                           uri + "' in a GLB (not .png, .jpg, .webp or .ktx2); write a .gltf");
    }
    const size_t padding = (4 - bin_size % 4) % 4;
    bin_size += padding;
    document["bufferViews"].push_back(
        {{"buffer", 0}, {"byteOffset", bin_size}, {"byteLength", bytes->second.size()}});
    bin_size += bytes->second.size();
    parts.push_back({padding, &bytes->second});
    image.erase("uri");
    image["bufferView"] = document["bufferViews"].size() - 1;
    image["mimeType"] = *mime;
  }
  return parts;
}

}  // namespace

Result<GltfFiles> GazeAnimationWriter::Serialise() const {
  assert(!state_->pending);
  const GltfCharacter& character = state_->character;
  const GltfOutputOptions& output = state_->output;
  ordered_json document = state_->document;
  const AnimationData& data = state_->data;
  const ContainerStart& start = state_->start;
  GltfFiles files;
  std::optional<std::string> bin = start.bin;
  if (start.append_to_bin) {
    bin->append(data.bytes());
  } else {
    ordered_json new_buffer;
    const std::string bytes = data.bytes();
    new_buffer["byteLength"] = bytes.size();
    new_buffer["uri"] = "data:application/octet-stream;base64," + Base64(bytes);
    document["buffers"].push_back(new_buffer);
  }
  if (bin) {
    size_t bin_size = bin->size();
    Result<std::vector<ImagePart>> images = EmbedImages(character, output, document, bin_size);
    if (!images.ok()) return images.status();
    for (const ImagePart& image : images.value()) {
      bin->append(image.padding, '\0');
      bin->append(*image.bytes);
    }
  }
  if (start.append_to_bin || (output.glb && bin))
    document["buffers"][0]["byteLength"] = bin->size();
  if (!output.glb) {
    if (character.is_glb && character.has_bin_chunk) {
      // The buffer's bytes, without the chunk's padding (a .bin must be byteLength long).
      const size_t length = std::min(
          character.bin.size(), document["buffers"][0].value("byteLength", character.bin.size()));
      files.beside.emplace_back(
          output.bin_uri,
          std::string(character.bin.begin(), character.bin.begin() + ptrdiff_t(length)));
    }
    files.main = document.dump(2) + "\n";
    return files;
  }
  Result<std::string> glb = WriteGlb(document.dump(), bin, character.path);
  if (!glb.ok()) return glb.status();
  files.main = std::move(glb).value();
  return files;
}

Status GazeAnimationWriter::WriteGlbTo(OutputFile& out) const {
  assert(!state_->pending && StreamsGlb());
  const GltfCharacter& character = state_->character;
  ordered_json document = state_->document;
  const AnimationData& data = state_->data;
  size_t bin_size = data.end();
  Result<std::vector<ImagePart>> images =
      EmbedImages(character, state_->output, document, bin_size);
  if (!images.ok()) return images.status();
  document["buffers"][0]["byteLength"] = bin_size;
  std::string json = document.dump();
  json.append((4 - json.size() % 4) % 4, ' ');
  const size_t bin_padding = (4 - bin_size % 4) % 4;
  const size_t total = 12 + 8 + json.size() + 8 + bin_size + bin_padding;
  if (total > 0xFFFFFFFFull) {
    return Status::Error(character.path + ": the output would be " + std::to_string(total) +
                         " bytes, more than a GLB can hold (4 GiB)");
  }
  std::string head;
  for (uint32_t value : {0x46546C67U /* "glTF" */, 2U, uint32_t(total), uint32_t(json.size()),
                         0x4E4F534AU /* JSON */}) {
    for (int i = 0; i < 4; ++i) head.push_back(static_cast<char>((value >> (8 * i)) & 0xFF));
  }
  head.append(json);
  for (uint32_t value : {uint32_t(bin_size + bin_padding), 0x004E4942U /* BIN */}) {
    for (int i = 0; i < 4; ++i) head.push_back(static_cast<char>((value >> (8 * i)) & 0xFF));
  }
  head.append(*state_->start.bin);
  if (Status s = out.Write(head); !s.ok()) return s;
  if (Status s = data.CopyTo(out); !s.ok()) return s;
  for (const ImagePart& image : images.value()) {
    if (Status s = out.Write(std::string(image.padding, '\0')); !s.ok()) return s;
    if (Status s = out.Write(*image.bytes); !s.ok()) return s;
  }
  return out.Write(std::string(bin_padding, '\0'));
}

Result<std::string> BakeGazeAnimation(const GltfCharacter& character, const Rig& rig,
                                      const TrackFrames& frames,
                                      const GazeAnimationOptions& options) {
  GazeAnimationWriter writer(character);
  if (Status s = writer.Add(rig, frames, options); !s.ok()) return s;
  Result<GltfFiles> files = writer.Serialise();
  if (!files.ok()) return files.status();
  return std::move(files).value().main;
}

}  // namespace gazebake::io
