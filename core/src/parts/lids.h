#pragma once
// The lids: spontaneous blinks on their own clock, blinks other parts ask for
// (a gaze shift's), the refractory time between them, and the closure at any time.
#include <vector>

#include "gazebake/model.h"
#include "gazebake/random.h"
#include "gazebake/track.h"

namespace gazebake::parts {

class Lids {
 public:
  Lids(const BlinkModel& model, uint64_t seed) : model_(model), rng_(seed, RandomStream::kBlink) {}

  void Start(double t);
  // Spontaneous blinks due by the end of a step, each logged as an event.
  void Advance(double t_end_of_step, std::vector<GazeEvent>& events);
  // A blink at t, unless the lids are refractory then.
  void Blink(double t, BlinkCause cause, std::vector<GazeEvent>& events);
  // Closure (0 open, 1 closed) at t; t only increases between calls.
  double ClosureAt(double t);

 private:
  const BlinkModel& model_;
  Rng rng_;
  double next_spontaneous_ = 0.0;
  double last_blink_end_ = -1e300;
  std::vector<double> blink_starts_;
  size_t blink_cursor_ = 0;
};

}  // namespace gazebake::parts
