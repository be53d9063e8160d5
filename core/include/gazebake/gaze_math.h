#pragma once
// Small geometric helpers. Conventions (used everywhere in gazebake):
// right-handed, +Y up, the character faces +Z, so the character's left is +X.
// Yaw is a rotation about +Y (positive turns toward the character's left);
// pitch is positive looking up. A (yaw, pitch) direction is
// (sin(yaw) cos(pitch), sin(pitch), cos(yaw) cos(pitch)).
#include <Eigen/Geometry>

namespace gazebake {

using Vec3 = Eigen::Vector3d;
using Quat = Eigen::Quaterniond;

inline constexpr double kPi = 3.14159265358979323846;
constexpr double DegToRad(double degrees) { return degrees * (kPi / 180.0); }
constexpr double RadToDeg(double radians) { return radians * (180.0 / kPi); }

struct YawPitch {
  double yaw = 0.0;    // radians
  double pitch = 0.0;  // radians
};

// Rotation that takes +Z to the (yaw, pitch) direction with no roll: Ry(yaw) * Rx(-pitch).
Quat YawPitchRotation(YawPitch angles);
Vec3 YawPitchDirection(YawPitch angles);
// Inverse of YawPitchDirection for a non-zero vector.
YawPitch DirectionYawPitch(const Vec3& direction);

// Angle in radians between two non-zero vectors, accurate for small angles.
double AngleBetween(const Vec3& a, const Vec3& b);

// A cone around +Z, with its trigonometry computed once.
struct Cone {
  explicit Cone(double half_angle);
  double half_angle;  // radians, below pi / 2
  double cos_half_angle;
  double sin_half_angle;
  // For a unit vector: strictly outside the cone.
  bool Excludes(const Vec3& unit_direction) const { return unit_direction.z() < cos_half_angle; }
};

// Unit `direction` limited to the cone, moved along the great circle toward +Z
// when outside it.
Vec3 ClampToCone(const Vec3& direction, const Cone& cone);

// Spherical interpolation of unit vectors, t in [0, 1].
Vec3 SlerpDirection(const Vec3& from, const Vec3& to, double t);

// Quaternion in the hemisphere of `reference` (q and -q are the same rotation).
Quat SameHemisphere(const Quat& q, const Quat& reference);

// hypot(a, b) < limit, deciding the clear cases without hypot (it is >=
// max(|a|, |b|)); the margin is far beyond both roundings, so the answer is
// always hypot's.
bool HypotBelow(double a, double b, double limit);
// false where hypot(a, b) > limit surely does not hold (hypot <= |a| + |b|);
// true where it may, for the caller to compute hypot.
bool HypotMayExceed(double a, double b, double limit);

// Eigen's Quaternion::slerp in two halves, bit for bit: the part that depends
// on the two rotations alone (an acos and a sin), made once for many t.
struct SlerpSetup {
  double dot = 0.0;
  double angle = 0.0;  // theta; unused when `linear`
  double sin_angle = 0.0;
  bool linear = true;  // the rotations (nearly) equal: Eigen blends linearly
};
SlerpSetup SetUpSlerp(const Quat& a, const Quat& b);
// a.slerp(t, b), given SetUpSlerp(a, b).
Quat Slerp(const Quat& a, const Quat& b, const SlerpSetup& setup, double t);

}  // namespace gazebake
