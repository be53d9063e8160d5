#include "gazebake/fixation_sequence.h"

#include <algorithm>
#include <cmath>

namespace gazebake {

double SampleDuration(Rng& rng, const DurationModel& duration) {
  switch (duration.distribution) {
    case DurationDistribution::kLogNormal:
      if (duration.sd_s == 0.0) return duration.mean_s;
      return SampleLogNormal(rng, LogNormalFromMeanSd(duration.mean_s, duration.sd_s));
    case DurationDistribution::kUniform: {
      const double value =
          rng.Uniform(duration.mean_s - duration.sd_s, duration.mean_s + duration.sd_s);
      return std::max(value, duration.floor_s);
    }
  }
  return duration.mean_s;
}

FixationSequence::FixationSequence(const SequenceModel& sequence, uint64_t seed)
    : sequence_(sequence),
      region_rng_(seed, RandomStream::kRegion),
      duration_rng_(seed, RandomStream::kDuration),
      random_target_rng_(seed, RandomStream::kRandomTarget) {}

FixationTarget FixationSequence::Next() {
  FixationTarget target;
  const long long index = index_++;
  switch (sequence_.kind) {
    case SequenceKind::kMarkov: {
      Region region = sequence_.initial_region;
      if (index > 0) {
        const auto& row = sequence_.transitions[RegionIndex(previous_)];
        region = static_cast<Region>(region_rng_.Categorical(row));
      }
      previous_ = region;
      target.region = region;
      target.duration_s = SampleDuration(duration_rng_, sequence_.durations[RegionIndex(region)]);
      break;
    }
    case SequenceKind::kCycle: {
      const CycleStep& step = sequence_.cycle[index % sequence_.cycle.size()];
      target.region = step.region;
      target.duration_s = step.duration_s;
      break;
    }
    case SequenceKind::kFixed:
      target.region = sequence_.fixed_region;
      break;
    case SequenceKind::kRandomRotation: {
      // Uniform over the disc of yaw/pitch within the range (rejection from the square),
      // so every draw is a rotation the eyes can make.
      const double range = DegToRad(sequence_.random_range_deg);
      YawPitch angles;
      do {
        angles.yaw = random_target_rng_.Uniform(-range, range);
        angles.pitch = random_target_rng_.Uniform(-range, range);
      } while (angles.yaw * angles.yaw + angles.pitch * angles.pitch > range * range);
      target.is_region = false;
      target.head_direction = angles;
      target.duration_s = random_target_rng_.Uniform(sequence_.random_interval_min_s,
                                                     sequence_.random_interval_max_s);
      break;
    }
  }
  return target;
}

}  // namespace gazebake
