#include "parts/head.h"

#include <cmath>

namespace gazebake::parts {

void Head::Start(const ViewerPose& viewer) {
  state_.angles = geometry_.HeadGoal(viewer);
  state_.velocity = {};
  goal_ = state_.angles;
  pose_ = geometry_.PoseFor(state_.angles);
}

std::optional<double> Head::Trigger(double t, const ViewerPose& viewer,
                                    const FixationTarget& eyes_target) {
  live_goal_ = geometry_.HeadGoal(viewer);
  const double goal_distance =
      std::hypot(live_goal_.yaw - state_.angles.yaw, live_goal_.pitch - state_.angles.pitch);
  // pose_ is still the head's pose before this step.
  const Vec3 to_target =
      (geometry_.TargetPoint(eyes_target, viewer, pose_) - pose_.cyclopean).normalized();
  const bool target_out_of_range =
      geometry_.eye_range().Excludes(pose_.world.conjugate() * to_target);
  if (shift_active_) return std::nullopt;
  const bool wanted = model_.mode == HeadMode::kAlwaysTrackFace ? true : target_out_of_range;
  if (!(wanted && goal_distance > DegToRad(model_.retarget_deg))) return std::nullopt;
  shift_active_ = true;
  shift_start_ = t;
  // A large gaze shift (|θhead − θeye| beyond the eye range) may bring a blink.
  if (!target_out_of_range) return std::nullopt;
  return RadToDeg(goal_distance);
}

void Head::Move(double t, double dt, std::vector<GazeEvent>& events) {
  // The goal follows the viewer during a shift (and always when tracking the face);
  // otherwise the head settles on the goal it last had.
  if (shift_active_ || model_.mode == HeadMode::kAlwaysTrackFace) goal_ = live_goal_;
  state_ = StepHead(state_, goal_, model_, dt);
  pose_ = geometry_.PoseFor(state_.angles);
  if (!shift_active_) return;
  const double remaining =
      std::hypot(goal_.yaw - state_.angles.yaw, goal_.pitch - state_.angles.pitch);
  if (remaining < DegToRad(model_.settle_deg)) {
    shift_active_ = false;
    GazeEvent event;
    event.type = EventType::kHeadShift;
    event.t0 = shift_start_;
    event.t1 = t;
    events.push_back(event);
  }
}

void Head::Finish(double t_end, std::vector<GazeEvent>& events) const {
  if (!shift_active_) return;
  GazeEvent event;
  event.type = EventType::kHeadShift;
  event.t0 = shift_start_;
  event.t1 = t_end;
  event.truncated = true;
  events.push_back(event);
}

}  // namespace gazebake::parts
