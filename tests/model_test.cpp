#include "gazebake/model.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <variant>

#include "gazebake_io/model_io.h"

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
  EXPECT_EQ(std::get<MarkovSequence>(model.sequence).initial_region, Region::kPFR);
  EXPECT_DOUBLE_EQ(
      std::get<MarkovSequence>(model.sequence).durations[RegionIndex(Region::kPRE)].mean_s, 0.20);
  EXPECT_DOUBLE_EQ(
      std::get<MarkovSequence>(model.sequence).durations[RegionIndex(Region::kPRE)].sd_s, 0.38);
  EXPECT_DOUBLE_EQ(
      std::get<MarkovSequence>(model.sequence).durations[RegionIndex(Region::kPUP)].sd_s, 0.15);
  EXPECT_DOUBLE_EQ(model.head.yaw_limit_deg, 76.4);
  EXPECT_DOUBLE_EQ(model.eye_range_deg, 20.0);
  EXPECT_NE(model.description.find("illustrative, not measured"), std::string::npos);
}

TEST(ValidateModel, RejectsRowsThatAreNotProbabilityVectors) {
  GazeModel model = PaperModel();
  std::get<MarkovSequence>(model.sequence)
      .transitions[RegionIndex(Region::kPLE)][RegionIndex(Region::kPRE)] += 0.01;
  Status s = ValidateModel(model);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("sequence.transitions.PLE"), std::string::npos) << s.message();
  EXPECT_NE(s.message().find("never renormalised"), std::string::npos);

  model = PaperModel();
  std::get<MarkovSequence>(model.sequence).transitions[0][0] = -0.1;
  std::get<MarkovSequence>(model.sequence).transitions[0][1] = 0.5;
  s = ValidateModel(model);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("sequence.transitions.PUP.PUP"), std::string::npos) << s.message();

  model = PaperModel();
  std::get<MarkovSequence>(model.sequence).transitions[7][3] =
      std::numeric_limits<double>::quiet_NaN();
  s = ValidateModel(model);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("sequence.transitions.PDN.PFL: is NaN"), std::string::npos)
      << s.message();

  // Within 1e-6 is accepted as is.
  model = PaperModel();
  std::get<MarkovSequence>(model.sequence).transitions[2][2] += 5e-7;
  EXPECT_TRUE(ValidateModel(model).ok());
}

TEST(ValidateModel, RejectsBadParametersNamingTheField) {
  GazeModel model = PaperModel();
  std::get<MarkovSequence>(model.sequence).durations[RegionIndex(Region::kPM)].sd_s = -0.1;
  EXPECT_NE(ValidateModel(model).message().find("sequence.durations.PM.sd_s"), std::string::npos);

  model = PaperModel();
  model.head.yaw_limit_deg = std::numeric_limits<double>::infinity();
  EXPECT_NE(ValidateModel(model).message().find("head.yaw_limit_deg"), std::string::npos);

  model = PaperModel();
  model.blinks.close_s = 0;
  EXPECT_NE(ValidateModel(model).message().find("blinks.close_s"), std::string::npos);

  model = SimpleModel();
  std::get<CycleSequence>(model.sequence).steps.clear();
  EXPECT_NE(ValidateModel(model).message().find("sequence.steps"), std::string::npos);

  model = RandomModel();
  std::get<RandomRotationSequence>(model.sequence).range_deg = 30;
  EXPECT_NE(ValidateModel(model).message().find("sequence.range_deg"), std::string::npos);
}

}  // namespace
}  // namespace gazebake

namespace gazebake {
namespace {

GazeModel MainSequencePaper() {
  GazeModel model = PaperModel();
  model.name = "paper-main-sequence";
  MainSequenceSaccadeLaw law;
  law.peak_time_fraction = 0.35;
  model.saccade = law;
  return model;
}

TEST(SaccadeLaws, AMainSequenceModelFileReadsBackAsWritten) {
  const GazeModel model = MainSequencePaper();
  const std::string text = io::ModelToJson(model);
  EXPECT_NE(text.find("\"law\": \"main_sequence\""), std::string::npos);
  Result<GazeModel> read = io::ParseModelJson(text, "m.json");
  ASSERT_TRUE(read.ok()) << read.status().message();
  ASSERT_TRUE(std::holds_alternative<MainSequenceSaccadeLaw>(read.value().saccade));
  EXPECT_EQ(std::get<MainSequenceSaccadeLaw>(read.value().saccade).peak_time_fraction, 0.35);
  EXPECT_EQ(io::ModelToJson(read.value()), text);
  // The paper's law is written as version-1 files always had it, without "law".
  EXPECT_EQ(io::ModelToJson(PaperModel()).find("\"law\""), std::string::npos);
}

TEST(FixationalLaws, MicrosaccadesReadBackAndStillEyesAreWrittenAsBefore) {
  GazeModel model = PaperModel();
  MicrosaccadeFixation micro;
  micro.rate_hz = 2.0;
  model.fixational = micro;
  const std::string text = io::ModelToJson(model);
  Result<GazeModel> read = io::ParseModelJson(text, "m.json");
  ASSERT_TRUE(read.ok()) << read.status().message();
  ASSERT_TRUE(std::holds_alternative<MicrosaccadeFixation>(read.value().fixational));
  EXPECT_EQ(std::get<MicrosaccadeFixation>(read.value().fixational).rate_hz, 2.0);
  EXPECT_EQ(io::ModelToJson(read.value()), text);
  EXPECT_EQ(io::ModelToJson(PaperModel()).find("fixational"), std::string::npos);
  std::get<MicrosaccadeFixation>(model.fixational).refractory_s = 0.5;  // 2/s cannot fit
  EXPECT_NE(ValidateModel(model).message().find("fixational.refractory_s"), std::string::npos);
  std::string unknown = text;
  unknown.replace(unknown.find("\"microsaccades\""), 15, "\"tremor\"");
  read = io::ParseModelJson(unknown, "m.json");
  ASSERT_FALSE(read.ok());
  EXPECT_NE(read.status().message().find("m.json: fixational.law"), std::string::npos)
      << read.status().message();
}

TEST(BlinkVariationLaws, VariableBlinksReadBackAndFixedOnesAreWrittenAsBefore) {
  GazeModel model = PaperModel();
  VariableBlinks variable;
  variable.incomplete_share = 0.3;
  model.blink_variation = variable;
  const std::string text = io::ModelToJson(model);
  Result<GazeModel> read = io::ParseModelJson(text, "m.json");
  ASSERT_TRUE(read.ok()) << read.status().message();
  ASSERT_TRUE(std::holds_alternative<VariableBlinks>(read.value().blink_variation));
  EXPECT_EQ(std::get<VariableBlinks>(read.value().blink_variation).incomplete_share, 0.3);
  EXPECT_EQ(io::ModelToJson(read.value()), text);
  EXPECT_EQ(io::ModelToJson(PaperModel()).find("blink_variation"), std::string::npos);
  std::get<VariableBlinks>(model.blink_variation).length_cv = -0.1;
  EXPECT_NE(ValidateModel(model).message().find("blink_variation.length_cv"), std::string::npos);
}

TEST(HeadCoordinationLaws, GradedHeadReadsBackAndTheTriggeredOneIsWrittenAsBefore) {
  const GazeModel model = NaturalModel();
  ASSERT_TRUE(std::holds_alternative<GradedHead>(model.head_coordination));
  const std::string text = io::ModelToJson(model);
  Result<GazeModel> read = io::ParseModelJson(text, "m.json");
  ASSERT_TRUE(read.ok()) << read.status().message();
  EXPECT_EQ(io::ModelToJson(read.value()), text);
  EXPECT_EQ(io::ModelToJson(PaperModel()).find("head_coordination"), std::string::npos);
  GazeModel bad = model;
  std::get<GradedHead>(bad.head_coordination).share_full_deg = 10.0;  // below the onset
  EXPECT_NE(ValidateModel(bad).message().find("head_coordination.share_full_deg"),
            std::string::npos);
}

TEST(PursuitLaws, SmoothPursuitReadsBackAndLockedGazeIsWrittenAsBefore) {
  GazeModel model = PaperModel();
  SmoothPursuit smooth;
  smooth.latency_s = 0.18;
  model.pursuit = smooth;
  const std::string text = io::ModelToJson(model);
  Result<GazeModel> read = io::ParseModelJson(text, "m.json");
  ASSERT_TRUE(read.ok()) << read.status().message();
  EXPECT_EQ(std::get<SmoothPursuit>(read.value().pursuit).latency_s, 0.18);
  EXPECT_EQ(io::ModelToJson(read.value()), text);
  EXPECT_EQ(io::ModelToJson(PaperModel()).find("pursuit"), std::string::npos);
  std::get<SmoothPursuit>(model.pursuit).time_constant_s = 0.0;
  EXPECT_NE(ValidateModel(model).message().find("pursuit.time_constant_s"), std::string::npos);
}

TEST(SaccadeLaws, EachLawChecksItsOwnFields) {
  GazeModel model = MainSequencePaper();
  std::get<MainSequenceSaccadeLaw>(model.saccade).peak_time_fraction = 1.2;
  Status status = ValidateModel(model);
  EXPECT_NE(status.message().find("saccade.peak_time_fraction"), std::string::npos)
      << status.message();
  model = MainSequencePaper();
  std::get<MainSequenceSaccadeLaw>(model.saccade).peak_speed_max_deg_s = 50.0;
  status = ValidateModel(model);
  EXPECT_NE(status.message().find("peak speed is not above the mean speed"), std::string::npos)
      << status.message();
  const std::string unknown = [] {
    std::string text = io::ModelToJson(MainSequencePaper());
    const std::string law = "\"main_sequence\"";
    return text.replace(text.find(law), law.size(), "\"ballistic\"");
  }();
  Result<GazeModel> read = io::ParseModelJson(unknown, "m.json");
  ASSERT_FALSE(read.ok());
  EXPECT_NE(read.status().message().find("m.json: saccade.law"), std::string::npos)
      << read.status().message();
  const std::string foreign = [] {
    std::string text = io::ModelToJson(PaperModel());
    const std::string field = "\"fraction_per_step\"";
    return text.replace(text.find(field), field.size(), "\"peak_time_fraction\"");
  }();
  read = io::ParseModelJson(foreign, "m.json");
  ASSERT_FALSE(read.ok());
  EXPECT_NE(read.status().message().find("saccade.peak_time_fraction"), std::string::npos)
      << read.status().message();
}

}  // namespace
}  // namespace gazebake
