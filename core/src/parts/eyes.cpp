#include "parts/eyes.h"

#include <algorithm>
#include <type_traits>

namespace gazebake::parts {

namespace {

// log of the beta density's peak, for exponents a = n f and b = n (1 - f).
double LogPeakOfBeta(double n, double f) {
  const double a = n * f, b = n * (1.0 - f);
  const double log_peak_density =
      (a > 0.0 ? a * std::log(f) : 0.0) + (b > 0.0 ? b * std::log(1.0 - f) : 0.0);
  return log_peak_density -
         (std::lgamma(a + 1.0) + std::lgamma(b + 1.0) - std::lgamma(a + b + 2.0));
}

}  // namespace

double MainSequenceSaccade::Start(double t, double remaining) {
  const double amplitude_deg = RadToDeg(remaining);
  duration_ = law_.duration_base_s + law_.duration_per_deg_s * amplitude_deg;
  double peak_deg_s =
      law_.peak_speed_max_deg_s * -std::expm1(-amplitude_deg / law_.peak_speed_scale_deg);
  // A gaze shift the head joins is slower than the eyes' own saccade.
  if (law_.head_free_per_deg_s > 0.0 && amplitude_deg > law_.head_free_from_deg) {
    duration_ += law_.head_free_per_deg_s * (amplitude_deg - law_.head_free_from_deg);
  }
  // Scatter about the main sequence: longer saccades peak lower (the profile keeps its shape).
  if (scatter_rng_) {
    const double factor =
        SampleLogNormal(*scatter_rng_, LogNormalFromMeanSd(1.0, law_.duration_cv));
    duration_ *= factor;
    peak_deg_s /= factor;
  }
  // The profile's peak over its mean speed; above 1 (ValidateModel checks it).
  const double ratio = std::max(1.0, peak_deg_s * duration_ / std::max(amplitude_deg, 1e-12));
  const double f = law_.peak_time_fraction;
  double low = 0.0, high = 400.0;
  for (int i = 0; i < 100; ++i) {  // the peak grows with n: bisection
    const double mid = 0.5 * (low + high);
    (LogPeakOfBeta(mid, f) < std::log(ratio) ? low : high) = mid;
  }
  const double n = 0.5 * (low + high);
  const double a = n * f, b = n * (1.0 - f);
  // The integral of the density by the trapezoid rule on a fine table, normalised.
  position_.assign(kTableIntervals + 1, 0.0);
  auto density = [&](double u) { return std::pow(u, a) * std::pow(1.0 - u, b); };
  double previous = density(0.0);
  for (int k = 1; k <= kTableIntervals; ++k) {
    const double current = density(double(k) / kTableIntervals);
    position_[size_t(k)] = position_[size_t(k - 1)] + 0.5 * (previous + current);
    previous = current;
  }
  const double total = position_.back();
  for (double& p : position_) p /= total;
  return t + duration_;
}

double MainSequenceSaccade::Left(double elapsed) const {
  if (duration_ <= 0.0 || elapsed >= duration_) return 0.0;
  if (elapsed <= 0.0) return 1.0;
  const double x = elapsed / duration_ * kTableIntervals;
  const size_t k = std::min(size_t(x), size_t(kTableIntervals - 1));
  const double u = x - double(k);
  return 1.0 - (position_[k] + u * (position_[k + 1] - position_[k]));
}

SaccadeMotion::SaccadeMotion(const SaccadeLaw& law, uint64_t seed)
    : motion_(std::visit(
          [seed](const auto& l) -> std::variant<ExponentialSaccade, MainSequenceSaccade> {
            using Law = std::decay_t<decltype(l)>;
            if constexpr (std::is_same_v<Law, ExponentialSaccadeLaw>) {
              return ExponentialSaccade(l);
            } else {
              return MainSequenceSaccade(l, seed);
            }
          },
          law)) {}

void Eyes::Start(double t, const ViewerPose& viewer, const HeadPose& head) {
  target_ = attention_.Next(t);
  const AimGoal goal = geometry_.Aim(geometry_.TargetPoint(target_, viewer, head), head);
  direction_ = goal.direction;
  distance_ = goal.distance;
  phase_ = Phase::kFixation;
  fixation_start_ = t;
  fixation_end_ = FixationEnd(t);
  fixational_.StartFixation(t);
}

void Eyes::StartSaccade(double t, const HeadPose& head) {
  // The saccade is kept as the offset from the gaze to its (moving) target, and
  // that offset shrinks by the saccade law. Measured against the target, not
  // the world, the law holds exactly while the viewer and the head move, so
  // the saccade's end is known when it starts.
  const AimGoal goal =
      geometry_.Aim(geometry_.TargetPoint(target_, targets_[target_.target].At(t), head), head);
  saccade_start_ = t;
  saccade_offset_ = Quat::FromTwoVectors(goal.direction, direction_);
  saccade_distance_offset_ = distance_ - goal.distance;
  saccade_size_ = AngleBetween(goal.direction, direction_);
  saccade_end_ = saccade_.Start(t, saccade_size_);
  phase_ = Phase::kSaccade;
  saccade_target_ = goal.direction;
  pursuit_goal_ = goal.direction;
  pursuit_time_ = t;
}

Vec3 Eyes::FollowTarget(const Vec3& from, const Vec3& target_now, double dt, double gain,
                        bool saturate) const {
  // The target's turn since the last step, when it is a smooth move (not faster
  // than the pursuit's top speed: a jump is not followed).
  const double moved = AngleBetween(pursuit_goal_, target_now);
  if (!(moved > 0.0 && dt > 0.0 && RadToDeg(moved) <= pursuit_->max_speed_deg_s * dt)) return from;
  if (saturate && pursuit_->saturation_deg_s > 0.0) {
    // The eyes' speed g v / (1 + (g v / saturation)^4)^(1/4): the gain falls with speed.
    const double ratio = gain * RadToDeg(moved) / dt / pursuit_->saturation_deg_s;
    gain /= std::sqrt(std::sqrt(1.0 + ratio * ratio * ratio * ratio));
  }
  const Quat turn = Quat::FromTwoVectors(pursuit_goal_, target_now);
  return (Quat::Identity().slerp(gain, turn) * from).normalized();
}

std::optional<Eyes::SaccadeStart> Eyes::Advance(double t_end, const ViewerPose& viewer,
                                                const HeadPose& head,
                                                std::vector<GazeEvent>& events) {
  std::optional<SaccadeStart> started;
  const int entry_target = target_.target;
  for (;;) {
    if (phase_ == Phase::kFixation) {
      if (fixation_end_ > t_end) break;
      LogFixation(fixation_end_, false, events);
      previous_target_ = target_;
      target_ = attention_.Next(fixation_end_);
      StartSaccade(fixation_end_, head);
      started = SaccadeStart{saccade_start_, RadToDeg(saccade_size_)};
      continue;
    }
    if (saccade_end_ > t_end) break;
    if (saccade_end_ > saccade_start_) LogSaccade(saccade_end_, false, events);
    phase_ = Phase::kFixation;
    fixation_start_ = saccade_end_;
    // A catch-up saccade leaves the fixation's planned end where it was.
    fixation_end_ = catch_up_ ? std::max(fixation_end_, saccade_end_) : FixationEnd(saccade_end_);
    catch_up_ = false;
    // With pursuit, the fixation starts where the saccade landed.
    if (pursuit_) {
      pursuit_direction_ = saccade_target_;
      pursuit_time_ = saccade_end_;
      behind_since_.reset();
    } else {
      pursuit_restart_ = true;
    }
    fixational_.StartFixation(saccade_end_);
  }
  // The gaze at t_end: on the target while resting (it stays on the target in the
  // world while the head moves: VOR), or offset from it by the shrinking saccade offset.
  const AimGoal goal = geometry_.Aim(
      geometry_.TargetPoint(
          target_, target_.target == entry_target ? viewer : targets_[target_.target].At(t_end),
          head),
      head);
  if (phase_ == Phase::kFixation && pursuit_) {
    // The gaze turns with the target at the pursuit's gain of its speed (not
    // with a jump), closes the rest with a first-order lag; behind by more
    // than catch_up_deg for the latency, a saccade catches up.
    if (pursuit_restart_) {
      pursuit_direction_ = goal.direction;
      pursuit_restart_ = false;
      behind_since_.reset();
    } else {
      const double dt = t_end - pursuit_time_;
      pursuit_direction_ =
          FollowTarget(pursuit_direction_, goal.direction, dt, pursuit_->velocity_gain, true);
      // Small position errors are closed smoothly; larger ones are left to a
      // catch-up saccade.
      if (RadToDeg(AngleBetween(pursuit_direction_, goal.direction)) <= pursuit_->catch_up_deg) {
        const double follow = -std::expm1(-dt / pursuit_->time_constant_s);
        pursuit_direction_ = SlerpDirection(pursuit_direction_, goal.direction, follow);
      }
    }
    pursuit_goal_ = goal.direction;
    pursuit_time_ = t_end;
    const double behind_deg = RadToDeg(AngleBetween(pursuit_direction_, goal.direction));
    if (behind_deg <= pursuit_->catch_up_deg) {
      behind_since_.reset();
    } else if (!behind_since_) {
      behind_since_ = t_end;
    } else if (t_end - *behind_since_ >= pursuit_->latency_s) {
      LogFixation(t_end, false, events);
      previous_target_ = target_;
      direction_ = pursuit_direction_;  // the saccade starts where the eyes are
      StartSaccade(t_end, head);
      catch_up_ = true;
      behind_since_.reset();
      started = SaccadeStart{saccade_start_, RadToDeg(saccade_size_)};
    }
  }
  if (phase_ == Phase::kFixation) {
    const Vec3 on_target = pursuit_ ? pursuit_direction_ : goal.direction;
    direction_ = pursuit_ ? head.world * ClampToCone(head.world.conjugate() * on_target,
                                                     geometry_.eye_limit())
                          : goal.direction;
    distance_ = goal.distance;
    if (const std::optional<Eigen::Vector2d> offset = fixational_.OffsetAt(t_end)) {
      // Off the target by the offset, in the head's yaw and pitch.
      YawPitch in_head = DirectionYawPitch(head.world.conjugate() * on_target);
      in_head.yaw += DegToRad(offset->x());
      in_head.pitch += DegToRad(offset->y());
      direction_ = head.world * ClampToCone(YawPitchDirection(in_head), geometry_.eye_limit());
    }
    return started;
  }
  // With pursuit the saccade's target moves with the target's smooth motion,
  // not with a jump during it (a later catch-up saccade takes that).
  Vec3 aim = goal.direction;
  if (pursuit_) {
    saccade_target_ =
        FollowTarget(saccade_target_, goal.direction, t_end - pursuit_time_, 1.0, false);
    pursuit_goal_ = goal.direction;
    pursuit_time_ = t_end;
    aim = saccade_target_;
  }
  SaccadeGaze(t_end, goal, aim, head, direction_, distance_);
  return started;
}

void Eyes::SaccadeGaze(double t, const AimGoal& goal, const Vec3& aim, const HeadPose& head,
                       Vec3& direction, double& distance) const {
  const double left = saccade_.Left(t - saccade_start_);
  const Quat offset = Quat::Identity().slerp(left, saccade_offset_);
  // Limited to the eye range: the head may have turned under the eyes.
  direction =
      head.world * ClampToCone(head.world.conjugate() * (offset * aim), geometry_.eye_limit());
  distance = goal.distance + saccade_distance_offset_ * left;
}

void Eyes::Finish(double t_end, std::vector<GazeEvent>& events) const {
  if (phase_ == Phase::kFixation) {
    LogFixation(t_end, true, events);
  } else if (t_end > saccade_start_) {
    LogSaccade(t_end, true, events);
  }
}

void Eyes::LogFixation(double t1, bool truncated, std::vector<GazeEvent>& events) const {
  GazeEvent fixation;
  fixation.type = EventType::kFixation;
  fixation.t0 = fixation_start_;
  fixation.t1 = t1;
  fixation.truncated = truncated;
  fixation.target = target_.target;
  fixation.aversion = target_.aversion;
  if (target_.is_region) {
    fixation.region = target_.region;
  } else {
    fixation.eye_rotation = target_.averted ? target_.away : target_.head_direction;
  }
  events.push_back(fixation);
}

void Eyes::LogSaccade(double t1, bool truncated, std::vector<GazeEvent>& events) const {
  GazeEvent event;
  event.type = EventType::kSaccade;
  event.t0 = saccade_start_;
  event.t1 = t1;
  event.truncated = truncated;
  if (previous_target_.is_region) event.from = previous_target_.region;
  if (target_.is_region) event.to = target_.region;
  event.from_target = previous_target_.target;
  event.to_target = target_.target;
  event.from_aversion = previous_target_.aversion;
  event.to_aversion = target_.aversion;
  events.push_back(event);
}

}  // namespace gazebake::parts
