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
  const long long index = index_++;
  return std::visit([&](const auto& law) { return NextOf(law, index); }, sequence_);
}

FixationTarget FixationSequence::NextOf(const MarkovSequence& law, long long index) {
  FixationTarget target;
  Region region = law.initial_region;
  if (index > 0) {
    const auto& row = law.transitions[RegionIndex(previous_)];
    region = static_cast<Region>(region_rng_.Categorical(row));
  }
  previous_ = region;
  target.region = region;
  target.duration_s = SampleDuration(duration_rng_, law.durations[RegionIndex(region)]);
  return target;
}

FixationTarget FixationSequence::NextOf(const CycleSequence& law, long long index) {
  FixationTarget target;
  const CycleStep& step = law.steps[size_t(index) % law.steps.size()];
  target.region = step.region;
  target.duration_s = step.duration_s;
  return target;
}

FixationTarget FixationSequence::NextOf(const FixedSequence& law, long long) {
  FixationTarget target;
  target.region = law.region;
  return target;
}

FixationTarget FixationSequence::NextOf(const RandomRotationSequence& law, long long) {
  // Uniform over the disc of yaw/pitch within the range (rejection from the square),
  // so every draw is a rotation the eyes can make.
  FixationTarget target;
  const double range = DegToRad(law.range_deg);
  YawPitch angles;
  do {
    angles.yaw = random_target_rng_.Uniform(-range, range);
    angles.pitch = random_target_rng_.Uniform(-range, range);
  } while (angles.yaw * angles.yaw + angles.pitch * angles.pitch > range * range);
  target.is_region = false;
  target.head_direction = angles;
  target.duration_s = random_target_rng_.Uniform(law.interval_min_s, law.interval_max_s);
  return target;
}

}  // namespace gazebake
