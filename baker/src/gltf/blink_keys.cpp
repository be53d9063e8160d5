#include "gltf/blink_keys.h"

#include <algorithm>

namespace gazebake::io {

std::vector<ClosedBlinkKey> BlinkClosedTimes(const GazeTrack& track, const BlinkModel& model) {
  std::vector<ClosedBlinkKey> closed;
  for (const GazeEvent& event : track.events) {
    if (event.type != EventType::kBlink) continue;
    const double close = model.close_s * event.length_scale;
    const double hold = model.closed_s * event.length_scale;
    closed.push_back({event.t0 + close, event.closure});
    closed.push_back({event.t0 + close + hold, event.closure});
  }
  return closed;
}

BlinkKeys MergeBlinkKeys(const TrackFrames& frames, std::vector<ClosedBlinkKey> closed) {
  BlinkKeys keys;
  if (frames.size() == 0) return keys;
  closed.erase(std::remove_if(closed.begin(), closed.end(),
                              [&](const ClosedBlinkKey& key) {
                                return !(key.t > frames.t.front() && key.t < frames.t.back());
                              }),
               closed.end());
  std::stable_sort(closed.begin(), closed.end(),
                   [](const ClosedBlinkKey& a, const ClosedBlinkKey& b) { return a.t < b.t; });
  size_t next = 0;
  constexpr double kSameKey = 1e-6;  // s: a frame this close already is the key
  for (size_t i = 0; i < frames.size(); ++i) {
    for (; next < closed.size() && closed[next].t <= frames.t[i] + kSameKey; ++next) {
      if (closed[next].t < frames.t[i] - kSameKey &&
          (keys.t.empty() || closed[next].t > keys.t.back() + kSameKey)) {
        keys.t.push_back(closed[next].t);
        keys.weight.push_back(closed[next].weight);
      }
    }
    keys.t.push_back(frames.t[i]);
    keys.weight.push_back(frames.blink[i]);
  }
  return keys;
}

}  // namespace gazebake::io
