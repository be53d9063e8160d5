#include "parts/geometry.h"

#include <algorithm>

#include "gazebake/head_motion.h"

namespace gazebake::parts {

HeadPose Geometry::PoseFor(YawPitch head, double torso_yaw, double roll) const {
  const CharacterHead& character = character_;
  if (torso_yaw != 0.0) {
    // Posed relative to the torso, then carried by its turn about its pivot:
    // body * turn * head_in_torso = body * head, since yaws about one axis add.
    HeadPose pose = PoseFor({head.yaw - torso_yaw, head.pitch}, 0.0, roll);
    const Quat turn = character.body_rotation * Quat(Eigen::AngleAxisd(torso_yaw, Vec3::UnitY())) *
                      character.body_rotation.conjugate();
    auto carry = [&](const Vec3& p) -> Vec3 {
      return character.torso_pivot + turn * (p - character.torso_pivot);
    };
    pose.world = (turn * pose.world).normalized();
    pose.pivot = carry(pose.pivot);
    pose.left_eye = carry(pose.left_eye);
    pose.right_eye = carry(pose.right_eye);
    pose.cyclopean = 0.5 * (pose.left_eye + pose.right_eye);
    return pose;
  }
  HeadPose pose;
  pose.world = character.body_rotation * YawPitchRotation(head);
  if (roll != 0.0) pose.world = pose.world * Quat(Eigen::AngleAxisd(roll, Vec3::UnitZ()));
  pose.pivot = character.head_pivot;
  if (character.neck_share > 0.0) {
    // The neck's part of the head's rotation, as a rotation in the world.
    const Quat head_in_world = pose.world * character.body_rotation.conjugate();
    const Quat neck_in_world = Quat::Identity().slerp(character.neck_share, head_in_world);
    pose.pivot =
        character.neck_pivot + neck_in_world * (character.head_pivot - character.neck_pivot);
  }
  pose.left_eye = pose.pivot + pose.world * character.left_eye_offset;
  pose.right_eye = pose.pivot + pose.world * character.right_eye_offset;
  pose.cyclopean = 0.5 * (pose.left_eye + pose.right_eye);
  return pose;
}

Vec3 Geometry::FaceCentre(const ViewerPose& viewer, int target) const {
  const FaceLayout& layout = this->layout(target);
  return viewer.position +
         viewer.rotation * (layout.tracked_to_origin + layout.Offset(Region::kPN));
}

Vec3 Geometry::TargetPoint(const FixationTarget& target, const ViewerPose& viewer,
                           const HeadPose& pose) const {
  if (target.is_region) {
    const FaceLayout& layout = this->layout(target.target);
    return viewer.position +
           viewer.rotation * (layout.tracked_to_origin + layout.Offset(target.region));
  }
  const Vec3 face = FaceCentre(viewer, target.target);
  const double distance = (face - pose.cyclopean).norm();
  if (target.averted) {
    // Away from the face by `away`, in the body's frame: where the eyes go does
    // not swing with the head's own motion.
    YawPitch direction =
        DirectionYawPitch(character_.body_rotation.conjugate() * (face - pose.cyclopean));
    direction.yaw += target.away.yaw;
    direction.pitch += target.away.pitch;
    return pose.cyclopean + character_.body_rotation * (YawPitchDirection(direction) * distance);
  }
  // An eye rotation relative to the head, at the distance of the viewer's face.
  return pose.cyclopean + pose.world * (YawPitchDirection(target.head_direction) * distance);
}

AimGoal Geometry::Aim(const Vec3& point, const HeadPose& pose) const {
  const Vec3 offset = point - pose.cyclopean;
  AimGoal goal;
  goal.distance = std::max(offset.norm(), 1e-3);
  const Vec3 in_head = pose.world.conjugate() * (offset / goal.distance);
  goal.direction = pose.world * ClampToCone(in_head, eye_limit_);
  return goal;
}

YawPitch Geometry::WithinNeck(YawPitch total, double torso_yaw) const {
  if (torso_yaw == 0.0) return ClampHeadAngles(total, head_model_);
  // Angles within the limits come back exactly as they were (no round trip
  // through the torso's frame), so callers can tell a clamp by comparing.
  const double limit = DegToRad(head_model_.yaw_limit_deg);
  const double relative = total.yaw - torso_yaw;
  const YawPitch clamped = ClampHeadAngles({0.0, total.pitch}, head_model_);
  const double yaw = relative > limit    ? torso_yaw + limit
                     : relative < -limit ? torso_yaw - limit
                                         : total.yaw;
  return {yaw, clamped.pitch};
}

YawPitch Geometry::FaceDirection(const ViewerPose& viewer, int target) const {
  const Vec3 in_body =
      character_.body_rotation.conjugate() * (FaceCentre(viewer, target) - character_.head_pivot);
  return DirectionYawPitch(in_body);
}

YawPitch Geometry::HeadGoal(const ViewerPose& viewer, int target, double torso_yaw) const {
  return WithinNeck(FaceDirection(viewer, target), torso_yaw);
}

YawPitch Geometry::HeadGoal(const ViewerPose& viewer, const FixationTarget& target,
                            double torso_yaw) const {
  return HeadGoalFrom(FaceDirection(viewer, target.target), target, torso_yaw);
}

YawPitch Geometry::HeadGoalFrom(YawPitch face_direction, const FixationTarget& target,
                                double torso_yaw) const {
  if (target.averted) {
    face_direction.yaw += target.away.yaw;
    face_direction.pitch += target.away.pitch;
  }
  return WithinNeck(face_direction, torso_yaw);
}

double Geometry::FaceYaw(const ViewerPose& viewer, int target) const {
  return FaceDirection(viewer, target).yaw;
}

}  // namespace gazebake::parts
