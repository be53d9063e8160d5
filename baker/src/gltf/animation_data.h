#pragma once
// The binary side of glTF animations being written: float data appended to one
// buffer, each array described by a buffer view and an accessor.
#include <algorithm>
#include <cassert>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "gazebake/key_reduction.h"
#include "gazebake_io/file_io.h"
#include "gazebake_io/gltf_animation_writer.h"

namespace gazebake::io {

// Bytes kept in memory or, given an output path to spill beside, in an
// unnamed scratch file there (an animation too long to hold).
class ByteStore {
 public:
  explicit ByteStore(std::string spill_beside = {}) : spill_beside_(std::move(spill_beside)) {}
  [[nodiscard]] Status Append(std::string_view bytes) {
    size_ += bytes.size();
    if (spill_beside_.empty()) {
      memory_.append(bytes);
      return Status::Ok();
    }
    if (!spill_) {
      Result<SpillFile> created = SpillFile::Create(spill_beside_);
      if (!created.ok()) return created.status();
      spill_.emplace(std::move(created).value());
    }
    return spill_->Append(bytes);
  }
  size_t size() const { return size_; }
  bool spilled() const { return spill_.has_value(); }
  const std::string& memory() const { return memory_; }
  [[nodiscard]] Status CopyTo(OutputFile& out) {
    return spill_ ? spill_->CopyTo(out) : out.Write(memory_);
  }

 private:
  std::string spill_beside_;
  std::string memory_;
  std::optional<SpillFile> spill_;
  size_t size_ = 0;
};

// Collects the new binary data and the JSON objects that describe it: float
// arrays held in ByteStores (in memory, or on disk until the file is written).
class AnimationData {
 public:
  explicit AnimationData(size_t base_offset) : base_offset_(base_offset) {}

  // Float data in `store` (which must outlive this) as one buffer view and
  // accessor, with its extremes when given; returns the accessor index.
  int AddStored(nlohmann::ordered_json& document, int buffer, ByteStore& store, const char* type,
                int components, std::optional<std::pair<float, float>> range) {
    const size_t offset = PadToFour();
    if (store.spilled()) {
      pieces_.push_back({{}, &store});
      pieces_.push_back({});
    } else {
      pieces_.back().owned.append(store.memory());
    }
    size_ += store.size();
    return Describe(document, buffer, offset, store.size(), type, components, range);
  }

  size_t end() const { return base_offset_ + size_; }
  bool spilled() const { return pieces_.size() > 1; }
  // The bytes, when none are in a scratch file.
  std::string bytes() const {
    assert(!spilled());
    return pieces_.front().owned;
  }
  [[nodiscard]] Status CopyTo(OutputFile& out) const {
    for (const Piece& piece : pieces_) {
      if (Status s = piece.stored ? piece.stored->CopyTo(out) : out.Write(piece.owned); !s.ok())
        return s;
    }
    return Status::Ok();
  }

 private:
  struct Piece {
    std::string owned;
    ByteStore* stored = nullptr;
  };
  size_t PadToFour() {
    while ((base_offset_ + size_) % 4 != 0) {
      pieces_.back().owned.push_back('\0');
      ++size_;
    }
    return base_offset_ + size_;
  }
  static int Describe(nlohmann::ordered_json& document, int buffer, size_t offset, size_t length,
                      const char* type, int components,
                      const std::optional<std::pair<float, float>>& range) {
    nlohmann::ordered_json view;
    view["buffer"] = buffer;
    view["byteOffset"] = offset;
    view["byteLength"] = length;
    document["bufferViews"].push_back(view);
    nlohmann::ordered_json accessor;
    accessor["bufferView"] = document["bufferViews"].size() - 1;
    accessor["componentType"] = 5126;  // FLOAT
    accessor["count"] = length / sizeof(float) / size_t(components);
    accessor["type"] = type;
    if (range) {
      // Exact float32 extremes: the validator compares them with the data.
      accessor["min"] = nlohmann::ordered_json::array({static_cast<double>(range->first)});
      accessor["max"] = nlohmann::ordered_json::array({static_cast<double>(range->second)});
    }
    document["accessors"].push_back(accessor);
    return static_cast<int>(document["accessors"].size() - 1);
  }

  size_t base_offset_;
  size_t size_ = 0;
  // Owned bytes, with a stored (spilled) piece between two owned ones.
  std::vector<Piece> pieces_ = std::vector<Piece>(1);
};

// Every key of `count`: what a channel keeps with reduction off.
inline std::vector<size_t> AllKeys(size_t count) {
  std::vector<size_t> keys(count);
  for (size_t i = 0; i < count; ++i) keys[i] = i;
  return keys;
}

// The keys each driven joint's rotation channel (float32 x, y, z, w per key)
// keeps; `parents` as ReduceJointKeys takes them, so every joint's world
// rotation stays within the error.
inline std::vector<std::vector<size_t>> JointKeysToKeep(
    const std::vector<double>& t, const std::vector<std::vector<float>>& joint_values,
    const std::vector<int>& parents, const KeyOptions& options) {
  if (!options.reduce)
    return std::vector<std::vector<size_t>>(joint_values.size(), AllKeys(t.size()));
  std::vector<std::vector<Quat>> rotations(joint_values.size());
  for (size_t j = 0; j < joint_values.size(); ++j) {
    const std::vector<float>& values = joint_values[j];
    rotations[j].resize(values.size() / 4);
    for (size_t i = 0; i < rotations[j].size(); ++i) {
      rotations[j][i] =
          Quat(values[4 * i + 3], values[4 * i], values[4 * i + 1], values[4 * i + 2]);
    }
  }
  return ReduceJointKeys(t, rotations, parents, RotationBlend::kSlerp,
                         options.max_rotation_error_deg);
}

// The keys a weights channel (`width` float32 weights per key) keeps.
inline std::vector<size_t> WeightKeysToKeep(const std::vector<double>& t,
                                            const std::vector<float>& values, size_t width,
                                            const KeyOptions& options) {
  if (!options.reduce) return AllKeys(t.size());
  return ReduceLinearKeys(t, std::vector<double>(values.begin(), values.end()), width,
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
