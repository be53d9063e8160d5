// VRM Animation (.vrma) played where avatar runtimes play it: three.js with
// three-vrm and three-vrm-animation (npm, pinned by tests/vrm_runtime's
// lockfile), in Node, through three-vrm's default loop (mixer.update, then
// vrm.update). tests/vrm_runtime/play.mjs reports what the avatar does; the
// assertions are here.
//
// Two avatars: three-vrm's cube (../shared/data), whose lookAt range maps
// turn a 90° gaze into a 10° eye turn, and one the test makes from it
// (make_avatar.mjs) with other proportions, a rest rotation on every bone
// and linear range maps.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "gazebake/blink.h"
#include "gazebake/face_layout.h"
#include "gazebake/model.h"
#include "gazebake/trajectory.h"
#include "gazebake_io/track_io.h"
#include "test_support.h"

namespace gazebake {
namespace {

using testing::CliResult;
using testing::ReadFile;
using testing::RunCli;
using testing::RunShell;
using testing::SourcePath;
using testing::TempDir;

const std::string kCube = SourcePath("../shared/data/three-vrm-cube/cube.gltf");

Vec3 ToVec3(const nlohmann::json& value) {
  return {value[0].get<double>(), value[1].get<double>(), value[2].get<double>()};
}

double Degrees(const Vec3& a, const Vec3& b) { return RadToDeg(AngleBetween(a, b)); }

// Everything the runtime is asked about, and what the bake says should be there.
struct Checks {
  std::vector<double> times;
  struct Fixation {
    double t;
    Vec3 target;  // the fixated face region, world
  };
  std::vector<Fixation> fixations;
  std::vector<double> blink_closed;  // the middle of each blink's closed phase
  std::vector<double> head_times;    // frame times, every 5th frame
  std::vector<Vec3> head_forward;    // the baked head's forward at those frames
};

Checks MakeChecks(const GazeTrack& track) {
  const ViewerTrajectory viewer(testing::Walkaround());
  const FaceLayout layout = DefaultFaceLayout();
  const BlinkModel blinks = PaperModel().blinks;
  Checks checks;
  for (const GazeEvent& event : track.events) {
    if (event.truncated) continue;
    if (event.type == EventType::kFixation && event.t1 - event.t0 > 0.1) {
      const double t = 0.5 * (event.t0 + event.t1);
      const ViewerPose pose = viewer.Sample(t);
      const Vec3 target =
          pose.position + pose.rotation * (layout.tracked_to_origin + layout.Offset(*event.region));
      checks.fixations.push_back({t, target});
      checks.times.push_back(t);
    }
    if (event.type == EventType::kBlink) {
      checks.blink_closed.push_back(event.t0 + blinks.close_s + 0.5 * blinks.closed_s);
      checks.times.push_back(checks.blink_closed.back());
    }
  }
  for (size_t i = 0; i < track.frames.size(); i += 5) {
    checks.head_times.push_back(track.frames.t[i]);
    checks.head_forward.push_back(YawPitchDirection(
        {DegToRad(track.frames.head_yaw_deg[i]), DegToRad(track.frames.head_pitch_deg[i])}));
    checks.times.push_back(track.frames.t[i]);
  }
  return checks;
}

struct Played {
  nlohmann::json report;
  std::map<double, const nlohmann::json*> at;  // sample by time
};

// Runs play.mjs; the report, or a failure with what Node printed.
::testing::AssertionResult Play(const std::string& vrm, const std::string& vrma,
                                const Checks& checks, const TempDir& dir, Played& played) {
  const std::string checks_path = dir.Path("checks.json");
  dir.Write("checks.json", nlohmann::json{{"times", checks.times}}.dump());
  const CliResult run = RunShell("node '" + SourcePath("tests/vrm_runtime/play.mjs") + "' --vrm '" +
                                 vrm + "' --vrma '" + vrma + "' --checks '" + checks_path + "'");
  if (run.exit_code != 0) {
    return ::testing::AssertionFailure() << "play.mjs exited " << run.exit_code << ":\n" << run.out;
  }
  // stderr is joined to stdout: the report is the last line.
  const size_t start = run.out.rfind("\n{");
  played.report = nlohmann::json::parse(run.out.substr(start == std::string::npos ? 0 : start + 1));
  for (const nlohmann::json& sample : played.report["samples"]) {
    played.at[sample["t"].get<double>()] = &sample;
  }
  return ::testing::AssertionSuccess();
}

const nlohmann::json& At(const Played& played, double t) { return *played.at.at(t); }

// A bone's rotation since rest, from its reported forward alone (the head has no roll in the
// model).
Vec3 Forward(const nlohmann::json& sample, const char* bone) {
  return ToVec3(sample[bone]["forward"]).normalized();
}

// The runtime's head follows the bake: at every 5th frame the head's world
// forward is the baked one (VRM 1.0 avatars face +Z, standing at the origin).
void ExpectHeadFollowsBake(const Played& played, const Checks& checks) {
  double worst = 0.0;
  double worst_t = 0.0;
  for (size_t i = 0; i < checks.head_times.size(); ++i) {
    const Vec3& baked = checks.head_forward[i];
    const double error = Degrees(Forward(At(played, checks.head_times[i]), "head"), baked);
    if (error > worst) std::tie(worst, worst_t) = std::pair(error, checks.head_times[i]);
  }
  EXPECT_LT(worst, 0.05) << "head off the baked rotation by " << worst
                         << " degrees at t=" << worst_t;
}

// The viewer walks behind: the head turns toward them.
void ExpectHeadTurnsBehind(const Played& played, const Checks& checks) {
  const ViewerTrajectory viewer(testing::Walkaround());
  double most_turned = 0.0;
  size_t behind = 0;
  for (double t : checks.head_times) {
    const Vec3 at = viewer.Sample(t).position;
    const double viewer_azimuth = RadToDeg(std::atan2(at.x(), at.z()));
    if (std::fabs(viewer_azimuth) < 100.0) continue;
    ++behind;
    const Vec3 head = Forward(At(played, t), "head");
    const double head_yaw = RadToDeg(std::atan2(head.x(), head.z()));
    // Same side as the viewer.
    most_turned = std::max(most_turned, std::copysign(1.0, viewer_azimuth) * head_yaw);
  }
  ASSERT_GT(behind, 10u) << "the walkaround never goes behind the character";
  EXPECT_GT(most_turned, 45.0) << "the head never turned toward the viewer behind it";
}

// Each blink's closed phase shows the blink expression at 1; fixations away
// from blinks show it at 0.
void ExpectBlinks(const Played& played, const Checks& checks) {
  ASSERT_FALSE(checks.blink_closed.empty());
  for (double t : checks.blink_closed) {
    EXPECT_GT(At(played, t)["blink"].get<double>(), 0.999) << "blink not closed at t=" << t;
  }
  for (const Checks::Fixation& fixation : checks.fixations) {
    const bool near_blink =
        std::any_of(checks.blink_closed.begin(), checks.blink_closed.end(),
                    [&](double closed) { return std::fabs(closed - fixation.t) < 0.3; });
    if (near_blink) continue;
    EXPECT_EQ(At(played, fixation.t)["blink"].get<double>(), 0.0) << "t=" << fixation.t;
  }
}

// The fixated region is within the 20° eye range from the lookAt origin (else
// the eyes are at the edge of their range, by the model, and the head catches up).
bool WithinEyeRange(const nlohmann::json& sample, const Vec3& target) {
  const Vec3 origin = ToVec3(sample["look_at_origin"]);
  return Degrees(Forward(sample, "head"), target - origin) < 19.5;
}

struct Aim {
  double worst_look_at = 0.0;  // vrm.lookAt's direction against the region
  double worst_eye = 0.0;      // each eye's forward against the region, from the lookAt origin
  double worst_eye_t = 0.0;
  size_t checked = 0;
};

Aim MeasureAim(const Played& played, const Checks& checks) {
  Aim aim;
  for (const Checks::Fixation& fixation : checks.fixations) {
    const nlohmann::json& sample = At(played, fixation.t);
    if (!WithinEyeRange(sample, fixation.target)) continue;
    const Vec3 wanted = fixation.target - ToVec3(sample["look_at_origin"]);
    ++aim.checked;
    aim.worst_look_at =
        std::max(aim.worst_look_at, Degrees(ToVec3(sample["look_at_direction"]), wanted));
    for (const char* eye : {"left_eye", "right_eye"}) {
      const double error = Degrees(Forward(sample, eye), wanted);
      if (error > aim.worst_eye)
        std::tie(aim.worst_eye, aim.worst_eye_t) = std::pair(error, fixation.t);
    }
  }
  return aim;
}

class VrmRuntime : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(
        std::filesystem::exists(SourcePath("tests/vrm_runtime/node_modules/@pixiv/three-vrm")))
        << "run tools/install-deps.sh --test (npm ci in tests/vrm_runtime)";
    const CliResult made = RunShell("node '" + SourcePath("tests/vrm_runtime/make_avatar.mjs") +
                                    "' '" + kCube + "' '" + dir_.Path("avatar") + "'");
    ASSERT_EQ(made.exit_code, 0) << made.out;
    second_ = dir_.Path("avatar/rotated_rest.gltf");
  }

  // Bakes `character` (empty: none) to a .vrma and a track of the same run.
  void Bake(const std::string& character, const std::string& name, GazeTrack& track,
            const std::string& model = "paper") {
    for (const char* extension : {".vrma", ".json"}) {
      std::vector<std::string> args = {"bake",   "--viewer", SourcePath("examples/walkaround.json"),
                                       "--seed", "7",        "--model",
                                       model,    "--out",    dir_.Path(name + extension)};
      if (!character.empty()) args.insert(args.end(), {"--character", character});
      const CliResult run = RunCli(args);
      ASSERT_EQ(run.exit_code, 0) << run.err;
    }
    auto loaded = io::LoadTrack(dir_.Path(name + ".json"));
    ASSERT_TRUE(loaded.ok()) << loaded.status().message();
    track = loaded.value().track;
    const std::string verdict = testing::Validate(dir_.Path(name + ".vrma"));
    EXPECT_EQ(verdict.rfind("errors=0 ", 0), 0u) << verdict;
  }

  TempDir dir_;
  std::string second_;
};

TEST_F(VrmRuntime, CubePlaysTheBakeThroughItsOwnLookAtRangeMaps) {
  GazeTrack track;
  ASSERT_NO_FATAL_FAILURE(Bake(kCube, "cube", track));
  const Checks checks = MakeChecks(track);
  Played played;
  ASSERT_TRUE(Play(kCube, dir_.Path("cube.vrma"), checks, dir_, played));
  EXPECT_TRUE(played.report["messages"].empty()) << played.report["messages"].dump();
  EXPECT_NEAR(played.report["duration"].get<double>(), track.frames.t.back(), 1e-4);
  ExpectHeadFollowsBake(played, checks);
  ExpectHeadTurnsBehind(played, checks);
  ExpectBlinks(played, checks);
  const Aim aim = MeasureAim(played, checks);
  EXPECT_GT(aim.checked, 40u);
  EXPECT_LT(aim.worst_look_at, 1.0) << "the lookAt direction misses the fixated region";
  // The cube's range maps (inputMaxValue 90, outputScale 10) turn its eyes by
  // a ninth of the lookAt angle, as its author chose: the eyes are where the
  // map puts them, relative to the head.
  double worst_map = 0.0;
  for (const Checks::Fixation& fixation : checks.fixations) {
    const nlohmann::json& sample = At(played, fixation.t);
    const Vec3 head = Forward(sample, "head");
    const Quat head_rotation = Quat::FromTwoVectors(Vec3::UnitZ(), head);
    const double yaw = sample["look_at_yaw"].get<double>() * 10.0 / 90.0;
    const double pitch = sample["look_at_pitch"].get<double>() * 10.0 / 90.0;
    // three-vrm's eye rotation: Euler YXZ (yaw about +Y, then pitch about +X, positive down).
    const Quat eye_in_head = Quat(Eigen::AngleAxisd(DegToRad(yaw), Vec3::UnitY())) *
                             Quat(Eigen::AngleAxisd(DegToRad(pitch), Vec3::UnitX()));
    // The model's head has no roll, so its rotation from +Z to its forward
    // differs from the real one by a roll about the forward only; compare
    // angles from the head forward instead of full directions.
    const Vec3 expected = eye_in_head * Vec3::UnitZ();
    const Vec3 eye = head_rotation.conjugate() * Forward(sample, "left_eye");
    worst_map = std::max(worst_map,
                         std::fabs(Degrees(eye, Vec3::UnitZ()) - Degrees(expected, Vec3::UnitZ())));
  }
  EXPECT_LT(worst_map, 0.1) << "the eyes are not where the cube's range maps put them";
}

TEST_F(VrmRuntime, RotatedRestAvatarLooksAtTheFixatedRegion) {
  GazeTrack track;
  ASSERT_NO_FATAL_FAILURE(Bake(second_, "second", track));
  const Checks checks = MakeChecks(track);
  Played played;
  ASSERT_TRUE(Play(second_, dir_.Path("second.vrma"), checks, dir_, played));
  EXPECT_TRUE(played.report["messages"].empty()) << played.report["messages"].dump();
  ExpectHeadFollowsBake(played, checks);
  ExpectHeadTurnsBehind(played, checks);
  ExpectBlinks(played, checks);
  const Aim aim = MeasureAim(played, checks);
  EXPECT_GT(aim.checked, 40u);
  EXPECT_LT(aim.worst_look_at, 1.0);
  // Linear range maps: each eye's forward is the gaze from between the eyes.
  EXPECT_LT(aim.worst_eye, 1.0) << "at t=" << aim.worst_eye_t;
  std::printf("rotated-rest avatar: %zu fixations, lookAt worst %.3f deg, eyes worst %.3f deg\n",
              aim.checked, aim.worst_look_at, aim.worst_eye);
}

// A .vrma is for any avatar: the cube's bake on the other avatar turns its
// head the same way and gives its lookAt the same angles.
TEST_F(VrmRuntime, OneTakeRetargetsOntoAnotherAvatar) {
  GazeTrack track;
  ASSERT_NO_FATAL_FAILURE(Bake(kCube, "cube", track));
  const Checks checks = MakeChecks(track);
  Played on_cube;
  Played on_second;
  ASSERT_TRUE(Play(kCube, dir_.Path("cube.vrma"), checks, dir_, on_cube));
  ASSERT_TRUE(Play(second_, dir_.Path("cube.vrma"), checks, dir_, on_second));
  ExpectHeadFollowsBake(on_second, checks);
  double worst = 0.0;
  for (double t : checks.times) {
    for (const char* angle : {"look_at_yaw", "look_at_pitch"}) {
      worst = std::max(worst, std::fabs(At(on_cube, t)[angle].get<double>() -
                                        At(on_second, t)[angle].get<double>()));
    }
  }
  EXPECT_LT(worst, 1e-3) << "lookAt angles differ between avatars by " << worst << " degrees";
}

// The natural preset's take: its chest turn, neck and head play in three-vrm
// as the bake's head rotation (the torso carries the head past the neck's
// 76.4° when the viewer is behind), and its lids are lookUp/lookDown tracks.
TEST_F(VrmRuntime, NaturalTakeTurnsTheChestAndTheHeadFollowsTheBake) {
  GazeTrack track;
  ASSERT_NO_FATAL_FAILURE(Bake("", "natural", track, "natural"));
  ASSERT_FALSE(track.frames.torso_yaw_deg.empty());
  const Checks checks = MakeChecks(track);
  Played played;
  ASSERT_TRUE(Play(second_, dir_.Path("natural.vrma"), checks, dir_, played));
  EXPECT_TRUE(played.report["messages"].empty()) << played.report["messages"].dump();
  ExpectHeadFollowsBake(played, checks);
  double most_turned = 0.0;
  for (double t : checks.head_times) {
    const Vec3 head = Forward(At(played, t), "head");
    most_turned = std::max(most_turned, std::fabs(RadToDeg(std::atan2(head.x(), head.z()))));
  }
  EXPECT_GT(most_turned, 90.0);
  // The take's JSON chunk (a GLB: 12-byte header, then the chunk's length and type).
  const std::string glb = testing::ReadFile(dir_.Path("natural.vrma"));
  ASSERT_GT(glb.size(), 20u);
  uint32_t json_length = 0;
  std::memcpy(&json_length, glb.data() + 12, 4);
  const nlohmann::json take = nlohmann::json::parse(glb.substr(20, json_length));
  const nlohmann::json& expressions =
      take["extensions"]["VRMC_vrm_animation"]["expressions"]["preset"];
  EXPECT_TRUE(expressions.contains("lookUp"));
  EXPECT_TRUE(expressions.contains("lookDown"));
  std::printf("natural take: head turned up to %.1f deg from the body's forward\n", most_turned);
}

// Without a character the take is for a default humanoid; it still plays.
TEST_F(VrmRuntime, DefaultHumanoidTakePlaysOnAnAvatar) {
  GazeTrack track;
  ASSERT_NO_FATAL_FAILURE(Bake("", "default", track));
  const Checks checks = MakeChecks(track);
  Played played;
  ASSERT_TRUE(Play(second_, dir_.Path("default.vrma"), checks, dir_, played));
  EXPECT_TRUE(played.report["messages"].empty()) << played.report["messages"].dump();
  ExpectHeadFollowsBake(played, checks);
  ExpectBlinks(played, checks);
}

}  // namespace
}  // namespace gazebake
