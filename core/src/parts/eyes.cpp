#include "parts/eyes.h"

namespace gazebake::parts {

void Eyes::Start(double t, const ViewerPose& viewer, const HeadPose& head) {
  target_ = attention_.Next();
  const AimGoal goal = geometry_.Aim(geometry_.TargetPoint(target_, viewer, head), head);
  direction_ = goal.direction;
  distance_ = goal.distance;
  phase_ = Phase::kFixation;
  fixation_start_ = t;
  fixation_end_ = t + target_.duration_s;
}

void Eyes::StartSaccade(double t, const HeadPose& head) {
  // The saccade is kept as the offset from the gaze to its (moving) target, and
  // that offset shrinks by the saccade law. Measured against the target, not
  // the world, the law holds exactly while the viewer and the head move, so
  // the saccade's end is known when it starts.
  const AimGoal goal = geometry_.Aim(geometry_.TargetPoint(target_, viewer_.At(t), head), head);
  saccade_start_ = t;
  saccade_offset_ = Quat::FromTwoVectors(goal.direction, direction_);
  saccade_distance_offset_ = distance_ - goal.distance;
  saccade_end_ = saccade_.EndTime(t, AngleBetween(goal.direction, direction_));
  phase_ = Phase::kSaccade;
}

void Eyes::Advance(double t_end, const ViewerPose& viewer, const HeadPose& head,
                   std::vector<GazeEvent>& events) {
  for (;;) {
    if (phase_ == Phase::kFixation) {
      if (fixation_end_ > t_end) break;
      LogFixation(fixation_end_, false, events);
      previous_target_ = target_;
      target_ = attention_.Next();
      StartSaccade(fixation_end_, head);
      continue;
    }
    if (saccade_end_ > t_end) break;
    if (saccade_end_ > saccade_start_) LogSaccade(saccade_end_, false, events);
    phase_ = Phase::kFixation;
    fixation_start_ = saccade_end_;
    fixation_end_ = saccade_end_ + target_.duration_s;
  }
  // The gaze at t_end: on the target while resting (it stays on the target in the
  // world while the head moves: VOR), or offset from it by the shrinking saccade offset.
  const AimGoal goal = geometry_.Aim(geometry_.TargetPoint(target_, viewer, head), head);
  if (phase_ == Phase::kFixation) {
    direction_ = goal.direction;
    distance_ = goal.distance;
    return;
  }
  const double left = saccade_.Left(t_end - saccade_start_);
  const Quat offset = Quat::Identity().slerp(left, saccade_offset_);
  // Limited to the eye range: the head may have turned under the eyes.
  direction_ = head.world * ClampToCone(head.world.conjugate() * (offset * goal.direction),
                                        geometry_.eye_range());
  distance_ = goal.distance + saccade_distance_offset_ * left;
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
  if (target_.is_region) {
    fixation.region = target_.region;
  } else {
    fixation.eye_rotation = target_.head_direction;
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
  events.push_back(event);
}

}  // namespace gazebake::parts
