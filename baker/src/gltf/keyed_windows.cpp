#include "gltf/keyed_windows.h"

#include <algorithm>
#include <cassert>
#include <limits>

#include "gltf/blink_keys.h"

namespace gazebake::io {

using nlohmann::ordered_json;

// A sampler's keys kept so far (float32 times and values), and which earlier
// samplers have kept the same times in every window so far.
struct KeyedWindows::Kept {
  explicit Kept(const std::string& spill_beside) : times(spill_beside), values(spill_beside) {}
  ByteStore times, values;
  float first_time = 0.0F, last_time = 0.0F;
  size_t keys = 0;
  std::vector<size_t> same_times_as;
  std::vector<float> window_times;  // the current window's, to compare
};

namespace {

// The first `count` entries (`width` numbers each).
template <typename T>
std::vector<T> FirstOf(const std::vector<T>& values, size_t count, size_t width) {
  return std::vector<T>(values.begin(), values.begin() + ptrdiff_t(count * width));
}
template <typename T>
void DropFirst(std::vector<T>& values, size_t count, size_t width) {
  values.erase(values.begin(), values.begin() + ptrdiff_t(count * width));
}

}  // namespace

KeyedWindows::KeyedWindows(std::vector<WindowSampler> samplers, std::vector<int> parents, bool lids,
                           bool eyes, KeyOptions keys, double start_s,
                           const std::string& spill_beside)
    : samplers_(std::move(samplers)),
      parents_(std::move(parents)),
      lids_(lids),
      eyes_(eyes),
      keys_(keys),
      start_s_(start_s),
      joint_values_(parents_.size()) {
  for (size_t k = 0; k < samplers_.size(); ++k) {
    kept_.push_back(std::make_unique<Kept>(spill_beside));
    for (size_t earlier = 0; earlier < k; ++earlier) kept_[k]->same_times_as.push_back(earlier);
  }
}

KeyedWindows::~KeyedWindows() = default;

void KeyedWindows::AddFrames(const std::vector<double>& t, const std::vector<double>& blink,
                             const std::vector<double>& lid_deg, const std::vector<double>& eye_deg,
                             const std::vector<std::vector<float>>& joint_values) {
  assert(joint_values.size() == joint_values_.size());
  assert(!eyes_ || eye_deg.size() == t.size() * kEyeAngles);
  t_.insert(t_.end(), t.begin(), t.end());
  blink_.insert(blink_.end(), blink.begin(), blink.end());
  if (lids_) lid_deg_.insert(lid_deg_.end(), lid_deg.begin(), lid_deg.end());
  if (eyes_) eye_deg_.insert(eye_deg_.end(), eye_deg.begin(), eye_deg.end());
  for (size_t j = 0; j < joint_values.size(); ++j) {
    joint_values_[j].insert(joint_values_[j].end(), joint_values[j].begin(), joint_values[j].end());
  }
}

void KeyedWindows::AddClosedKeys(const std::vector<ClosedBlinkKey>& closed) {
  closed_.insert(closed_.end(), closed.begin(), closed.end());
}

Status KeyedWindows::Advance(double closed_known_through) {
  while (t_.size() > kKeyWindowFrames && t_[kKeyWindowFrames] <= closed_known_through) {
    if (Status s = CloseWindow(kKeyWindowFrames + 1); !s.ok()) return s;
  }
  return Status::Ok();
}

Status KeyedWindows::Finish() {
  if (Status s = Advance(std::numeric_limits<double>::infinity()); !s.ok()) return s;
  if (first_window_ || t_.size() > 1) return CloseWindow(t_.size());
  return Status::Ok();
}

namespace {

// Times as the file keeps them: float32, from the animation's start.
std::vector<double> StoredTimes(const std::vector<double>& t, double start_s) {
  std::vector<double> stored(t.size());
  for (size_t k = 0; k < t.size(); ++k) stored[k] = static_cast<float>(t[k] - start_s);
  return stored;
}

// Appends the keys a window keeps (a later window's first key is the last
// one's last, kept already), at their StoredTimes `stored_t`.
Status KeepKeys(ByteStore& times, ByteStore& values_out, float& first_time, float& last_time,
                size_t& count, std::vector<float>& window_times,
                const std::vector<double>& stored_t, const std::vector<size_t>& keys,
                const std::vector<float>& values, size_t width, size_t written_width,
                bool first_window) {
  std::string times_bytes, values_bytes;
  window_times.clear();
  const std::vector<float> zeros(written_width > width ? written_width - width : 0, 0.0F);
  for (size_t i = first_window ? 0 : 1; i < keys.size(); ++i) {
    const float time = static_cast<float>(stored_t[keys[i]]);
    if (count == 0) first_time = time;
    last_time = time;
    ++count;
    window_times.push_back(time);
    times_bytes.append(reinterpret_cast<const char*>(&time), sizeof(float));
    values_bytes.append(reinterpret_cast<const char*>(&values[keys[i] * width]),
                        width * sizeof(float));
    values_bytes.append(reinterpret_cast<const char*>(zeros.data()), zeros.size() * sizeof(float));
  }
  if (Status s = times.Append(times_bytes); !s.ok()) return s;
  return values_out.Append(values_bytes);
}

}  // namespace

Status KeyedWindows::CloseWindow(size_t frames) {
  const bool whole = frames == t_.size();
  const std::vector<double> window_t = whole ? std::vector<double>() : FirstOf(t_, frames, 1);
  const std::vector<double>& t = whole ? t_ : window_t;
  std::vector<std::vector<float>> window_joints;
  if (!whole) {
    for (const std::vector<float>& values : joint_values_) {
      window_joints.push_back(FirstOf(values, frames, 4));
    }
  }
  const std::vector<std::vector<float>>& joints = whole ? joint_values_ : window_joints;
  // Keys are chosen at the times the file keeps (float32, from the
  // animation's start), so the error is bounded as the keys play.
  const std::vector<double> stored_t = StoredTimes(t, start_s_);
  const std::vector<std::vector<size_t>> joint_keys =
      JointKeysToKeep(stored_t, joints, parents_, keys_);
  // The blink's keys: the frames, and the closed keys between them.
  BlinkKeys blink;
  std::vector<double> stored_blink_t;  // blink.t's StoredTimes
  // Per blink key: the frame it falls in and how far into it (the lids'
  // offset and the eyes' angles are linear between frames).
  std::vector<std::pair<size_t, double>> blink_at;
  const bool any_at_blink_keys = std::any_of(
      samplers_.begin(), samplers_.end(),
      [](const WindowSampler& sampler) { return !sampler.rotation && sampler.at_blink_keys; });
  if (any_at_blink_keys) {
    blink = MergeBlinkKeys(t, whole ? blink_ : FirstOf(blink_, frames, 1), closed_, start_s_);
    stored_blink_t = StoredTimes(blink.t, start_s_);
    if (lids_ || eyes_) {
      blink_at.reserve(blink.t.size());
      size_t frame = 0;
      for (double time : blink.t) {
        while (frame + 1 < frames && t[frame + 1] <= time) ++frame;
        const double span = frame + 1 < frames ? t[frame + 1] - t[frame] : 0.0;
        const double u = span > 0.0 ? std::clamp((time - t[frame]) / span, 0.0, 1.0) : 0.0;
        blink_at.emplace_back(frame, u);
      }
    }
  }
  // A frame's value, or the value linear between frames at a blink key.
  auto between = [&](const std::vector<double>& values, size_t width, size_t index,
                     const std::pair<size_t, double>& at) {
    const auto [frame, u] = at;
    const double here = values[frame * width + index];
    return frame + 1 < frames ? here + u * (values[(frame + 1) * width + index] - here) : here;
  };
  for (size_t s = 0; s < samplers_.size(); ++s) {
    const WindowSampler& sampler = samplers_[s];
    Kept& kept = *kept_[s];
    Status status = Status::Ok();
    if (sampler.rotation) {
      status = KeepKeys(kept.times, kept.values, kept.first_time, kept.last_time, kept.keys,
                        kept.window_times, stored_t, joint_keys[sampler.joint],
                        joints[sampler.joint], 4, 4, first_window_);
    } else {
      const std::vector<double>& key_t = sampler.at_blink_keys ? stored_blink_t : stored_t;
      std::vector<float> values;
      values.reserve(key_t.size() * sampler.width);
      for (size_t k = 0; k < key_t.size(); ++k) {
        MorphInputs inputs;
        inputs.blink = sampler.at_blink_keys ? blink.weight[k] : blink_[k];
        if (lids_) {
          inputs.lid_deg =
              sampler.at_blink_keys ? between(lid_deg_, 1, 0, blink_at[k]) : lid_deg_[k];
        }
        if (eyes_) {
          for (size_t a = 0; a < kEyeAngles; ++a) {
            inputs.eye_deg[a] = sampler.at_blink_keys
                                    ? between(eye_deg_, kEyeAngles, a, blink_at[k])
                                    : eye_deg_[k * kEyeAngles + a];
          }
        }
        sampler.weights(inputs, values);
      }
      const std::vector<size_t> keys = WeightKeysToKeep(key_t, values, sampler.width, keys_);
      status = KeepKeys(kept.times, kept.values, kept.first_time, kept.last_time, kept.keys,
                        kept.window_times, key_t, keys, values, sampler.width,
                        sampler.written_width, first_window_);
    }
    if (!status.ok()) return status;
  }
  // Samplers share a time accessor only when every window kept the same times.
  for (const std::unique_ptr<Kept>& kept : kept_) {
    std::vector<size_t>& same = kept->same_times_as;
    same.erase(std::remove_if(same.begin(), same.end(),
                              [&](size_t earlier) {
                                return kept_[earlier]->window_times != kept->window_times;
                              }),
               same.end());
  }
  const double last_t = t[frames - 1];
  closed_.erase(std::remove_if(closed_.begin(), closed_.end(),
                               [&](const ClosedBlinkKey& key) { return key.t <= last_t; }),
                closed_.end());
  DropFirst(t_, frames - 1, 1);
  DropFirst(blink_, frames - 1, 1);
  if (lids_) DropFirst(lid_deg_, frames - 1, 1);
  if (eyes_) DropFirst(eye_deg_, frames - 1, kEyeAngles);
  for (std::vector<float>& values : joint_values_) DropFirst(values, frames - 1, 4);
  first_window_ = false;
  return Status::Ok();
}

void KeyedWindows::Describe(ordered_json& document, int buffer, AnimationData& data,
                            ordered_json& animation) {
  // Time accessors are written where a sampler first needs them, so with
  // every key kept the file is as it was before reduction existed.
  std::vector<int> time_accessor(samplers_.size());
  for (size_t k = 0; k < samplers_.size(); ++k) {
    const WindowSampler& sampler = samplers_[k];
    Kept& kept = *kept_[k];
    time_accessor[k] = kept.same_times_as.empty()
                           ? data.AddStored(document, buffer, kept.times, "SCALAR", 1,
                                            std::pair{kept.first_time, kept.last_time})
                           : time_accessor[kept.same_times_as.front()];
    const int output = sampler.rotation
                           ? data.AddStored(document, buffer, kept.values, "VEC4", 4, std::nullopt)
                           : data.AddStored(document, buffer, kept.values, sampler.written_type,
                                            int(sampler.written_width), std::nullopt);
    AddLinearChannel(animation, size_t(time_accessor[k]), size_t(output), sampler.node,
                     sampler.path);
  }
}

}  // namespace gazebake::io
