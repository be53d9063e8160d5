#pragma once
// Which target the eyes go to next and how long they rest there (MODEL.md §3, §4, §8).
// The n-th target depends only on the model and the seed, never on kinematics,
// so event times can change (say, with the viewer's path) without changing the sequence.
#include <cstdint>
#include <limits>

#include "gazebake/gaze_math.h"
#include "gazebake/model.h"
#include "gazebake/random.h"

namespace gazebake {

// Gaze aversion: which way the eyes look away from a face.
enum class Aversion { kNone, kUp, kSide, kDown };

struct FixationTarget {
  bool is_region = true;
  Region region = Region::kPN;  // when is_region
  YawPitch head_direction;  // when !is_region and not averted: an eye rotation relative to the head
  double duration_s = std::numeric_limits<double>::infinity();  // rest after arriving
  // Scenes: the scene target looked at (or, averted, looked away from); the
  // one viewer of a bake without a scene is target 0.
  int target = 0;
  // Looking away from the target's face by `away` (yaw and pitch added to its
  // direction in the body's frame).
  bool averted = false;
  Aversion aversion = Aversion::kNone;
  YawPitch away;
  // The fixation ends by this time (trajectory seconds) at the latest.
  double end_by_s = std::numeric_limits<double>::infinity();
};

double SampleDuration(Rng& rng, const DurationModel& duration);

class FixationSequence {
 public:
  // Precondition: ValidateModel passed for the model holding `sequence`.
  FixationSequence(const SequenceModel& sequence, uint64_t seed);
  FixationTarget Next();

 private:
  // The n-th target (n = index) by each law.
  FixationTarget NextOf(const MarkovSequence& law, long long index);
  FixationTarget NextOf(const CycleSequence& law, long long index);
  FixationTarget NextOf(const FixedSequence& law, long long index);
  FixationTarget NextOf(const RandomRotationSequence& law, long long index);

  const SequenceModel& sequence_;
  Rng region_rng_;
  Rng duration_rng_;
  Rng random_target_rng_;
  long long index_ = 0;
  Region previous_ = Region::kPN;
};

}  // namespace gazebake
