#include "gltf/blink_keys.h"

#include <algorithm>

namespace gazebake::io {

std::vector<ClosedBlinkKey> BlinkClosedTimes(const GazeTrack& track, const BlinkModel& model) {
  std::vector<ClosedBlinkKey> closed;
  for (const GazeEvent& event : track.events) {
    if (event.type != EventType::kBlink) continue;
    AppendBlinkClosedTimes({event.t0, event.length_scale, event.closure}, model, closed);
  }
  return closed;
}

void AppendBlinkClosedTimes(const BlinkStart& blink, const BlinkModel& model,
                            std::vector<ClosedBlinkKey>& out) {
  const double close = model.close_s * blink.length_scale;
  const double hold = model.closed_s * blink.length_scale;
  out.push_back({blink.t0 + close, blink.closure});
  out.push_back({blink.t0 + close + hold, blink.closure});
}

BlinkKeys MergeBlinkKeys(const std::vector<double>& frame_t, const std::vector<double>& frame_blink,
                         std::vector<ClosedBlinkKey> closed, double start_s) {
  auto stored = [&](double t) { return static_cast<float>(t - start_s); };
  BlinkKeys keys;
  if (frame_t.empty()) return keys;
  closed.erase(std::remove_if(closed.begin(), closed.end(),
                              [&](const ClosedBlinkKey& key) {
                                return !(key.t > frame_t.front() && key.t < frame_t.back());
                              }),
               closed.end());
  std::stable_sort(closed.begin(), closed.end(),
                   [](const ClosedBlinkKey& a, const ClosedBlinkKey& b) { return a.t < b.t; });
  size_t next = 0;
  constexpr double kSameKey = 1e-6;  // s: a frame this close already is the key
  for (size_t i = 0; i < frame_t.size(); ++i) {
    for (; next < closed.size() && closed[next].t <= frame_t[i] + kSameKey; ++next) {
      const double t = closed[next].t;
      if (t < frame_t[i] - kSameKey && stored(t) < stored(frame_t[i]) &&
          (keys.t.empty() || (t > keys.t.back() + kSameKey && stored(t) > stored(keys.t.back())))) {
        keys.t.push_back(closed[next].t);
        keys.weight.push_back(closed[next].weight);
      }
    }
    keys.t.push_back(frame_t[i]);
    keys.weight.push_back(frame_blink[i]);
  }
  return keys;
}

}  // namespace gazebake::io
