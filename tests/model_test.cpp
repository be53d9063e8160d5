#include "gazebake/model.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace gazebake {
namespace {

TEST(Presets, AllValidate) {
  for (const std::string& name : PresetNames()) {
    const Result<GazeModel> model = PresetModel(name);
    ASSERT_TRUE(model.ok()) << name;
    EXPECT_EQ(model.value().name, name);
    const Status status = ValidateModel(model.value());
    EXPECT_TRUE(status.ok()) << name << ": " << status.message();
  }
  EXPECT_FALSE(PresetModel("nope").ok());
}

TEST(Presets, PaperUsesTable1AndStartsAtPFR) {
  const GazeModel model = PaperModel();
  EXPECT_EQ(model.sequence.initial_region, Region::kPFR);
  EXPECT_DOUBLE_EQ(model.sequence.durations[RegionIndex(Region::kPRE)].mean_s, 0.20);
  EXPECT_DOUBLE_EQ(model.sequence.durations[RegionIndex(Region::kPRE)].sd_s, 0.38);
  EXPECT_DOUBLE_EQ(model.sequence.durations[RegionIndex(Region::kPUP)].sd_s, 0.15);
  EXPECT_DOUBLE_EQ(model.head.yaw_limit_deg, 76.4);
  EXPECT_DOUBLE_EQ(model.eye_range_deg, 20.0);
  EXPECT_NE(model.description.find("illustrative, not measured"), std::string::npos);
}

TEST(ValidateModel, RejectsRowsThatAreNotProbabilityVectors) {
  GazeModel model = PaperModel();
  model.sequence.transitions[RegionIndex(Region::kPLE)][RegionIndex(Region::kPRE)] += 0.01;
  Status s = ValidateModel(model);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("sequence.transitions.PLE"), std::string::npos) << s.message();
  EXPECT_NE(s.message().find("never renormalised"), std::string::npos);

  model = PaperModel();
  model.sequence.transitions[0][0] = -0.1;
  model.sequence.transitions[0][1] = 0.5;
  s = ValidateModel(model);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("sequence.transitions.PUP.PUP"), std::string::npos) << s.message();

  model = PaperModel();
  model.sequence.transitions[7][3] = std::numeric_limits<double>::quiet_NaN();
  s = ValidateModel(model);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("sequence.transitions.PDN.PFL: is NaN"), std::string::npos)
      << s.message();

  // Within 1e-6 is accepted as is.
  model = PaperModel();
  model.sequence.transitions[2][2] += 5e-7;
  EXPECT_TRUE(ValidateModel(model).ok());
}

TEST(ValidateModel, RejectsBadParametersNamingTheField) {
  GazeModel model = PaperModel();
  model.sequence.durations[RegionIndex(Region::kPM)].sd_s = -0.1;
  EXPECT_NE(ValidateModel(model).message().find("sequence.durations.PM.sd_s"), std::string::npos);

  model = PaperModel();
  model.head.yaw_limit_deg = std::numeric_limits<double>::infinity();
  EXPECT_NE(ValidateModel(model).message().find("head.yaw_limit_deg"), std::string::npos);

  model = PaperModel();
  model.blinks.close_s = 0;
  EXPECT_NE(ValidateModel(model).message().find("blinks.close_s"), std::string::npos);

  model = SimpleModel();
  model.sequence.cycle.clear();
  EXPECT_NE(ValidateModel(model).message().find("sequence.steps"), std::string::npos);

  model = RandomModel();
  model.sequence.random_range_deg = 30;
  EXPECT_NE(ValidateModel(model).message().find("sequence.range_deg"), std::string::npos);
}

}  // namespace
}  // namespace gazebake
