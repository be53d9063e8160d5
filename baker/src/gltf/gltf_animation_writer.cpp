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
#include "gltf/keyed_windows.h"
#include "support/gltf_extensions.h"

namespace gazebake::io {
namespace {

using nlohmann::ordered_json;

std::vector<int> RigNodes(const Rig& rig) {
  std::vector<int> nodes = {rig.head.node};
  // (Eyes without nodes are moved by shapes, or not at all.)
  if (rig.left_eye.node >= 0) nodes.push_back(rig.left_eye.node);
  if (rig.right_eye.node >= 0) nodes.push_back(rig.right_eye.node);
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
    // a GLB, data: ones included), so the GLB needs nothing beside it. An
    // EXT_meshopt_compression fallback buffer has no bytes: it stays a buffer
    // of its own (buffers 1, 2, ...), as in the input.
    std::string merged;
    std::vector<size_t> offsets(buffers.size(), 0);
    std::vector<size_t> new_index(buffers.size(), 0);
    ordered_json kept = ordered_json::array({ordered_json::object()});
    bool first_found = false;
    for (size_t i = 0; i < buffers.size(); ++i) {
      if (IsMeshoptFallbackBuffer(buffers[i])) {
        new_index[i] = kept.size();
        kept.push_back(buffers[i]);
        continue;
      }
      if (!first_found) {
        kept[0] = buffers[i];
        kept[0].erase("uri");
        first_found = true;
      }
      merged = PaddedToFour(std::move(merged));
      offsets[i] = merged.size();
      merged.append(character.buffer_bytes[i]);
    }
    auto repoint = [&](ordered_json& holder) {
      const auto buffer = holder.find("buffer");
      if (buffer == holder.end() || !buffer->is_number_unsigned()) return;
      const size_t index = buffer->get<size_t>();
      if (index >= offsets.size()) return;
      holder["buffer"] = new_index[index];
      if (new_index[index] == 0) {
        holder["byteOffset"] = holder.value("byteOffset", size_t{0}) + offsets[index];
      }
    };
    for (ordered_json& view : document["bufferViews"]) {
      repoint(view);
      // EXT_meshopt_compression keeps its compressed bytes in a buffer of its own.
      if (view.contains("extensions") && view["extensions"].contains("EXT_meshopt_compression")) {
        repoint(view["extensions"]["EXT_meshopt_compression"]);
      }
    }
    buffers = std::move(kept);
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

// Blink, lid follow and eye shapes drive a mesh node's morph targets.
struct MorphDrive {
  const BlinkBind* bind;
  enum class By { kBlink, kLidUp, kLidDown, kLook } by;
  const LookShape* look = nullptr;  // with kLook
};

// How far an eye shape is on: its angle in its direction through its range
// map (a VRM range map; ARKit's shapes full at their range).
double LookAmount(const LookShape& shape, const MorphInputs& inputs) {
  const size_t eye = shape.eye == LookEye::kBoth ? 0 : shape.eye == LookEye::kLeft ? 2 : 4;
  const double yaw = inputs.eye_deg[eye];
  const double pitch = inputs.eye_deg[eye + 1];
  const double angle = shape.direction == LookDirection::kLeft    ? yaw
                       : shape.direction == LookDirection::kRight ? -yaw
                       : shape.direction == LookDirection::kUp    ? pitch
                                                                  : -pitch;
  return shape.output_scale * std::clamp(angle / shape.input_max_deg, 0.0, 1.0);
}

// An eye's rotation relative to the head as yaw (+ toward the character's
// left) and pitch (+ up), degrees: its forward's direction.
std::pair<double, double> EyeYawPitchDeg(const Quat& rotation) {
  const Vec3 forward = rotation * Vec3::UnitZ();
  return {RadToDeg(std::atan2(forward.x(), forward.z())),
          RadToDeg(std::atan2(forward.y(), std::hypot(forward.x(), forward.z())))};
}

// An animation being added a chunk of frames at a time: its driven joints,
// retargeted chunk by chunk, and its samplers keyed a window at a time.
struct PendingAnimation {
  GazeAnimationOptions options;
  Rig rig;
  int replace_index = -1;
  std::string spill_beside;
  Quat body = Quat::Identity();
  std::vector<RetargetJoint> joints;
  std::vector<Quat> last_local;  // each joint's last local rotation (its hemisphere)
  bool lids = false;
  bool eyes = false;                      // eye shapes read the eyes' angles
  std::unique_ptr<KeyedWindows> windows;  // made from the first frames
  std::vector<ClosedBlinkKey> closed_before_frames;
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
  // The keys of animations added: `data` may point into their stores.
  std::vector<std::unique_ptr<KeyedWindows>> written;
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
  if (rig.left_eye.node >= 0) parts.push_back({&rig.left_eye, RigPart::kLeftEye});
  if (rig.right_eye.node >= 0) parts.push_back({&rig.right_eye, RigPart::kRightEye});
  std::vector<int> joint_nodes;
  std::vector<int> parents;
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
    parents.push_back(joint.driven_ancestor);
    joint_nodes.push_back(rig_node->node);
  }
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
  std::vector<WindowSampler> samplers;
  for (const auto& [node, joint] : joint_of_node) {
    WindowSampler sampler;
    sampler.node = node;
    sampler.joint = joint;
    samplers.push_back(sampler);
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
  for (const LookShape& shape : rig.look_shapes) {
    binds_by_node[shape.bind.node].push_back({&shape.bind, MorphDrive::By::kLook, &shape});
  }
  pending.eyes = !rig.look_shapes.empty();
  for (auto& [node, binds] : binds_by_node) {
    const GltfMeshInfo& mesh = character.meshes[size_t(character.nodes[size_t(node)].mesh)];
    // The node's own weights override the mesh's (both checked against the
    // target count when the file was loaded).
    const std::vector<double>& node_weights = character.nodes[size_t(node)].weights;
    const std::vector<double> defaults = node_weights.empty() ? mesh.default_weights : node_weights;
    WindowSampler sampler;
    sampler.node = node;
    sampler.path = "weights";
    sampler.rotation = false;
    sampler.width = defaults.size();
    const double lid_range_deg = rig.lid_range_deg;
    sampler.weights = [defaults, drives = std::move(binds), lid_range_deg](
                          const MorphInputs& inputs, std::vector<float>& out) {
      std::vector<double> weights = defaults;
      const auto [up, down] = LidShapes(inputs.lid_deg, lid_range_deg);
      for (const MorphDrive& drive : drives) {
        const double amount = drive.by == MorphDrive::By::kBlink   ? inputs.blink
                              : drive.by == MorphDrive::By::kLidUp ? up
                              : drive.by == MorphDrive::By::kLook  ? LookAmount(*drive.look, inputs)
                                                                   : down;
        weights[size_t(drive.bind->target)] += amount * drive.bind->weight;
      }
      for (double w : weights) out.push_back(static_cast<float>(w));
    };
    samplers.push_back(std::move(sampler));
  }
  pending.windows = std::make_unique<KeyedWindows>(std::move(samplers), std::move(parents),
                                                   pending.lids, pending.eyes, pending.options.keys,
                                                   pending.options.start_s, pending.spill_beside);
  return Status::Ok();
}

// Retargets a chunk of frames onto the window.
Status AppendFrames(const GltfCharacter& character, ordered_json& document,
                    const TrackFrames& baked, PendingAnimation& pending) {
  // A character without eyes: its head carries the gaze.
  const std::optional<TrackFrames> carried =
      pending.rig.head_carries_gaze ? std::optional(WithGazeOnHead(baked)) : std::nullopt;
  const TrackFrames& frames = carried ? *carried : baked;
  if (!pending.windows) {
    if (Status s = SetUpAnimation(character, document, frames, pending); !s.ok()) return s;
  }
  const std::vector<RetargetedJoint> retargeted =
      Retarget(pending.joints, pending.body, frames,
               pending.rig.neck ? pending.rig.neck_share : 0.0, pending.last_local);
  pending.last_local.resize(pending.joints.size());
  std::vector<std::vector<float>> joint_values(pending.joints.size());
  for (size_t j = 0; j < pending.joints.size(); ++j) {
    pending.last_local[j] = retargeted[j].local.back();
    joint_values[j].reserve(frames.size() * 4);
    for (const Quat& q : retargeted[j].local) {
      // float32 components renormalised so the stored quaternion is unit.
      Eigen::Vector4f v(float(q.x()), float(q.y()), float(q.z()), float(q.w()));
      v.normalize();
      joint_values[j].insert(joint_values[j].end(), {v[0], v[1], v[2], v[3]});
    }
  }
  std::vector<double> eye_deg;
  if (pending.eyes) {
    eye_deg.reserve(frames.size() * kEyeAngles);
    for (size_t i = 0; i < frames.size(); ++i) {
      const auto [left_yaw, left_pitch] = EyeYawPitchDeg(frames.left_eye_rotation[i]);
      const auto [right_yaw, right_pitch] = EyeYawPitchDeg(frames.right_eye_rotation[i]);
      eye_deg.insert(eye_deg.end(), {frames.eye_yaw_deg[i], frames.eye_pitch_deg[i], left_yaw,
                                     left_pitch, right_yaw, right_pitch});
    }
  }
  pending.windows->AddFrames(frames.t, frames.blink, frames.lid_pitch_deg, eye_deg, joint_values);
  return Status::Ok();
}

}  // namespace

Status GazeAnimationWriter::Append(const TrackFrames& frames,
                                   const std::vector<ClosedBlinkKey>& closed,
                                   double closed_known_through) {
  assert(state_->pending);
  PendingAnimation& pending = *state_->pending;
  if (frames.size() > 0) {
    if (Status s = AppendFrames(state_->character, state_->document, frames, pending); !s.ok())
      return s;
  }
  // Closed keys given before any frame wait for the windows the frames make.
  std::vector<ClosedBlinkKey>& waiting = pending.closed_before_frames;
  waiting.insert(waiting.end(), closed.begin(), closed.end());
  if (!pending.windows) return Status::Ok();
  pending.windows->AddClosedKeys(waiting);
  waiting.clear();
  return pending.windows->Advance(closed_known_through);
}

Status GazeAnimationWriter::End() {
  assert(state_->pending);
  PendingAnimation& pending = *state_->pending;
  if (!pending.windows) return Status::Error(state_->character.path + ": the bake has no frames");
  if (Status s = pending.windows->Finish(); !s.ok()) return s;
  ordered_json& document = state_->document;
  ordered_json animation;
  animation["name"] = pending.options.name;
  animation["channels"] = ordered_json::array();
  animation["samplers"] = ordered_json::array();
  pending.windows->Describe(document, state_->buffer, state_->data, animation);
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
  state_->written.push_back(std::move(pending.windows));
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
  return WriteGlbPieces(
      out, document.dump(), bin_size,
      [&](OutputFile& file) -> Status {
        if (Status s = file.Write(*state_->start.bin); !s.ok()) return s;
        if (Status s = data.CopyTo(file); !s.ok()) return s;
        for (const ImagePart& image : images.value()) {
          if (Status s = file.Write(std::string(image.padding, '\0')); !s.ok()) return s;
          if (Status s = file.Write(*image.bytes); !s.ok()) return s;
        }
        return Status::Ok();
      },
      character.path);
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
