#pragma once
// The viewer as the character's (possibly moving) body sees it: the model
// runs in the body's rest frame (simulation.h, BodyMotion).
#include <algorithm>
#include <optional>
#include <vector>

#include "gazebake/simulation.h"
#include "gazebake/trajectory.h"

namespace gazebake::parts {

class ViewerInBody {
 public:
  ViewerInBody(const ViewerTrajectory& viewer, const std::optional<BodyMotion>& motion)
      : viewer_(viewer),
        cursor_(viewer),
        motion_spec_(motion),
        motion_(motion ? std::optional<ViewerTrajectory>(ViewerTrajectory(motion->poses))
                       : std::nullopt) {}

  // At any time, by binary search.
  ViewerPose At(double t) const;
  // For the steps, whose times only increase: by cursors.
  ViewerPose StepAt(double t);
  // Until when the viewer, as the body sees it, holds exactly still from t.
  double StillUntil(double t) const {
    const double viewer = viewer_.StillUntil(t);
    return motion_ ? std::min(viewer, motion_->StillUntil(t)) : viewer;
  }
  // With a moving body the viewer's motion as the body sees it has no simple
  // bound (MaxPointSpeed is the viewer's own).
  bool body_moves() const { return motion_.has_value(); }
  const ViewerTrajectory& trajectory() const { return viewer_; }

 private:
  const ViewerTrajectory& viewer_;
  TrajectoryCursor cursor_;
  const std::optional<BodyMotion>& motion_spec_;
  const std::optional<ViewerTrajectory> motion_;  // the body's, when it moves
  std::optional<TrajectoryCursor> motion_cursor_;
};

// Every target of the scene as the body sees it, by index (the one viewer of
// a bake without a scene is target 0).
class TargetsInBody {
 public:
  TargetsInBody(const std::vector<const ViewerTrajectory*>& trajectories,
                const std::optional<BodyMotion>& motion) {
    targets_.reserve(trajectories.size());
    for (const ViewerTrajectory* trajectory : trajectories)
      targets_.emplace_back(*trajectory, motion);
  }
  ViewerInBody& operator[](int target) { return targets_[static_cast<size_t>(target)]; }
  const ViewerInBody& operator[](int target) const { return targets_[static_cast<size_t>(target)]; }
  bool body_moves() const { return targets_.front().body_moves(); }

 private:
  std::vector<ViewerInBody> targets_;
};

}  // namespace gazebake::parts
