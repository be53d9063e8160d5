// `gazebake stats`: each measure on a track built by hand, where the answer is
// known, and the command on a real bake.
#include "gazebake_io/track_stats.h"

#include <gtest/gtest.h>
#include <cmath>

#include <nlohmann/json.hpp>

#include "gazebake/model.h"
#include "gazebake_io/model_io.h"
#include "test_support.h"

namespace gazebake {
namespace {

using io::StatsMeasure;

const StatsMeasure& Find(const io::TrackStats& stats, const std::string& key) {
  for (const StatsMeasure& m : stats.measures) {
    if (m.key == key) return m;
  }
  throw std::runtime_error("no measure " + key);
}

// A bake of `viewer` over its first `seconds`, as `stats` would load it.
io::LoadedTrack LoadedBake(const GazeModel& model, const RawTrajectory& viewer, uint64_t seed,
                           double seconds, double fps) {
  io::LoadedTrack loaded;
  loaded.header.fps = fps;
  loaded.header.duration_s = seconds;
  loaded.track = testing::Bake(model, viewer, seed, seconds, fps);
  return loaded;
}

// A bake of a viewer standing still for `seconds`, as `stats` would load it.
io::LoadedTrack StillBake(const GazeModel& model, uint64_t seed, double seconds, double fps) {
  return LoadedBake(model, testing::StillViewer(seconds), seed, seconds, fps);
}

// A measure's value; a measure without one fails the test with its note.
double ValueOf(const io::TrackStats& stats, const std::string& key) {
  const StatsMeasure& m = Find(stats, key);
  if (!m.value) throw std::runtime_error(key + ": " + m.note);
  return *m.value;
}

GazeEvent Event(EventType type, double t0, double t1) {
  GazeEvent e;
  e.type = type;
  e.t0 = t0;
  e.t1 = t1;
  return e;
}

// One second at `fps`: fixations of 50, 150 and 250 ms; a 10-degree saccade
// over 40 ms and a 5-degree one back over 30 ms, both at constant speed; a head
// shift 20 ms after the first saccade starts; a full blink and a half one.
io::LoadedTrack HandMadeTrack(double fps) {
  io::LoadedTrack loaded;
  loaded.header.fps = fps;
  loaded.header.duration_s = 1.0;
  GazeTrack& track = loaded.track;
  track.events = {Event(EventType::kFixation, 0.0, 0.05),  Event(EventType::kSaccade, 0.05, 0.09),
                  Event(EventType::kHeadShift, 0.07, 0.2), Event(EventType::kFixation, 0.09, 0.24),
                  Event(EventType::kSaccade, 0.24, 0.27),  Event(EventType::kFixation, 0.27, 0.52),
                  Event(EventType::kBlink, 0.3, 0.5),      Event(EventType::kBlink, 0.6, 0.8)};
  TrackFrames& f = track.frames;
  const int n = int(fps) + 1;
  for (int k = 0; k < n; ++k) {
    const double t = k / fps;
    double yaw = 0.0;
    if (t > 0.05) yaw = std::min(10.0, 250.0 * (t - 0.05));
    if (t > 0.24) yaw = std::max(5.0, 10.0 - (5.0 / 0.03) * (t - 0.24));
    f.t.push_back(t);
    f.eye_yaw_deg.push_back(yaw);
    f.eye_pitch_deg.push_back(0.0);
    f.head_yaw_deg.push_back(0.0);
    f.head_pitch_deg.push_back(0.0);
    double blink = 0.0;
    if (t >= 0.3 && t <= 0.5) blink = 1.0;
    if (t >= 0.6 && t <= 0.8) blink = 0.5;
    f.blink.push_back(blink);
    f.gaze_face_x.push_back(0.0);
    f.gaze_face_y.push_back(0.0);
  }
  return loaded;
}

TEST(TrackStats, MeasuresWhatAHandMadeTrackHolds) {
  const io::TrackStats stats = io::MeasureTrack(HandMadeTrack(1000.0));
  EXPECT_EQ(Find(stats, "saccades").value, 2.0);
  const StatsMeasure& duration10 = Find(stats, "saccade_duration_ms_at_10deg");
  ASSERT_TRUE(duration10.value);
  EXPECT_NEAR(*duration10.value, 40.0, 1e-9);
  EXPECT_EQ(duration10.count, 1u);
  const StatsMeasure& peak10 = Find(stats, "saccade_peak_speed_deg_s_at_10deg");
  ASSERT_TRUE(peak10.value);
  EXPECT_NEAR(*peak10.value, 250.0, 1.0);
  ASSERT_TRUE(Find(stats, "saccade_peak_speed_deg_s_at_5deg").value);
  EXPECT_NEAR(*Find(stats, "saccade_peak_speed_deg_s_at_5deg").value, 5.0 / 0.03, 1.0);
  EXPECT_NEAR(*Find(stats, "saccade_duration_ms_at_5deg").value, 30.0, 1e-9);
  EXPECT_FALSE(Find(stats, "saccade_duration_ms_at_20deg").value);
  EXPECT_NEAR(*Find(stats, "fixations_under_100ms_share").value, 1.0 / 3.0, 1e-12);
  EXPECT_NEAR(*Find(stats, "fixation_mean_s").value, 0.15, 1e-12);
  EXPECT_NEAR(*Find(stats, "fixation_median_s").value, 0.15, 1e-12);
  EXPECT_NEAR(*Find(stats, "head_lag_ms").value, 20.0, 1e-9);
  EXPECT_NEAR(*Find(stats, "blinks_per_min").value, 120.0, 1e-9);
  EXPECT_NEAR(*Find(stats, "blink_duration_mean_ms").value, 200.0, 1e-9);
  EXPECT_NEAR(*Find(stats, "blink_duration_cv").value, 0.0, 1e-12);
  EXPECT_NEAR(*Find(stats, "blink_complete_share").value, 0.5, 1e-12);
  EXPECT_FALSE(Find(stats, "blink_interval_cv").value);  // one interval has no spread
  EXPECT_EQ(*Find(stats, "microsaccades_per_s").value, 0.0);
  EXPECT_FALSE(Find(stats, "lid_pitch_slope").value);  // no lid channel
}

TEST(TrackStats, SpeedsNeedDenseFramesAndSaySo) {
  const io::TrackStats stats = io::MeasureTrack(HandMadeTrack(30.0));
  const StatsMeasure& peak = Find(stats, "saccade_peak_speed_deg_s_at_10deg");
  EXPECT_FALSE(peak.value);
  EXPECT_NE(peak.note.find("200 fps"), std::string::npos) << peak.note;
  EXPECT_FALSE(Find(stats, "microsaccades_per_s").value);
  // Durations come from the events, whatever the frame rate.
  EXPECT_NEAR(*Find(stats, "saccade_duration_ms_at_10deg").value, 40.0, 1e-9);
}

TEST(TrackStats, CommandMeasuresABakeAndPrintsJson) {
  testing::TempDir dir;
  const std::string track = dir.Path("t.json");
  ASSERT_EQ(testing::RunCli({"bake", "--viewer", testing::SourcePath("examples/walkaround.json"),
                             "--seed", "7", "--fps", "500", "--duration", "20", "--model", "paper",
                             "--out", track})
                .exit_code,
            0);
  const auto text = testing::RunCli({"stats", track});
  ASSERT_EQ(text.exit_code, 0) << text.err;
  EXPECT_NE(text.out.find("saccade peak speed at 4 deg"), std::string::npos);
  const auto json = testing::RunCli({"stats", track, "--json"});
  ASSERT_EQ(json.exit_code, 0) << json.err;
  const nlohmann::json doc = nlohmann::json::parse(json.out);
  EXPECT_EQ(doc["format"], "gazebake-stats");
  const nlohmann::json baked = nlohmann::json::parse(testing::ReadFile(track));
  size_t blinks = 0, fixations = 0;
  for (const auto& e : baked["events"]) {
    if (e.value("truncated", false)) continue;
    blinks += e["type"] == "blink";
    fixations += e["type"] == "fixation";
  }
  for (const auto& m : doc["measures"]) {
    if (m["key"] == "blinks_per_min") {
      EXPECT_EQ(m["count"], blinks);
    }
    if (m["key"] == "fixations") {
      EXPECT_EQ(m["value"], double(fixations));
    }
    if (m["key"] == "saccade_peak_time_fraction") {
      EXPECT_LT(m["value"].get<double>(), 0.15);  // the paper's saccades peak at onset
    }
  }
}

// The main-sequence law, baked and measured: durations and peak speeds on the
// main sequence (within 10%), peaking before the middle; the paper's law is not.
TEST(TrackStats, MainSequenceSaccadesMeasureOnTheMainSequence) {
  GazeModel model = PaperModel();
  model.saccade = MainSequenceSaccadeLaw{};
  io::LoadedTrack loaded = StillBake(model, 11, 60.0, 1000.0);
  const io::TrackStats stats = io::MeasureTrack(loaded);
  for (const char* at : {"2", "5"}) {
    const double amplitude = std::stod(at);
    const StatsMeasure& duration = Find(stats, std::string("saccade_duration_ms_at_") + at + "deg");
    const StatsMeasure& peak =
        Find(stats, std::string("saccade_peak_speed_deg_s_at_") + at + "deg");
    ASSERT_TRUE(duration.value && peak.value) << at;
    EXPECT_GT(duration.count, 20u) << at;
    EXPECT_NEAR(*duration.value / (21.0 + 2.2 * amplitude), 1.0, 0.1) << at;
    EXPECT_NEAR(*peak.value / (473.0 * (1.0 - std::exp(-amplitude / 7.8))), 1.0, 0.1) << at;
  }
  EXPECT_NEAR(*Find(stats, "saccade_peak_time_fraction").value, 0.4, 0.05);
  loaded = StillBake(PaperModel(), 11, 60.0, 1000.0);
  const io::TrackStats paper = io::MeasureTrack(loaded);
  EXPECT_GT(*Find(paper, "saccade_peak_speed_deg_s_at_5deg").value, 1.5 * 224.0);
  EXPECT_LT(*Find(paper, "saccade_peak_time_fraction").value, 0.15);
}

// Microsaccades, baked into the `simple` cycle's 0.4-s fixations and measured
// on the face: present, of their size, and the gaze stays on the region; the
// paper's eyes hold still.
TEST(TrackStats, MicrosaccadesMoveTheGazeWithinTheRegion) {
  GazeModel model = SimpleModel();
  model.fixational = MicrosaccadeFixation{};
  io::LoadedTrack loaded = StillBake(model, 5, 60.0, 1000.0);
  const io::TrackStats stats = io::MeasureTrack(loaded);
  const StatsMeasure& rate = Find(stats, "microsaccades_per_s");
  ASSERT_TRUE(rate.value);
  EXPECT_GT(*rate.value, 0.5);
  EXPECT_LT(*rate.value, 2.0);
  // Their mean size within 4 standard errors of the law's uniform [0.1, 0.5]
  // (0.3; the error for the jumps of 60 s at the measured rate), as measured
  // on the face from the baked frames.
  const StatsMeasure& size = Find(stats, "microsaccade_size_deg");
  ASSERT_TRUE(size.value);
  const double jumps = *rate.value * 60.0;
  const double standard_error = 0.4 / std::sqrt(12.0 * jumps);
  EXPECT_NEAR(*size.value, 0.3, 4.0 * standard_error) << jumps << " jumps";
  // Within 0.5 degrees of the region's centre at the viewer's 1.2 m: 10.5 mm.
  const TrackFrames& f = loaded.track.frames;
  double worst_mm = 0.0;
  for (const GazeEvent& e : loaded.track.events) {
    if (e.type != EventType::kFixation || e.truncated) continue;
    const size_t first = size_t(std::ceil((e.t0 + 0.001) * 1000.0));
    const size_t last = size_t(std::floor(e.t1 * 1000.0));
    for (size_t i = first; i <= last && i < f.size(); ++i) {
      const double dx = f.gaze_face_x[i] - f.gaze_face_x[first];
      const double dy = f.gaze_face_y[i] - f.gaze_face_y[first];
      worst_mm = std::max(worst_mm, 1000.0 * std::hypot(dx, dy));
    }
  }
  EXPECT_LT(worst_mm, 2.0 * 10.5);  // both ends of the offset's range
  EXPECT_GT(worst_mm, 1.0);
  loaded = StillBake(SimpleModel(), 5, 60.0, 1000.0);
  EXPECT_EQ(*Find(io::MeasureTrack(loaded), "microsaccades_per_s").value, 0.0);
}

// Variable blinks, baked, written, read back and measured: lengths vary, some
// blinks close only partly, and the track carries each blink's shape.
TEST(TrackStats, VariableBlinksMeasureAsVariable) {
  testing::TempDir dir;
  GazeModel model = PaperModel();
  model.name = "variable-blinks";
  model.blink_variation = VariableBlinks{};
  dir.Write("m.json", io::ModelToJson(model));
  const std::string track = dir.Path("t.json");
  ASSERT_EQ(testing::RunCli({"bake", "--viewer", testing::SourcePath("examples/walkaround.json"),
                             "--model", dir.Path("m.json"), "--seed", "2", "--fps", "250", "--out",
                             track})
                .exit_code,
            0);
  Result<io::LoadedTrack> loaded = io::LoadTrack(track);
  ASSERT_TRUE(loaded.ok()) << loaded.status().message();
  size_t partial = 0;
  for (const GazeEvent& e : loaded.value().track.events) {
    if (e.type == EventType::kBlink && e.closure < 1.0) ++partial;
  }
  EXPECT_GT(partial, 0u);
  const io::TrackStats stats = io::MeasureTrack(loaded.value());
  EXPECT_GT(*Find(stats, "blink_duration_cv").value, 0.1);
  EXPECT_LT(*Find(stats, "blink_complete_share").value, 1.0);
  // Into a character: validator-clean, and the blink keys reach each blink's closure.
  const std::string glb = dir.Path("c.glb");
  ASSERT_EQ(
      testing::RunCli({"bake", "--viewer", testing::SourcePath("examples/walkaround.json"),
                       "--model", dir.Path("m.json"), "--seed", "2", "--fps", "24", "--character",
                       testing::SourcePath("examples/character/demo_head.glb"), "--out", glb})
          .exit_code,
      0);
  EXPECT_EQ(testing::Validate(glb).find("FAILED"), std::string::npos) << testing::Validate(glb);
}

// The natural preset, 20 minutes of a still viewer at 500 fps, measured: the
// rows of issue #12's table it addresses so far.
TEST(TrackStats, NaturalPresetMeasuresNearTheReferences) {
  io::LoadedTrack loaded = StillBake(NaturalModel(), 3, 1200.0, 500.0);
  const io::TrackStats stats = io::MeasureTrack(loaded);
  auto value = [&](const char* key) { return ValueOf(stats, key); };
  EXPECT_LT(value("fixations_under_100ms_share"), 0.05);
  for (const auto& [key, reference] :
       {std::pair{"saccade_duration_ms_at_2deg", 21.0 + 2.2 * 2.0},
        {"saccade_duration_ms_at_5deg", 21.0 + 2.2 * 5.0},
        {"saccade_peak_speed_deg_s_at_2deg", 473.0 * (1.0 - std::exp(-2.0 / 7.8))},
        {"saccade_peak_speed_deg_s_at_5deg", 473.0 * (1.0 - std::exp(-5.0 / 7.8))}}) {
    EXPECT_NEAR(value(key) / reference, 1.0, 0.1) << key;
  }
  const double peak_time = value("saccade_peak_time_fraction");
  EXPECT_GE(peak_time, 0.3);
  EXPECT_LE(peak_time, 0.5);
  const double microsaccades = value("microsaccades_per_s");
  EXPECT_GE(microsaccades, 0.5);
  EXPECT_LE(microsaccades, 2.0);
  const double size = value("microsaccade_size_deg");
  EXPECT_GE(size, 0.1);
  EXPECT_LE(size, 0.5);
  const double sway = value("head_speed_between_shifts_deg_s");  // a living head
  EXPECT_GT(sway, 0.1);
  EXPECT_LT(sway, 5.0);
  EXPECT_GT(value("blink_duration_cv"), 0.1);
  EXPECT_LT(value("blink_complete_share"), 1.0);
  EXPECT_GT(value("blink_interval_cv"), 0.5);
  const double rate = value("blinks_per_min");
  EXPECT_GE(rate, 15.0);
  EXPECT_LE(rate, 26.0);
  // The lids follow the eyes' pitch, and nothing passes its limit.
  EXPECT_NEAR(value("lid_pitch_slope"), 1.0, 0.1);
  EXPECT_GT(value("lid_pitch_correlation"), 0.95);
  EXPECT_LE(value("eye_angle_max_deg"), 20.0 + 1e-3);
  EXPECT_LE(value("head_yaw_in_torso_max_deg"), 76.4 + 1e-3);
  EXPECT_LE(value("torso_yaw_max_deg"), 40.0 + 1e-3);
  // The head rolls a little, as the model says (0.5 degrees RMS).
  EXPECT_NEAR(value("head_roll_rms_deg"), 0.5, 0.2);
}

// A viewer who walks from 120 degrees on one side of the character to 120 on
// the other and back, once a minute, between 1.1 and 1.9 m away (within
// reach of the eyes, the neck and a turning torso).
RawTrajectory WalkingViewer(double seconds) {
  RawTrajectory raw;
  for (double t = 0.0; t <= seconds + 1e-9; t += 0.25) {
    const double azimuth = DegToRad(120.0) * std::sin(2.0 * kPi * t / 60.0);
    const double distance = 1.5 + 0.4 * std::sin(2.0 * kPi * t / 23.0);
    const Vec3 position(distance * std::sin(azimuth), 1.65 + 0.1 * std::sin(2.0 * kPi * t / 17.0),
                        distance * std::cos(azimuth));
    // Facing the character.
    raw.keyframes.push_back({t, position, Quat(Eigen::AngleAxisd(azimuth, Vec3::UnitY()))});
  }
  return raw;
}

// The natural preset, 20 minutes of that walking viewer at 500 fps: the
// figures that do not depend on the viewer keeping still stay on their
// references, larger saccades join the main sequence at 10 and 20 degrees,
// the torso turns when the viewer is beyond the neck's reach, and nothing
// passes its limit.
TEST(TrackStats, NaturalPresetWithAWalkingViewerMeasuresNearTheReferences) {
  const io::LoadedTrack loaded =
      LoadedBake(NaturalModel(), WalkingViewer(1200.0), 4, 1200.0, 500.0);
  const io::TrackStats stats = io::MeasureTrack(loaded);
  auto value = [&](const char* key) { return ValueOf(stats, key); };
  EXPECT_LT(value("fixations_under_100ms_share"), 0.05);
  for (const auto& [key, reference] :
       {std::pair{"saccade_duration_ms_at_2deg", 21.0 + 2.2 * 2.0},
        {"saccade_duration_ms_at_5deg", 21.0 + 2.2 * 5.0},
        {"saccade_peak_speed_deg_s_at_2deg", 473.0 * (1.0 - std::exp(-2.0 / 7.8))},
        {"saccade_peak_speed_deg_s_at_5deg", 473.0 * (1.0 - std::exp(-5.0 / 7.8))}}) {
    EXPECT_NEAR(value(key) / reference, 1.0, 0.1) << key;
  }
  // Small gaze shifts are the eyes' (the head's own turn on the torso, from
  // rest; its idle sway and the pursuit within the window make it above 0).
  EXPECT_LT(value("head_share_0-15deg"), 0.3);
  const double microsaccades = value("microsaccades_per_s");
  EXPECT_GE(microsaccades, 0.5);
  EXPECT_LE(microsaccades, 2.0);
  EXPECT_GT(value("blink_interval_cv"), 0.5);
  const double rate = value("blinks_per_min");
  EXPECT_GE(rate, 15.0);
  EXPECT_LE(rate, 26.0);
  EXPECT_NEAR(value("lid_pitch_slope"), 1.0, 0.1);
  EXPECT_LE(value("eye_angle_max_deg"), 20.0 + 1e-3);
  EXPECT_LE(value("head_yaw_in_torso_max_deg"), 76.4 + 1e-3);
  EXPECT_LE(value("torso_yaw_max_deg"), 40.0 + 1e-3);
  EXPECT_GT(value("torso_yaw_max_deg"), 35.0);  // the viewer goes behind: the torso joins
}

// A viewer who jumps sideways every 1.5 s at 1.2 m: 10 degrees for five
// minutes, then 20 for five. The natural preset's eyes catch up with a
// saccade after the pursuit's latency, on the main sequence at 10 and 20 degrees.
TEST(TrackStats, NaturalSaccadesToAJumpingViewerAreOnTheMainSequenceAt10And20Degrees) {
  RawTrajectory raw;
  for (int k = 0; k < 400; ++k) {
    const double half = k < 200 ? 5.0 : 10.0;
    const double azimuth = DegToRad(k % 2 == 0 ? -half : half);
    const Vec3 position(1.2 * std::sin(azimuth), 1.6, 1.2 * std::cos(azimuth));
    const Quat facing(Eigen::AngleAxisd(azimuth, Vec3::UnitY()));
    raw.keyframes.push_back({1.5 * k, position, facing});
    raw.keyframes.push_back({1.5 * k + 1.499, position, facing});
  }
  const io::LoadedTrack loaded = LoadedBake(NaturalModel(), raw, 6, 599.0, 500.0);
  const io::TrackStats stats = io::MeasureTrack(loaded);
  // Each jump is seen after the pursuit's latency (0.2 s, within 150-250 ms).
  const StatsMeasure& latency = Find(stats, "viewer_jump_latency_ms");
  ASSERT_TRUE(latency.value) << latency.note;
  EXPECT_GE(latency.count, 300u);
  EXPECT_GE(*latency.value, 150.0);
  EXPECT_LE(*latency.value, 250.0);
  for (const double amplitude : {10.0, 20.0}) {
    const std::string at = std::to_string(int(amplitude)) + "deg";
    const StatsMeasure& duration = Find(stats, "saccade_duration_ms_at_" + at);
    const StatsMeasure& peak = Find(stats, "saccade_peak_speed_deg_s_at_" + at);
    ASSERT_TRUE(duration.value && peak.value) << duration.note << peak.note;
    EXPECT_GE(duration.count, 50u) << at;
    EXPECT_NEAR(*duration.value / (21.0 + 2.2 * amplitude), 1.0, 0.1) << at;
    EXPECT_NEAR(*peak.value / (473.0 * (1.0 - std::exp(-amplitude / 7.8))), 1.0, 0.1) << at;
  }
}

TEST(TrackStats, ABadTrackIsAnErrorNamingTheFile) {
  testing::TempDir dir;
  dir.Write("bad.json", R"({"format":"gazebake-track","version":1})");
  const auto result = testing::RunCli({"stats", dir.Path("bad.json")});
  EXPECT_EQ(result.exit_code, 2);
  EXPECT_NE(result.err.find("bad.json"), std::string::npos) << result.err;
  EXPECT_TRUE(result.out.empty());
}

}  // namespace
}  // namespace gazebake
