#include "gazebake/random.h"

#include <cassert>
#include <cmath>

namespace gazebake {
namespace {

uint64_t SplitMix64(uint64_t& x) {
  x += 0x9E3779B97F4A7C15ull;
  uint64_t z = x;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

uint64_t RotateLeft(uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }

}  // namespace

Rng::Rng(uint64_t seed, RandomStream stream) {
  // Mix the stream id into the seed through one SplitMix64 round so that
  // neighbouring seeds and streams start far apart.
  uint64_t mixer = static_cast<uint64_t>(stream);
  uint64_t x = seed ^ SplitMix64(mixer);
  for (uint64_t& word : state_) word = SplitMix64(x);
}

uint64_t Rng::NextU64() {
  const uint64_t result = RotateLeft(state_[1] * 5, 7) * 9;
  const uint64_t t = state_[1] << 17;
  state_[2] ^= state_[0];
  state_[3] ^= state_[1];
  state_[1] ^= state_[2];
  state_[0] ^= state_[3];
  state_[2] ^= t;
  state_[3] = RotateLeft(state_[3], 45);
  return result;
}

double Rng::Uniform01() { return static_cast<double>(NextU64() >> 11) * 0x1.0p-53; }

double Rng::Uniform(double low, double high) { return low + (high - low) * Uniform01(); }

double Rng::StandardNormal() {
  for (;;) {
    const double u = 2.0 * Uniform01() - 1.0;
    const double v = 2.0 * Uniform01() - 1.0;
    const double s = u * u + v * v;
    if (s > 0.0 && s < 1.0) {
      // The polar method yields two values; using one keeps the stream stateless
      // beyond the generator, at the cost of a few extra draws.
      return u * std::sqrt(-2.0 * std::log(s) / s);
    }
  }
}

int Rng::Categorical(std::span<const double> weights) {
  assert(!weights.empty());
  double total = 0.0;
  for (double w : weights) total += w;
  const double target = Uniform01() * total;
  double cumulative = 0.0;
  int last_positive = 0;
  for (size_t i = 0; i < weights.size(); ++i) {
    if (weights[i] <= 0.0) continue;
    cumulative += weights[i];
    last_positive = static_cast<int>(i);
    if (target < cumulative) return last_positive;
  }
  // Rounding can leave target == total; the last non-zero weight takes it.
  return last_positive;
}

LogNormalParameters LogNormalFromMeanSd(double mean, double sd) {
  assert(mean > 0.0 && sd >= 0.0);
  const double variance_ratio = (sd * sd) / (mean * mean);
  const double sigma_squared = std::log1p(variance_ratio);
  return {std::log(mean) - 0.5 * sigma_squared, std::sqrt(sigma_squared)};
}

double SampleLogNormal(Rng& rng, const LogNormalParameters& parameters) {
  return std::exp(parameters.mu + parameters.sigma * rng.StandardNormal());
}

}  // namespace gazebake
