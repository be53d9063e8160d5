#include "gazebake/head_motion.h"

#include <gtest/gtest.h>

#include <cmath>

namespace gazebake {
namespace {

TEST(HeadMotion, ReachesTheGoalWithBoundedSpeedAndAcceleration) {
  const HeadModel model;
  HeadState state;
  const YawPitch goal{DegToRad(60), DegToRad(-10)};
  const double dt = 0.001;
  double max_speed = 0.0;
  double max_acceleration = 0.0;
  double max_overshoot = 0.0;
  double settle_time = -1.0;
  for (int i = 0; i < 3000; ++i) {
    const HeadState next = StepHead(state, goal, model, dt);
    const double speed = std::hypot(next.velocity.yaw, next.velocity.pitch);
    const double acceleration = std::hypot(next.velocity.yaw - state.velocity.yaw,
                                           next.velocity.pitch - state.velocity.pitch) /
                                dt;
    max_speed = std::max(max_speed, speed);
    max_acceleration = std::max(max_acceleration, acceleration);
    max_overshoot = std::max(max_overshoot, next.angles.yaw - goal.yaw);
    const double remaining = std::hypot(goal.yaw - next.angles.yaw, goal.pitch - next.angles.pitch);
    if (settle_time < 0 && remaining < DegToRad(model.settle_deg)) settle_time = (i + 1) * dt;
    state = next;
  }
  EXPECT_LE(RadToDeg(max_speed), model.max_speed_deg_s + 1e-9);
  EXPECT_LE(RadToDeg(max_acceleration), model.max_acceleration_deg_s2 * (1 + 1e-9));
  // Discrete braking overshoots a little; far less than settle_deg (0.5).
  EXPECT_LT(RadToDeg(max_overshoot), 0.1);
  // A 61-degree turn takes about half a second to a second.
  EXPECT_GT(settle_time, 0.4);
  EXPECT_LT(settle_time, 1.2);
  EXPECT_NEAR(state.angles.yaw, goal.yaw, 1e-6);
}

TEST(HeadMotion, NeverPassesTheLimits) {
  HeadModel model;
  model.yaw_limit_deg = 30;
  model.pitch_limit_deg = 10;
  HeadState state;
  state.velocity = {DegToRad(500), DegToRad(500)};  // even when thrown at them
  for (int i = 0; i < 2000; ++i) {
    state = StepHead(state, {DegToRad(80), DegToRad(40)}, model, 0.001);
    ASSERT_LE(state.angles.yaw, DegToRad(30) + 1e-15);
    ASSERT_LE(state.angles.pitch, DegToRad(10) + 1e-15);
  }
  EXPECT_EQ(ClampHeadAngles({DegToRad(-100), 0}, model).yaw, DegToRad(-30));
}

}  // namespace
}  // namespace gazebake
