#pragma once
// The binary side of glTF animations being written: float data appended to one
// buffer, each array described by a buffer view and an accessor.
#include <algorithm>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "gazebake/key_reduction.h"
#include "gazebake_io/gltf_animation_writer.h"

namespace gazebake::io {

// Collects the new binary data and the JSON objects that describe it.
class AnimationData {
 public:
  explicit AnimationData(size_t base_offset) : base_offset_(base_offset) {}

  // Appends float data as one buffer view and accessor; returns the accessor index.
  int AddFloats(nlohmann::ordered_json& document, int buffer, const std::vector<float>& values,
                const char* type, int components, bool with_min_max) {
    while ((base_offset_ + data_.size()) % 4 != 0) data_.push_back('\0');
    const size_t offset = base_offset_ + data_.size();
    data_.append(reinterpret_cast<const char*>(values.data()), values.size() * sizeof(float));
    nlohmann::ordered_json view;
    view["buffer"] = buffer;
    view["byteOffset"] = offset;
    view["byteLength"] = values.size() * sizeof(float);
    document["bufferViews"].push_back(view);
    nlohmann::ordered_json accessor;
    accessor["bufferView"] = document["bufferViews"].size() - 1;
    accessor["componentType"] = 5126;  // FLOAT
    accessor["count"] = values.size() / size_t(components);
    accessor["type"] = type;
    if (with_min_max) {
      // Exact float32 extremes: the validator compares them with the data.
      const auto [low, high] = std::minmax_element(values.begin(), values.end());
      accessor["min"] = nlohmann::ordered_json::array({static_cast<double>(*low)});
      accessor["max"] = nlohmann::ordered_json::array({static_cast<double>(*high)});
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

// The times of one set of dense keys (the frames, or the blink keys), written
// as one accessor per distinct choice of keys: channels that keep the same
// keys share it.
class KeyTimes {
 public:
  KeyTimes(std::vector<double> t, double start_s) : t_(std::move(t)), start_s_(start_s) {}

  const std::vector<double>& t() const { return t_; }
  std::vector<size_t> All() const {
    std::vector<size_t> keys(t_.size());
    for (size_t i = 0; i < keys.size(); ++i) keys[i] = i;
    return keys;
  }
  int Accessor(nlohmann::ordered_json& document, int buffer, AnimationData& data,
               const std::vector<size_t>& keys) {
    const auto found = written_.find(keys);
    if (found != written_.end()) return found->second;
    std::vector<float> times;
    times.reserve(keys.size());
    for (size_t key : keys) times.push_back(static_cast<float>(t_[key] - start_s_));
    const int accessor = data.AddFloats(document, buffer, times, "SCALAR", 1, true);
    written_.emplace(keys, accessor);
    return accessor;
  }

 private:
  std::vector<double> t_;
  double start_s_;
  std::map<std::vector<size_t>, int> written_;
};

// The keys each driven joint's rotation channel (float32 x, y, z, w per key)
// keeps; `parents` as ReduceJointKeys takes them, so every joint's world
// rotation stays within the error.
inline std::vector<std::vector<size_t>> JointKeysToKeep(
    const KeyTimes& times, const std::vector<std::vector<float>>& joint_values,
    const std::vector<int>& parents, const KeyOptions& options) {
  if (!options.reduce) return std::vector<std::vector<size_t>>(joint_values.size(), times.All());
  std::vector<std::vector<Quat>> rotations(joint_values.size());
  for (size_t j = 0; j < joint_values.size(); ++j) {
    const std::vector<float>& values = joint_values[j];
    rotations[j].resize(values.size() / 4);
    for (size_t i = 0; i < rotations[j].size(); ++i) {
      rotations[j][i] =
          Quat(values[4 * i + 3], values[4 * i], values[4 * i + 1], values[4 * i + 2]);
    }
  }
  return ReduceJointKeys(times.t(), rotations, parents, RotationBlend::kSlerp,
                         options.max_rotation_error_deg);
}

// The keys a weights channel (`width` float32 weights per key) keeps.
inline std::vector<size_t> WeightKeysToKeep(const KeyTimes& times, const std::vector<float>& values,
                                            size_t width, const KeyOptions& options) {
  if (!options.reduce) return times.All();
  return ReduceLinearKeys(times.t(), std::vector<double>(values.begin(), values.end()), width,
                          options.max_weight_error);
}

// Appends a LINEAR sampler (times `input`, values `output`, both accessor
// indices) and the channel driving `path` of `node` with it.
inline void AddLinearChannel(nlohmann::ordered_json& animation, size_t input, size_t output,
                             int node, const char* path) {
  animation["samplers"].push_back(
      {{"input", input}, {"interpolation", "LINEAR"}, {"output", output}});
  animation["channels"].push_back({{"sampler", animation["samplers"].size() - 1},
                                   {"target", {{"node", node}, {"path", path}}}});
}

}  // namespace gazebake::io
