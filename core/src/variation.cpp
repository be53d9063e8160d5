#include "gazebake/variation.h"

#include <type_traits>

#include <cmath>

#include "gazebake/random.h"

namespace gazebake {

ModelVariation DrawVariation(uint64_t seed, const VariationSpread& spread) {
  Rng rng(seed, RandomStream::kVariation);
  ModelVariation variation;
  // Drawn in a fixed order: part of the reproducibility promise.
  variation.duration_scale = std::exp(spread.duration * rng.StandardNormal());
  variation.blink_interval_scale = std::exp(spread.blink_interval * rng.StandardNormal());
  variation.eye_preference = std::exp(spread.eye_preference * rng.StandardNormal());
  variation.mouth_preference = std::exp(spread.mouth_preference * rng.StandardNormal());
  return variation;
}

GazeModel ApplyVariation(const GazeModel& model, const ModelVariation& variation) {
  GazeModel varied = model;
  // Each law's durations scale; the Markov chain's eye and mouth columns are
  // weighted and each row renormalised.
  std::visit(
      [&](auto& sequence) {
        using Law = std::decay_t<decltype(sequence)>;
        if constexpr (std::is_same_v<Law, MarkovSequence>) {
          for (DurationModel& duration : sequence.durations) {
            duration.mean_s *= variation.duration_scale;
            duration.sd_s *= variation.duration_scale;
            duration.floor_s *= variation.duration_scale;
          }
          for (auto& row : sequence.transitions) {
            row[RegionIndex(Region::kPLE)] *= variation.eye_preference;
            row[RegionIndex(Region::kPRE)] *= variation.eye_preference;
            row[RegionIndex(Region::kPM)] *= variation.mouth_preference;
            double sum = 0.0;
            for (double p : row) sum += p;
            if (sum > 0.0) {
              for (double& p : row) p /= sum;
            }
          }
        } else if constexpr (std::is_same_v<Law, CycleSequence>) {
          for (CycleStep& step : sequence.steps) step.duration_s *= variation.duration_scale;
        } else if constexpr (std::is_same_v<Law, RandomRotationSequence>) {
          sequence.interval_min_s *= variation.duration_scale;
          sequence.interval_max_s *= variation.duration_scale;
        } else {
          static_assert(std::is_same_v<Law, FixedSequence>, "a sequence law without a variation");
        }
      },
      varied.sequence);
  // A personality's glances and looks away keep their shares and scale in length.
  if (auto* attention = std::get_if<ConversationAttention>(&varied.attention)) {
    attention->listening_glance_s *= variation.duration_scale;
    attention->speaking_glance_s *= variation.duration_scale;
    attention->idle_glance_s *= variation.duration_scale;
    attention->motion_glance_s *= variation.duration_scale;
  }
  varied.blinks.interval_mean_s *= variation.blink_interval_scale;
  varied.blinks.interval_sd_s *= variation.blink_interval_scale;
  return varied;
}

}  // namespace gazebake
