#include "gazebake/head_motion.h"

#include <algorithm>
#include <cmath>

namespace gazebake {

YawPitch ClampHeadAngles(YawPitch angles, const HeadModel& model) {
  const double yaw_limit = DegToRad(model.yaw_limit_deg);
  const double pitch_limit = DegToRad(model.pitch_limit_deg);
  return {std::clamp(angles.yaw, -yaw_limit, yaw_limit),
          std::clamp(angles.pitch, -pitch_limit, pitch_limit)};
}

HeadState StepHead(const HeadState& state, YawPitch goal, const HeadModel& model, double dt) {
  const double max_speed = DegToRad(model.max_speed_deg_s);
  const double max_acceleration = DegToRad(model.max_acceleration_deg_s2);
  const double error_yaw = goal.yaw - state.angles.yaw;
  const double error_pitch = goal.pitch - state.angles.pitch;
  const double remaining = std::hypot(error_yaw, error_pitch);

  // Commanded velocity, along the straight line to the goal in (yaw, pitch).
  double command_yaw = 0.0;
  double command_pitch = 0.0;
  if (remaining > 0.0) {
    const double speed = std::min(
        {max_speed, std::sqrt(2.0 * max_acceleration * remaining), model.gain_per_s * remaining});
    command_yaw = speed * error_yaw / remaining;
    command_pitch = speed * error_pitch / remaining;
  }
  // Velocity changes by at most max_acceleration * dt.
  double change_yaw = command_yaw - state.velocity.yaw;
  double change_pitch = command_pitch - state.velocity.pitch;
  const double max_change = max_acceleration * dt;
  // (hypot only where the limit may bind: the outcome is hypot's)
  if (HypotMayExceed(change_yaw, change_pitch, max_change)) {
    const double change = std::hypot(change_yaw, change_pitch);
    if (change > max_change) {
      change_yaw *= max_change / change;
      change_pitch *= max_change / change;
    }
  }
  HeadState next;
  next.velocity = {state.velocity.yaw + change_yaw, state.velocity.pitch + change_pitch};
  next.angles = {state.angles.yaw + next.velocity.yaw * dt,
                 state.angles.pitch + next.velocity.pitch * dt};
  // The limits are hard: the neck never passes them, whatever the velocity.
  const YawPitch clamped = ClampHeadAngles(next.angles, model);
  if (clamped.yaw != next.angles.yaw) next.velocity.yaw = 0.0;
  if (clamped.pitch != next.angles.pitch) next.velocity.pitch = 0.0;
  next.angles = clamped;
  return next;
}

}  // namespace gazebake
