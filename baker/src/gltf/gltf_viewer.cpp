// A node of a glTF scene as the viewer: its world pose over an animation.
#include "support/tinygltf_support.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>

#include "gazebake/limits.h"
#include "gazebake_io/viewer_io.h"

namespace gazebake::io {
namespace {

// A glTF animation as the viewer is sampled at 60 Hz: bound its span, and the
// samples times (chain nodes + channels) it costs (4 hours of a camera under a
// few parents is about 5e6).
constexpr double kMaxGltfViewerSpanS = 14400.0;
constexpr double kMaxViewerSamplingWork = 6.0e6;

// Reads accessor `index` as floats (normalised integers are converted), or an error.
Result<std::vector<float>> ReadAccessor(const tinygltf::Model& model, int index,
                                        const std::string& where) {
  // LoadTinyGltf checked the index and that the accessor lies within its buffer.
  assert(index >= 0 && size_t(index) < model.accessors.size());
  const tinygltf::Accessor& accessor = model.accessors[size_t(index)];
  const int components = tinygltf::GetNumComponentsInType(uint32_t(accessor.type));
  const int component_size = tinygltf::GetComponentSizeInBytes(uint32_t(accessor.componentType));
  if (accessor.bufferView < 0 || components <= 0 || component_size <= 0) {
    return Status::Error(where + ": accessor " + std::to_string(index) + " has no usable data");
  }
  if (!ViewHasBytes(model, accessor.bufferView)) {
    return Status::Error(where + ": accessor " + std::to_string(index) +
                         " is compressed (EXT_meshopt_compression), which gazebake does not "
                         "decode in a viewer file (save the camera's animation uncompressed)");
  }
  const tinygltf::BufferView& view = model.bufferViews[size_t(accessor.bufferView)];
  const tinygltf::Buffer& buffer = model.buffers[size_t(view.buffer)];
  const size_t element = size_t(components) * size_t(component_size);
  const size_t stride = view.byteStride > 0 ? view.byteStride : element;
  const size_t begin = view.byteOffset + accessor.byteOffset;
  std::vector<float> values(accessor.count * size_t(components));
  for (size_t i = 0; i < accessor.count; ++i) {
    const unsigned char* p = buffer.data.data() + begin + i * stride;
    for (int c = 0; c < components; ++c) {
      const unsigned char* q = p + size_t(c) * size_t(component_size);
      float value = 0.0f;
      switch (accessor.componentType) {
        case TINYGLTF_COMPONENT_TYPE_FLOAT:
          std::memcpy(&value, q, 4);
          break;
        case TINYGLTF_COMPONENT_TYPE_BYTE:
          value = std::max(float(int8_t(*q)) / 127.0f, -1.0f);
          break;
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
          value = float(*q) / 255.0f;
          break;
        case TINYGLTF_COMPONENT_TYPE_SHORT: {
          int16_t v;
          std::memcpy(&v, q, 2);
          value = std::max(float(v) / 32767.0f, -1.0f);
          break;
        }
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
          uint16_t v;
          std::memcpy(&v, q, 2);
          value = float(v) / 65535.0f;
          break;
        }
        default:
          return Status::Error(where + ": accessor " + std::to_string(index) +
                               " has a component type animations cannot use");
      }
      values[i * size_t(components) + size_t(c)] = value;
    }
  }
  return values;
}

struct Channel {
  int node = -1;
  std::string path;  // translation, rotation, scale
  std::string interpolation;
  std::vector<float> times;
  std::vector<float> values;
  int width = 3;  // components per element
};

// glTF rotation keys are unit quaternions; a zero or unnormalised one would be
// interpolated into an orientation the file never gave. (The tolerance admits
// keys quantised to normalised 8-bit integers, about 1/127 off.)
Status CheckUnitRotationKeys(const Channel& channel, const std::string& where) {
  if (channel.path != "rotation") return Status::Ok();
  const bool cubic = channel.interpolation == "CUBICSPLINE";
  const size_t stride = cubic ? 12 : 4;
  const size_t value_at = cubic ? 4 : 0;  // a cubic key is in-tangent, value, out-tangent
  for (size_t k = 0; k * stride + value_at + 4 <= channel.values.size(); ++k) {
    const float* q = channel.values.data() + k * stride + value_at;
    const double norm = std::sqrt(double(q[0]) * q[0] + double(q[1]) * q[1] + double(q[2]) * q[2] +
                                  double(q[3]) * q[3]);
    if (!(std::fabs(norm - 1.0) <= 0.02)) {
      return Status::Error(where + ": rotation key " + std::to_string(k) +
                           " is not a unit quaternion (length " + std::to_string(norm) + ")");
    }
  }
  return Status::Ok();
}

// Value of a channel at time t (clamped to its keys), as a 4-vector for rotations.
Eigen::Vector4d Evaluate(const Channel& channel, double t) {
  const auto& times = channel.times;
  const int w = channel.width;
  const bool cubic = channel.interpolation == "CUBICSPLINE";
  // CUBICSPLINE stores (in-tangent, value, out-tangent) per key.
  auto value_at = [&](size_t key, int part) {
    Eigen::Vector4d v(0, 0, 0, 1);
    const size_t base = cubic ? (key * 3 + size_t(part)) * size_t(w) : key * size_t(w);
    for (int c = 0; c < w; ++c) v[c] = channel.values[base + size_t(c)];
    return v;
  };
  if (t <= times.front()) return value_at(0, 1);
  if (t >= times.back()) return value_at(times.size() - 1, 1);
  // Keys are float32: t rounded to float may fall on or past either end key, so
  // the segment is clamped to the keys there are (found by the fuzzer).
  const size_t after =
      size_t(std::upper_bound(times.begin(), times.end(), float(t)) - times.begin());
  const size_t k = std::min(std::max<size_t>(after, 1), times.size() - 1) - 1;
  const double t0 = times[k];
  const double t1 = times[k + 1];
  const double u = std::clamp((t - t0) / (t1 - t0), 0.0, 1.0);
  if (channel.interpolation == "STEP") return value_at(k, 1);
  if (cubic) {
    const double d = t1 - t0;
    const double u2 = u * u, u3 = u2 * u;
    Eigen::Vector4d v =
        (2 * u3 - 3 * u2 + 1) * value_at(k, 1) + d * (u3 - 2 * u2 + u) * value_at(k, 2) +
        (-2 * u3 + 3 * u2) * value_at(k + 1, 1) + d * (u3 - u2) * value_at(k + 1, 0);
    if (w == 4) v.normalize();
    return v;
  }
  const Eigen::Vector4d a = value_at(k, 1);
  const Eigen::Vector4d b = value_at(k + 1, 1);
  if (w == 4) {
    const Quat qa(a[3], a[0], a[1], a[2]);
    const Quat qb(b[3], b[0], b[1], b[2]);
    const Quat q = qa.normalized().slerp(u, qb.normalized());
    return Eigen::Vector4d(q.x(), q.y(), q.z(), q.w());
  }
  return a + u * (b - a);
}

}  // namespace

Result<RawTrajectory> ParseGltfViewer(const std::string& bytes, const ViewerSource& source) {
  Result<tinygltf::Model> loaded = LoadTinyGltf(bytes, source.path, source.outside_uris);
  if (!loaded.ok()) return loaded.status();
  const tinygltf::Model& model = loaded.value();
  int node = -1;
  if (source.node_index >= 0) {
    if (size_t(source.node_index) >= model.nodes.size()) {
      return Status::Error(source.path + ": node " + std::to_string(source.node_index) +
                           " is out of range");
    }
    node = source.node_index;
  }
  for (size_t i = 0; i < model.nodes.size() && node < 0; ++i) {
    if (model.nodes[i].name == source.node) node = static_cast<int>(i);
  }
  if (node < 0) return Status::Error(source.path + ": no node named '" + source.node + "'");
  // LoadTinyGltf checked the hierarchy is a forest: the walk up ends.
  const std::vector<int> parent = NodeParents(model);
  std::vector<int> chain;  // the node and its ancestors, root last
  for (int n = node; n >= 0; n = parent[size_t(n)]) chain.push_back(n);

  // The animation: the one named, or the first that moves the node or an ancestor.
  int chosen = -1;
  for (size_t a = 0; a < model.animations.size() && chosen < 0; ++a) {
    const tinygltf::Animation& animation = model.animations[a];
    if (!source.animation.empty()) {
      if (animation.name == source.animation) chosen = static_cast<int>(a);
      continue;
    }
    for (const tinygltf::AnimationChannel& channel : animation.channels) {
      if (std::find(chain.begin(), chain.end(), channel.target_node) != chain.end()) {
        chosen = static_cast<int>(a);
      }
    }
  }
  if (chosen < 0) {
    return Status::Error(source.path + ": " +
                         (source.animation.empty()
                              ? "no animation moves node '" + source.node + "'"
                              : "no animation named '" + source.animation + "'"));
  }
  const tinygltf::Animation& animation = model.animations[size_t(chosen)];
  std::vector<Channel> channels;
  double start = std::numeric_limits<double>::infinity();
  double end = -std::numeric_limits<double>::infinity();
  for (size_t c = 0; c < animation.channels.size(); ++c) {
    const tinygltf::AnimationChannel& target = animation.channels[c];
    const std::string where = source.path + ": animations[" + std::to_string(chosen) +
                              "].channels[" + std::to_string(c) + "]";
    if (target.sampler < 0 || size_t(target.sampler) >= animation.samplers.size()) {
      return Status::Error(where + ": sampler out of range");
    }
    const tinygltf::AnimationSampler& sampler = animation.samplers[size_t(target.sampler)];
    Result<std::vector<float>> times = ReadAccessor(model, sampler.input, where);
    if (!times.ok()) return times.status();
    if (times.value().empty()) return Status::Error(where + ": no keys");
    start = std::min(start, double(times.value().front()));
    end = std::max(end, double(times.value().back()));
    if (std::find(chain.begin(), chain.end(), target.target_node) == chain.end()) continue;
    if (target.target_path == "weights") continue;
    Channel channel;
    channel.node = target.target_node;
    channel.path = target.target_path;
    channel.interpolation = sampler.interpolation.empty() ? "LINEAR" : sampler.interpolation;
    channel.width = channel.path == "rotation" ? 4 : 3;
    channel.times = std::move(times).value();
    Result<std::vector<float>> values = ReadAccessor(model, sampler.output, where);
    if (!values.ok()) return values.status();
    channel.values = std::move(values).value();
    const size_t per_key = size_t(channel.width) * (channel.interpolation == "CUBICSPLINE" ? 3 : 1);
    if (channel.values.size() != channel.times.size() * per_key) {
      return Status::Error(where + ": output has " + std::to_string(channel.values.size()) +
                           " values for " + std::to_string(channel.times.size()) + " keys");
    }
    for (size_t k = 1; k < channel.times.size(); ++k) {
      if (!(channel.times[k] > channel.times[k - 1])) {
        return Status::Error(where + ": key times do not increase at key " + std::to_string(k));
      }
    }
    if (Status s = CheckUnitRotationKeys(channel, where); !s.ok()) return s;
    channels.push_back(std::move(channel));
  }
  if (!(end > start)) return Status::Error(source.path + ": the animation has no duration");
  // Sampled at source.sample_rate_hz: bound the work before it starts.
  if (start < -kMaxAbsoluteTimeS || end > kMaxAbsoluteTimeS || end - start > kMaxGltfViewerSpanS) {
    return Status::Error(source.path + ": animations[" + std::to_string(chosen) +
                         "]: its keys span " + std::to_string(start) + " to " +
                         std::to_string(end) +
                         " s, longer than a glTF viewer animation may be (14400 s)");
  }

  RawTrajectory raw;
  const long long samples =
      static_cast<long long>(std::floor((end - start) * source.sample_rate_hz));
  // Each sample walks the node's chain and its channels: bound that work too
  // (a day at 60 Hz for a camera under a few parents is about 2.6e7).
  const double work = double(samples) * double(chain.size() + channels.size());
  if (work > kMaxViewerSamplingWork) {
    return Status::Error(source.path + ": sampling node '" + source.node + "' (" +
                         std::to_string(chain.size()) + " nodes deep, " +
                         std::to_string(channels.size()) + " channels) " + std::to_string(samples) +
                         " times is more work than gazebake does; "
                         "shorten the animation or flatten the hierarchy");
  }
  for (long long k = 0; k <= samples + 1; ++k) {
    const double t = k <= samples ? start + double(k) / source.sample_rate_hz : end;
    if (k == samples + 1 && !(t > raw.keyframes.back().t)) break;
    Eigen::Affine3d world = Eigen::Affine3d::Identity();
    for (auto it = chain.rbegin(); it != chain.rend(); ++it) {
      const tinygltf::Node& n = model.nodes[size_t(*it)];
      // Animated channels override the node's own translation, rotation and scale.
      NodeTrs trs = NodeRestTrs(n);
      for (const Channel& channel : channels) {
        if (channel.node != *it) continue;
        const Eigen::Vector4d v = Evaluate(channel, t);
        if (channel.path == "translation") trs.translation = v.head<3>();
        if (channel.path == "rotation") trs.rotation = Quat(v[3], v[0], v[1], v[2]);
        if (channel.path == "scale") trs.scale = v.head<3>();
      }
      const Eigen::Affine3d local = NodeLocalTransform(n, &trs);
      world = world * local;
    }
    ViewerKeyframe key;
    key.t = t;
    key.position = world.translation();
    if (!world.matrix().allFinite()) {
      // Stop at the first bad sample rather than after sampling everything.
      return Status::Error(source.path + ": node '" + source.node +
                           "' at t = " + std::to_string(t) + " s: its transform is not finite");
    }
    // A zero scale (or a zero rotation) anywhere up the chain leaves the
    // viewer without an orientation: world.rotation() would make one up.
    if (std::fabs(world.linear().determinant()) < 1e-12) {
      return Status::Error(source.path + ": node '" + source.node +
                           "' at t = " + std::to_string(t) +
                           " s: its transform has no orientation (a zero scale)");
    }
    key.rotation = Quat(world.rotation());
    raw.keyframes.push_back(key);
  }
  if (Status s = ValidateTrajectory(raw); !s.ok())
    return Status::Error(source.path + ": " + s.message());
  return raw;
}

}  // namespace gazebake::io
