#include "gazebake/trajectory.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace gazebake {
namespace {

RawTrajectory TwoKeys(const Quat& a, const Quat& b) {
  RawTrajectory raw;
  raw.keyframes.push_back({0.0, Vec3(0, 0, 0), a});
  raw.keyframes.push_back({1.0, Vec3(2, 0, 0), b});
  return raw;
}

TEST(Trajectory, InterpolatesPositionLinearlyAndRotationBySlerp) {
  const Quat b(Eigen::AngleAxisd(DegToRad(90), Vec3::UnitY()));
  const ViewerTrajectory trajectory(TwoKeys(Quat::Identity(), b));
  const ViewerPose mid = trajectory.Sample(0.5);
  EXPECT_NEAR((mid.position - Vec3(1, 0, 0)).norm(), 0.0, 1e-12);
  EXPECT_NEAR(mid.rotation.angularDistance(Quat(Eigen::AngleAxisd(DegToRad(45), Vec3::UnitY()))),
              0.0, 1e-12);
  // Clamped outside the range.
  EXPECT_NEAR((trajectory.Sample(-1).position - Vec3(0, 0, 0)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((trajectory.Sample(5).position - Vec3(2, 0, 0)).norm(), 0.0, 1e-12);
}

TEST(Trajectory, SignFlippedQuaternionsTakeTheShortWay) {
  // Recorded data flips q and -q: the same orientation must not spin through 360 degrees.
  const Quat a(Eigen::AngleAxisd(DegToRad(10), Vec3::UnitY()));
  const Quat b(Eigen::AngleAxisd(DegToRad(20), Vec3::UnitY()));
  const Quat minus_b(-b.w(), -b.x(), -b.y(), -b.z());
  const ViewerTrajectory trajectory(TwoKeys(a, minus_b));
  const ViewerPose mid = trajectory.Sample(0.5);
  EXPECT_NEAR(mid.rotation.angularDistance(Quat(Eigen::AngleAxisd(DegToRad(15), Vec3::UnitY()))),
              0.0, 1e-9);
}

TEST(Trajectory, NormalisesRotations) {
  const ViewerTrajectory trajectory(TwoKeys(Quat(2, 0, 0, 0), Quat(0, 0, 0, 3)));
  EXPECT_NEAR(trajectory.Sample(0.3).rotation.norm(), 1.0, 1e-12);
}

TEST(Trajectory, CursorAgreesWithRandomAccess) {
  RawTrajectory raw;
  for (int i = 0; i < 50; ++i) {
    raw.keyframes.push_back({i * 0.1 + (i % 3) * 0.01, Vec3(i, i * i, -i),
                             Quat(Eigen::AngleAxisd(0.05 * i, Vec3(1, 2, 3).normalized()))});
  }
  const ViewerTrajectory trajectory(raw);
  TrajectoryCursor cursor(trajectory);
  for (double t = -0.5; t < 6.0; t += 0.013) {
    const ViewerPose a = trajectory.Sample(t);
    const ViewerPose b = cursor.Sample(t);
    ASSERT_EQ(a.position, b.position) << t;
    ASSERT_EQ(a.rotation.coeffs(), b.rotation.coeffs()) << t;
  }
}

TEST(Trajectory, SaysHowLongItHoldsStillAndHowFastAPointOnItMoves) {
  RawTrajectory raw;
  const Vec3 here(0, 1.6, 1), there(1, 1.6, 1);
  const Quat turned(Eigen::AngleAxisd(0.5, Vec3::UnitY()));
  raw.keyframes = {{0.0, here, Quat::Identity()},
                   {2.0, here, Quat::Identity()},
                   {3.0, here, Quat::Identity()},
                   {4.0, there, turned},
                   {6.0, there, turned}};
  const ViewerTrajectory trajectory(raw);
  EXPECT_EQ(trajectory.StillUntil(0.5), 3.0);  // through two held segments
  EXPECT_EQ(trajectory.StillUntil(3.5), 3.5);  // moving
  EXPECT_EQ(trajectory.StillUntil(4.5),
            std::numeric_limits<double>::infinity());  // held to the end
  // The held pose is the key's to the bit (no slerp rounding).
  EXPECT_TRUE(trajectory.Sample(1.3).rotation.coeffs() == Quat::Identity().coeffs());
  EXPECT_TRUE(trajectory.Sample(4.7).position == there);
  // 1 m in 1 s, turning 0.5 rad in it: a point 0.2 m out moves at most 1.1 m/s.
  EXPECT_NEAR(trajectory.MaxPointSpeed(3.2, 3.4, 0.2), 1.1, 1e-12);
  EXPECT_EQ(trajectory.MaxPointSpeed(0.0, 2.5, 0.2), 0.0);
  EXPECT_NEAR(trajectory.MaxPointSpeed(2.5, 5.0, 0.0), 1.0, 1e-12);
}

TEST(ValidateTrajectory, RejectsBadKeyframesNamingThem) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  RawTrajectory empty;
  EXPECT_FALSE(ValidateTrajectory(empty).ok());

  RawTrajectory raw = TwoKeys(Quat::Identity(), Quat::Identity());
  raw.source = "walk.csv";
  raw.source_line = {2, 3};
  EXPECT_TRUE(ValidateTrajectory(raw).ok());

  RawTrajectory same_time = raw;
  same_time.keyframes[1].t = 0.0;
  const Status s = ValidateTrajectory(same_time);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("walk.csv:3"), std::string::npos) << s.message();
  EXPECT_NE(s.message().find("does not increase"), std::string::npos);

  RawTrajectory nan_time = raw;
  nan_time.keyframes[0].t = nan;
  EXPECT_NE(ValidateTrajectory(nan_time).message().find("walk.csv:2"), std::string::npos);

  RawTrajectory zero_rotation = raw;
  zero_rotation.keyframes[1].rotation = Quat(0, 0, 0, 0);
  EXPECT_NE(ValidateTrajectory(zero_rotation).message().find("zero quaternion"), std::string::npos);

  RawTrajectory nan_rotation = raw;
  nan_rotation.keyframes[1].rotation = Quat(nan, 0, 0, 0);
  EXPECT_NE(ValidateTrajectory(nan_rotation).message().find("rotation is not finite"),
            std::string::npos);

  RawTrajectory nan_position = raw;
  nan_position.keyframes[1].position.y() = nan;
  EXPECT_NE(ValidateTrajectory(nan_position).message().find("position"), std::string::npos);
}

}  // namespace
}  // namespace gazebake
