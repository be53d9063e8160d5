#include "gazebake/random.h"

#include <gtest/gtest.h>

#include <set>

#include <cmath>
#include <vector>

namespace gazebake {
namespace {

TEST(Rng, SameSeedAndStreamGiveTheSameNumbers) {
  Rng a(42, RandomStream::kRegion);
  Rng b(42, RandomStream::kRegion);
  for (int i = 0; i < 1000; ++i) ASSERT_EQ(a.NextU64(), b.NextU64());
}

TEST(Rng, FirstValuesAreFixedForever) {
  // Part of the reproducibility promise: a change here changes every bake.
  Rng rng(0, RandomStream::kRegion);
  const uint64_t first = rng.NextU64();
  const uint64_t second = rng.NextU64();
  Rng again(0, RandomStream::kRegion);
  EXPECT_EQ(again.NextU64(), first);
  EXPECT_EQ(again.NextU64(), second);
  EXPECT_EQ(first, 17154914556750032435ull);
}

// Two generators are independent when neither repeats the other's outputs (as
// sets: a stream that is another shifted by a few steps shares almost all
// of them) and their uniforms are uncorrelated, also one step apart: |r| below
// 4/sqrt(n) (4 standard errors of a correlation of independent uniforms).
// A generator whose streams were the same sequence offset by one draw, or
// whose seeds 7 and 8 started one step apart, fails both.
TEST(Rng, StreamsAndSeedsAreIndependent) {
  constexpr int kDraws = 100000;
  auto draws = [&](uint64_t seed, RandomStream stream) {
    Rng rng(seed, stream);
    std::vector<uint64_t> out(kDraws);
    for (uint64_t& value : out) value = rng.NextU64();
    return out;
  };
  auto correlation = [](const std::vector<uint64_t>& a, const std::vector<uint64_t>& b,
                        size_t shift) {
    const size_t n = a.size() - shift;
    double sa = 0, sb = 0, saa = 0, sbb = 0, sab = 0;
    for (size_t i = 0; i < n; ++i) {
      const double x = double(a[i] >> 11) * 0x1.0p-53;
      const double y = double(b[i + shift] >> 11) * 0x1.0p-53;
      sa += x, sb += y, saa += x * x, sbb += y * y, sab += x * y;
    }
    const double cov = sab / double(n) - (sa / double(n)) * (sb / double(n));
    const double va = saa / double(n) - (sa / double(n)) * (sa / double(n));
    const double vb = sbb / double(n) - (sb / double(n)) * (sb / double(n));
    return cov / std::sqrt(va * vb);
  };
  const std::vector<uint64_t> region = draws(7, RandomStream::kRegion);
  const std::vector<uint64_t> blink = draws(7, RandomStream::kBlink);
  const std::vector<uint64_t> other_seed = draws(8, RandomStream::kRegion);
  const double bound = 4.0 / std::sqrt(double(kDraws));
  for (const auto& [name, other] :
       {std::pair<const char*, const std::vector<uint64_t>*>{"another stream", &blink},
        {"another seed", &other_seed}}) {
    const std::set<uint64_t> seen(region.begin(), region.end());
    size_t shared = 0;
    for (uint64_t value : *other) shared += seen.count(value);
    EXPECT_EQ(shared, 0u) << name;
    for (size_t shift : {0u, 1u}) {
      EXPECT_LT(std::fabs(correlation(region, *other, shift)), bound)
          << name << ", shift " << shift;
      EXPECT_LT(std::fabs(correlation(*other, region, shift)), bound)
          << name << ", shift " << shift;
    }
  }
  // The control: a stream against itself one step on shares all but one value.
  std::vector<uint64_t> shifted(region.begin() + 1, region.end());
  const std::set<uint64_t> seen(region.begin(), region.end());
  size_t shared = 0;
  for (uint64_t value : shifted) shared += seen.count(value);
  EXPECT_EQ(shared, shifted.size());
}

TEST(Rng, Uniform01StaysInRangeWithTheRightMoments) {
  Rng rng(1, RandomStream::kDuration);
  const int n = 1'000'000;
  double sum = 0.0;
  double sum_squares = 0.0;
  for (int i = 0; i < n; ++i) {
    const double u = rng.Uniform01();
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    sum += u;
    sum_squares += u * u;
  }
  const double mean = sum / n;
  const double variance = sum_squares / n - mean * mean;
  // Standard error of the mean: sqrt(1/12 / n) = 2.9e-4; 4 SE.
  EXPECT_NEAR(mean, 0.5, 4 * 2.9e-4);
  EXPECT_NEAR(variance, 1.0 / 12.0, 4 * 9.0e-5);
}

TEST(Rng, StandardNormalHasMeanZeroAndUnitVariance) {
  Rng rng(2, RandomStream::kDuration);
  const int n = 1'000'000;
  double sum = 0.0;
  double sum_squares = 0.0;
  for (int i = 0; i < n; ++i) {
    const double z = rng.StandardNormal();
    sum += z;
    sum_squares += z * z;
  }
  const double mean = sum / n;
  EXPECT_NEAR(mean, 0.0, 4.0 / std::sqrt(n));
  EXPECT_NEAR(sum_squares / n - mean * mean, 1.0, 4.0 * std::sqrt(2.0 / n));
}

TEST(Rng, CategoricalFollowsTheWeightsAndSkipsZeros) {
  Rng rng(3, RandomStream::kRegion);
  const std::vector<double> weights = {0.1, 0.0, 0.6, 0.3};
  std::vector<int> counts(weights.size(), 0);
  const int n = 200'000;
  for (int i = 0; i < n; ++i) ++counts[rng.Categorical(weights)];
  EXPECT_EQ(counts[1], 0);
  for (size_t i = 0; i < weights.size(); ++i) {
    const double p = weights[i];
    EXPECT_NEAR(counts[i] / double(n), p, 4 * std::sqrt(p * (1 - p) / n) + 1e-12) << i;
  }
}

TEST(LogNormal, ParametersReproduceTheMeanAndSd) {
  const LogNormalParameters p = LogNormalFromMeanSd(0.2, 0.38);
  const double mean = std::exp(p.mu + p.sigma * p.sigma / 2);
  const double variance =
      (std::exp(p.sigma * p.sigma) - 1) * std::exp(2 * p.mu + p.sigma * p.sigma);
  EXPECT_NEAR(mean, 0.2, 1e-12);
  EXPECT_NEAR(std::sqrt(variance), 0.38, 1e-12);
}

// Table 1's means and SDs, sampled: the log-normal reading reproduces them.
TEST(LogNormal, SamplesMatchTable1) {
  struct Row {
    double mean, sd;
  };
  for (const Row row : {Row{0.11, 0.14}, Row{0.20, 0.38}, Row{0.24, 0.25}, Row{0.19, 0.35}}) {
    Rng rng(4, RandomStream::kDuration);
    const LogNormalParameters p = LogNormalFromMeanSd(row.mean, row.sd);
    const int n = 4'000'000;
    double sum = 0.0;
    double sum_squares = 0.0;
    for (int i = 0; i < n; ++i) {
      const double x = SampleLogNormal(rng, p);
      ASSERT_GT(x, 0.0);
      sum += x;
      sum_squares += x * x;
    }
    const double mean = sum / n;
    const double sd = std::sqrt(sum_squares / n - mean * mean);
    // Honest tolerances from the log-normal's own moments: SE(mean) = sd / sqrt(n);
    // SE(sd) = sd * sqrt((kurtosis - 1) / (4 n)), kurtosis of a log-normal below.
    const double s2 = p.sigma * p.sigma;
    const double kurtosis = std::exp(4 * s2) + 2 * std::exp(3 * s2) + 3 * std::exp(2 * s2) - 3;
    EXPECT_NEAR(mean, row.mean, 4 * row.sd / std::sqrt(n)) << row.mean;
    EXPECT_NEAR(sd, row.sd, 4 * row.sd * std::sqrt((kurtosis - 1) / (4.0 * n))) << row.sd;
    // And within a few percent, which is what a user reads off Table 1.
    EXPECT_NEAR(mean / row.mean, 1.0, 0.01);
    EXPECT_NEAR(sd / row.sd, 1.0, 0.04);
  }
}

}  // namespace
}  // namespace gazebake
