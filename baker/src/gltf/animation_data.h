#pragma once
// The binary side of glTF animations being written: float data appended to one
// buffer, each array described by a buffer view and an accessor.
#include <algorithm>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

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
