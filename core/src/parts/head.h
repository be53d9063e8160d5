#pragma once
// The head: whether a head shift starts (the eyes' target beyond their range,
// or always tracking the face), the turn toward the viewer's face, and when
// the shift settles (MODEL.md §6).
#include <cassert>
#include <limits>
#include <optional>
#include <vector>

#include "gazebake/head_motion.h"
#include "gazebake/model.h"
#include "gazebake/random.h"
#include "gazebake/track.h"
#include "parts/geometry.h"

namespace gazebake::parts {

class Head {
 public:
  Head(const Geometry& geometry, const HeadModel& model, const HeadCoordination& coordination,
       uint64_t seed);

  // Where the torso is (radians, relative to the body) and how far it may
  // turn: the head's angles stay relative to the body, its yaw within the
  // neck's limit about the torso's. Set before Start and each step's Trigger.
  void SetTorso(double yaw, double yaw_limit) {
    torso_yaw_ = yaw;
    torso_yaw_limit_ = yaw_limit;
  }
  // Settled at t, facing the viewer (scene target `target`, at `viewer`) within the neck's limits.
  void Start(double t, const ViewerPose& viewer, int target);
  // The first half of a step: checks whether a head shift starts at t, given
  // where the eyes' target is. When one starts because the target left the
  // eye range (a gaze shift, which may bring a blink): the shift's size in
  // degrees. `face`, where not null, is the Geometry::FaceDirection of the
  // eyes' target at `viewer`, computed before.
  std::optional<double> Trigger(double t, const ViewerPose& viewer,
                                const FixationTarget& eyes_target, const YawPitch* face = nullptr);
  // The second half: turns the head over dt; a shift that settles is logged.
  // Its pose is computed where wanted (frames, the eyes) and where the next
  // step's trigger reads it (no shift under way); elsewhere angles() and
  // pose() are not to be read until a step wants them.
  void Move(double t, double dt, bool pose_wanted, std::vector<GazeEvent>& events);
  // The eyes started a saccade at t of `gaze_deg` toward a target: with
  // graded coordination the head plans its share of the shift, to start after
  // its latency (the paper's head ignores this).
  void GazeShiftStarted(double t, double gaze_deg, const ViewerPose& viewer,
                        const FixationTarget& target);
  // A shift still under way at the end of the bake, logged as truncated.
  void Finish(double t_end, std::vector<GazeEvent>& events) const;
  // The start of the shift under way or planned (the event it will log);
  // infinity with none.
  double OpenSince() const {
    return shift_active_ ? shift_start_
           : planned_    ? planned_start_
                         : std::numeric_limits<double>::infinity();
  }

  // Where the head is, relative to the body: its turn plus any idle sway.
  YawPitch angles() const {
    assert(pose_current_);
    return current_;
  }
  // Its roll about its forward (radians; + tilts its top toward the character's right).
  double roll() const { return roll_; }
  double torso_yaw() const { return torso_yaw_; }
  const HeadPose& pose() const {
    assert(pose_current_);
    return pose_;
  }
  // Exactly still and staying so while the viewer and the eyes' target hold
  // still: no shift under way or planned, no idle sway, no torso turning it,
  // and a step of `dt` leaves its state as it is
  // to the bit (settled on its goal, or as close as doubles get).
  bool AtRest(double dt) const;
  bool tracks_face() const { return tracking_; }
  // A head shift is under way.
  bool shifting() const { return shift_active_; }

 private:
  const Geometry& geometry_;
  const HeadModel& model_;
  // The sway at t (zero without idle motion): three sinusoids per axis.
  YawPitch Idle(double t) const;
  double IdleRoll(double t) const;
  void Pose(double t);
  // Ends the shift under way if the head has come close enough to its goal.
  void Settle(double t, std::vector<GazeEvent>& events);

  double torso_yaw_ = 0.0;
  double torso_yaw_limit_ = 0.0;
  HeadState state_;
  YawPitch current_;           // state_.angles plus the sway
  HeadPose pose_;              // of current_
  bool pose_current_ = false;  // current_ and pose_ are of the last step
  struct Sway {
    double amplitude = 0.0;  // radians, per sinusoid
    double angular_frequency = 0.0;
    double phase = 0.0;
  };
  std::vector<Sway> yaw_sway_, pitch_sway_, roll_sway_;
  double roll_ = 0.0;
  YawPitch goal_;
  YawPitch live_goal_;  // from Trigger, for Move (set where Move follows it)
  bool shift_active_ = false;
  double shift_start_ = 0.0;
  // Graded coordination: the law, a planned turn and the limits of the one under way.
  std::optional<GradedHead> graded_;
  // Each planned turn's latency factor (GradedHead::latency_cv above 0).
  std::optional<Rng> latency_rng_;
  bool tracking_ = false;  // TrackingHead: the goal follows the viewer always
  bool planned_ = false;
  int planned_target_ = 0;    // the scene target a planned turn goes toward
  int shift_target_ = 0;      // and the one of the shift under way
  bool graded_turn_ = false;  // the shift under way is a planned share
  double planned_start_ = 0.0;
  YawPitch planned_goal_;
  HeadModel shift_model_;  // model_ with the turn's speed
};

}  // namespace gazebake::parts
