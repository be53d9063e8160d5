#include "gazebake/fixation_sequence.h"

#include <gtest/gtest.h>

#include <cmath>

namespace gazebake {
namespace {

TEST(FixationSequence, MarkovStartsAtTheInitialRegionAndRepeatsForASeed) {
  const GazeModel model = PaperModel();
  FixationSequence a(model.sequence, 5);
  FixationSequence b(model.sequence, 5);
  FixationSequence c(model.sequence, 6);
  const FixationTarget first = a.Next();
  EXPECT_EQ(first.region, Region::kPFR);
  EXPECT_EQ(b.Next().duration_s, first.duration_s);
  EXPECT_EQ(c.Next().region, Region::kPFR);
  int differences = 0;
  for (int i = 0; i < 200; ++i) {
    const FixationTarget x = a.Next();
    const FixationTarget y = b.Next();
    ASSERT_EQ(x.region, y.region);
    ASSERT_EQ(x.duration_s, y.duration_s);
    differences += x.region != c.Next().region;
  }
  EXPECT_GT(differences, 50);
}

TEST(FixationSequence, NeverStepsWhereTheMatrixHasZero) {
  GazeModel model = PaperModel();
  // From PLE only to PRE or PN.
  auto& row = std::get<MarkovSequence>(model.sequence).transitions[RegionIndex(Region::kPLE)];
  row.fill(0.0);
  row[RegionIndex(Region::kPRE)] = 0.5;
  row[RegionIndex(Region::kPN)] = 0.5;
  ASSERT_TRUE(ValidateModel(model).ok());
  FixationSequence sequence(model.sequence, 1);
  Region previous = sequence.Next().region;
  for (int i = 0; i < 5000; ++i) {
    const Region next = sequence.Next().region;
    if (previous == Region::kPLE) {
      ASSERT_TRUE(next == Region::kPRE || next == Region::kPN);
    }
    previous = next;
  }
}

TEST(FixationSequence, UniformDurationsStayInTheirRangeAboveTheFloor) {
  GazeModel model = PaperModel();
  for (DurationModel& d : std::get<MarkovSequence>(model.sequence).durations) {
    d = {DurationDistribution::kUniform, 0.2, 0.3, 0.05};
  }
  ASSERT_TRUE(ValidateModel(model).ok());
  FixationSequence sequence(model.sequence, 2);
  int at_floor = 0;
  const int n = 20000;
  for (int i = 0; i < n; ++i) {
    const double d = sequence.Next().duration_s;
    ASSERT_GE(d, 0.05);
    ASSERT_LT(d, 0.5);
    at_floor += d == 0.05;
  }
  // Uniform on [-0.1, 0.5): draws below 0.05 are a quarter of all.
  EXPECT_NEAR(at_floor / double(n), 0.25, 4 * std::sqrt(0.25 * 0.75 / n));
}

TEST(FixationSequence, RandomRotationsFillTheDisc) {
  const GazeModel model = RandomModel();
  FixationSequence sequence(model.sequence, 3);
  double max_radius = 0.0;
  int right_half = 0;
  const int n = 20000;
  for (int i = 0; i < n; ++i) {
    const FixationTarget target = sequence.Next();
    ASSERT_FALSE(target.is_region);
    const double radius = std::hypot(target.head_direction.yaw, target.head_direction.pitch);
    ASSERT_LE(radius, DegToRad(20));
    max_radius = std::max(max_radius, radius);
    right_half += target.head_direction.yaw > 0;
    ASSERT_GE(target.duration_s, 0.0);
    ASSERT_LE(target.duration_s, 3.0);
  }
  EXPECT_GT(RadToDeg(max_radius), 19.9);
  EXPECT_NEAR(right_half / double(n), 0.5, 4 * std::sqrt(0.25 / n));
}

}  // namespace
}  // namespace gazebake
