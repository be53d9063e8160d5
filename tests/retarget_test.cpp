// Retargeting (core/retarget.h) and the bone rotations a track carries for a
// head file's bones: checked by forward kinematics of the chain, not by
// restating the formulas.
#include "gazebake/retarget.h"

#include <gtest/gtest.h>

#include <cmath>

#include "gazebake/model.h"
#include "gazebake_io/track_io.h"
#include "test_support.h"

namespace gazebake {
namespace {

using testing::Bake;
using testing::RunCli;
using testing::SourcePath;
using testing::TempDir;
using testing::Walkaround;

double AngleDeg(const Quat& a, const Quat& b) { return RadToDeg(a.angularDistance(b)); }

Quat Turn(double degrees, const Vec3& axis) {
  return Quat(Eigen::AngleAxisd(DegToRad(degrees), axis.normalized()));
}

// A chain as rigs have it: root (not driven) > neck > spacer (not driven) >
// head > left eye and right eye, every rest local rotation different; the
// body faces 30 degrees to the left.
struct Chain {
  Quat body = BodyRotation(Vec3(std::sin(DegToRad(30.0)), 0.0, std::cos(DegToRad(30.0))));
  Quat root = Turn(-90.0, Vec3::UnitX());
  Quat neck_local = Turn(12.0, Vec3(1, 0.2, 0));
  Quat spacer_local = Turn(-7.0, Vec3(0.3, 1, 0.1));
  Quat head_local = Turn(25.0, Vec3(0, 0.4, 1));
  Quat left_local = Turn(80.0, Vec3(1, 1, 0));
  Quat right_local = Turn(-40.0, Vec3(0, 1, 1));

  Quat NeckRest() const { return root * neck_local; }
  Quat SpacerRest() const { return NeckRest() * spacer_local; }
  Quat HeadRest() const { return SpacerRest() * head_local; }

  std::vector<RetargetJoint> Joints() const {
    auto joint = [&](RigPart part, const Quat& rest, const Quat& parent_rest, int ancestor) {
      RetargetJoint j;
      j.part = part;
      j.rest_world = rest;
      j.parent_rest_world = parent_rest;
      j.driven_ancestor = ancestor;
      return WithRestAxes(j, body);
    };
    return {joint(RigPart::kNeck, NeckRest(), root, -1),
            joint(RigPart::kHead, HeadRest(), SpacerRest(), 0),
            joint(RigPart::kLeftEye, HeadRest() * left_local, HeadRest(), 1),
            joint(RigPart::kRightEye, HeadRest() * right_local, HeadRest(), 1)};
  }
};

TEST(Retarget, ForwardKinematicsOfTheLocalRotationsGiveEveryPartItsGaze) {
  const GazeTrack track = Bake(PaperModel(), Walkaround(), 3, 10.0, 30.0);
  const Chain chain;
  const std::vector<RetargetJoint> joints = chain.Joints();
  const std::vector<RetargetedJoint> out = Retarget(joints, chain.body, track.frames, 0.3);
  ASSERT_EQ(out.size(), 4u);
  double worst_deg = 0.0;
  size_t worst_frame = 0;
  for (size_t i = 0; i < track.frames.size(); ++i) {
    // The chain posed: driven joints take their new local rotation, the rest keep theirs.
    const Quat neck = chain.root * out[0].local[i];
    const Quat head = neck * chain.spacer_local * out[1].local[i];
    const Quat left = head * out[2].local[i];
    const Quat right = head * out[3].local[i];
    const std::pair<Quat, RigPart> posed[] = {{neck, RigPart::kNeck},
                                              {head, RigPart::kHead},
                                              {left, RigPart::kLeftEye},
                                              {right, RigPart::kRightEye}};
    for (size_t k = 0; k < 4; ++k) {
      const auto& [world, part] = posed[k];
      EXPECT_LT(AngleDeg(world, out[k].world[i]), 1e-9) << "joint " << k << " frame " << i;
      // Where the joint's gaze axes point is where the bake asks that part to look.
      const Quat gaze = PartGazeOrientation(part, chain.body, track.frames, i, 0.3);
      const double look = RadToDeg(AngleBetween(world * joints[k].forward, gaze * Vec3::UnitZ()));
      const double up = RadToDeg(AngleBetween(world * joints[k].up, gaze * Vec3::UnitY()));
      if (std::max(look, up) > worst_deg) worst_deg = std::max(look, up), worst_frame = i;
    }
    if (i > 0) {
      for (size_t k = 0; k < 4; ++k) EXPECT_GE(out[k].local[i].dot(out[k].local[i - 1]), 0.0);
    }
  }
  EXPECT_LT(worst_deg, 1e-9) << "worst at frame " << worst_frame;
  // The bake moves: the test is not of a still pose.
  EXPECT_GT(AngleDeg(out[1].world.front(), out[1].world.back()), 5.0);
}

TEST(Retarget, RestRelativeRotationIsThePoseOnTopOfTheRestPose) {
  const GazeTrack track = Bake(PaperModel(), Walkaround(), 3, 10.0, 30.0);
  const Chain chain;
  const std::vector<RetargetJoint> joints = chain.Joints();
  const std::vector<RetargetedJoint> out = Retarget(joints, chain.body, track.frames, 0.3);
  for (size_t i = 0; i < track.frames.size(); i += 7) {
    // A Blender bone: parent's pose * (parent_rest^-1 * rest) * Q.
    const Quat neck = chain.root * (chain.root.conjugate() * joints[0].rest_world) *
                      RestRelativeRotation(joints[0], out[0].local[i]);
    EXPECT_LT(AngleDeg(neck, out[0].world[i]), 1e-9);
    const Quat head_parent = neck * chain.spacer_local;
    const Quat head = head_parent *
                      (joints[1].parent_rest_world.conjugate() * joints[1].rest_world) *
                      RestRelativeRotation(joints[1], out[1].local[i]);
    EXPECT_LT(AngleDeg(head, out[1].world[i]), 1e-9);
  }
}

// A head file with bones: the track gives each its rotation, which on a
// still-standing identity rig is the neck's share of the head's and the rest.
TEST(TrackBones, HeadFileBonesGetRotationsMatchingTheBake) {
  TempDir dir;
  dir.Write(
      "head.json",
      R"({"format":"gazebake-head","version":1,"head_pivot":[0,1.52,0],)"
      R"("left_eye":[0.032,1.6,0.07],"right_eye":[-0.032,1.6,0.07],)"
      R"("neck_pivot":[0,1.45,0],"neck_share":0.3,"bones":[)"
      R"({"name":"Neck","drives":"neck","rest_rotation":[0,0,0,1]},)"
      R"({"name":"Head","drives":"head","rest_rotation":[0,0,0,1],"driven_parent":"Neck",)"
      R"("world_rotation":true},)"
      R"({"name":"Eye.L","drives":"left_eye","rest_rotation":[0,0,0,1],"driven_parent":"Head"}]})");
  const std::string out = dir.Path("t.json");
  const auto result = RunCli({"bake", "--viewer", SourcePath("examples/walkaround.json"), "--head",
                              dir.Path("head.json"), "--seed", "3", "--duration", "10", "--model",
                              "paper", "--out", out});
  ASSERT_EQ(result.exit_code, 0) << result.err;
  Result<io::LoadedTrack> loaded = io::LoadTrack(out);
  ASSERT_TRUE(loaded.ok()) << loaded.status().message();
  const TrackFrames& f = loaded.value().track.frames;
  const std::vector<io::TrackBone>& bones = loaded.value().bones;
  ASSERT_EQ(bones.size(), 3u);
  EXPECT_EQ(bones[0].name, "Neck");
  EXPECT_EQ(bones[1].drives, RigPart::kHead);
  EXPECT_TRUE(bones[0].world_rotation.empty());
  ASSERT_EQ(bones[1].world_rotation.size(), f.size());
  double worst_deg = 0.0;
  for (size_t i = 0; i < f.size(); ++i) {
    const Quat neck = Quat::Identity().slerp(0.3, f.head_rotation[i]);
    worst_deg = std::max({worst_deg, AngleDeg(bones[0].rotation[i], neck),
                          AngleDeg(bones[1].rotation[i], neck.conjugate() * f.head_rotation[i]),
                          AngleDeg(bones[1].world_rotation[i], f.head_rotation[i]),
                          AngleDeg(bones[2].rotation[i], f.left_eye_rotation[i])});
  }
  EXPECT_LT(worst_deg, 1e-4);  // the track's 7 decimals
}

TEST(TrackBones, TracksWithoutBonesAreUnchanged) {
  TempDir dir;
  const std::string out = dir.Path("t.json");
  const auto result = RunCli({"bake", "--viewer", SourcePath("examples/walkaround.json"), "--seed",
                              "3", "--duration", "2", "--out", out});
  ASSERT_EQ(result.exit_code, 0) << result.err;
  EXPECT_EQ(testing::ReadFile(out).find("\"bones\""), std::string::npos);
  Result<io::LoadedTrack> loaded = io::LoadTrack(out);
  ASSERT_TRUE(loaded.ok());
  EXPECT_TRUE(loaded.value().bones.empty());
}

}  // namespace
}  // namespace gazebake

namespace gazebake {
namespace {

// A head without eyes carries the gaze: its rotation is the head's turn, then
// the cyclopean gaze relative to it; the eyes rest. (A break of the order, or
// of the pitch's sign, fails: the head's forward is checked against the gaze's.)
TEST(WithGazeOnHead, TheHeadPointsWhereTheEyesWouldLook) {
  TrackFrames frames;
  frames.t = {0.0};
  frames.head_rotation = {YawPitchRotation({DegToRad(30.0), DegToRad(-10.0)})};
  frames.eye_yaw_deg = {12.0};
  frames.eye_pitch_deg = {8.0};
  const Quat eye = YawPitchRotation({DegToRad(12.0), DegToRad(8.0)});
  frames.left_eye_rotation = frames.right_eye_rotation = {eye};
  const TrackFrames carried = WithGazeOnHead(frames);
  const Vec3 gaze = frames.head_rotation[0] * eye * Vec3::UnitZ();
  EXPECT_LT(RadToDeg(AngleBetween(carried.head_rotation[0] * Vec3::UnitZ(), gaze)), 1e-9);
  EXPECT_EQ(carried.left_eye_rotation[0].coeffs(), Quat::Identity().coeffs());
  EXPECT_EQ(carried.right_eye_rotation[0].coeffs(), Quat::Identity().coeffs());
  EXPECT_EQ(carried.eye_yaw_deg[0], 0.0);
  EXPECT_EQ(carried.eye_pitch_deg[0], 0.0);
  EXPECT_EQ(carried.t, frames.t);
}

}  // namespace
}  // namespace gazebake
