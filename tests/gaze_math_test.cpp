#include "gazebake/gaze_math.h"

#include <gtest/gtest.h>

namespace gazebake {
namespace {

TEST(YawPitch, PositiveYawTurnsTowardTheCharactersLeft) {
  // The character faces +Z with +Y up, so its left is +X.
  const Vec3 d = YawPitchDirection({DegToRad(90), 0});
  EXPECT_NEAR(d.x(), 1.0, 1e-12);
  EXPECT_NEAR(d.z(), 0.0, 1e-12);
}

TEST(YawPitch, PositivePitchLooksUp) {
  const Vec3 d = YawPitchDirection({0, DegToRad(30)});
  EXPECT_GT(d.y(), 0.49);
  const Vec3 rotated = YawPitchRotation({0, DegToRad(30)}) * Vec3::UnitZ();
  EXPECT_NEAR((rotated - d).norm(), 0.0, 1e-12);
}

TEST(YawPitch, RotationAndDirectionAgreeAndRoundTrip) {
  for (double yaw : {-70.0, -20.0, 0.0, 13.0, 76.4}) {
    for (double pitch : {-30.0, -5.0, 0.0, 12.0, 29.0}) {
      const YawPitch angles{DegToRad(yaw), DegToRad(pitch)};
      const Vec3 d = YawPitchDirection(angles);
      EXPECT_NEAR((YawPitchRotation(angles) * Vec3::UnitZ() - d).norm(), 0.0, 1e-12);
      const YawPitch back = DirectionYawPitch(d);
      EXPECT_NEAR(back.yaw, angles.yaw, 1e-12);
      EXPECT_NEAR(back.pitch, angles.pitch, 1e-12);
      // No roll: the rotated up stays in the vertical plane of the direction.
      const Vec3 up = YawPitchRotation(angles) * Vec3::UnitY();
      EXPECT_NEAR(up.dot(YawPitchRotation(angles) * Vec3::UnitX()), 0.0, 1e-12);
      EXPECT_NEAR((YawPitchRotation(angles) * Vec3::UnitX()).y(), 0.0, 1e-12);
    }
  }
}

TEST(ClampToCone, LeavesInsideAloneAndMovesOutsideToTheEdge) {
  const Cone range(DegToRad(20));
  const Vec3 inside = YawPitchDirection({DegToRad(10), DegToRad(5)});
  EXPECT_EQ(ClampToCone(inside, range), inside);
  const Vec3 outside = YawPitchDirection({DegToRad(50), DegToRad(10)});
  const Vec3 clamped = ClampToCone(outside, range);
  EXPECT_NEAR(clamped.norm(), 1.0, 1e-12);
  EXPECT_NEAR(AngleBetween(clamped, Vec3::UnitZ()), range.half_angle, 1e-12);
  // It keeps the direction's side: still to the left and up.
  EXPECT_GT(clamped.x(), 0.0);
  EXPECT_GT(clamped.y(), 0.0);
  EXPECT_NEAR(AngleBetween(ClampToCone(-Vec3::UnitZ(), range), Vec3::UnitZ()), range.half_angle,
              1e-12);
  EXPECT_TRUE(range.Excludes(outside));
  EXPECT_FALSE(range.Excludes(inside));
}

TEST(SlerpDirection, MovesTheGivenFractionOfTheAngle) {
  const Vec3 a = YawPitchDirection({0, 0});
  const Vec3 b = YawPitchDirection({DegToRad(40), 0});
  const Vec3 mid = SlerpDirection(a, b, 0.8);
  EXPECT_NEAR(AngleBetween(a, mid), DegToRad(32), 1e-12);
  EXPECT_NEAR(mid.norm(), 1.0, 1e-12);
}

TEST(SameHemisphere, FlipsOnlyWhenNeeded) {
  const Quat q(Eigen::AngleAxisd(0.3, Vec3::UnitY()));
  const Quat minus(-q.w(), -q.x(), -q.y(), -q.z());
  EXPECT_GT(SameHemisphere(minus, q).dot(q), 0.0);
  EXPECT_EQ(SameHemisphere(q, q).coeffs(), q.coeffs());
}

}  // namespace
}  // namespace gazebake
