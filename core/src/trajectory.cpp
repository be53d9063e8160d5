#include "gazebake/trajectory.h"

#include "gazebake/limits.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace gazebake {
namespace {

std::string Where(const RawTrajectory& raw, size_t i) {
  if (raw.source.empty()) return "keyframe " + std::to_string(i);
  if (i < raw.source_line.size()) return raw.source + ":" + std::to_string(raw.source_line[i]);
  return raw.source + ": keyframes[" + std::to_string(i) + "]";
}

bool IsFinite(const Quat& q) {
  return std::isfinite(q.w()) && std::isfinite(q.x()) && std::isfinite(q.y()) &&
         std::isfinite(q.z());
}

}  // namespace

Status ValidateTrajectory(const RawTrajectory& raw) {
  if (raw.keyframes.empty()) return Status::Error("the trajectory has no keyframes");
  for (size_t i = 0; i < raw.keyframes.size(); ++i) {
    const ViewerKeyframe& key = raw.keyframes[i];
    if (!std::isfinite(key.t)) return Status::Error(Where(raw, i) + ": time is not finite");
    if (!std::isfinite(key.position.x()) || !std::isfinite(key.position.y()) ||
        !std::isfinite(key.position.z())) {
      return Status::Error(Where(raw, i) + ": position is not finite");
    }
    if (std::fabs(key.t) > kMaxAbsoluteTimeS) {
      return Status::Error(Where(raw, i) + ": time " + std::to_string(key.t) +
                           " s is outside [-1e6, 1e6] s");
    }
    if (key.position.cwiseAbs().maxCoeff() > kMaxCoordinateM) {
      return Status::Error(Where(raw, i) + ": position is farther than " +
                           std::to_string(int(kMaxCoordinateM)) +
                           " m from the origin (metres expected)");
    }
    if (!IsFinite(key.rotation)) return Status::Error(Where(raw, i) + ": rotation is not finite");
    if (key.rotation.norm() < 1e-6) {
      return Status::Error(Where(raw, i) + ": rotation is a zero quaternion");
    }
    if (i > 0 && !(key.t > raw.keyframes[i - 1].t)) {
      return Status::Error(Where(raw, i) + ": time " + std::to_string(key.t) +
                           " does not increase (previous " +
                           std::to_string(raw.keyframes[i - 1].t) + ")");
    }
  }
  return Status::Ok();
}

ViewerTrajectory::ViewerTrajectory(const RawTrajectory& raw) : keyframes_(raw.keyframes) {
  for (size_t i = 0; i < keyframes_.size(); ++i) {
    keyframes_[i].rotation.normalize();
    // Recorded data flips between q and -q; slerp must not take the long way.
    if (i > 0) {
      keyframes_[i].rotation = SameHemisphere(keyframes_[i].rotation, keyframes_[i - 1].rotation);
    }
  }
}

ViewerPose ViewerTrajectory::Interpolate(size_t segment, double t) const {
  if (segment + 1 >= keyframes_.size()) return Interpolate(segment, t, SlerpSetup{});
  return Interpolate(segment, t,
                     SetUpSlerp(keyframes_[segment].rotation, keyframes_[segment + 1].rotation));
}

ViewerPose ViewerTrajectory::Interpolate(size_t segment, double t, const SlerpSetup& slerp) const {
  const ViewerKeyframe& a = keyframes_[segment];
  if (segment + 1 >= keyframes_.size() || t <= a.t) return {a.position, a.rotation};
  const ViewerKeyframe& b = keyframes_[segment + 1];
  if (t >= b.t) return {b.position, b.rotation};
  // A held pose is exactly the key's (slerp of equal keys may differ in the last bit).
  if (SamePose(a, b)) return {a.position, a.rotation};
  const double u = (t - a.t) / (b.t - a.t);
  return {a.position + u * (b.position - a.position), Slerp(a.rotation, b.rotation, slerp, u)};
}

ViewerPose ViewerTrajectory::Sample(double t) const {
  // Last keyframe with time <= t.
  auto after = std::upper_bound(keyframes_.begin(), keyframes_.end(), t,
                                [](double value, const ViewerKeyframe& k) { return value < k.t; });
  const size_t segment = after == keyframes_.begin() ? 0 : (after - keyframes_.begin()) - 1;
  return Interpolate(segment, t);
}

double ViewerTrajectory::StillUntil(double t) const {
  if (t >= keyframes_.back().t) return std::numeric_limits<double>::infinity();
  auto after = std::upper_bound(keyframes_.begin(), keyframes_.end(), t,
                                [](double value, const ViewerKeyframe& k) { return value < k.t; });
  if (after == keyframes_.begin()) return t;  // before the first key: held, but rare; no skip
  size_t segment = size_t(after - keyframes_.begin()) - 1;
  if (!SamePose(keyframes_[segment], keyframes_[segment + 1])) return t;
  while (segment + 1 < keyframes_.size() &&
         SamePose(keyframes_[segment], keyframes_[segment + 1])) {
    ++segment;
  }
  return segment + 1 >= keyframes_.size() ? std::numeric_limits<double>::infinity()
                                          : keyframes_[segment].t;
}

double ViewerTrajectory::MaxPointSpeed(double t0, double t1, double lever_m) const {
  auto after = std::upper_bound(keyframes_.begin(), keyframes_.end(), t0,
                                [](double value, const ViewerKeyframe& k) { return value < k.t; });
  size_t segment = after == keyframes_.begin() ? 0 : size_t(after - keyframes_.begin()) - 1;
  double fastest = 0.0;
  for (; segment + 1 < keyframes_.size() && keyframes_[segment].t < t1; ++segment) {
    const ViewerKeyframe& a = keyframes_[segment];
    const ViewerKeyframe& b = keyframes_[segment + 1];
    const double span = b.t - a.t;
    const Quat turn = a.rotation.conjugate() * b.rotation;
    const double angle = 2.0 * std::atan2(turn.vec().norm(), std::fabs(turn.w()));
    fastest = std::max(fastest, ((b.position - a.position).norm() + angle * lever_m) / span);
  }
  return fastest;
}

ViewerPose TrajectoryCursor::Sample(double t) {
  const auto& keys = trajectory_.keyframes_;
  while (segment_ + 1 < keys.size() && keys[segment_ + 1].t <= t) ++segment_;
  if (segment_ + 1 >= keys.size()) return trajectory_.Interpolate(segment_, t);
  if (slerp_segment_ != segment_) {
    slerp_ = SetUpSlerp(keys[segment_].rotation, keys[segment_ + 1].rotation);
    slerp_segment_ = segment_;
  }
  return trajectory_.Interpolate(segment_, t, slerp_);
}

}  // namespace gazebake
