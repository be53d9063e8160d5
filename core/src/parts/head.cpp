#include "parts/head.h"

#include <algorithm>
#include <cmath>
#include <type_traits>

namespace gazebake::parts {

Head::Head(const Geometry& geometry, const HeadModel& model, const HeadCoordination& coordination,
           uint64_t seed)
    : geometry_(geometry), model_(model), shift_model_(model) {
  std::visit(
      [&](const auto& law) {
        using Law = std::decay_t<decltype(law)>;
        if constexpr (std::is_same_v<Law, GradedHead>) {
          graded_ = law;
          if (law.latency_cv > 0.0) latency_rng_.emplace(seed, RandomStream::kHeadLatency);
          if (law.idle_amplitude_deg > 0.0) {
            // Periods at ratios 1 : 0.61 : 0.37 (no common beat), random phases;
            // three equal sinusoids of amplitude a have an RMS of a * sqrt(1.5).
            Rng rng(seed, RandomStream::kHeadIdle);
            const double amplitude = DegToRad(law.idle_amplitude_deg) / std::sqrt(1.5);
            for (std::vector<Sway>* axis : {&yaw_sway_, &pitch_sway_}) {
              for (double ratio : {1.0, 0.61, 0.37}) {
                axis->push_back(
                    {amplitude, 2.0 * kPi / (law.idle_period_s * ratio), rng.Uniform(-kPi, kPi)});
              }
            }
          }
          if (law.idle_roll_deg > 0.0) {
            // After the yaw and pitch draws, so those stay as they were.
            Rng rng(seed, RandomStream::kHeadIdle);
            for (int k = 0; k < 6; ++k) rng.Uniform(-kPi, kPi);
            const double amplitude = DegToRad(law.idle_roll_deg) / std::sqrt(1.5);
            for (double ratio : {1.0, 0.61, 0.37}) {
              roll_sway_.push_back(
                  {amplitude, 2.0 * kPi / (law.idle_period_s * ratio), rng.Uniform(-kPi, kPi)});
            }
          }
        } else if constexpr (std::is_same_v<Law, TrackingHead>) {
          tracking_ = true;
        } else {
          static_assert(std::is_same_v<Law, TriggeredHead>, "a head law without a part");
        }
      },
      coordination);
}

void Head::GazeShiftStarted(double t, double gaze_deg, const ViewerPose& viewer,
                            const FixationTarget& target) {
  // A turn under way is replanned only for another of the scene's targets.
  if (!graded_ || (shift_active_ && target.target == shift_target_)) return;
  const GradedHead& law = *graded_;
  const YawPitch face = geometry_.HeadGoal(viewer, target, torso_yaw_);
  const double to_face_deg =
      RadToDeg(std::hypot(face.yaw - state_.angles.yaw, face.pitch - state_.angles.pitch));
  if (to_face_deg <= 0.0) return;
  double share = law.share_max * std::clamp((gaze_deg - law.share_onset_deg) /
                                                (law.share_full_deg - law.share_onset_deg),
                                            0.0, 1.0);
  // At least enough that the face comes within the eyes' reach (with a
  // margin), or within their resting range where the law has one.
  const double reach_deg = law.eye_rest_max_deg > 0.0
                               ? law.eye_rest_max_deg
                               : 0.9 * RadToDeg(geometry_.eye_range().half_angle);
  share = std::max(share, (to_face_deg - reach_deg) / to_face_deg);
  if (share * to_face_deg < law.min_turn_deg) return;
  planned_ = true;
  planned_target_ = target.target;
  double latency = law.latency_s + law.latency_per_deg_s * gaze_deg;
  if (latency_rng_) {
    latency *= SampleLogNormal(*latency_rng_, LogNormalFromMeanSd(1.0, law.latency_cv));
  }
  planned_start_ = t + latency;
  planned_goal_ = {state_.angles.yaw + share * (face.yaw - state_.angles.yaw),
                   state_.angles.pitch + share * (face.pitch - state_.angles.pitch)};
}

double Head::IdleRoll(double t) const {
  double roll = 0.0;
  for (const Sway& s : roll_sway_)
    roll += s.amplitude * std::sin(s.angular_frequency * t + s.phase);
  return roll;
}

YawPitch Head::Idle(double t) const {
  YawPitch sway;
  for (const Sway& s : yaw_sway_)
    sway.yaw += s.amplitude * std::sin(s.angular_frequency * t + s.phase);
  for (const Sway& s : pitch_sway_) {
    sway.pitch += s.amplitude * std::sin(s.angular_frequency * t + s.phase);
  }
  return sway;
}

void Head::Pose(double t) {
  current_ = state_.angles;
  if (!yaw_sway_.empty()) {
    const YawPitch sway = Idle(t);
    current_ = geometry_.WithinNeck(
        {state_.angles.yaw + sway.yaw, state_.angles.pitch + sway.pitch}, torso_yaw_);
  }
  if (!roll_sway_.empty()) roll_ = IdleRoll(t);
  pose_ = geometry_.PoseFor(current_, torso_yaw_, roll_);
  pose_current_ = true;
}

void Head::Start(double t, const ViewerPose& viewer, int target) {
  state_.angles = geometry_.HeadGoal(viewer, target, torso_yaw_);
  state_.velocity = {};
  goal_ = state_.angles;
  Pose(t);
}

std::optional<double> Head::Trigger(double t, const ViewerPose& viewer,
                                    const FixationTarget& eyes_target, const YawPitch* face) {
  auto goal = [&] {
    return face != nullptr ? geometry_.HeadGoalFrom(*face, eyes_target, torso_yaw_)
                           : geometry_.HeadGoal(viewer, eyes_target, torso_yaw_);
  };
  // Only what this step uses is computed: the viewer's goal where Move follows
  // it or a shift may start, the eye range only where a shift may start.
  // (A turn is planned while another is under way only toward another target.)
  const bool replanned = shift_active_ && planned_ && t >= planned_start_;
  if (shift_active_ && !replanned) {
    if (!graded_turn_) live_goal_ = goal();
    return std::nullopt;
  }
  if (graded_ && planned_) {
    // A planned turn waits for its latency; the eyes lead.
    if (t < planned_start_) return std::nullopt;
    // The planned share of a gaze shift, at its own speed (a turn under way
    // turns on toward the new target: one head shift).
    planned_ = false;
    graded_turn_ = true;
    if (!shift_active_) shift_start_ = planned_start_;
    shift_active_ = true;
    shift_target_ = planned_target_;
    goal_ = planned_goal_;
    const double turn_deg =
        RadToDeg(std::hypot(goal_.yaw - state_.angles.yaw, goal_.pitch - state_.angles.pitch));
    shift_model_ = model_;
    shift_model_.max_speed_deg_s =
        std::min(model_.max_speed_deg_s, graded_->speed_per_deg_s * turn_deg);
    return turn_deg;
  }
  // pose_ is still the head's pose before this step.
  const Vec3 to_target =
      (geometry_.TargetPoint(eyes_target, viewer, pose_) - pose_.cyclopean).normalized();
  const bool target_out_of_range =
      geometry_.head_trigger().Excludes(pose_.world.conjugate() * to_target);
  if (!tracking_ && !target_out_of_range) return std::nullopt;
  live_goal_ = goal();
  const double goal_distance =
      std::hypot(live_goal_.yaw - state_.angles.yaw, live_goal_.pitch - state_.angles.pitch);
  if (!(goal_distance > DegToRad(model_.retarget_deg))) return std::nullopt;
  shift_active_ = true;
  shift_start_ = t;
  shift_target_ = eyes_target.target;
  planned_ = false;
  graded_turn_ = false;
  shift_model_ = model_;
  // A large gaze shift (|θhead − θeye| beyond the eye range) may bring a blink.
  if (!target_out_of_range) return std::nullopt;
  return RadToDeg(goal_distance);
}

void Head::Move(double t, double dt, bool pose_wanted, std::vector<GazeEvent>& events) {
  // The goal follows the viewer during a shift (and always when tracking the face);
  // otherwise the head settles on the goal it last had.
  // A graded turn keeps the goal it planned.
  if (!graded_turn_ && (shift_active_ || tracking_)) {
    goal_ = live_goal_;
  }
  if (torso_yaw_limit_ == 0.0) {
    state_ = StepHead(state_, goal_, graded_ ? shift_model_ : model_, dt);
  } else {
    // The torso widens the head's reach relative to the body; relative to the
    // torso the neck's limit stays hard.
    HeadModel reach = graded_ ? shift_model_ : model_;
    reach.yaw_limit_deg += RadToDeg(torso_yaw_limit_);
    state_ = StepHead(state_, goal_, reach, dt);
    const YawPitch within = geometry_.WithinNeck(state_.angles, torso_yaw_);
    if (within.yaw != state_.angles.yaw) state_.velocity.yaw = 0.0;
    state_.angles = within;
  }
  if (shift_active_) Settle(t, events);
  // The next step's trigger reads the pose unless a shift is under way.
  pose_current_ = false;
  if (pose_wanted || !shift_active_) Pose(t);
}

void Head::Settle(double t, std::vector<GazeEvent>& events) {
  // Measured to the goal as far as the neck can reach it about the torso now:
  // a goal past the neck's limit ends the shift at the limit.
  const YawPitch reachable = geometry_.WithinNeck(goal_, torso_yaw_);
  if (HypotBelow(reachable.yaw - state_.angles.yaw, reachable.pitch - state_.angles.pitch,
                 DegToRad(model_.settle_deg))) {
    shift_active_ = false;
    graded_turn_ = false;
    GazeEvent event;
    event.type = EventType::kHeadShift;
    event.t0 = shift_start_;
    event.t1 = t;
    events.push_back(event);
  }
}

bool Head::AtRest(double dt) const {
  // Tracking the face is resting too while the viewer holds still: the goal it
  // follows holds still with them.
  if (shift_active_ || planned_ || !yaw_sway_.empty() || !pitch_sway_.empty() ||
      !roll_sway_.empty() || torso_yaw_limit_ != 0.0) {
    return false;
  }
  const HeadState next = StepHead(state_, goal_, graded_ ? shift_model_ : model_, dt);
  return next.angles.yaw == state_.angles.yaw && next.angles.pitch == state_.angles.pitch &&
         next.velocity.yaw == state_.velocity.yaw && next.velocity.pitch == state_.velocity.pitch;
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
