#pragma once
// The lids: spontaneous blinks on their own clock, blinks other parts ask for
// (a gaze shift's), the refractory time between them, each blink's shape
// (fixed, or variable in length and completeness), and the closure at any time.
#include <limits>
#include <optional>
#include <vector>

#include "gazebake/model.h"
#include "gazebake/random.h"
#include "gazebake/scene.h"
#include "gazebake/track.h"

namespace gazebake::parts {

class Lids {
 public:
  // `conversation`: the scene's, for a rate that changes while the character
  // speaks (BlinkModel::speaking_rate_factor).
  Lids(const BlinkModel& model, const BlinkVariation& variation, uint64_t seed,
       const std::vector<Utterance>& conversation = {});

  void Start(double t);
  // Spontaneous blinks due by the end of a step, each logged as an event.
  void Advance(double t_end_of_step, std::vector<GazeEvent>& events);
  // A blink at t, unless the lids are refractory then.
  void Blink(double t, BlinkCause cause, std::vector<GazeEvent>& events);
  // A gaze shift of `shift_deg` starts at t: a blink, always for fixed
  // blinks, with the variation's probability for variable ones.
  void GazeShift(double t, double shift_deg, std::vector<GazeEvent>& events);
  // When the next spontaneous blink starts (infinity without them); a blink
  // under way changes nothing but the closure, which is a function of time.
  double NextSpontaneous() const {
    return model_.spontaneous ? next_spontaneous_ : std::numeric_limits<double>::infinity();
  }
  // Closure (0 open, 1 closed) at t; t only increases between calls.
  double ClosureAt(double t);
  // Every blink started so far, in order.
  const std::vector<BlinkStart>& started() const { return blinks_; }

 private:
  const BlinkModel& model_;
  Rng rng_;
  std::optional<VariableBlinks> variable_;
  // Variable blinks' own draws, so the intervals' stream stays as it was.
  std::optional<Rng> shape_rng_;
  // With a speaking rate: who speaks when.
  std::optional<ConversationTimeline> timeline_;
  // The interval to the next spontaneous blink, drawn at t.
  double NextInterval(double t);
  double next_spontaneous_ = 0.0;
  double last_blink_end_ = -1e300;
  std::vector<BlinkStart> blinks_;
  size_t blink_cursor_ = 0;
};

}  // namespace gazebake::parts
