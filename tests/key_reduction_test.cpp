#include "gazebake/key_reduction.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "gazebake/model.h"
#include "gazebake/random.h"
#include "gazebake/retarget.h"
#include "test_support.h"

namespace gazebake {
namespace {

std::vector<double> Times(size_t count, double step) {
  std::vector<double> t(count);
  for (size_t i = 0; i < count; ++i) t[i] = double(i) * step;
  return t;
}

// Every `step` seconds from t0 to t1: the instants the metric is sampled at.
std::vector<double> Samples(double t0, double t1, double step) {
  std::vector<double> times;
  for (double time = t0; time <= t1 + 1e-12; time += step) times.push_back(time);
  return times;
}

TEST(KeyReduction, KeepsTheEndsOfAConstantOrStraightChannel) {
  const std::vector<double> t = Times(100, 1.0 / 60.0);
  std::vector<double> still(100, 0.25), ramp(100);
  for (size_t i = 0; i < 100; ++i) ramp[i] = 0.01 * double(i);
  EXPECT_EQ(ReduceLinearKeys(t, still, 1, 0.005), (std::vector<size_t>{0, 99}));
  EXPECT_EQ(ReduceLinearKeys(t, ramp, 1, 0.005), (std::vector<size_t>{0, 99}));
  EXPECT_EQ(ReduceLinearKeys({0.0}, {1.0}, 1, 0.005), (std::vector<size_t>{0}));
  EXPECT_EQ(ReduceLinearKeys({0.0, 1.0}, {1.0, 0.0}, 1, 0.005), (std::vector<size_t>{0, 1}));
  std::vector<Quat> turning(100);
  for (size_t i = 0; i < 100; ++i) {
    turning[i] = Quat(Eigen::AngleAxisd(DegToRad(0.5 * double(i)), Vec3::UnitY()));
  }
  // Constant speed about one axis is exactly a slerp from the first to the last.
  EXPECT_EQ(ReduceRotationKeys(t, turning, RotationBlend::kSlerp, 0.05),
            (std::vector<size_t>{0, 99}));
}

TEST(KeyReduction, KeepsEveryCornerOfABlink) {
  // A blink's four ramps (close, hold, open) between open stretches: the
  // corners are the only keys a linear player needs.
  const std::vector<double> t = Times(61, 0.01);
  std::vector<double> blink(61, 0.0);
  for (size_t i = 20; i <= 25; ++i) blink[i] = double(i - 20) / 5.0;
  for (size_t i = 25; i <= 28; ++i) blink[i] = 1.0;
  for (size_t i = 28; i <= 38; ++i) blink[i] = 1.0 - double(i - 28) / 10.0;
  EXPECT_EQ(ReduceLinearKeys(t, blink, 1, 0.005), (std::vector<size_t>{0, 20, 25, 28, 38, 60}));
}

TEST(KeyReduction, HoldsPlayExactly) {
  // Open lids creeping back to exactly 0, then held: within the error a chord
  // would cut the tail, but the open hold must stay exactly open.
  const std::vector<double> t = Times(40, 0.01);
  std::vector<double> lids(40, 0.0);
  for (size_t i = 0; i < 10; ++i) lids[i] = 0.004 * double(10 - i) / 10.0;
  const std::vector<size_t> keys = ReduceLinearKeys(t, lids, 1, 0.005);
  EXPECT_EQ(keys, (std::vector<size_t>{0, 10, 39}));
  std::vector<double> out;
  for (double time = 0.1; time <= 0.39; time += 0.001) {
    PlayLinear(KeepKeys(t, keys), KeepKeys(lids, keys), 1, time, out);
    ASSERT_EQ(out[0], 0.0) << time;
  }
  // The same for a rotation that comes to rest.
  std::vector<Quat> eye(40, Quat(Eigen::AngleAxisd(0.1, Vec3::UnitY())));
  for (size_t i = 0; i < 10; ++i) {
    eye[i] = Quat(Eigen::AngleAxisd(0.1 + DegToRad(0.0001) * double(10 - i), Vec3::UnitY()));
  }
  EXPECT_EQ(ReduceRotationKeys(t, eye, RotationBlend::kSlerp, 0.05),
            (std::vector<size_t>{0, 10, 39}));
}

TEST(KeyReduction, ASmoothCurveNeedsAboutTheFewestKeysItsCurvatureAllows) {
  // sin(2 pi t) for 10 s at 1 kHz: a chord of length h is off by at most
  // A w^2 h^2 / 8, so within e the fewest keys are about 10 s / sqrt(8e / (A w^2)).
  const std::vector<double> t = Times(10001, 0.001);
  std::vector<double> wave(t.size());
  const double omega = 2.0 * kPi;
  for (size_t i = 0; i < t.size(); ++i) wave[i] = std::sin(omega * t[i]);
  const double tolerance = 0.005;
  const std::vector<size_t> keys = ReduceLinearKeys(t, wave, 1, tolerance);
  const double fewest = 10.0 / std::sqrt(8.0 * tolerance / (omega * omega));
  EXPECT_GT(double(keys.size()), 0.6 * fewest);  // where curvature is low, chords are longer
  EXPECT_LT(double(keys.size()), 1.1 * fewest);
  const KeyError error = LinearKeyError(t, wave, KeepKeys(t, keys), KeepKeys(wave, keys), 1,
                                        Samples(0.0, 10.0, 0.0001));
  EXPECT_LE(error.worst, tolerance);
  EXPECT_GT(error.worst, 0.8 * tolerance);  // the budget is used, not wasted
}

TEST(KeyReduction, NoisyChannelsStayWithinTheErrorAtEveryInstant) {
  // A random walk (no structure to exploit), several components per key as a
  // weights channel has; checked at ten samples per key.
  Rng rng(7, RandomStream::kRegion);
  const size_t count = 2000, width = 3;
  const std::vector<double> t = Times(count, 1.0 / 60.0);
  std::vector<double> values(count * width, 0.0);
  for (size_t i = 1; i < count; ++i) {
    for (size_t c = 0; c < width; ++c) {
      values[i * width + c] = values[(i - 1) * width + c] + 0.004 * (rng.Uniform01() - 0.5);
    }
  }
  const std::vector<size_t> keys = ReduceLinearKeys(t, values, width, 0.005);
  EXPECT_LT(keys.size(), count / 2);
  const KeyError error = LinearKeyError(t, values, KeepKeys(t, keys), KeepKeys(values, keys, width),
                                        width, Samples(0.0, t.back(), 1.0 / 600.0));
  EXPECT_LE(error.worst, 0.005);
}

TEST(KeyReduction, RotationsStayWithinTheErrorForBothBlends) {
  // An eye-like channel: holds, fast turns and a slow drift about changing axes.
  const size_t count = 3600;
  const std::vector<double> t = Times(count, 1.0 / 60.0);
  std::vector<Quat> rotations(count);
  for (size_t i = 0; i < count; ++i) {
    const double s = t[i];
    const double yaw = 10.0 * std::sin(0.7 * s) + 5.0 * std::floor(std::fmod(s, 3.0));
    const double pitch = 4.0 * std::cos(1.3 * s);
    rotations[i] = YawPitchRotation({DegToRad(yaw), DegToRad(pitch)});
  }
  for (RotationBlend blend : {RotationBlend::kSlerp, RotationBlend::kNlerp}) {
    const std::vector<size_t> keys = ReduceRotationKeys(t, rotations, blend, 0.05);
    EXPECT_LT(keys.size(), count / 3);
    const KeyError error =
        RotationKeyError(t, rotations, KeepKeys(t, keys), KeepKeys(rotations, keys), blend,
                         Samples(0.0, t.back(), 0.001));
    EXPECT_LE(error.worst, 0.05);
    EXPECT_GT(error.worst, 0.02);
  }
}

TEST(KeyReduction, TheMetricReportsTheWorstErrorAndWhereItIs) {
  const std::vector<double> t = {0.0, 1.0, 2.0, 3.0};
  const std::vector<double> dense = {0.0, 0.0, 0.0, 0.0};
  const std::vector<double> reduced = {0.0, 0.0, 0.1, 0.0};
  const KeyError error = LinearKeyError(t, dense, t, reduced, 1, Samples(0.0, 3.0, 0.25));
  EXPECT_NEAR(error.worst, 0.1, 1e-12);
  EXPECT_DOUBLE_EQ(error.at_t, 2.0);
  const std::vector<Quat> still(4, Quat::Identity());
  std::vector<Quat> off = still;
  off[1] = Quat(Eigen::AngleAxisd(DegToRad(1.0), Vec3::UnitX()));
  const KeyError angle =
      RotationKeyError(t, still, t, off, RotationBlend::kSlerp, Samples(0.0, 3.0, 0.5));
  EXPECT_NEAR(angle.worst, 1.0, 1e-9);
  EXPECT_DOUBLE_EQ(angle.at_t, 1.0);
  // Both players hold their ends outside the keys.
  std::vector<double> out;
  PlayLinear(t, reduced, 1, -5.0, out);
  EXPECT_EQ(out[0], 0.0);
  PlayLinear(t, reduced, 1, 2.5, out);
  EXPECT_NEAR(out[0], 0.05, 1e-12);
}

TEST(KeyReduction, AngleIsAccurateForTinyRotationsAndIgnoresTheSign) {
  const Quat a = Quat(Eigen::AngleAxisd(DegToRad(1e-4), Vec3::UnitZ()));
  EXPECT_NEAR(RotationAngleDeg(Quat::Identity(), a), 1e-4, 1e-12);
  const Quat negated(-a.w(), -a.x(), -a.y(), -a.z());
  EXPECT_NEAR(RotationAngleDeg(a, negated), 0.0, 1e-12);
  // Blending takes the shorter arc whichever sign a key was stored with.
  const Quat half = BlendRotations(Quat::Identity(), Quat(-std::cos(0.1), 0.0, -std::sin(0.1), 0.0),
                                   0.5, RotationBlend::kSlerp);
  EXPECT_NEAR(RotationAngleDeg(half, Quat(Eigen::AngleAxisd(0.1, Vec3::UnitY()))), 0.0, 1e-9);
}

// The add-on's answers (tests/addon/key_answers.py) for `cases`.
nlohmann::json AddOnAnswers(const nlohmann::json& cases) {
  const testing::TempDir dir;
  dir.Write("cases.json", cases.dump());
  const testing::CliResult python =
      testing::RunShell("python3 '" + testing::SourcePath("tests/addon/key_answers.py") + "' '" +
                        dir.Path("cases.json") + "'");
  EXPECT_EQ(python.exit_code, 0) << python.out;
  if (python.exit_code != 0) return nlohmann::json::array();
  return nlohmann::json::parse(python.out.substr(python.out.rfind("\n[") + 1));
}

// The Blender add-on keys the lids' shape keys as the baker weighs its lid
// morphs and VRM lookUp/lookDown (LidShapes), to the bit.
TEST(KeyReduction, TheAddOnWeighsTheLidsAsTheBaker) {
  std::vector<double> pitches;
  for (int i = -400; i <= 400; ++i) pitches.push_back(0.0731 * double(i));  // +-29 degrees
  nlohmann::json cases = nlohmann::json::array();
  const std::vector<double> ranges = {kDefaultLidRangeDeg, 7.5, 45.0};
  for (double range : ranges) cases.push_back({{"lid_pitch_deg", pitches}, {"range_deg", range}});
  const nlohmann::json answers = AddOnAnswers(cases);
  ASSERT_EQ(answers.size(), ranges.size());
  for (size_t r = 0; r < ranges.size(); ++r) {
    for (size_t i = 0; i < pitches.size(); ++i) {
      const LidShapeWeights baker = LidShapes(pitches[i], ranges[r]);
      ASSERT_EQ(answers[r][0][i].get<double>(), baker.up) << pitches[i] << " at " << ranges[r];
      ASSERT_EQ(answers[r][1][i].get<double>(), baker.down) << pitches[i] << " at " << ranges[r];
    }
  }
}

// The Blender add-on keeps its own key reduction (it reduces channels only
// Blender has: aim targets, lid bones); on the same channels it keeps the
// same keys as the baker. tests/addon/key_answers.py runs the add-on's
// bpy-free core in plain Python.
TEST(KeyReduction, TheAddOnKeepsTheSameKeysAsTheBaker) {
  struct Case {
    std::string what;
    std::vector<double> values;
    double max_error;
  };
  std::vector<Case> cases;
  // A natural bake's blink and lid weights at 30 and 24 fps (the add-on's use).
  for (double fps : {30.0, 24.0}) {
    const GazeTrack track = testing::Bake(NaturalModel(), testing::Walkaround(), 11, 40.0, fps);
    cases.push_back({"blink", track.frames.blink, kDefaultMaxWeightError});
    std::vector<double> up, down;
    for (double lid : track.frames.lid_pitch_deg) {
      up.push_back(std::clamp(lid / 20.0, 0.0, 1.0));
      down.push_back(std::clamp(-lid / 20.0, 0.0, 1.0));
    }
    cases.push_back({"lid up", up, kDefaultMaxWeightError});
    cases.push_back({"lid down", down, 0.02});
  }
  // A random walk with holds, a sine and a square wave, at two errors.
  Rng rng(5, RandomStream::kBlink);
  std::vector<double> walk(600, 0.0), sine(600), square(600);
  for (size_t i = 1; i < walk.size(); ++i) {
    walk[i] = rng.Uniform01() < 0.3 ? walk[i - 1] : walk[i - 1] + rng.Uniform(-0.02, 0.02);
  }
  for (size_t i = 0; i < sine.size(); ++i) {
    sine[i] = 0.5 + 0.5 * std::sin(double(i) * 0.05);
    square[i] = (i / 37) % 2 == 0 ? 0.0 : 1.0;
  }
  for (double error : {0.005, 0.05}) {
    cases.push_back({"walk", walk, error});
    cases.push_back({"sine", sine, error});
    cases.push_back({"square", square, error});
  }
  nlohmann::json input = nlohmann::json::array();
  for (const Case& c : cases) input.push_back({{"values", c.values}, {"max_error", c.max_error}});
  const nlohmann::json answers = AddOnAnswers(input);
  ASSERT_EQ(answers.size(), cases.size());
  size_t compared = 0;
  for (size_t i = 0; i < cases.size(); ++i) {
    // Frames are evenly spaced: the baker's times are the frames' (as its track's).
    const Case& c = cases[i];
    const std::vector<double> t = Times(c.values.size(), 1.0 / 30.0);
    const std::vector<size_t> baker = ReduceLinearKeys(t, c.values, 1, c.max_error);
    EXPECT_EQ(answers[i].get<std::vector<size_t>>(), baker)
        << c.what << " at " << c.max_error << ": the add-on keeps other keys";
    EXPECT_LT(baker.size(), c.values.size()) << c.what;  // a case that reduces
    compared += baker.size();
  }
  EXPECT_GT(compared, 200u);
}

}  // namespace
}  // namespace gazebake
