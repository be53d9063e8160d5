#include "gazebake/gaze_math.h"

#include <gtest/gtest.h>

#include <cmath>

#include "gazebake/random.h"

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

Quat RandomRotation(Rng& rng) {
  return Quat(rng.StandardNormal(), rng.StandardNormal(), rng.StandardNormal(),
              rng.StandardNormal())
      .normalized();
}

TEST(Slerp, GivesEigensBitsForEveryT) {
  Rng rng(3, RandomStream::kRegion);
  int pairs = 0;
  for (int k = 0; k < 3000; ++k) {
    const Quat a = RandomRotation(rng);
    // Far apart, close (a recorded session's neighbouring keys), equal, and
    // in the other hemisphere.
    Quat b = RandomRotation(rng);
    if (k % 4 == 1) b = a.slerp(1e-4 * rng.Uniform01(), b);
    if (k % 4 == 2) b = a;
    if (k % 4 == 3) b = Quat(-b.coeffs());
    const SlerpSetup setup = SetUpSlerp(a, b);
    for (double t : {0.0, 1e-3, rng.Uniform01(), 0.5, 1.0 - 1e-3, 1.0}) {
      const Quat ours = Slerp(a, b, setup, t);
      const Quat eigen = a.slerp(t, b);
      ASSERT_EQ(ours.coeffs(), eigen.coeffs()) << "pair " << k << ", t " << t;
    }
    ++pairs;
  }
  EXPECT_EQ(pairs, 3000);
}

TEST(HypotShortcuts, AnswerAsHypotDoesAtTheirBoundaries) {
  Rng rng(4, RandomStream::kRegion);
  int decided_without_hypot = 0;
  for (int k = 0; k < 200000; ++k) {
    const double a = rng.Uniform(-1.0, 1.0);
    const double b = k % 3 == 0 ? 0.0 : rng.Uniform(-1.0, 1.0);
    // Limits at, and a few ulps either side of, each value the shortcuts
    // compare with: hypot itself, max(|a|, |b|) and |a| + |b|, and where each
    // shortcut stops deciding.
    const double h = std::hypot(a, b);
    const double largest = std::max(std::fabs(a), std::fabs(b));
    const double sum = std::fabs(a) + std::fabs(b);
    const double pick[] = {h, largest, sum, sum / (1.0 - 1e-12), largest / (1.0 + 1e-12)};
    double limit = pick[k % 5];
    for (int ulps = (k / 5) % 5 - 2; ulps > 0; --ulps) limit = std::nextafter(limit, 10.0);
    for (int ulps = (k / 5) % 5 - 2; ulps < 0; ++ulps) limit = std::nextafter(limit, 0.0);
    ASSERT_EQ(HypotBelow(a, b, limit), h < limit) << a << " " << b << " " << limit;
    if (!HypotMayExceed(a, b, limit)) {
      ASSERT_FALSE(h > limit) << a << " " << b << " " << limit;
      ++decided_without_hypot;
    }
  }
  // The shortcut does decide: |a| + |b| is under the limit for some of them.
  EXPECT_GT(decided_without_hypot, 1000);
}

}  // namespace
}  // namespace gazebake
