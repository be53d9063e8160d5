#pragma once
// Blink keys for baked animations: a key per frame, and keys where each blink
// is fully closed, so the lids close at any frame rate (the closed phase, 30 ms
// by default, can fall between frames).
#include <vector>

#include "gazebake/model.h"
#include "gazebake/track.h"
#include "gazebake_io/gltf_animation_writer.h"

namespace gazebake::io {

// The start and end of each blink's closed phase (trajectory time), with how
// far the lids close there.
std::vector<ClosedBlinkKey> BlinkClosedTimes(const GazeTrack& track, const BlinkModel& model);

struct BlinkKeys {
  std::vector<double> t;       // trajectory time
  std::vector<double> weight;  // 0 open, 1 closed
};

// The frames' blink values, with each closed key that falls inside the
// frames' span and not on a frame.
BlinkKeys MergeBlinkKeys(const TrackFrames& frames, std::vector<ClosedBlinkKey> closed);

}  // namespace gazebake::io
