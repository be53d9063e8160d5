#pragma once
// The torso: still (the paper), or turning about the body's up axis when the
// viewer's face is beyond the neck's comfortable reach (TurningTorso).
#include <optional>

#include "gazebake/head_motion.h"
#include "gazebake/model.h"
#include "parts/geometry.h"

namespace gazebake::parts {

class Torso {
 public:
  Torso(const Geometry& geometry, const TorsoLaw& law);

  // Whether the torso can turn at all (a track without it has no torso channel).
  bool turns() const { return law_.has_value(); }
  // Settled at t, at its goal for the viewer (scene target `target`, at `viewer`).
  void Start(const ViewerPose& viewer, int target);
  // Over dt toward the goal for the viewer; a turn starts when the goal is
  // more than the law's retarget angle away and ends within its settle angle.
  // `face`, where not null, is the Geometry::FaceDirection of `target` at `viewer`.
  void Move(double dt, const ViewerPose& viewer, int target, const YawPitch* face = nullptr);
  // The torso's yaw relative to the body (radians; + toward the character's left).
  double yaw() const { return state_.angles.yaw; }
  // Its yaw limit (radians; 0 when it does not turn).
  double yaw_limit() const;

 private:
  // The yaw the torso takes for the viewer: the face's yaw beyond the onset, within the limit.
  double Goal(double face_yaw) const;

  const Geometry& geometry_;
  std::optional<TurningTorso> law_;
  HeadModel motion_;  // the torso's turn, as a yaw-only bounded-speed motion
  HeadState state_;
  double goal_ = 0.0;
  bool turning_ = false;
};

}  // namespace gazebake::parts
