#include "gazebake/gaze_math.h"

#include <algorithm>
#include <cmath>

namespace gazebake {

Quat YawPitchRotation(YawPitch angles) {
  const Quat yaw(Eigen::AngleAxisd(angles.yaw, Vec3::UnitY()));
  const Quat pitch(Eigen::AngleAxisd(-angles.pitch, Vec3::UnitX()));
  return yaw * pitch;
}

Vec3 YawPitchDirection(YawPitch angles) {
  const double cos_pitch = std::cos(angles.pitch);
  return {std::sin(angles.yaw) * cos_pitch, std::sin(angles.pitch),
          std::cos(angles.yaw) * cos_pitch};
}

YawPitch DirectionYawPitch(const Vec3& direction) {
  const double horizontal = std::hypot(direction.x(), direction.z());
  return {std::atan2(direction.x(), direction.z()), std::atan2(direction.y(), horizontal)};
}

double AngleBetween(const Vec3& a, const Vec3& b) {
  // atan2 of |a x b| and a.b keeps precision near 0 and pi, unlike acos.
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

Cone::Cone(double angle)
    : half_angle(angle), cos_half_angle(std::cos(angle)), sin_half_angle(std::sin(angle)) {}

Vec3 ClampToCone(const Vec3& direction, const Cone& cone) {
  if (!cone.Excludes(direction)) return direction;
  const double sideways = std::hypot(direction.x(), direction.y());
  if (sideways == 0.0) {
    // Straight behind: any great circle leads back; pick the one through +X.
    return {cone.sin_half_angle, 0.0, cone.cos_half_angle};
  }
  const double scale = cone.sin_half_angle / sideways;
  return {direction.x() * scale, direction.y() * scale, cone.cos_half_angle};
}

Vec3 SlerpDirection(const Vec3& from, const Vec3& to, double t) {
  const double angle = AngleBetween(from, to);
  if (angle < 1e-9) return (from + t * (to - from)).normalized();
  const double sin_angle = std::sin(angle);
  return (std::sin((1.0 - t) * angle) / sin_angle) * from + (std::sin(t * angle) / sin_angle) * to;
}

Quat SameHemisphere(const Quat& q, const Quat& reference) {
  if (q.dot(reference) < 0.0) return Quat(-q.w(), -q.x(), -q.y(), -q.z());
  return q;
}

bool HypotBelow(double a, double b, double limit) {
  if (std::max(std::fabs(a), std::fabs(b)) >= limit * (1.0 + 1e-12)) return false;
  return std::hypot(a, b) < limit;
}

bool HypotMayExceed(double a, double b, double limit) {
  return !(std::fabs(a) + std::fabs(b) <= limit * (1.0 - 1e-12));
}

// The same operations, in the same order, as Eigen 3.4's QuaternionBase::slerp.
SlerpSetup SetUpSlerp(const Quat& a, const Quat& b) {
  SlerpSetup setup;
  setup.dot = a.dot(b);
  const double abs_dot = std::abs(setup.dot);
  setup.linear = abs_dot >= 1.0 - Eigen::NumTraits<double>::epsilon();
  if (!setup.linear) {
    setup.angle = std::acos(abs_dot);
    setup.sin_angle = std::sin(setup.angle);
  }
  return setup;
}

Quat Slerp(const Quat& a, const Quat& b, const SlerpSetup& setup, double t) {
  double scale0 = 1.0 - t;
  double scale1 = t;
  if (!setup.linear) {
    scale0 = std::sin((1.0 - t) * setup.angle) / setup.sin_angle;
    scale1 = std::sin(t * setup.angle) / setup.sin_angle;
  }
  if (setup.dot < 0.0) scale1 = -scale1;
  return Quat(scale0 * a.coeffs() + scale1 * b.coeffs());
}

}  // namespace gazebake
