#include "gazebake_io/gltf_animation_writer.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <optional>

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
};

GazeAnimationWriter::GazeAnimationWriter(const GltfCharacter& character)
    : GazeAnimationWriter(character, SameContainer(character)) {}
GazeAnimationWriter::GazeAnimationWriter(const GltfCharacter& character, GltfOutputOptions output)
    : state_(std::make_unique<State>(character, std::move(output))) {}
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
  std::vector<RetargetJoint> joints;
  std::vector<int> joint_nodes;
  for (const auto& [rig_node, part] : parts) {
    const GltfNodeInfo& info = character.nodes[size_t(rig_node->node)];
    RetargetJoint joint;
    joint.part = part;
    joint.rest_world = info.rest_rotation;
    if (info.parent >= 0)
      joint.parent_rest_world = character.nodes[size_t(info.parent)].rest_rotation;
    joint = WithRestAxes(joint, body);
    if (rig_node->forward) joint.forward = *rig_node->forward;
    if (rig_node->up) joint.up = *rig_node->up;
    for (int ancestor = info.parent; ancestor >= 0 && joint.driven_ancestor < 0;
         ancestor = character.nodes[size_t(ancestor)].parent) {
      for (size_t k = 0; k < joint_nodes.size(); ++k) {
        if (joint_nodes[k] == ancestor) joint.driven_ancestor = static_cast<int>(k);
      }
    }
    joints.push_back(joint);
    joint_nodes.push_back(rig_node->node);
  }
  const std::vector<RetargetedJoint> retargeted =
      Retarget(joints, body, frames, rig.neck ? rig.neck_share : 0.0);
  std::map<int, size_t> joint_of_node;  // ordered by node index: deterministic
  for (size_t k = 0; k < joints.size(); ++k) joint_of_node[joint_nodes[k]] = k;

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

  // Time accessors are written where a channel first needs them, so with every
  // key kept the file is as it was before reduction existed.
  KeyTimes frame_times(frames.t, options.start_s);

  ordered_json animation;
  animation["name"] = options.name;
  animation["channels"] = ordered_json::array();
  animation["samplers"] = ordered_json::array();
  std::vector<std::vector<float>> joint_values(joints.size());
  std::vector<int> parents(joints.size());
  for (size_t k = 0; k < joints.size(); ++k) {
    std::vector<float>& values = joint_values[k];
    values.reserve(n * 4);
    for (const Quat& q : retargeted[k].local) {
      // float32 components renormalised so the stored quaternion is unit.
      Eigen::Vector4f v(float(q.x()), float(q.y()), float(q.z()), float(q.w()));
      v.normalize();
      values.insert(values.end(), {v[0], v[1], v[2], v[3]});
    }
    parents[k] = joints[k].driven_ancestor;
  }
  const std::vector<std::vector<size_t>> joint_keys =
      JointKeysToKeep(frame_times, joint_values, parents, options.keys);
  for (const auto& [node, joint] : joint_of_node) {
    const std::vector<size_t>& keys = joint_keys[joint];
    const int input = frame_times.Accessor(document, buffer, data, keys);
    AddLinearChannel(animation, size_t(input),
                     size_t(data.AddFloats(document, buffer, KeepKeys(joint_values[joint], keys, 4),
                                           "VEC4", 4, false)),
                     node, "rotation");
  }
  // Blink and lid follow: one weights channel per mesh node, other targets at
  // their defaults, keyed per frame and where each blink is fully closed.
  struct MorphDrive {
    const BlinkBind* bind;
    enum class By { kBlink, kLidUp, kLidDown } by;
  };
  std::map<int, std::vector<MorphDrive>> binds_by_node;
  for (const BlinkBind& bind : rig.blinks) {
    binds_by_node[bind.node].push_back({&bind, MorphDrive::By::kBlink});
  }
  const bool lids = !frames.lid_pitch_deg.empty();
  if (lids) {
    for (const BlinkBind& bind : rig.lid_up) {
      binds_by_node[bind.node].push_back({&bind, MorphDrive::By::kLidUp});
    }
    for (const BlinkBind& bind : rig.lid_down) {
      binds_by_node[bind.node].push_back({&bind, MorphDrive::By::kLidDown});
    }
  }
  const BlinkKeys blink = MergeBlinkKeys(frames, options.blink_closed_times);
  // The lids' offset at each blink key: the frames' values, linear between frames.
  std::vector<double> lid_deg;
  if (lids) {
    lid_deg.reserve(blink.t.size());
    size_t frame = 0;
    for (double t : blink.t) {
      while (frame + 1 < n && frames.t[frame + 1] <= t) ++frame;
      const double span = frame + 1 < n ? frames.t[frame + 1] - frames.t[frame] : 0.0;
      const double u = span > 0.0 ? std::clamp((t - frames.t[frame]) / span, 0.0, 1.0) : 0.0;
      lid_deg.push_back(frame + 1 < n
                            ? frames.lid_pitch_deg[frame] + u * (frames.lid_pitch_deg[frame + 1] -
                                                                 frames.lid_pitch_deg[frame])
                            : frames.lid_pitch_deg[frame]);
    }
  }
  // The blink keys are the frames' unless a blink's closed phase falls between frames.
  std::optional<KeyTimes> own_blink_times;
  if (blink.t.size() != n) own_blink_times.emplace(blink.t, options.start_s);
  KeyTimes& blink_times = own_blink_times ? *own_blink_times : frame_times;
  for (const auto& [node, binds] : binds_by_node) {
    const GltfMeshInfo& mesh = character.meshes[size_t(character.nodes[size_t(node)].mesh)];
    // The node's own weights override the mesh's (both checked against the
    // target count when the file was loaded).
    const std::vector<double>& node_weights = character.nodes[size_t(node)].weights;
    const std::vector<double> defaults = node_weights.empty() ? mesh.default_weights : node_weights;
    std::vector<float> values;
    values.reserve(blink.t.size() * defaults.size());
    for (size_t k = 0; k < blink.t.size(); ++k) {
      std::vector<double> weights = defaults;
      const double up = lids ? std::clamp(lid_deg[k] / rig.lid_range_deg, 0.0, 1.0) : 0.0;
      const double down = lids ? std::clamp(-lid_deg[k] / rig.lid_range_deg, 0.0, 1.0) : 0.0;
      for (const MorphDrive& drive : binds) {
        const double amount = drive.by == MorphDrive::By::kBlink   ? blink.weight[k]
                              : drive.by == MorphDrive::By::kLidUp ? up
                                                                   : down;
        weights[size_t(drive.bind->target)] += amount * drive.bind->weight;
      }
      for (double w : weights) values.push_back(static_cast<float>(w));
    }
    const std::vector<size_t> keys =
        WeightKeysToKeep(blink_times, values, defaults.size(), options.keys);
    const int input = blink_times.Accessor(document, buffer, data, keys);
    AddLinearChannel(
        animation, size_t(input),
        size_t(data.AddFloats(document, buffer, KeepKeys(values, keys, defaults.size()), "SCALAR",
                              1, false)),
        node, "weights");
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

Result<GltfFiles> GazeAnimationWriter::Serialise() const {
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
    new_buffer["byteLength"] = data.bytes().size();
    new_buffer["uri"] = "data:application/octet-stream;base64," + Base64(data.bytes());
    document["buffers"].push_back(new_buffer);
  }
  if (output.glb && !character.is_glb && document.contains("images")) {
    // Embedded images: buffer views at the end of the BIN chunk.
    for (size_t i = 0; i < document["images"].size(); ++i) {
      ordered_json& image = document["images"][i];
      if (!image.contains("uri") || !image["uri"].is_string()) continue;
      const std::string uri = image["uri"].get<std::string>();
      const auto bytes = output.images.find(uri);
      if (bytes == output.images.end()) continue;  // kept as a reference (the job warned)
      const std::optional<std::string> mime = ImageMimeType(uri);
      if (!mime) {
        return Status::Error(character.path + ": images[" + std::to_string(i) +
                             "]: cannot embed '" + uri +
                             "' in a GLB (not .png, .jpg, .webp or .ktx2); write a .gltf");
      }
      *bin = PaddedToFour(std::move(*bin));
      document["bufferViews"].push_back(
          {{"buffer", 0}, {"byteOffset", bin->size()}, {"byteLength", bytes->second.size()}});
      bin->append(bytes->second);
      image.erase("uri");
      image["bufferView"] = document["bufferViews"].size() - 1;
      image["mimeType"] = *mime;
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
