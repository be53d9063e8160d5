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

// StepHead as first written, with hypot at every step: the reference the
// shortcut must match bit for bit.
HeadState StepHeadWithHypot(const HeadState& state, YawPitch goal, const HeadModel& model,
                            double dt) {
  const double max_speed = DegToRad(model.max_speed_deg_s);
  const double max_acceleration = DegToRad(model.max_acceleration_deg_s2);
  const double error_yaw = goal.yaw - state.angles.yaw;
  const double error_pitch = goal.pitch - state.angles.pitch;
  const double remaining = std::hypot(error_yaw, error_pitch);
  double command_yaw = 0.0;
  double command_pitch = 0.0;
  if (remaining > 0.0) {
    const double speed = std::min(
        {max_speed, std::sqrt(2.0 * max_acceleration * remaining), model.gain_per_s * remaining});
    command_yaw = speed * error_yaw / remaining;
    command_pitch = speed * error_pitch / remaining;
  }
  double change_yaw = command_yaw - state.velocity.yaw;
  double change_pitch = command_pitch - state.velocity.pitch;
  const double change = std::hypot(change_yaw, change_pitch);
  const double max_change = max_acceleration * dt;
  if (change > max_change) {
    change_yaw *= max_change / change;
    change_pitch *= max_change / change;
  }
  HeadState next;
  next.velocity = {state.velocity.yaw + change_yaw, state.velocity.pitch + change_pitch};
  next.angles = {state.angles.yaw + next.velocity.yaw * dt,
                 state.angles.pitch + next.velocity.pitch * dt};
  const YawPitch clamped = ClampHeadAngles(next.angles, model);
  if (clamped.yaw != next.angles.yaw) next.velocity.yaw = 0.0;
  if (clamped.pitch != next.angles.pitch) next.velocity.pitch = 0.0;
  next.angles = clamped;
  return next;
}

TEST(HeadMotion, StepsAsWithHypotAtEveryStepToTheBit) {
  // Turns toward goals that jump about (a viewer who walks), from rest and
  // at speed: every step's state equals the reference's.
  const HeadModel model;
  HeadState ours, reference;
  const double goals[][2] = {{60, -10}, {-30, 5}, {-29.9, 5.1}, {80, 20}, {0, 0}, {0.2, -0.1}};
  long long steps = 0;
  for (const auto& goal_deg : goals) {
    const YawPitch goal{DegToRad(goal_deg[0]), DegToRad(goal_deg[1])};
    for (int k = 0; k < 700; ++k, ++steps) {
      ours = StepHead(ours, goal, model, 0.001);
      reference = StepHeadWithHypot(reference, goal, model, 0.001);
      ASSERT_EQ(ours.angles.yaw, reference.angles.yaw) << "step " << steps;
      ASSERT_EQ(ours.angles.pitch, reference.angles.pitch) << "step " << steps;
      ASSERT_EQ(ours.velocity.yaw, reference.velocity.yaw) << "step " << steps;
      ASSERT_EQ(ours.velocity.pitch, reference.velocity.pitch) << "step " << steps;
    }
  }
  EXPECT_EQ(steps, 6 * 700);
}

}  // namespace
}  // namespace gazebake
