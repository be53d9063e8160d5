#pragma once
// The head: whether a head shift starts (the eyes' target beyond their range,
// or always tracking the face), the turn toward the viewer's face, and when
// the shift settles (MODEL.md §6).
#include <optional>
#include <vector>

#include "gazebake/head_motion.h"
#include "gazebake/model.h"
#include "gazebake/track.h"
#include "parts/geometry.h"

namespace gazebake::parts {

class Head {
 public:
  Head(const Geometry& geometry, const HeadModel& model) : geometry_(geometry), model_(model) {}

  // Settled, facing the viewer within the neck's limits.
  void Start(const ViewerPose& viewer);
  // The first half of a step: checks whether a head shift starts at t, given
  // where the eyes' target is. When one starts because the target left the
  // eye range (a gaze shift, which may bring a blink): the shift's size in degrees.
  std::optional<double> Trigger(double t, const ViewerPose& viewer,
                                const FixationTarget& eyes_target);
  // The second half: turns the head over dt; a shift that settles is logged.
  void Move(double t, double dt, std::vector<GazeEvent>& events);
  // A shift still under way at the end of the bake, logged as truncated.
  void Finish(double t_end, std::vector<GazeEvent>& events) const;

  YawPitch angles() const { return state_.angles; }
  const HeadPose& pose() const { return pose_; }

 private:
  const Geometry& geometry_;
  const HeadModel& model_;
  HeadState state_;
  HeadPose pose_;  // of state_.angles
  YawPitch goal_;
  YawPitch live_goal_;  // from Trigger, for Move
  bool shift_active_ = false;
  double shift_start_ = 0.0;
};

}  // namespace gazebake::parts
