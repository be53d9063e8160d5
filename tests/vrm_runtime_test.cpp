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

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <map>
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
  std::vector<Quat> head_rotation;   // the baked head's rotation (from rest, body frame) there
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
    checks.head_rotation.push_back(track.frames.head_rotation[i]);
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

// A bone's forward: the avatar's forward turned by the bone's rotation since rest.
Vec3 Forward(const nlohmann::json& sample, const char* bone) {
  return ToVec3(sample[bone]["forward"]).normalized();
}

// A bone's rotation since rest as the runtime reports it, in the frame of an
// avatar facing +Z (the bake's character frame).
Quat Rotation(const nlohmann::json& sample, const char* bone) {
  const nlohmann::json& q = sample[bone]["rotation"];
  return Quat(q[3].get<double>(), q[0].get<double>(), q[1].get<double>(), q[2].get<double>());
}

double QuatDegrees(const Quat& a, const Quat& b) { return RadToDeg(a.angularDistance(b)); }

// The runtime's head follows the bake: at every 5th frame the head's rotation
// since rest is the baked one, roll included (VRM avatars stand at the origin).
// The bound, 0.05°, is the take's key reduction (--max-error-deg 0.05); the
// negative control: the same comparison against the bake turned by a 0.2° roll
// about the head's forward must fail it.
void ExpectHeadFollowsBake(const Played& played, const Checks& checks) {
  double worst = 0.0, worst_t = 0.0, best_rolled = 180.0;
  const Quat roll(Eigen::AngleAxisd(DegToRad(0.2), Vec3::UnitZ()));
  for (size_t i = 0; i < checks.head_times.size(); ++i) {
    const Quat played_head = Rotation(At(played, checks.head_times[i]), "head");
    const double error = QuatDegrees(played_head, checks.head_rotation[i]);
    if (error > worst) std::tie(worst, worst_t) = std::pair(error, checks.head_times[i]);
    best_rolled = std::min(best_rolled, QuatDegrees(played_head, checks.head_rotation[i] * roll));
  }
  EXPECT_LT(worst, 0.05) << "head off the baked rotation by " << worst
                         << " degrees at t=" << worst_t;
  EXPECT_GT(best_rolled, 0.05) << "the comparison does not see a 0.2 degree roll";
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
  // (The cube's lookAt origin is 1 cm in front of its eye bones: its take is
  // aimed from the eye bones, as its track is, for the head to be compared
  // with the track's. FarLookAtOriginAimsTheTakeFromThatOrigin tests the aim.)
  void Bake(const std::string& character, const std::string& name, GazeTrack& track,
            const std::string& model = "paper") {
    const std::vector<std::string> aim = character == kCube
                                             ? std::vector<std::string>{"--vrma-aim", "eyes"}
                                             : std::vector<std::string>{};
    for (const char* extension : {".vrma", ".json"}) {
      std::vector<std::string> args = {"bake",   "--viewer", SourcePath("examples/walkaround.json"),
                                       "--seed", "7",        "--model",
                                       model,    "--out",    dir_.Path(name + extension)};
      if (!character.empty()) args.insert(args.end(), {"--character", character});
      args.insert(args.end(), aim.begin(), aim.end());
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
    const Quat head_rotation = Rotation(sample, "head");
    const double yaw = sample["look_at_yaw"].get<double>() * 10.0 / 90.0;
    const double pitch = sample["look_at_pitch"].get<double>() * 10.0 / 90.0;
    // three-vrm's eye rotation: Euler YXZ (yaw about +Y, then pitch about +X, positive down).
    const Quat eye_in_head = Quat(Eigen::AngleAxisd(DegToRad(yaw), Vec3::UnitY())) *
                             Quat(Eigen::AngleAxisd(DegToRad(pitch), Vec3::UnitX()));
    // The eye's direction in the head's frame, the head's full rotation (roll
    // included) taken out.
    const Vec3 expected = eye_in_head * Vec3::UnitZ();
    const Vec3 eye = head_rotation.conjugate() * Forward(sample, "left_eye");
    worst_map = std::max(worst_map, Degrees(eye, expected));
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

// An avatar whose lookAt origin stands 12 cm from its eye bones (its author's
// offsetFromHeadBone moved up): a .vrma aims from that origin, as three-vrm
// aims, so the runtime's lookAt looks at each fixated region from there. The
// negative control: the same take aimed from the eye bones (--vrma-aim eyes)
// misses by the parallax, about atan(0.12 / distance).
TEST_F(VrmRuntime, FarLookAtOriginAimsTheTakeFromThatOrigin) {
  nlohmann::json avatar = nlohmann::json::parse(testing::ReadFile(second_));
  // 12 cm up in the world (across the line of sight to a viewer at eye
  // height): the offset is in the head's space, turned by its rest rotation.
  const size_t head = avatar["extensions"]["VRMC_vrm"]["humanoid"]["humanBones"]["head"]["node"];
  const Quat head_world = testing::LoadCharacter(second_).nodes[head].rest_rotation;
  const Vec3 shift = head_world.conjugate() * Vec3(0.0, 0.12, 0.0);
  nlohmann::json& offset = avatar["extensions"]["VRMC_vrm"]["lookAt"]["offsetFromHeadBone"];
  for (int axis = 0; axis < 3; ++axis) offset[axis] = offset[axis].get<double>() + shift[axis];
  const std::string far = dir_.Path("avatar/far_origin.gltf");
  dir_.Write("avatar/far_origin.gltf", avatar.dump(1));
  const CliResult inspected = RunCli({"inspect", far});
  ASSERT_EQ(inspected.exit_code, 0) << inspected.err;
  EXPECT_NE(inspected.out.find("lookAt origin: ("), std::string::npos) << inspected.out;
  EXPECT_NE(inspected.out.find("12 cm from the eye bones' midpoint"), std::string::npos)
      << inspected.out;

  struct Measured {
    double median_look_at = 0.0;
    double median_eye = 0.0;
  };
  auto measure = [&](const std::string& name, const std::vector<std::string>& aim) {
    Measured measured;
    const std::string vrma = dir_.Path(name + ".vrma");
    const std::vector<std::string> bake = {
        "bake",   "--viewer",    SourcePath("examples/walkaround.json"),
        "--seed", "7",           "--model",
        "paper",  "--character", far};
    std::vector<std::string> take = bake;
    take.insert(take.end(), {"--out", vrma});
    take.insert(take.end(), aim.begin(), aim.end());
    const CliResult run = RunCli(take);
    EXPECT_EQ(run.exit_code, 0) << run.err;
    // (The aim is the .vrma's: the track of the same run aims from the eyes.)
    std::vector<std::string> track = bake;
    track.insert(track.end(), {"--out", dir_.Path(name + ".json")});
    EXPECT_EQ(RunCli(track).exit_code, 0);
    auto loaded = io::LoadTrack(dir_.Path(name + ".json"));
    EXPECT_TRUE(loaded.ok());
    if (!loaded.ok()) return measured;
    const Checks checks = MakeChecks(loaded.value().track);
    Played played;
    EXPECT_TRUE(Play(far, vrma, checks, dir_, played));
    std::vector<double> look_at, eye;
    for (const Checks::Fixation& fixation : checks.fixations) {
      const nlohmann::json& sample = At(played, fixation.t);
      if (!WithinEyeRange(sample, fixation.target)) continue;
      look_at.push_back(Degrees(ToVec3(sample["look_at_direction"]),
                                fixation.target - ToVec3(sample["look_at_origin"])));
      const Vec3 eyes =
          0.5 * (ToVec3(sample["left_eye"]["position"]) + ToVec3(sample["right_eye"]["position"]));
      eye.push_back(Degrees(ToVec3(sample["look_at_direction"]), fixation.target - eyes));
    }
    EXPECT_GT(look_at.size(), 40u);
    if (look_at.empty()) return measured;
    std::sort(look_at.begin(), look_at.end());
    std::sort(eye.begin(), eye.end());
    measured.median_look_at = look_at[look_at.size() / 2];
    measured.median_eye = eye[eye.size() / 2];
    std::printf(
        "far lookAt origin, %s: lookAt median %.3f deg from the origin, %.3f from the eyes\n",
        name.c_str(), measured.median_look_at, measured.median_eye);
    return measured;
  };
  const Measured from_origin = measure("from_origin", {});
  const Measured from_eyes = measure("from_eyes", {"--vrma-aim", "eyes"});
  // Keys within 0.05 deg for each of the head and the lookAt: 0.1 deg.
  // (Measured here: 0.013 deg from the origin, 6.0 deg for the control.)
  EXPECT_LT(from_origin.median_look_at, 0.1) << "the lookAt misses from its own origin";
  // The parallax of 12 cm at the walkaround's 1-3 m is 2.3-6.8 deg.
  EXPECT_GT(from_eyes.median_look_at, 2.0) << "the negative control does not miss";
  EXPECT_GT(from_origin.median_eye, 2.0) << "the eye bones do not see the parallax";
  EXPECT_LT(from_eyes.median_eye, 0.1) << "aimed from the eyes, the eyes' aim misses";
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
  const std::string glb = testing::ReadFile(dir_.Path("natural.vrma"));
  ASSERT_GT(glb.size(), 20u);
  const nlohmann::json take = nlohmann::json::parse(testing::SplitGlb(glb).json);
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

// A VRM 1.0 avatar we did not make whose lookAt is of type expression and
// which has no eye bones (vrm-specification's isBinary sample,
// tests/data/third_party): it bakes without a rig file, the eyes aiming from
// its lookAt origin, and three-vrm's lookAt lands on the fixated region.
TEST_F(VrmRuntime, ExpressionLookAtAvatarWithoutEyeBonesLooksAtTheFixatedRegion) {
  const std::string avatar = SourcePath("tests/data/third_party/expression_lookat_vrm1.vrm");
  GazeTrack track;
  ASSERT_NO_FATAL_FAILURE(Bake(avatar, "expression", track));
  const Checks checks = MakeChecks(track);
  Played played;
  ASSERT_TRUE(Play(avatar, dir_.Path("expression.vrma"), checks, dir_, played));
  ExpectHeadFollowsBake(played, checks);
  std::vector<double> errors;
  for (const Checks::Fixation& fixation : checks.fixations) {
    const nlohmann::json& sample = At(played, fixation.t);
    if (!WithinEyeRange(sample, fixation.target)) continue;
    errors.push_back(Degrees(ToVec3(sample["look_at_direction"]),
                             fixation.target - ToVec3(sample["look_at_origin"])));
  }
  ASSERT_GT(errors.size(), 40u);
  std::sort(errors.begin(), errors.end());
  const double median = errors[errors.size() / 2];
  EXPECT_LT(median, 3.0) << "the lookAt misses the fixated region";
  std::printf("expression lookAt avatar: %zu fixations, lookAt median %.3f deg, worst %.3f deg\n",
              errors.size(), median, errors.back());
  // Into its own container too: the validator adds nothing.
  const std::string out = dir_.Path("expression_out.vrm");
  const CliResult run = RunCli({"bake", "--viewer", SourcePath("examples/walkaround.json"),
                                "--character", avatar, "--out", out});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const std::string before = testing::Validate(avatar);
  const std::string after = testing::Validate(out);
  EXPECT_EQ(after.substr(0, after.find('\n')), before.substr(0, before.find('\n')));
}

// A GLB's JSON and BIN chunk.
struct GlbParts {
  nlohmann::json json;
  std::string bin;
};

GlbParts ReadGlbParts(const std::string& bytes) {
  testing::GlbSplit split = testing::SplitGlb(bytes);
  return {nlohmann::json::parse(split.json), std::move(split.bin)};
}

std::string GlbBytes(const GlbParts& parts) {
  std::string text = parts.json.dump();
  while (text.size() % 4 != 0) text.push_back(' ');
  std::string bin = parts.bin;
  while (bin.size() % 4 != 0) bin.push_back('\0');
  std::string out;
  auto u32 = [&](uint32_t v) { out.append(reinterpret_cast<const char*>(&v), 4); };
  u32(0x46546C67);
  u32(2);
  u32(uint32_t(12 + 8 + text.size() + 8 + bin.size()));
  u32(uint32_t(text.size()));
  u32(0x4E4F534A);
  out += text;
  u32(uint32_t(bin.size()));
  u32(0x004E4942);
  out += bin;
  return out;
}

// The look expressions' range maps the derived avatars carry (degrees, scale).
struct RangeMap {
  double input_max;
  double scale;
  double operator()(double deg) const { return scale * std::clamp(deg / input_max, 0.0, 1.0); }
};
constexpr RangeMap kHorizontal{30.0, 0.8};
constexpr RangeMap kUp{20.0, 0.6};
constexpr RangeMap kDown{25.0, 0.7};

// The Ready Player Me avatar made a VRM whose lookAt is of type expression
// (VRM 1.0) or BlendShape (VRM 0.x): its humanoid (no eye bones), its look
// expressions bound to its own ARKit shapes (lookLeft: eyeLookOutLeft and
// eyeLookInRight, ...), blink to eyeBlinkLeft/Right, and the range maps above.
// No public VRM 0.x avatar with a BlendShape lookAt was found to test on;
// this one is the avatar a VRoid or UniVRM user would make from it. A VRM 0.x
// avatar faces -Z: its root is turned half round.
std::string RpmAsExpressionVrm(bool vrm0) {
  GlbParts glb =
      ReadGlbParts(ReadFile(SourcePath("tests/data/third_party/rpm_avatar_arkit_meshopt.glb")));
  nlohmann::json& j = glb.json;
  auto node = [&](const std::string& name) {
    for (size_t i = 0; i < j["nodes"].size(); ++i) {
      if (j["nodes"][i].value("name", "") == name) return int(i);
    }
    throw std::runtime_error("no node " + name);
  };
  auto target = [&](const std::string& mesh_node, const std::string& name) {
    const nlohmann::json& names =
        j["meshes"][j["nodes"][node(mesh_node)]["mesh"].get<int>()]["extras"]["targetNames"];
    for (size_t i = 0; i < names.size(); ++i) {
      if (names[i] == name) return int(i);
    }
    throw std::runtime_error("no morph " + name);
  };
  const std::vector<std::pair<const char*, const char*>> bones = {{"hips", "Hips"},
                                                                  {"spine", "Spine"},
                                                                  {"chest", "Spine1"},
                                                                  {"upperChest", "Spine2"},
                                                                  {"neck", "Neck"},
                                                                  {"head", "Head"},
                                                                  {"leftUpperArm", "LeftArm"},
                                                                  {"leftLowerArm", "LeftForeArm"},
                                                                  {"leftHand", "LeftHand"},
                                                                  {"rightUpperArm", "RightArm"},
                                                                  {"rightLowerArm", "RightForeArm"},
                                                                  {"rightHand", "RightHand"},
                                                                  {"leftUpperLeg", "LeftUpLeg"},
                                                                  {"leftLowerLeg", "LeftLeg"},
                                                                  {"leftFoot", "LeftFoot"},
                                                                  {"rightUpperLeg", "RightUpLeg"},
                                                                  {"rightLowerLeg", "RightLeg"},
                                                                  {"rightFoot", "RightFoot"}};
  // Each look expression's shapes: on the face and on the eyeball it turns.
  const std::vector<std::pair<const char*, std::vector<std::pair<const char*, const char*>>>>
      looks = {{"lookLeft",
                {{"Wolf3D_Head", "eyeLookOutLeft"},
                 {"Wolf3D_Head", "eyeLookInRight"},
                 {"EyeLeft", "eyeLookOutLeft"},
                 {"EyeRight", "eyeLookInRight"}}},
               {"lookRight",
                {{"Wolf3D_Head", "eyeLookInLeft"},
                 {"Wolf3D_Head", "eyeLookOutRight"},
                 {"EyeLeft", "eyeLookInLeft"},
                 {"EyeRight", "eyeLookOutRight"}}},
               {"lookUp",
                {{"Wolf3D_Head", "eyeLookUpLeft"},
                 {"Wolf3D_Head", "eyeLookUpRight"},
                 {"EyeLeft", "eyeLookUpLeft"},
                 {"EyeRight", "eyeLookUpRight"}}},
               {"lookDown",
                {{"Wolf3D_Head", "eyeLookDownLeft"},
                 {"Wolf3D_Head", "eyeLookDownRight"},
                 {"EyeLeft", "eyeLookDownLeft"},
                 {"EyeRight", "eyeLookDownRight"}}},
               {"blink", {{"Wolf3D_Head", "eyeBlinkLeft"}, {"Wolf3D_Head", "eyeBlinkRight"}}}};
  if (!vrm0) {
    nlohmann::json human = nlohmann::json::object();
    for (const auto& [bone, name] : bones) human[bone] = {{"node", node(name)}};
    nlohmann::json presets = nlohmann::json::object();
    for (const auto& [preset, binds] : looks) {
      nlohmann::json list = nlohmann::json::array();
      for (const auto& [mesh_node, shape] : binds) {
        list.push_back(
            {{"node", node(mesh_node)}, {"index", target(mesh_node, shape)}, {"weight", 1.0}});
      }
      presets[preset] = {{"morphTargetBinds", list}};
    }
    auto map = [](const RangeMap& m) {
      return nlohmann::json{{"inputMaxValue", m.input_max}, {"outputScale", m.scale}};
    };
    j["extensionsUsed"].push_back("VRMC_vrm");
    j["extensions"]["VRMC_vrm"] = {{"specVersion", "1.0"},
                                   {"meta",
                                    {{"name", "rpm"},
                                     {"authors", {"Ready Player Me"}},
                                     {"licenseUrl", "https://vrm.dev/licenses/1.0/"},
                                     {"otherLicenseUrl", "https://opensource.org/licenses/MIT"}}},
                                   {"humanoid", {{"humanBones", human}}},
                                   {"lookAt",
                                    {{"type", "expression"},
                                     {"offsetFromHeadBone", {0.0, 0.06, 0.08}},
                                     {"rangeMapHorizontalInner", map(kHorizontal)},
                                     {"rangeMapHorizontalOuter", map(kHorizontal)},
                                     {"rangeMapVerticalUp", map(kUp)},
                                     {"rangeMapVerticalDown", map(kDown)}}},
                                   {"expressions", {{"preset", presets}}}};
  } else {
    nlohmann::json human = nlohmann::json::array();
    for (const auto& [bone, name] : bones) human.push_back({{"bone", bone}, {"node", node(name)}});
    nlohmann::json groups = nlohmann::json::array();
    for (const auto& [preset, binds] : looks) {
      nlohmann::json list = nlohmann::json::array();
      for (const auto& [mesh_node, shape] : binds) {
        list.push_back({{"mesh", j["nodes"][node(mesh_node)]["mesh"]},
                        {"index", target(mesh_node, shape)},
                        {"weight", 100}});
      }
      std::string lower = preset;
      std::transform(lower.begin(), lower.end(), lower.begin(), ::tolower);
      groups.push_back({{"name", preset}, {"presetName", lower}, {"binds", list}});
    }
    auto map = [](const RangeMap& m) {
      return nlohmann::json{
          {"curve", {0, 0, 0, 1, 1, 1, 1, 0}}, {"xRange", m.input_max}, {"yRange", m.scale}};
    };
    j["extensionsUsed"].push_back("VRM");
    j["extensions"]["VRM"] = {{"exporterVersion", "gazebake test"},
                              {"specVersion", "0.0"},
                              {"meta", {{"title", "rpm"}, {"author", "Ready Player Me"}}},
                              {"humanoid", {{"humanBones", human}}},
                              {"firstPerson",
                               {{"firstPersonBone", node("Head")},
                                {"firstPersonBoneOffset", {{"x", 0.0}, {"y", 0.06}, {"z", -0.08}}},
                                {"lookAtTypeName", "BlendShape"},
                                {"lookAtHorizontalInner", map(kHorizontal)},
                                {"lookAtHorizontalOuter", map(kHorizontal)},
                                {"lookAtVerticalUp", map(kUp)},
                                {"lookAtVerticalDown", map(kDown)}}},
                              {"blendShapeMaster", {{"blendShapeGroups", groups}}}};
    j["nodes"][node("Armature")]["rotation"] = {0.0, 1.0, 0.0, 0.0};
  }
  return GlbBytes(glb);
}

// The look expressions a lookAt of type expression sets from the cyclopean
// gaze (VRM 1.0 lookAt.md; three-vrm's VRMLookAtExpressionApplier), written out.
std::array<double, 4> LookExpressions(double yaw_deg, double pitch_deg) {
  return {kHorizontal(yaw_deg), kHorizontal(-yaw_deg), kUp(pitch_deg), kDown(-pitch_deg)};
}

// Runs play_gltf.mjs; the report, or a failure with what Node printed.// Runs play_gltf.mjs; the
// report, or a failure with what Node printed.
::testing::AssertionResult PlayGltf(const std::string& file, const nlohmann::json& checks,
                                    const TempDir& dir, nlohmann::json& report) {
  dir.Write("gltf_checks.json", checks.dump());
  const CliResult run =
      RunShell("node '" + SourcePath("tests/vrm_runtime/play_gltf.mjs") + "' --gltf '" + file +
               "' --checks '" + dir.Path("gltf_checks.json") + "'");
  if (run.exit_code != 0) {
    return ::testing::AssertionFailure() << "play_gltf.mjs exited " << run.exit_code << ":\n"
                                         << run.out;
  }
  const size_t start = run.out.rfind("\n{");
  report = nlohmann::json::parse(run.out.substr(start == std::string::npos ? 0 : start + 1));
  return ::testing::AssertionSuccess();
}

// An eye's yaw (+ toward the character's left) and pitch (+ up) in degrees
// from its rotation relative to the head (rest looking along +Z).
std::pair<double, double> YawPitchDeg(const Quat& rotation) {
  const Vec3 f = rotation * Vec3::UnitZ();
  return {RadToDeg(std::atan2(f.x(), f.z())),
          RadToDeg(std::atan2(f.y(), std::hypot(f.x(), f.z())))};
}

// A Ready Player Me avatar (its SDK's template, MIT; textures removed and
// meshopt-compressed with glTF-Transform: tests/data/third_party) with eye
// bones and ARKit's 52 shapes, played as a plain glTF in three.js: the eye
// bones look at the fixated region, the skin's eyeLook shapes follow each
// eye's angle (full at 45 degrees, the rule written out here), and the
// eyeballs' own eyeLook shapes stay at rest (the bones turn them).
TEST(GltfRuntime, ReadyPlayerMeAvatarEyesAndArkitShapesFollowTheBake) {
  const TempDir dir;
  const std::string avatar = SourcePath("tests/data/third_party/rpm_avatar_arkit_meshopt.glb");
  const std::string out = dir.Path("rpm.glb");
  const std::string track_path = dir.Path("rpm.json");
  for (const std::string& path : {out, track_path}) {
    const CliResult run = RunCli({"bake", "--viewer", SourcePath("examples/walkaround.json"),
                                  "--seed", "7", "--character", avatar, "--out", path});
    ASSERT_EQ(run.exit_code, 0) << run.err;
  }
  const std::string before = testing::Validate(avatar);
  const std::string after = testing::Validate(out);
  EXPECT_EQ(after.substr(0, after.find(" infos")), before.substr(0, before.find(" infos")));
  // Into a .vrma too (the humanoid found by name).
  const std::string take = dir.Path("rpm.vrma");
  const CliResult vrma = RunCli({"bake", "--viewer", SourcePath("examples/walkaround.json"),
                                 "--character", avatar, "--out", take});
  ASSERT_EQ(vrma.exit_code, 0) << vrma.err;
  EXPECT_EQ(testing::Validate(take).rfind("errors=0 warnings=0", 0), 0u);
  auto loaded = io::LoadTrack(track_path);
  ASSERT_TRUE(loaded.ok()) << loaded.status().message();
  const GazeTrack& track = loaded.value().track;
  const Checks checks = MakeChecks(track);

  const std::vector<std::string> shapes = {"eyeLookOutLeft",  "eyeLookInLeft",   "eyeLookUpLeft",
                                           "eyeLookDownLeft", "eyeLookOutRight", "eyeLookInRight",
                                           "eyeLookUpRight",  "eyeLookDownRight"};
  nlohmann::json request = {{"clip", "gaze"},
                            {"times", checks.times},
                            {"nodes", {"LeftEye", "RightEye", "Head"}},
                            {"morphs", nlohmann::json::array()}};
  for (const std::string& shape : shapes) {
    request["morphs"].push_back({{"node", "Wolf3D_Head"}, {"target", shape}});
  }
  request["morphs"].push_back({{"node", "EyeLeft"}, {"target", "eyeLookOutLeft"}});
  nlohmann::json report;
  ASSERT_TRUE(PlayGltf(out, request, dir, report));
  std::map<double, const nlohmann::json*> at;
  for (const nlohmann::json& sample : report["samples"]) at[sample["t"].get<double>()] = &sample;

  // The shapes at every 5th frame against the rule applied to the track's eyes.
  double worst = 0.0;
  double worst_t = 0.0;
  double most = 0.0;
  for (size_t i = 0; i < track.frames.size(); i += 5) {
    const nlohmann::json& sample = *at.at(track.frames.t[i]);
    const auto [left_yaw, left_pitch] = YawPitchDeg(track.frames.left_eye_rotation[i]);
    const auto [right_yaw, right_pitch] = YawPitchDeg(track.frames.right_eye_rotation[i]);
    auto full_at_45 = [](double deg) { return std::clamp(deg / 45.0, 0.0, 1.0); };
    const double expected[8] = {full_at_45(left_yaw),    full_at_45(-left_yaw),
                                full_at_45(left_pitch),  full_at_45(-left_pitch),
                                full_at_45(-right_yaw),  full_at_45(right_yaw),
                                full_at_45(right_pitch), full_at_45(-right_pitch)};
    for (size_t k = 0; k < 8; ++k) {
      const double error = std::fabs(sample["morphs"][k].get<double>() - expected[k]);
      if (error > worst) std::tie(worst, worst_t) = std::pair(error, track.frames.t[i]);
      most = std::max(most, expected[k]);
    }
    EXPECT_EQ(sample["morphs"][8].get<double>(), 0.0) << "the eyeball's own shape moved";
  }
  EXPECT_GT(most, 0.3) << "the eyes never turned far enough to test the shapes";
  EXPECT_LT(worst, 0.01) << "an eye shape is off the rule by " << worst << " at t=" << worst_t;

  // The eye bones on the fixated region (where it is within the eyes' range).
  std::vector<double> errors;
  for (const Checks::Fixation& fixation : checks.fixations) {
    const nlohmann::json& sample = *at.at(fixation.t);
    const nlohmann::json& head = sample["nodes"]["Head"]["since_rest"];
    const Quat head_since(head[3].get<double>(), head[0].get<double>(), head[1].get<double>(),
                          head[2].get<double>());
    for (const char* eye : {"LeftEye", "RightEye"}) {
      const nlohmann::json& q = sample["nodes"][eye]["since_rest"];
      const Quat since(q[3].get<double>(), q[0].get<double>(), q[1].get<double>(),
                       q[2].get<double>());
      const Vec3 position = ToVec3(sample["nodes"][eye]["position"]);
      if (Degrees(head_since * Vec3::UnitZ(), fixation.target - position) > 19.5) continue;
      errors.push_back(Degrees(since * Vec3::UnitZ(), fixation.target - position));
    }
  }
  ASSERT_GT(errors.size(), 40u);
  std::sort(errors.begin(), errors.end());
  EXPECT_LT(errors[errors.size() / 2], 3.0) << "the eyes miss the fixated region";
  std::printf(
      "Ready Player Me avatar: eyes median %.3f deg (p95 %.3f) from the region; shapes "
      "worst %.4f off the rule (at t=%.3f s)\n",
      errors[errors.size() / 2], errors[errors.size() * 95 / 100], worst, worst_t);
}

// The same avatar without eye bones (renamed: a face rig with ARKit shapes
// alone, as Live Link Face drives one): the shapes carry the eyes, the
// eyeballs' own included, each eye's by the rule, full at 45 degrees.
TEST(GltfRuntime, ArkitShapesAloneCarryTheEyes) {
  const TempDir dir;
  GlbParts glb =
      ReadGlbParts(ReadFile(SourcePath("tests/data/third_party/rpm_avatar_arkit_meshopt.glb")));
  for (nlohmann::json& node : glb.json["nodes"]) {
    if (node.value("name", "") == "LeftEye") node["name"] = "LeftEyeSocket";
    if (node.value("name", "") == "RightEye") node["name"] = "RightEyeSocket";
  }
  dir.Write("face.glb", GlbBytes(glb));
  const std::string inspect = RunCli({"inspect", dir.Path("face.glb")}).out;
  EXPECT_NE(inspect.find("left eye: no node: moved by shapes"), std::string::npos) << inspect;
  for (const char* out : {"face_out.glb", "face.json"}) {
    const CliResult run =
        RunCli({"bake", "--viewer", SourcePath("examples/walkaround.json"), "--seed", "7",
                "--character", dir.Path("face.glb"), "--out", dir.Path(out)});
    ASSERT_EQ(run.exit_code, 0) << run.err;
  }
  auto loaded = io::LoadTrack(dir.Path("face.json"));
  ASSERT_TRUE(loaded.ok()) << loaded.status().message();
  const GazeTrack& track = loaded.value().track;
  nlohmann::json request = {{"clip", "gaze"},
                            {"times", nlohmann::json::array()},
                            {"nodes", {"Head"}},
                            {"morphs",
                             {{{"node", "EyeLeft"}, {"target", "eyeLookOutLeft"}},
                              {{"node", "EyeLeft"}, {"target", "eyeLookInLeft"}},
                              {{"node", "EyeRight"}, {"target", "eyeLookUpRight"}},
                              {{"node", "EyeRight"}, {"target", "eyeLookDownRight"}}}}};
  for (size_t i = 0; i < track.frames.size(); i += 5) request["times"].push_back(track.frames.t[i]);
  nlohmann::json report;
  ASSERT_TRUE(PlayGltf(dir.Path("face_out.glb"), request, dir, report));
  double worst = 0.0;
  double most = 0.0;
  for (size_t k = 0; k < report["samples"].size(); ++k) {
    const size_t i = k * 5;
    const auto [left_yaw, left_pitch] = YawPitchDeg(track.frames.left_eye_rotation[i]);
    const auto [right_yaw, right_pitch] = YawPitchDeg(track.frames.right_eye_rotation[i]);
    auto full_at_45 = [](double deg) { return std::clamp(deg / 45.0, 0.0, 1.0); };
    const double expected[4] = {full_at_45(left_yaw), full_at_45(-left_yaw),
                                full_at_45(right_pitch), full_at_45(-right_pitch)};
    for (size_t m = 0; m < 4; ++m) {
      worst =
          std::max(worst, std::fabs(report["samples"][k]["morphs"][m].get<double>() - expected[m]));
      most = std::max(most, expected[m]);
    }
  }
  EXPECT_GT(most, 0.3);
  EXPECT_LT(worst, 0.01) << "an eyeball's shape is off the rule";
}

// Both derived avatars: into a .vrma played by three-vrm, the lookAt lands on
// the fixated region and the look expressions three-vrm sets are the range
// maps of the baked gaze; into their own container (.vrm) played as a plain
// glTF, the baked morph weights are the same range maps; the eye bones stay
// at rest (the lookAt moves the eyes by shapes).
void ExpectExpressionLookAtAvatarFollowsTheRangeMaps(bool vrm0) {
  const TempDir dir;
  dir.Write("avatar.vrm", RpmAsExpressionVrm(vrm0));
  const std::string avatar = dir.Path("avatar.vrm");
  const std::string inspect = RunCli({"inspect", avatar}).out;
  EXPECT_NE(inspect.find("are not animated"), std::string::npos) << inspect;
  for (const char* out : {"take.vrma", "take.json", "baked.vrm"}) {
    const CliResult run = RunCli({"bake", "--viewer", SourcePath("examples/walkaround.json"),
                                  "--seed", "7", "--character", avatar, "--out", dir.Path(out)});
    ASSERT_EQ(run.exit_code, 0) << run.err;
  }
  const std::string before = testing::Validate(avatar);
  const std::string after = testing::Validate(dir.Path("baked.vrm"));
  EXPECT_EQ(after.substr(0, after.find(" infos")), before.substr(0, before.find(" infos")));
  auto loaded = io::LoadTrack(dir.Path("take.json"));
  ASSERT_TRUE(loaded.ok()) << loaded.status().message();
  const GazeTrack& track = loaded.value().track;
  const Checks checks = MakeChecks(track);

  Played played;
  ASSERT_TRUE(Play(avatar, dir.Path("take.vrma"), checks, dir, played));
  std::vector<double> aim;
  for (const Checks::Fixation& fixation : checks.fixations) {
    const nlohmann::json& sample = At(played, fixation.t);
    if (!WithinEyeRange(sample, fixation.target)) continue;
    aim.push_back(Degrees(ToVec3(sample["look_at_direction"]),
                          fixation.target - ToVec3(sample["look_at_origin"])));
  }
  // (The walkaround circles a character facing +Z; a VRM 0.x one faces -Z, so
  // fewer of its fixations are within the eyes' range.)
  ASSERT_GT(aim.size(), vrm0 ? 10u : 40u);
  std::sort(aim.begin(), aim.end());
  EXPECT_LT(aim[aim.size() / 2], 3.0) << "the lookAt misses the fixated region";
  double worst_runtime = 0.0;
  for (size_t i = 0; i < track.frames.size(); i += 5) {
    const nlohmann::json& look = At(played, track.frames.t[i])["look"];
    const std::array<double, 4> expected =
        LookExpressions(track.frames.eye_yaw_deg[i], track.frames.eye_pitch_deg[i]);
    const char* names[4] = {"lookLeft", "lookRight", "lookUp", "lookDown"};
    for (size_t k = 0; k < 4; ++k) {
      worst_runtime =
          std::max(worst_runtime, std::fabs(look[names[k]].get<double>() - expected[k]));
    }
  }
  EXPECT_LT(worst_runtime, 0.01) << "three-vrm's look expressions are off the range maps";

  // The .vrm's own animation: each face shape is its one look expression's weight.
  nlohmann::json request = {{"clip", "gaze"},
                            {"times", nlohmann::json::array()},
                            {"nodes", {"LeftEye", "Head"}},
                            {"morphs",
                             {{{"node", "Wolf3D_Head"}, {"target", "eyeLookOutLeft"}},
                              {{"node", "Wolf3D_Head"}, {"target", "eyeLookOutRight"}},
                              {{"node", "Wolf3D_Head"}, {"target", "eyeLookUpLeft"}},
                              {{"node", "Wolf3D_Head"}, {"target", "eyeLookDownLeft"}}}}};
  for (size_t i = 0; i < track.frames.size(); i += 5) request["times"].push_back(track.frames.t[i]);
  nlohmann::json report;
  ASSERT_TRUE(PlayGltf(dir.Path("baked.vrm"), request, dir, report));
  double worst_baked = 0.0;
  double most = 0.0;
  for (size_t k = 0; k < report["samples"].size(); ++k) {
    const nlohmann::json& sample = report["samples"][k];
    const size_t i = k * 5;
    const std::array<double, 4> expected =
        LookExpressions(track.frames.eye_yaw_deg[i], track.frames.eye_pitch_deg[i]);
    for (size_t m = 0; m < 4; ++m) {
      worst_baked =
          std::max(worst_baked, std::fabs(sample["morphs"][m].get<double>() - expected[m]));
      most = std::max(most, expected[m]);
    }
    // The eye bone turns only with the head (its rotation since rest is the head's).
    auto since = [&](const char* name) {
      const nlohmann::json& q = sample["nodes"][name]["since_rest"];
      return Quat(q[3].get<double>(), q[0].get<double>(), q[1].get<double>(), q[2].get<double>());
    };
    EXPECT_LT(since("LeftEye").angularDistance(since("Head")), 1e-4) << "the eye bone moved";
  }
  EXPECT_GT(most, 0.2) << "the gaze never turned far enough to test the maps";
  EXPECT_LT(worst_baked, 0.01) << "the baked shapes are off the range maps";
  std::printf(
      "%s expression lookAt: lookAt median %.3f deg; three-vrm's expressions within %.4f, "
      "the baked shapes within %.4f of the range maps\n",
      vrm0 ? "VRM 0.x" : "VRM 1.0", aim[aim.size() / 2], worst_runtime, worst_baked);
}

TEST(GltfRuntime, Vrm1ExpressionLookAtAvatarFollowsItsRangeMaps) {
  ExpectExpressionLookAtAvatarFollowsTheRangeMaps(false);
}

TEST(GltfRuntime, Vrm0BlendShapeLookAtAvatarFollowsItsRangeMaps) {
  ExpectExpressionLookAtAvatarFollowsTheRangeMaps(true);
}

// A Mixamo-rigged figure without eyes (Ready Player Me's headwear sample,
// MIT; textures removed: tests/data/third_party), played as a plain glTF in
// three.js: it bakes without a rig file, its head carries the gaze, and the
// face (from the point 8 cm above and 7 cm in front of the head's pivot, as
// inspect states) points at the fixated region.
TEST(GltfRuntime, EyelessMixamoFiguresHeadLooksAtTheFixatedRegion) {
  const TempDir dir;
  const std::string figure = SourcePath("tests/data/third_party/rpm_headwear_mixamo_eyeless.glb");
  const std::string out = dir.Path("eyeless.glb");
  const std::string track_path = dir.Path("eyeless.json");
  for (const std::string& path : {out, track_path, dir.Path("eyeless.vrma")}) {
    const CliResult run = RunCli({"bake", "--viewer", SourcePath("examples/walkaround.json"),
                                  "--seed", "7", "--character", figure, "--out", path});
    ASSERT_EQ(run.exit_code, 0) << run.err;
  }
  const std::string before = testing::Validate(figure);
  const std::string after = testing::Validate(out);
  EXPECT_EQ(after.substr(0, after.find(" infos")), before.substr(0, before.find(" infos")));
  EXPECT_EQ(testing::Validate(dir.Path("eyeless.vrma")).rfind("errors=0 warnings=0", 0), 0u);
  EXPECT_NE(ReadFile(track_path).find("\"head_carries_gaze\": true"), std::string::npos);
  auto loaded = io::LoadTrack(track_path);
  ASSERT_TRUE(loaded.ok()) << loaded.status().message();
  const Checks checks = MakeChecks(loaded.value().track);
  nlohmann::json request = {{"clip", "gaze"},
                            {"times", checks.times},
                            {"nodes", {"mixamorig:Head"}},
                            {"morphs", nlohmann::json::array()}};
  nlohmann::json report;
  ASSERT_TRUE(PlayGltf(out, request, dir, report));
  std::map<double, const nlohmann::json*> at;
  for (const nlohmann::json& sample : report["samples"]) at[sample["t"].get<double>()] = &sample;
  const Vec3 face_from_head(0.0, 0.08, 0.07);  // the figure faces +Z at rest
  std::vector<double> errors;
  for (const Checks::Fixation& fixation : checks.fixations) {
    const nlohmann::json& head = (*at.at(fixation.t))["nodes"]["mixamorig:Head"];
    const nlohmann::json& q = head["since_rest"];
    const Quat since(q[3].get<double>(), q[0].get<double>(), q[1].get<double>(),
                     q[2].get<double>());
    const Vec3 face = ToVec3(head["position"]) + since * face_from_head;
    errors.push_back(Degrees(since * Vec3::UnitZ(), fixation.target - face));
  }
  ASSERT_GT(errors.size(), 40u);
  std::sort(errors.begin(), errors.end());
  EXPECT_LT(errors[errors.size() / 2], 3.0) << "the face misses the fixated region";
  std::printf("eyeless figure: %zu fixations, face median %.3f deg (p90 %.3f) from the region\n",
              errors.size(), errors[errors.size() / 2], errors[errors.size() * 9 / 10]);
}

}  // namespace
}  // namespace gazebake
