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

}  // namespace gazebake
