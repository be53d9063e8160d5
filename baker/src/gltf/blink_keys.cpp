#include "gltf/blink_keys.h"

#include <algorithm>

namespace gazebake::io {

std::vector<double> BlinkClosedTimes(const GazeTrack& track, const BlinkModel& model) {
  std::vector<double> closed;
  for (const GazeEvent& event : track.events) {
    if (event.type != EventType::kBlink) continue;
    closed.push_back(event.t0 + model.close_s);
    closed.push_back(event.t0 + model.close_s + model.closed_s);
  }
  return closed;
}

BlinkKeys MergeBlinkKeys(const TrackFrames& frames, std::vector<double> closed) {
  BlinkKeys keys;
  if (frames.size() == 0) return keys;
  closed.erase(
      std::remove_if(closed.begin(), closed.end(),
                     [&](double t) { return !(t > frames.t.front() && t < frames.t.back()); }),
      closed.end());
  std::sort(closed.begin(), closed.end());
  size_t next = 0;
  constexpr double kSameKey = 1e-6;  // s: a frame this close already is the key
  for (size_t i = 0; i < frames.size(); ++i) {
    for (; next < closed.size() && closed[next] <= frames.t[i] + kSameKey; ++next) {
      if (closed[next] < frames.t[i] - kSameKey &&
          (keys.t.empty() || closed[next] > keys.t.back() + kSameKey)) {
        keys.t.push_back(closed[next]);
        keys.weight.push_back(1.0);
      }
    }
    keys.t.push_back(frames.t[i]);
    keys.weight.push_back(frames.blink[i]);
  }
  return keys;
}

}  // namespace gazebake::io
