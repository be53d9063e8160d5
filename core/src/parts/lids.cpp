#include "parts/lids.h"

#include <algorithm>

#include "gazebake/blink.h"

namespace gazebake::parts {

void Lids::Start(double t) {
  if (model_.spontaneous) next_spontaneous_ = t + SampleBlinkInterval(rng_, model_);
}

void Lids::Blink(double t, BlinkCause cause, std::vector<GazeEvent>& events) {
  if (t < last_blink_end_ + model_.refractory_s) return;
  GazeEvent event;
  event.type = EventType::kBlink;
  event.t0 = t;
  event.t1 = t + BlinkDuration(model_);
  event.cause = cause;
  events.push_back(event);
  blink_starts_.push_back(t);
  last_blink_end_ = event.t1;
  // Any blink restarts the spontaneous clock.
  if (model_.spontaneous) {
    next_spontaneous_ =
        std::max(t + SampleBlinkInterval(rng_, model_), last_blink_end_ + model_.refractory_s);
  }
}

void Lids::Advance(double t_end_of_step, std::vector<GazeEvent>& events) {
  if (!model_.spontaneous) return;
  while (next_spontaneous_ <= t_end_of_step)
    Blink(next_spontaneous_, BlinkCause::kSpontaneous, events);
}

double Lids::ClosureAt(double t) {
  // Blinks never overlap (the refractory time is >= 0), so the latest one started decides.
  while (blink_cursor_ + 1 < blink_starts_.size() && blink_starts_[blink_cursor_ + 1] <= t) {
    ++blink_cursor_;
  }
  if (blink_starts_.empty() || blink_starts_[blink_cursor_] > t) return 0.0;
  return BlinkClosure(t - blink_starts_[blink_cursor_], model_);
}

}  // namespace gazebake::parts
