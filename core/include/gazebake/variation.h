#pragma once
// Per-variant variation beyond the seed, for batches: each variant's model is
// the base model with a few character traits scaled, drawn from the variant's
// own seed (a stream of its own, so the variant's gaze draws are unchanged by it).
#include <cstdint>

#include "gazebake/model.h"

namespace gazebake {

struct ModelVariation {
  double duration_scale = 1.0;        // every fixation duration (mean and SD)
  double blink_interval_scale = 1.0;  // spontaneous blink intervals (mean and SD)
  double eye_preference = 1.0;        // weight of steps to the eyes (PLE, PRE)
  double mouth_preference = 1.0;      // weight of steps to the mouth (PM)
};

// Each factor is exp(N(0, spread)): a spread of 0.2 gives factors mostly within
// 0.67-1.5 (two SDs).
struct VariationSpread {
  double duration = 0.2;
  double blink_interval = 0.25;
  double eye_preference = 0.3;
  double mouth_preference = 0.3;
};

ModelVariation DrawVariation(uint64_t seed, const VariationSpread& spread);

// The varied model. Preferences multiply the Markov matrix's columns, and each
// row is then divided by its new sum: a new model, deliberately made, not a
// repaired input. Non-Markov sequences get the duration scale on their steps.
GazeModel ApplyVariation(const GazeModel& model, const ModelVariation& variation);

}  // namespace gazebake
