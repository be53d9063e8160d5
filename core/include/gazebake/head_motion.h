#pragma once
// The neck: a smooth, bounded-speed turn toward a goal (MODEL.md §6; the paper
// does not model neck speed). Per step the commanded speed is
//   min(max_speed, sqrt(2 * max_acceleration * remaining), gain * remaining)
// toward the goal, and the actual angular velocity moves toward it by at most
// max_acceleration * dt. The sqrt term brakes in time, the gain term stops softly.
#include "gazebake/gaze_math.h"
#include "gazebake/model.h"

namespace gazebake {

struct HeadState {
  YawPitch angles;    // relative to the body's forward, radians
  YawPitch velocity;  // radians per second
};

// Goal limited to the model's yaw and pitch limits.
YawPitch ClampHeadAngles(YawPitch angles, const HeadModel& model);
HeadState StepHead(const HeadState& state, YawPitch goal, const HeadModel& model, double dt);

}  // namespace gazebake
