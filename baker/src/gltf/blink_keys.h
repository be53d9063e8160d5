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
// The same for one blink, appended to `out`.
void AppendBlinkClosedTimes(const BlinkStart& blink, const BlinkModel& model,
                            std::vector<ClosedBlinkKey>& out);

struct BlinkKeys {
  std::vector<double> t;       // trajectory time
  std::vector<double> weight;  // 0 open, 1 closed
};

// The frames' blink values, with each closed key that falls inside the
// frames' span and not on a frame. Files keep key times as float32 from
// `start_s`: a closed key whose float time would equal its neighbour's (a
// long bake's times are coarse: 1 ms apart past 8,192 s) is left out, so the
// times stay strictly increasing.
BlinkKeys MergeBlinkKeys(const std::vector<double>& frame_t, const std::vector<double>& frame_blink,
                         std::vector<ClosedBlinkKey> closed, double start_s);

}  // namespace gazebake::io
