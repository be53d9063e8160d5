// Statistical tests of a 20-minute bake of the paper model with a still viewer.
// Fixed seeds; tolerances are 4 standard errors computed from the model itself.
#include <gtest/gtest.h>

#include <array>
#include <cmath>

#include "gazebake/random.h"
#include "gazebake/simulation.h"
#include "test_support.h"

namespace gazebake {
namespace {

constexpr double kTwentyMinutes = 20 * 60;

class PaperModelStatistics : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    track_ = new GazeTrack(testing::Bake(PaperModel(), testing::StillViewer(kTwentyMinutes), 2026));
  }
  static void TearDownTestSuite() {
    delete track_;
    track_ = nullptr;
  }
  static std::vector<GazeEvent> Fixations() {
    std::vector<GazeEvent> out;
    for (const GazeEvent& e : track_->events) {
      if (e.type == EventType::kFixation) out.push_back(e);
    }
    return out;
  }
  static GazeTrack* track_;
};
GazeTrack* PaperModelStatistics::track_ = nullptr;

TEST_F(PaperModelStatistics, FirstFixationIsPFR) {
  EXPECT_EQ(Fixations().front().region, Region::kPFR);
  EXPECT_EQ(Fixations().front().t0, 0.0);
}

// Durations are log-normal with Table 1's mean and SD: ln d is normal with
// mu and sigma, so its sample mean has a standard error of sigma / sqrt(n)
// and its sample SD one of sigma / sqrt(2 n). Each within 4 of them, per
// region. (The SD of d itself had a band of 120-290% of the SD for a
// log-normal this skewed, so an SD of 0 passed. On ln d, the model's SDs
// scaled by 1.2 fail 5 of these 16 checks, by 1.3 eleven, by 0.8 ten: tried.)
TEST_F(PaperModelStatistics, DurationsPerRegionMatchTable1) {
  const GazeModel model = PaperModel();
  std::array<double, kRegionCount> sum{}, log_sum{}, log_sum_squares{};
  std::array<int, kRegionCount> count{};
  for (const GazeEvent& e : Fixations()) {
    if (e.truncated) continue;
    const int r = RegionIndex(*e.region);
    const double d = e.t1 - e.t0;
    sum[r] += d;
    log_sum[r] += std::log(d);
    log_sum_squares[r] += std::log(d) * std::log(d);
    ++count[r];
  }
  for (Region region : kAllRegions) {
    const int r = RegionIndex(region);
    const DurationModel& expected = std::get<MarkovSequence>(model.sequence).durations[r];
    ASSERT_GT(count[r], 200) << RegionCode(region);
    const double n = count[r];
    const LogNormalParameters p = LogNormalFromMeanSd(expected.mean_s, expected.sd_s);
    EXPECT_NEAR(sum[r] / n, expected.mean_s, 4 * expected.sd_s / std::sqrt(n))
        << RegionCode(region) << " n=" << n;
    const double log_mean = log_sum[r] / n;
    const double log_sd = std::sqrt(log_sum_squares[r] / n - log_mean * log_mean);
    EXPECT_NEAR(log_mean, p.mu, 4 * p.sigma / std::sqrt(n)) << RegionCode(region) << " n=" << n;
    EXPECT_NEAR(log_sd, p.sigma, 4 * p.sigma / std::sqrt(2 * n))
        << RegionCode(region) << " n=" << n;
  }
}

TEST_F(PaperModelStatistics, TransitionFrequenciesMatchTheMatrix) {
  const GazeModel model = PaperModel();
  std::array<std::array<int, kRegionCount>, kRegionCount> counts{};
  std::array<int, kRegionCount> row_totals{};
  const auto fixations = Fixations();
  for (size_t i = 1; i < fixations.size(); ++i) {
    const int from = RegionIndex(*fixations[i - 1].region);
    ++counts[from][RegionIndex(*fixations[i].region)];
    ++row_totals[from];
  }
  double chi_square = 0.0;
  int cells = 0;
  for (int from = 0; from < kRegionCount; ++from) {
    ASSERT_GT(row_totals[from], 200);
    for (int to = 0; to < kRegionCount; ++to) {
      const double p = std::get<MarkovSequence>(model.sequence).transitions[from][to];
      const double n = row_totals[from];
      const double observed = counts[from][to] / n;
      EXPECT_NEAR(observed, p, 4 * std::sqrt(p * (1 - p) / n))
          << RegionCode(kAllRegions[from]) << "->" << RegionCode(kAllRegions[to]);
      const double expected_count = p * n;
      chi_square += (counts[from][to] - expected_count) * (counts[from][to] - expected_count) /
                    expected_count;
      ++cells;
    }
  }
  // 8 rows x 7 degrees of freedom = 56; the 99.9th percentile of chi-square(56) is 94.5.
  EXPECT_LT(chi_square, 94.5) << cells << " cells";
}

TEST_F(PaperModelStatistics, EyesStayInRangeAndHeadWithinLimits) {
  const GazeModel model = PaperModel();
  const TrackFrames& f = track_->frames;
  ASSERT_EQ(f.size(), static_cast<size_t>(kTwentyMinutes * 30) + 1);
  for (size_t i = 0; i < f.size(); ++i) {
    // Tolerance: 1e-9 degrees of floating-point rounding over the exact clamp.
    for (const Quat* q : {&f.left_eye_rotation[i], &f.right_eye_rotation[i]}) {
      ASSERT_LE(RadToDeg(AngleBetween(*q * Vec3::UnitZ(), Vec3::UnitZ())),
                model.eye_range_deg + 1e-9);
    }
    ASSERT_LE(std::fabs(f.head_yaw_deg[i]), model.head.yaw_limit_deg);
  }
}

TEST_F(PaperModelStatistics, SpontaneousBlinksAtTheDocumentedRate) {
  const BlinkModel blinks = PaperModel().blinks;
  int spontaneous = 0;
  int gaze_shift = 0;
  for (const GazeEvent& e : track_->events) {
    if (e.type != EventType::kBlink) continue;
    (e.cause == BlinkCause::kSpontaneous ? spontaneous : gaze_shift)++;
  }
  EXPECT_EQ(gaze_shift, 0);  // a still viewer in front never needs a head turn
  // A renewal process: count ~ T / mean, SD ~ sqrt(count) * CV.
  const double expected = kTwentyMinutes / blinks.interval_mean_s;
  const double cv = blinks.interval_sd_s / blinks.interval_mean_s;
  EXPECT_NEAR(spontaneous, expected, 4 * std::sqrt(expected) * cv);
  EXPECT_NEAR(spontaneous / 20.0, 17.1, 1.5);  // about 17 a minute
}

}  // namespace
}  // namespace gazebake
