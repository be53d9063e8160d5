#pragma once
// Randomness the project owns: the generator and every distribution are defined
// here, so a seed gives the same numbers with any compiler or standard library.
#include <cstdint>
#include <span>

namespace gazebake {

// Independent random streams, one per sub-process of the model, so that changing
// one sub-process's settings (say, blinks) leaves the others' draws unchanged.
// The numeric values are part of the reproducibility promise: never renumber.
enum class RandomStream : uint64_t {
  kRegion = 1,           // which region next
  kDuration = 2,         // how long each fixation lasts
  kBlink = 3,            // spontaneous blink intervals
  kRandomTarget = 4,     // the comparison model "random": jump targets and intervals
  kVariation = 5,        // batch variants' model variation
  kBootstrap = 6,        // gazebake fit's bootstrap resamples
  kFixational = 7,       // microsaccades and drift within fixations
  kBlinkShape = 8,       // variable blinks: lengths, completeness, gaze-shift coin flips
  kHeadIdle = 9,         // the graded head's idle sway
  kAttention = 10,       // scenes: glances, looks away, aversion directions
  kMotionGlance = 11,    // scenes: whether an object's sudden motion draws a glance
  kHeadLatency = 12,     // the graded head's latency after the eyes
  kSaccadeScatter = 13,  // main-sequence saccades: each one's duration factor
  kTurnTaking = 14,      // scenes: anticipated turns, latencies, end-of-utterance looks
};

// xoshiro256** (Blackman & Vigna), seeded through SplitMix64.
class Rng {
 public:
  Rng(uint64_t seed, RandomStream stream);

  uint64_t NextU64();
  // Uniform on [0, 1), 53 random bits.
  double Uniform01();
  // Uniform on [low, high).
  double Uniform(double low, double high);
  // Standard normal, Marsaglia's polar method (needs only log and sqrt).
  double StandardNormal();
  // Index i with probability weights[i] / sum(weights); weights are non-negative.
  int Categorical(std::span<const double> weights);

 private:
  uint64_t state_[4];
};

// Log-normal with the given mean and standard deviation of the variable itself
// (not of its logarithm). mean > 0, sd >= 0.
struct LogNormalParameters {
  double mu = 0.0;
  double sigma = 0.0;
};
LogNormalParameters LogNormalFromMeanSd(double mean, double sd);
double SampleLogNormal(Rng& rng, const LogNormalParameters& parameters);

}  // namespace gazebake
