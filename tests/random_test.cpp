#include "gazebake/random.h"

#include <gtest/gtest.h>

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

TEST(Rng, StreamsAndSeedsAreIndependent) {
  Rng region(7, RandomStream::kRegion);
  Rng blink(7, RandomStream::kBlink);
  Rng other_seed(8, RandomStream::kRegion);
  int equal_streams = 0;
  int equal_seeds = 0;
  for (int i = 0; i < 1000; ++i) {
    const uint64_t r = region.NextU64();
    equal_streams += r == blink.NextU64();
    equal_seeds += r == other_seed.NextU64();
  }
  EXPECT_EQ(equal_streams, 0);
  EXPECT_EQ(equal_seeds, 0);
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
