// Scenes: attention over several people and objects, conversation, aversion,
// personalities (docs/model.md, "Scenes and conversation").
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <deque>
#include <filesystem>
#include <map>
#include <optional>
#include <stdexcept>

#include <nlohmann/json.hpp>
#include "gazebake/attention.h"
#include "gazebake/random.h"
#include "gazebake/simulation.h"
#include "gazebake/variation.h"

#include "gazebake_io/pictures.h"
#include "gazebake_io/scene_io.h"
#include "gazebake_io/track_io.h"
#include "gazebake_io/track_stats.h"
#include "parts/eyes.h"
#include "test_support.h"

namespace gazebake {
namespace {

// The bundled example, as `gazebake bake --scene` reads it.
struct BundledConversation {
  BundledConversation() {
    auto read =
        io::LoadScene(testing::SourcePath("examples/conversation/scene.json"), DefaultFaceLayout());
    if (!read.ok()) throw std::runtime_error(read.status().message());
    loaded = std::move(read).value();
    for (const RawTrajectory& raw : loaded.trajectories) trajectories.emplace_back(raw);
    for (const ViewerTrajectory& trajectory : trajectories) targets.push_back(&trajectory);
  }
  GazeTrack Bake(const std::string& model, uint64_t seed, double fps = 60.0) const {
    return Bake(PresetModel(model).value(), seed, fps);
  }
  GazeTrack Bake(const GazeModel& model, uint64_t seed, double fps = 60.0) const {
    BakeSpec spec;
    spec.model = model;
    spec.scene = loaded.scene;
    spec.settings.duration_s = 600.0;
    spec.settings.fps = fps;
    spec.settings.seed = seed;
    const Status valid = ValidateBake(spec, targets);
    if (!valid.ok()) throw std::runtime_error(valid.message());
    return RunBake(spec, targets);
  }
  io::LoadedScene loaded;
  std::deque<ViewerTrajectory> trajectories;
  TargetTrajectories targets;
};

const BundledConversation& Conversation() {
  static const BundledConversation conversation;
  return conversation;
}

// attentive with its turn-taking rules off (no anticipation, no end-of-utterance
// look, a fixed latency): the glance and aversion laws alone, as stated
// (turn-taking is measured in gaze_shift_test.cpp).
GazeModel AttentiveWithoutTurnTaking() {
  GazeModel model = AttentiveModel();
  ConversationAttention& law = std::get<ConversationAttention>(model.attention);
  law.anticipation_share = 0.0;
  law.end_look_share = 0.0;
  law.speaker_latency_cv = 0.0;
  return model;
}

// Within `tolerance` (relative) of `stated`, with the measured value in the message.
::testing::AssertionResult Within(double measured, double stated, double tolerance) {
  if (std::fabs(measured - stated) <= tolerance * stated) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "measured " << measured << ", stated " << stated
                                       << " (tolerance " << tolerance * 100 << "%)";
}

// The aversions docs/model.md states for the character's utterances. Glances
// (mean g) and looks away (mean o) alternate, cycles of c = g + o whose
// lengths vary with a squared coefficient of variation v = cv^2 (g^2 + o^2) / c^2;
// a share p of utterances start with an aversion, the others with a glance;
// a share q of later looks away are aversions (1 / (1 + object weight * total
// salience)). In an utterance of length L, by renewal theory, about
// p (1 + q ((L - c) / c + (1 + v) / 2)) + (1 - p) q ((L - g) / c + (1 + v) / 2).
double StatedSpeakingAversions(const ConversationAttention& law, const Scene& scene, double end_s) {
  const double g = law.speaking_glance_s;
  const double o = g * (1.0 - law.speaking_share) / law.speaking_share;
  const double c = g + o;
  const double v = law.glance_cv * law.glance_cv * (g * g + o * o) / (c * c);
  double salience = 0.0;
  for (const SceneTarget& target : scene.targets) {
    if (target.kind == TargetKind::kObject) salience += target.salience;
  }
  const double q = 1.0 / (1.0 + law.object_weight * salience);
  const double p = law.start_aversion;
  double aversions = 0.0;
  for (const Utterance& u : scene.conversation) {
    if (u.speaker != kCharacterSpeaks) continue;
    const double length = std::min(u.t1, end_s) - u.t0;
    aversions += p * (1.0 + q * ((length - c) / c + (1.0 + v) / 2.0)) +
                 (1.0 - p) * q * ((length - g) / c + (1.0 + v) / 2.0);
  }
  return aversions;
}

TEST(Conversation, TheBundledExampleShowsTheStatedShareGlancesAndAversionRate) {
  const BundledConversation& example = Conversation();
  const Scene& scene = example.loaded.scene;
  const ConversationAttention law =
      std::get<ConversationAttention>(AttentiveWithoutTurnTaking().attention);
  // 24 seeds of the ten-minute example, pooled (weighted by what each measure
  // counts): about 1,000 aversions and 1,600 glances, so that chance is a few
  // percent of each figure.
  double share = 0.0, listening_glance = 0.0, speaking_glance = 0.0, aversions = 0.0;
  size_t share_n = 0, listening_n = 0, speaking_n = 0;
  double speaking_min = 0.0;
  constexpr int kSeeds = 24;
  for (uint64_t seed = 1; seed <= kSeeds; ++seed) {
    const io::ConversationMeasures m =
        io::MeasureConversation(example.Bake(AttentiveWithoutTurnTaking(), seed), scene);
    share += m.speaker_share * double(m.listening_frames);
    share_n += m.listening_frames;
    listening_glance += m.listening_glance_s * double(m.listening_glances);
    listening_n += m.listening_glances;
    speaking_glance += m.speaking_glance_s * double(m.speaking_glances);
    speaking_n += m.speaking_glances;
    aversions += double(m.speaking_aversions);
    speaking_min += m.speaking_min;
  }
  EXPECT_TRUE(Within(share / double(share_n), law.listening_share, 0.10));
  EXPECT_TRUE(Within(listening_glance / double(listening_n), law.listening_glance_s, 0.10))
      << listening_n << " glances";
  EXPECT_TRUE(Within(speaking_glance / double(speaking_n), law.speaking_glance_s, 0.10))
      << speaking_n << " glances";
  const double stated = StatedSpeakingAversions(law, scene, 600.0) / (speaking_min / kSeeds);
  EXPECT_TRUE(Within(aversions / speaking_min, stated, 0.10)) << "aversions per minute";
  EXPECT_GT(speaking_n, 150u);
  EXPECT_GT(listening_n, 300u);
}

TEST(Conversation, AttentionReachesEachNewSpeakerWithinTheLatency) {
  const BundledConversation& example = Conversation();
  const Scene& scene = example.loaded.scene;
  const double latency =
      std::get<ConversationAttention>(AttentiveWithoutTurnTaking().attention).speaker_latency_s;
  size_t checked = 0;
  double latest = 0.0;  // the latest turn to a new speaker after its utterance starts
  for (uint64_t seed = 1; seed <= 3; ++seed) {
    const GazeTrack track = example.Bake(AttentiveWithoutTurnTaking(), seed);
    for (const Utterance& u : scene.conversation) {
      if (u.speaker == kCharacterSpeaks) continue;
      // On the speaker's face by the latency, plus a saccade under way then and
      // the one to the speaker (0.1 s each at most).
      const double by = u.t0 + latency + 0.2;
      const size_t frame = static_cast<size_t>(std::ceil(by * 60.0));
      ASSERT_LT(frame, track.frames.size());
      EXPECT_EQ(track.frames.gaze_target[frame], u.speaker) << "seed " << seed << ", t " << by;
      EXPECT_EQ(track.frames.gaze_averted[frame], 0) << "seed " << seed << ", t " << by;
      // And not before the utterance: the saccade that took it there starts after t0.
      const GazeEvent* last_turn = nullptr;
      for (const GazeEvent& event : track.events) {
        if (event.t0 > by) break;
        if (event.type == EventType::kSaccade && event.to_target == u.speaker &&
            event.from_target != u.speaker) {
          last_turn = &event;
        }
      }
      if (last_turn != nullptr && last_turn->t0 >= u.t0) {
        EXPECT_LE(last_turn->t0, u.t0 + latency + 0.1) << "seed " << seed;
        latest = std::max(latest, last_turn->t0 - u.t0);
      }
      ++checked;
    }
  }
  EXPECT_GT(checked, 50u);
  EXPECT_GE(latest, latency - 0.15) << "turns wait for the latency";
}

// One listener and a ball that starts to roll at 5 s, for 8 s.
struct RollingBall {
  explicit RollingBall(double salience) {
    scene.targets.push_back({"ann", TargetKind::kPerson, DefaultFaceLayout(), 1.0});
    scene.targets.push_back({"ball", TargetKind::kObject, PointLayout(), salience});
    RawTrajectory ball_raw;
    ball_raw.keyframes = {{0.0, {0.35, 1.0, 0.7}, Quat::Identity()},
                          {5.0, {0.35, 1.0, 0.7}, Quat::Identity()},
                          {6.0, {0.55, 1.0, 0.7}, Quat::Identity()},
                          {8.0, {0.55, 1.0, 0.7}, Quat::Identity()}};
    ann.emplace(testing::StillViewer(8.0));
    ball.emplace(ball_raw);
  }
  // Whether a saccade to the ball starts within [5 s, 5 s + latency].
  bool GlanceDrawn(const GazeModel& model, uint64_t seed) const {
    BakeSpec spec;
    spec.model = model;
    spec.scene = scene;
    spec.settings.duration_s = 8.0;
    spec.settings.seed = seed;
    const TargetTrajectories targets = {&*ann, &*ball};
    EXPECT_TRUE(ValidateBake(spec, targets).ok());
    const double latency = std::get<ConversationAttention>(model.attention).motion_latency_s;
    for (const GazeEvent& event : RunBake(spec, targets).events) {
      if (event.type == EventType::kSaccade && event.to_target == 1 && event.t0 >= 5.0 &&
          event.t0 <= 5.0 + latency + 1e-6) {
        return true;
      }
    }
    return false;
  }
  Scene scene;
  std::optional<ViewerTrajectory> ann, ball;
};

TEST(Conversation, AnObjectThatStartsToMoveDrawsAGlanceWithinTheLatencyAtTheStatedRate) {
  const GazeModel model = AttentiveModel();
  const double p = std::get<ConversationAttention>(model.attention).motion_probability;
  constexpr int kTrials = 400;
  for (const double salience : {1.0, 2.0}) {
    const RollingBall ball(salience);
    int drawn = 0;
    for (int seed = 0; seed < kTrials; ++seed) drawn += ball.GlanceDrawn(model, uint64_t(seed));
    const double stated = 1.0 - std::pow(1.0 - p, salience);
    // Binomial: three standard deviations.
    const double sd = std::sqrt(stated * (1.0 - stated) / kTrials);
    EXPECT_NEAR(double(drawn) / kTrials, stated, 3.0 * sd + 1e-9) << "salience " << salience;
  }
  // An object of no salience draws nothing.
  const RollingBall dull(0.0);
  for (int seed = 0; seed < 50; ++seed) EXPECT_FALSE(dull.GlanceDrawn(model, uint64_t(seed)));
}

TEST(Conversation, PersonalitiesDifferAsDocumented) {
  const BundledConversation& example = Conversation();
  std::map<std::string, io::ConversationMeasures> measured;
  for (const char* name : {"attentive", "shy", "confident", "distracted", "tired"}) {
    measured[name] = io::MeasureConversation(example.Bake(name, 3), example.loaded.scene);
  }
  EXPECT_GT(measured["shy"].averted_share, 1.5 * measured["confident"].averted_share);
  EXPECT_LT(measured["shy"].speaker_share, measured["attentive"].speaker_share);
  EXPECT_GT(measured["confident"].listening_glance_s, measured["attentive"].listening_glance_s);
  EXPECT_GT(measured["distracted"].target_share[2], 2.0 * measured["attentive"].target_share[2]);
  EXPECT_LT(measured["tired"].speaker_share, measured["attentive"].speaker_share);
}

TEST(Conversation, TiredBlinksMoreWithHeavierLidsAndSlowerSaccades) {
  const BundledConversation& example = Conversation();
  const GazeTrack attentive = example.Bake("attentive", 4);
  const GazeTrack tired = example.Bake("tired", 4);
  // Spontaneous blinks every 2 s on average against 3 s (less their refractory time).
  auto spontaneous = [](const GazeTrack& track) {
    return std::count_if(track.events.begin(), track.events.end(), [&](const GazeEvent& e) {
      return e.type == EventType::kBlink && e.cause == BlinkCause::kSpontaneous;
    });
  };
  EXPECT_GT(double(spontaneous(tired)), 1.3 * double(spontaneous(attentive)));
  // The lids follow the eyes' pitch 8 degrees lower than the attentive's.
  const TrackFrames& f = tired.frames;
  double worst = 0.0;
  for (size_t i = 0; i < f.size(); ++i) {
    worst = std::max(worst, std::fabs(f.lid_pitch_deg[i] - (f.eye_pitch_deg[i] - 8.0)));
  }
  EXPECT_LT(worst, 1e-9);
  for (size_t i = 0; i < attentive.frames.size(); ++i) {
    ASSERT_EQ(attentive.frames.lid_pitch_deg[i], attentive.frames.eye_pitch_deg[i]);
  }
  // Slower saccades: the same amplitudes take longer.
  const GazeModel attentive_model = AttentiveModel(), tired_model = TiredModel();
  parts::MainSequenceSaccade rested(std::get<MainSequenceSaccadeLaw>(attentive_model.saccade), 1);
  parts::MainSequenceSaccade slow(std::get<MainSequenceSaccadeLaw>(tired_model.saccade), 1);
  EXPECT_GT(slow.Start(0.0, DegToRad(15.0)), 1.1 * rested.Start(0.0, DegToRad(15.0)));
}

TEST(Conversation, ASceneBakeIsTheSameForTheSameSeedInChunksAndAtAnyFrameRate) {
  const BundledConversation& example = Conversation();
  BakeSpec spec;
  spec.model = DistractedModel();
  spec.scene = example.loaded.scene;
  spec.settings.duration_s = 120.0;
  spec.settings.seed = 9;
  const GazeTrack whole = RunBake(spec, example.targets);
  const GazeTrack again = RunBake(spec, example.targets);
  ASSERT_EQ(whole.events.size(), again.events.size());
  EXPECT_EQ(whole.frames.gaze_target, again.frames.gaze_target);
  EXPECT_EQ(whole.frames.eye_yaw_deg, again.frames.eye_yaw_deg);
  BakeRun run(spec, example.targets);
  TrackFrames chunk, joined;
  for (bool more = true; more;) {
    more = run.NextFrames(333, chunk);
    joined.gaze_target.insert(joined.gaze_target.end(), chunk.gaze_target.begin(),
                              chunk.gaze_target.end());
    joined.eye_yaw_deg.insert(joined.eye_yaw_deg.end(), chunk.eye_yaw_deg.begin(),
                              chunk.eye_yaw_deg.end());
  }
  EXPECT_EQ(joined.gaze_target, whole.frames.gaze_target);
  EXPECT_EQ(joined.eye_yaw_deg, whole.frames.eye_yaw_deg);
  // The schedule is in seconds: another frame rate gives the same events.
  spec.settings.fps = 24.0;
  const GazeTrack slower = RunBake(spec, example.targets);
  ASSERT_EQ(slower.events.size(), whole.events.size());
  for (size_t i = 0; i < whole.events.size(); ++i) {
    EXPECT_EQ(slower.events[i].t0, whole.events[i].t0) << "event " << i;
    EXPECT_EQ(slower.events[i].target, whole.events[i].target) << "event " << i;
  }
}

// A scene's variants sharing their steps (each person's and object's pose per
// step and their faces' directions): the same track to the bit, for each of
// the conversation presets, for several seeds (one SharedSteps serves them all).
TEST(Conversation, SharedStepsChangeNoBitOfASceneBake) {
  const BundledConversation& example = Conversation();
  BakeSpec spec;
  spec.scene = example.loaded.scene;
  spec.settings.duration_s = 40.0;
  spec.settings.fps = 60.0;
  const SharedSteps shared(spec, example.targets);
  for (const GazeModel& model :
       {AttentiveModel(), ShyModel(), ConfidentModel(), DistractedModel(), TiredModel()}) {
    spec.model = model;
    for (const uint64_t seed : {3u, 17u, 2026u}) {
      spec.settings.seed = seed;
      ASSERT_TRUE(shared.Fits(spec, example.targets));
      const GazeTrack alone = RunBake(spec, example.targets);
      const GazeTrack sharing = RunBake(spec, example.targets, shared);
      ASSERT_TRUE(testing::SameEvents(alone.events, sharing.events)) << model.name << " " << seed;
      testing::ExpectSameFrames(alone.frames, sharing.frames);
    }
  }
}

TEST(Conversation, EyesRestWhereTheTrackSaysTheGazeIs) {
  // Where the track says the gaze is (a face region, the ball, an aversion),
  // the eyes aim there: on a target's face the gaze point is the region's
  // offset (the ball's centre) at fixation midpoints, and an aversion ends off
  // the face by about its size.
  const BundledConversation& example = Conversation();
  BakeSpec spec;
  spec.model = AttentiveModel();
  spec.scene = example.loaded.scene;
  spec.settings.duration_s = 300.0;
  spec.settings.fps = 100.0;
  spec.settings.seed = 2;
  const GazeTrack track = RunBake(spec, example.targets);
  const FaceLayout layout = DefaultFaceLayout();
  std::vector<double> region_errors;
  size_t fixations = 0, out_of_reach = 0;
  std::vector<double> aversion_ratios;
  for (const GazeEvent& event : track.events) {
    if (event.type != EventType::kFixation) continue;
    if (event.truncated || event.t1 - event.t0 < 0.1) continue;
    const auto frame_at = [&](double t) { return static_cast<size_t>(std::lround(t * 100.0)); };
    if (event.aversion != Aversion::kNone) {
      const size_t end = frame_at(event.t1) - 1;
      ASSERT_EQ(track.frames.gaze_target[end], event.target);
      EXPECT_EQ(track.frames.gaze_averted[end], 1);
      // The face is 1.4 m away: the drawn size's offset on it.
      const double size = std::hypot(event.eye_rotation.yaw, event.eye_rotation.pitch);
      const double off = std::hypot(track.frames.gaze_face_x[end], track.frames.gaze_face_y[end]);
      aversion_ratios.push_back(off / (1.4 * std::tan(size)));
      continue;
    }
    const size_t i = frame_at((event.t0 + event.t1) * 0.5);
    ++fixations;
    const double mid = (event.t0 + event.t1) * 0.5;
    if (std::any_of(track.events.begin(), track.events.end(), [&](const GazeEvent& shift) {
          return shift.type == EventType::kHeadShift && shift.t0 <= mid && mid <= shift.t1;
        })) {
      ++out_of_reach;
      continue;
    }
    ASSERT_EQ(track.frames.gaze_target[i], event.target);
    const Vec3 expected = event.target == 2 ? Vec3::Zero() : layout.Offset(*event.region);
    const double off = std::hypot(track.frames.gaze_face_x[i] - expected.x(),
                                  track.frames.gaze_face_y[i] - expected.y());
    region_errors.push_back(off);
  }
  // Fixations while the head turns (a quarter) are left out: a target far to
  // the side waits for the head to bring it within the eyes' 20-degree range.
  EXPECT_LT(double(out_of_reach), 0.35 * double(fixations)) << out_of_reach << " of " << fixations;
  ASSERT_GT(region_errors.size(), 200u);
  std::sort(region_errors.begin(), region_errors.end());
  // Microsaccades and drift keep the gaze within 0.5 degrees (12 mm at 1.4 m)
  // of a region it has reached; pursuit still catching up after a turn is the rest.
  EXPECT_LT(region_errors[region_errors.size() / 2], 0.012) << "median";
  EXPECT_LT(region_errors[region_errors.size() * 9 / 10], 0.03) << "90th percentile";
  ASSERT_GT(aversion_ratios.size(), 20u);
  std::sort(aversion_ratios.begin(), aversion_ratios.end());
  EXPECT_NEAR(aversion_ratios[aversion_ratios.size() / 2], 1.0, 0.15) << "median";
  EXPECT_GT(aversion_ratios[aversion_ratios.size() / 10], 0.5) << "tenth percentile";
}

}  // namespace
}  // namespace gazebake

namespace gazebake {
namespace {

using testing::ReadFile;
using testing::RunCli;
using testing::SourcePath;
using testing::TempDir;

// A scene of the one viewer, as `--viewer FILE` sees it.
std::string OneViewerScene(const std::string& trajectory) {
  return R"({"format": "gazebake-scene", "version": 1,
             "targets": [{"id": "viewer", "kind": "person", "trajectory": ")" +
         trajectory + R"("}]})";
}

TEST(SceneCli, ASceneOfOnePersonBakesTheBytesOfViewer) {
  const TempDir dir;
  dir.Write("walk.json", ReadFile(SourcePath("examples/walkaround.json")));
  dir.Write("scene.json", OneViewerScene("walk.json"));
  for (const char* model : {"paper", "natural", "attentive", "shy"}) {
    for (const char* out : {"track.json", "take.glb"}) {
      const std::string from_viewer = dir.Path(std::string("v_") + out);
      const std::string from_scene = dir.Path(std::string("s_") + out);
      std::vector<std::string> common = {"--model", model, "--seed", "5", "--duration", "12"};
      if (std::string(out) == "take.glb") {
        common.push_back("--character");
        common.push_back(SourcePath("examples/character/demo_head.glb"));
      }
      std::vector<std::string> a = {"bake", "--viewer", dir.Path("walk.json"), "--out",
                                    from_viewer};
      std::vector<std::string> b = {"bake", "--scene", dir.Path("scene.json"), "--out", from_scene};
      a.insert(a.end(), common.begin(), common.end());
      b.insert(b.end(), common.begin(), common.end());
      ASSERT_EQ(RunCli(a).exit_code, 0) << model << " " << out;
      ASSERT_EQ(RunCli(b).exit_code, 0) << model << " " << out;
      EXPECT_EQ(ReadFile(from_viewer), ReadFile(from_scene)) << model << " " << out;
    }
    // A paper model's track stays version 1; conversational attention makes it 2.
    const bool conversational = std::string(model) == "attentive" || std::string(model) == "shy";
    EXPECT_NE(ReadFile(dir.Path("v_track.json"))
                  .find(conversational ? "\"version\": 2" : "\"version\": 1"),
              std::string::npos)
        << model;
  }
}

TEST(SceneCli, BakesTheBundledSceneIntoACharacterThatValidates) {
  const TempDir dir;
  const std::string scene = SourcePath("examples/conversation/scene.json");
  const auto glb =
      RunCli({"bake", "--scene", scene, "--model", "attentive", "--duration", "60", "--character",
              SourcePath("examples/character/demo_head.glb"), "--out", dir.Path("take.glb")});
  ASSERT_EQ(glb.exit_code, 0) << glb.err;
  EXPECT_EQ(testing::Validate(dir.Path("take.glb")).rfind("FAILED", 0), std::string::npos)
      << testing::Validate(dir.Path("take.glb"));
  const auto vrma = RunCli({"bake", "--scene", scene, "--model", "tired", "--duration", "60",
                            "--out", dir.Path("take.vrma")});
  ASSERT_EQ(vrma.exit_code, 0) << vrma.err;
  EXPECT_EQ(testing::Validate(dir.Path("take.vrma")).rfind("FAILED", 0), std::string::npos);
}

TEST(SceneCli, StatsMeasuresPersonalitiesApartOnTheBundledConversation) {
  const TempDir dir;
  const std::string scene = SourcePath("examples/conversation/scene.json");
  std::map<std::string, nlohmann::json> measures;
  for (const char* model : {"shy", "confident", "distracted"}) {
    const std::string track = dir.Path(std::string(model) + ".json");
    ASSERT_EQ(RunCli({"bake", "--scene", scene, "--model", model, "--seed", "2", "--out", track})
                  .exit_code,
              0);
    const auto stats = RunCli({"stats", track, "--json"});
    ASSERT_EQ(stats.exit_code, 0) << stats.err;
    const nlohmann::json document = nlohmann::json::parse(stats.out);
    for (const auto& m : document["measures"]) {
      if (m["value"].is_number()) measures[model][m["key"].get<std::string>()] = m["value"];
    }
    for (const char* key :
         {"averted_share", "speaker_share", "listening_glance_mean_s", "target_share.ball"}) {
      ASSERT_TRUE(measures[model].contains(key)) << model << " " << key;
    }
  }
  EXPECT_GT(measures["shy"]["averted_share"].get<double>(),
            1.5 * measures["confident"]["averted_share"].get<double>());
  EXPECT_LT(measures["shy"]["speaker_share"].get<double>(),
            measures["confident"]["speaker_share"].get<double>());
  EXPECT_GT(measures["confident"]["listening_glance_mean_s"].get<double>(),
            measures["shy"]["listening_glance_mean_s"].get<double>());
  EXPECT_GT(measures["distracted"]["target_share.ball"].get<double>(),
            2.0 * measures["confident"]["target_share.ball"].get<double>());
  // The track reads back with what the gaze was on.
  const auto loaded = io::LoadTrack(dir.Path("shy.json"));
  ASSERT_TRUE(loaded.ok()) << loaded.status().message();
  ASSERT_TRUE(loaded.value().header.scene.has_value());
  EXPECT_EQ(loaded.value().header.scene->targets.size(), 3u);
  EXPECT_EQ(loaded.value().track.frames.gaze_target.size(), loaded.value().track.frames.size());
}

}  // namespace
}  // namespace gazebake

namespace gazebake {
namespace {

TEST(SceneCli, BatchesOfAScenePlayBackFromTheManifestAndNoticeAChangedTrajectory) {
  const testing::TempDir dir;
  for (const char* file : {"scene.json", "ann.csv", "ben.csv", "ball.csv"}) {
    dir.Write(file,
              testing::ReadFile(testing::SourcePath(std::string("examples/conversation/") + file)));
  }
  const auto batch =
      testing::RunCli({"batch", "--scene", dir.Path("scene.json"), "--model", "distracted",
                       "--duration", "20", "--seeds", "1-3", "--jobs", "2", "--out",
                       dir.Path("take_{seed}.json"), "--manifest", dir.Path("m.json")});
  ASSERT_EQ(batch.exit_code, 0) << batch.err;
  const std::string take = testing::ReadFile(dir.Path("take_2.json"));
  // The same as one bake of that seed.
  ASSERT_EQ(testing::RunCli({"bake", "--scene", dir.Path("scene.json"), "--model", "distracted",
                             "--duration", "20", "--seed", "2", "--out", dir.Path("one.json")})
                .exit_code,
            0);
  EXPECT_EQ(testing::ReadFile(dir.Path("one.json")), take);
  std::filesystem::remove(dir.Path("take_2.json"));
  const auto rerun = testing::RunCli({"rerun", dir.Path("m.json"), "--seeds", "2"});
  ASSERT_EQ(rerun.exit_code, 0) << rerun.err;
  EXPECT_EQ(testing::ReadFile(dir.Path("take_2.json")), take);
  // A target's trajectory edited since: the manifest no longer describes the inputs.
  dir.Write("ball.csv", testing::ReadFile(dir.Path("ball.csv")) + "601,0.35,1,0.7,0,0,0,1\n");
  const auto stale = testing::RunCli({"rerun", dir.Path("m.json"), "--seeds", "2"});
  EXPECT_EQ(stale.exit_code, 2);
  EXPECT_NE(stale.err.find("has changed since the manifest was written"), std::string::npos)
      << stale.err;
}

}  // namespace
}  // namespace gazebake

namespace gazebake {
namespace {

TEST(SceneCli, AHeatMapOfASceneIsOfThePeoplesFacesOrOnePersons) {
  const testing::TempDir dir;
  const std::string track = dir.Path("t.json");
  ASSERT_EQ(
      testing::RunCli({"bake", "--scene", testing::SourcePath("examples/conversation/scene.json"),
                       "--model", "distracted", "--duration", "120", "--out", track})
          .exit_code,
      0);
  const auto loaded = io::LoadTrack(track);
  ASSERT_TRUE(loaded.ok());
  const auto all = io::RegionShares(loaded.value(), io::DefaultFaceRegions());
  const auto ann = io::RegionShares(loaded.value(), io::DefaultFaceRegions(), "ann");
  const auto ben = io::RegionShares(loaded.value(), io::DefaultFaceRegions(), "ben");
  double on_faces = 0.0;
  for (size_t r = 0; r < all.size(); ++r) {
    EXPECT_NEAR(all[r], ann[r] + ben[r], 1e-12) << "region " << r;
    on_faces += all[r];
  }
  // The ball and the aversions are on no face: less than the whole time.
  double not_averted_on_people = 0.0;
  const TrackFrames& f = loaded.value().track.frames;
  for (size_t i = 0; i < f.size(); ++i) {
    not_averted_on_people += f.gaze_averted[i] == 0 && f.gaze_target[i] != 2 ? 1.0 : 0.0;
  }
  EXPECT_LE(on_faces, not_averted_on_people / double(f.size()) + 1e-12);
  EXPECT_GT(on_faces, 0.2);
  const auto picture =
      testing::RunCli({"heatmap", track, "--target", "ben", "-o", dir.Path("h.png")});
  EXPECT_EQ(picture.exit_code, 0) << picture.err;
  // The preview gains a band of what the gaze is on and who speaks: the same
  // track without its scene draws less.
  const auto preview = testing::RunCli({"preview", track, "-o", dir.Path("p.svg")});
  ASSERT_EQ(preview.exit_code, 0) << preview.err;
  io::LoadedTrack without = loaded.value();
  without.header.scene.reset();
  ASSERT_TRUE(io::WritePreview(without, dir.Path("without.svg")).ok());
  EXPECT_GT(testing::ReadFile(dir.Path("p.svg")).size(),
            testing::ReadFile(dir.Path("without.svg")).size() + 10000)
      << "no scene band drawn";
  const auto object =
      testing::RunCli({"heatmap", track, "--target", "ball", "-o", dir.Path("b.png")});
  EXPECT_EQ(object.exit_code, 2);
  EXPECT_NE(object.err.find("--target: 'ball' is an object, not a face"), std::string::npos);
  EXPECT_FALSE(std::filesystem::exists(dir.Path("b.png")));
}

}  // namespace
}  // namespace gazebake

namespace gazebake {
namespace {

TEST(SceneCli, ATargetCanBeANodeOfAGltfSceneAndTheLimitsHold) {
  // Ben is the animated camera of examples/camera_orbit.gltf, circling the
  // character; Ann stands still in front. The eyes stay within their range
  // and the head within its limits, as in every bake.
  const testing::TempDir dir;
  dir.Write("orbit.gltf", testing::ReadFile(testing::SourcePath("examples/camera_orbit.gltf")));
  dir.Write("scene.json", R"({"format": "gazebake-scene", "version": 1, "targets": [
      {"id": "ann", "kind": "person", "position": [0, 1.65, 1.3]},
      {"id": "ben", "kind": "person", "trajectory": "orbit.gltf", "node": "ViewerCamera"}],
      "conversation": [{"speaker": "ben", "t0": 2, "t1": 12}, {"speaker": "ann", "t0": 12, "t1": 20}]})");
  const auto bake = testing::RunCli({"bake", "--scene", dir.Path("scene.json"), "--model",
                                     "attentive", "--fps", "60", "--out", dir.Path("t.json")});
  ASSERT_EQ(bake.exit_code, 0) << bake.err;
  const auto loaded = io::LoadTrack(dir.Path("t.json"));
  ASSERT_TRUE(loaded.ok());
  const GazeTrack& track = loaded.value().track;
  EXPECT_NEAR(loaded.value().header.duration_s, 20.0, 1e-9) << "the camera's 20 s";
  const TrackFrames& f = track.frames;
  double eye = 0.0, head_yaw = 0.0;
  for (size_t i = 0; i < f.size(); ++i) {
    // The angle from the head's forward of the direction Ry(yaw) Rx(-pitch) +Z.
    eye = std::max(eye, RadToDeg(std::acos(std::cos(DegToRad(f.eye_yaw_deg[i])) *
                                           std::cos(DegToRad(f.eye_pitch_deg[i])))));
    head_yaw = std::max(head_yaw, std::fabs(f.head_yaw_deg[i] - f.torso_yaw_deg[i]));
  }
  // attentive's eyes may reach their 45 deg oculomotor range in a large shift.
  EXPECT_LE(eye, 45.0 + 1e-3);
  EXPECT_LE(head_yaw, 76.4 + 1e-3);
  // While Ben speaks, the gaze is mostly on him, wherever the camera is.
  const io::ConversationMeasures m = io::MeasureConversation(track, *loaded.value().header.scene);
  EXPECT_GT(m.speaker_share, 0.5);
}

}  // namespace
}  // namespace gazebake

namespace gazebake {
namespace {

TEST(Personalities, VaryScalesGlancesAndKeepsShares) {
  ModelVariation variation;
  variation.duration_scale = 1.25;
  for (const GazeModel& model : {ShyModel(), ConfidentModel(), TiredModel()}) {
    const GazeModel varied = ApplyVariation(model, variation);
    const auto& before = std::get<ConversationAttention>(model.attention);
    const auto& after = std::get<ConversationAttention>(varied.attention);
    EXPECT_DOUBLE_EQ(after.listening_glance_s, 1.25 * before.listening_glance_s) << model.name;
    EXPECT_DOUBLE_EQ(after.speaking_glance_s, 1.25 * before.speaking_glance_s) << model.name;
    EXPECT_DOUBLE_EQ(after.idle_glance_s, 1.25 * before.idle_glance_s) << model.name;
    EXPECT_DOUBLE_EQ(after.motion_glance_s, 1.25 * before.motion_glance_s) << model.name;
    EXPECT_EQ(after.listening_share, before.listening_share) << model.name;
    EXPECT_EQ(after.speaking_share, before.speaking_share) << model.name;
    EXPECT_TRUE(ValidateModel(varied).ok()) << model.name;
  }
}

}  // namespace
}  // namespace gazebake

namespace gazebake {
namespace {

TEST(SceneCli, AnotherCharactersBakeIsAPersonWhoseEyesMoveAsItsTrackSays) {
  // Alice is baked first, looking at a viewer 1.2 m before her; then she
  // stands 1.5 m before Bob, facing him, and is the person of Bob's scene.
  const testing::TempDir dir;
  ASSERT_EQ(testing::RunCli({"bake", "--viewer", testing::SourcePath("examples/still_viewer.csv"),
                             "--model", "natural", "--duration", "20", "--fps", "60", "--out",
                             dir.Path("alice.json")})
                .exit_code,
            0);
  dir.Write("scene.json", R"({"format": "gazebake-scene", "version": 1, "targets": [
      {"id": "alice", "kind": "person", "bake": "alice.json", "position": [0, 0, 1.5],
       "rotation": [0, 1, 0, 0]}]})");
  const auto scene = io::LoadScene(dir.Path("scene.json"), DefaultFaceLayout());
  ASSERT_TRUE(scene.ok()) << scene.status().message();
  const auto alice = io::LoadTrack(dir.Path("alice.json"));
  ASSERT_TRUE(alice.ok());
  const RawTrajectory& eyes = scene.value().trajectories[0];
  ASSERT_EQ(eyes.keyframes.size(), alice.value().track.frames.size());
  for (size_t i = 0; i < eyes.keyframes.size(); i += 97) {
    const ViewerKeyframe& key = eyes.keyframes[i];
    // Her eyes: 1.60 m up, 7 cm before her head's pivot, turned with her head.
    EXPECT_NEAR(key.position.y(), 1.6, 0.05) << "t " << key.t;
    EXPECT_NEAR((key.position - Vec3(0, 1.6, 1.43)).norm(), 0.0, 0.06) << "t " << key.t;
    // She looks where her track says: her head's yaw, toward Bob (-Z) at rest.
    const Vec3 forward = key.rotation * -Vec3::UnitZ();
    const double yaw = RadToDeg(std::atan2(-forward.x(), -forward.z()));
    EXPECT_NEAR(yaw, alice.value().track.frames.head_yaw_deg[i], 0.01) << "t " << key.t;
  }
  const auto bob = testing::RunCli({"bake", "--scene", dir.Path("scene.json"), "--model",
                                    "attentive", "--out", dir.Path("bob.json")});
  ASSERT_EQ(bob.exit_code, 0) << bob.err;
}

}  // namespace
}  // namespace gazebake

namespace gazebake {
namespace {

// The definition, utterance by utterance, that the timeline answers in O(log n).
bool CharacterSpeaksByDefinition(const std::vector<Utterance>& c, double t) {
  for (const Utterance& u : c) {
    if (u.speaker == kCharacterSpeaks && u.t0 <= t && t < u.t1) return true;
  }
  return false;
}
int HeardByDefinition(const std::vector<Utterance>& c, double t, double latency) {
  int heard = -1;
  for (const Utterance& u : c) {  // in order of t0: the last under way started last
    if (u.speaker != kCharacterSpeaks && u.t0 + latency <= t && t < u.t1) heard = u.speaker;
  }
  return heard;
}

TEST(ConversationTimeline, AnswersAsTheDefinitionDoesForOverlappingUtterances) {
  Rng rng(3, RandomStream::kAttention);
  for (int trial = 0; trial < 20; ++trial) {
    std::vector<Utterance> conversation;
    double t = 0.0;
    for (int i = 0; i < 40; ++i) {
      t += rng.Uniform(0.0, 3.0);  // often before the previous one ends: overlaps
      // Whole tenths, so that starts, ends and latencies coincide at times.
      const double t0 = std::round(t * 10.0) / 10.0;
      const double t1 = t0 + std::round(rng.Uniform(0.1, 8.0) * 10.0) / 10.0;
      conversation.push_back({static_cast<int>(rng.Uniform(0.0, 4.0)) - 1, t0, t1});
    }
    for (const double latency : {0.0, 0.3, 1.0}) {
      const ConversationTimeline timeline(conversation, latency);
      for (double q = -1.0; q < t + 10.0; q += 0.05) {
        const double at = std::round(q * 100.0) / 100.0;
        ASSERT_EQ(timeline.CharacterSpeaks(at), CharacterSpeaksByDefinition(conversation, at))
            << "trial " << trial << " t " << at;
        ASSERT_EQ(timeline.Heard(at), HeardByDefinition(conversation, at, latency))
            << "trial " << trial << " latency " << latency << " t " << at;
      }
    }
  }
}

TEST(ConversationTimeline, AHundredThousandUtterancesAnswerAsTheirPattern) {
  // Ann and the character take turns of 0.5 s (times in binary fractions, so
  // every boundary is exact); she is heard 0.25 s into each of hers.
  std::vector<Utterance> conversation;
  for (int i = 0; i < 100000; ++i) {
    conversation.push_back({i % 2 == 0 ? 0 : kCharacterSpeaks, i * 0.5, i * 0.5 + 0.5});
  }
  const ConversationTimeline timeline(conversation, 0.25);
  int heard = 0, speaking = 0;
  for (int k = 0; k < 400000; ++k) {
    heard += timeline.Heard(k * 0.125) == 0;
    speaking += timeline.CharacterSpeaks(k * 0.125);
  }
  EXPECT_EQ(heard, 2 * 50000);     // at 0.25 and 0.375 s into each of hers
  EXPECT_EQ(speaking, 4 * 50000);  // every query in each of its own
}

}  // namespace
}  // namespace gazebake
