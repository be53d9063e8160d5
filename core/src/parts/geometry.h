#pragma once
// Where things are at one instant: the character's head posed at given angles,
// the viewer's face regions, and where the eyes must aim to see a target.
// Shared by the parts of the simulation; holds no state of its own.
#include <utility>
#include <vector>

#include "gazebake/character.h"
#include "gazebake/face_layout.h"
#include "gazebake/fixation_sequence.h"
#include "gazebake/gaze_math.h"
#include "gazebake/model.h"
#include "gazebake/trajectory.h"

namespace gazebake::parts {

// The character's head at one instant.
struct HeadPose {
  Quat world;  // head frame to world
  Vec3 pivot;
  Vec3 left_eye;
  Vec3 right_eye;
  Vec3 cyclopean;
};

// Where the eyes aim: a direction from the cyclopean point and a distance.
struct AimGoal {
  Vec3 direction;  // world, limited to the eye range
  double distance = 1.0;
};

class Geometry {
 public:
  // One layout per scene target, in the scene's order (an object's is PointLayout()).
  Geometry(const CharacterHead& character, std::vector<FaceLayout> layouts, const GazeModel& model)
      : character_(character),
        layouts_(std::move(layouts)),
        head_model_(model.head),
        eye_range_(DegToRad(model.eye_range_deg)),
        eye_limit_(DegToRad(EyeLimitDeg(model))),
        head_trigger_(DegToRad(HeadTriggerDeg(model))) {}
  // A single viewer.
  Geometry(const CharacterHead& character, const FaceLayout& layout, const GazeModel& model)
      : Geometry(character, std::vector<FaceLayout>{layout}, model) {}

  // The eyes' comfortable range (MODEL.md §6: 20 degrees).
  const Cone& eye_range() const { return eye_range_; }
  // How far the eyes can turn in the head: the eye range, or with combined
  // gaze shifts (GradedHead::oculomotor_range_deg) the oculomotor range.
  const Cone& eye_limit() const { return eye_limit_; }
  // A target outside this cone about the head's forward starts a head shift:
  // the eye range, or GradedHead::follow_deg.
  const Cone& head_trigger() const { return head_trigger_; }
  const FaceLayout& layout(int target) const { return layouts_[static_cast<size_t>(target)]; }

  // The head at `head` (relative to the body) rolled by `roll` about its
  // forward, the torso turned by `torso_yaw` (radians) about its pivot,
  // carrying neck and head with it.
  HeadPose PoseFor(YawPitch head, double torso_yaw = 0.0, double roll = 0.0) const;
  // `total` (relative to the body) with the head's yaw relative to the torso
  // and its pitch within the neck's limits.
  YawPitch WithinNeck(YawPitch total, double torso_yaw) const;
  // The centre of scene target `target`'s face (an object's point), for its pose `viewer`.
  Vec3 FaceCentre(const ViewerPose& viewer, int target) const;
  // The point the eyes aim at for `target`, its scene target at `viewer`.
  Vec3 TargetPoint(const FixationTarget& target, const ViewerPose& viewer,
                   const HeadPose& pose) const;
  AimGoal Aim(const Vec3& point, const HeadPose& pose) const;
  // The head angles (relative to the body) that face the viewer, within the
  // neck's limits about the torso's yaw.
  YawPitch HeadGoal(const ViewerPose& viewer, int target, double torso_yaw = 0.0) const;
  // The same for the eyes' target: an aversion's goal is turned away with it.
  YawPitch HeadGoal(const ViewerPose& viewer, const FixationTarget& target, double torso_yaw) const;
  // The same, from the FaceDirection of the target's pose.
  YawPitch HeadGoalFrom(YawPitch face_direction, const FixationTarget& target,
                        double torso_yaw) const;
  // The yaw of the viewer's face seen from the head's pivot at rest, relative
  // to the body, without limits.
  double FaceYaw(const ViewerPose& viewer, int target) const;
  // The viewer's face seen from the head's pivot at rest, relative to the body.
  YawPitch FaceDirection(const ViewerPose& viewer, int target) const;

 private:
  const CharacterHead& character_;
  const std::vector<FaceLayout> layouts_;
  const HeadModel& head_model_;
  static double EyeLimitDeg(const GazeModel& model) {
    const auto* graded = std::get_if<GradedHead>(&model.head_coordination);
    return graded != nullptr && graded->oculomotor_range_deg > 0.0 ? graded->oculomotor_range_deg
                                                                   : model.eye_range_deg;
  }
  static double HeadTriggerDeg(const GazeModel& model) {
    const auto* graded = std::get_if<GradedHead>(&model.head_coordination);
    return graded != nullptr && graded->follow_deg > 0.0 ? graded->follow_deg : model.eye_range_deg;
  }
  const Cone eye_range_;
  const Cone eye_limit_;
  const Cone head_trigger_;
};

}  // namespace gazebake::parts
