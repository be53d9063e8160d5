#pragma once
// Blink keys for baked animations: a key per frame, and keys where each blink
// is fully closed, so the lids close at any frame rate (the closed phase, 30 ms
// by default, can fall between frames).
#include <vector>

#include "gazebake/model.h"
#include "gazebake/track.h"

namespace gazebake::io {

// The start and end of each blink's closed phase (trajectory time).
std::vector<double> BlinkClosedTimes(const GazeTrack& track, const BlinkModel& model);

struct BlinkKeys {
  std::vector<double> t;       // trajectory time
  std::vector<double> weight;  // 0 open, 1 closed
};

// The frames' blink values, with 1 at each closed time that falls inside the
// frames' span and not on a frame.
BlinkKeys MergeBlinkKeys(const TrackFrames& frames, std::vector<double> closed_times);

}  // namespace gazebake::io
