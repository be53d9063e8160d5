#include "gazebake/retarget.h"

#include <algorithm>
#include <cassert>

namespace gazebake {

Eigen::Matrix3d LookFrame(const Vec3& forward, const Vec3& up) {
  const Vec3 z = forward.normalized();
  Vec3 x = up.cross(z);
  if (x.norm() < 1e-9) x = Vec3::UnitX().cross(z);
  x.normalize();
  const Vec3 y = z.cross(x);
  Eigen::Matrix3d m;
  m.col(0) = x;
  m.col(1) = y;
  m.col(2) = z;
  return m;
}

LidShapeWeights LidShapes(double lid_deg, double range_deg) {
  return {std::clamp(lid_deg / range_deg, 0.0, 1.0), std::clamp(-lid_deg / range_deg, 0.0, 1.0)};
}

Quat BodyRotation(const Vec3& body_forward) { return Quat(LookFrame(body_forward, Vec3::UnitY())); }

Quat PartGazeOrientation(RigPart part, const Quat& body, const TrackFrames& frames, size_t i,
                         double neck_share) {
  const bool torso = !frames.torso_rotation.empty();
  switch (part) {
    case RigPart::kTorso:
      return torso ? body * frames.torso_rotation[i] : body;
    case RigPart::kNeck:
      if (torso) {
        const Quat& turn = frames.torso_rotation[i];
        return body * turn *
               Quat::Identity().slerp(neck_share, turn.conjugate() * frames.head_rotation[i]);
      }
      return body * Quat::Identity().slerp(neck_share, frames.head_rotation[i]);
    case RigPart::kHead:
      return body * frames.head_rotation[i];
    case RigPart::kLeftEye:
      return body * frames.head_rotation[i] * frames.left_eye_rotation[i];
    case RigPart::kRightEye:
      return body * frames.head_rotation[i] * frames.right_eye_rotation[i];
  }
  return body;
}

RetargetJoint WithRestAxes(RetargetJoint joint, const Quat& body) {
  const Quat rest_to_local = joint.rest_world.conjugate();
  joint.forward = rest_to_local * (body * Vec3::UnitZ());
  joint.up = rest_to_local * (body * Vec3::UnitY());
  return joint;
}

std::vector<RetargetedJoint> Retarget(const std::vector<RetargetJoint>& joints, const Quat& body,
                                      const TrackFrames& frames, double neck_share) {
  return Retarget(joints, body, frames, neck_share, {});
}

std::vector<RetargetedJoint> Retarget(const std::vector<RetargetJoint>& joints, const Quat& body,
                                      const TrackFrames& frames, double neck_share,
                                      const std::vector<Quat>& previous_local) {
  assert(previous_local.empty() || previous_local.size() == joints.size());
  const size_t n = frames.size();
  std::vector<RetargetedJoint> out(joints.size());
  for (size_t j = 0; j < joints.size(); ++j) {
    const RetargetJoint& joint = joints[j];
    assert(joint.driven_ancestor < static_cast<int>(j));
    const Eigen::Matrix3d axes_inverse = LookFrame(joint.forward, joint.up).transpose();
    std::vector<Quat>& world = out[j].world;
    std::vector<Quat>& local = out[j].local;
    world.resize(n);
    local.resize(n);
    for (size_t i = 0; i < n; ++i) {
      const Quat gaze = PartGazeOrientation(joint.part, body, frames, i, neck_share);
      world[i] =
          Quat(LookFrame(gaze * Vec3::UnitZ(), gaze * Vec3::UnitY()) * axes_inverse).normalized();
      // The parent turns with its nearest driven ancestor.
      Quat parent_world = joint.parent_rest_world;
      if (joint.driven_ancestor >= 0) {
        const RetargetJoint& ancestor = joints[size_t(joint.driven_ancestor)];
        parent_world = out[size_t(joint.driven_ancestor)].world[i] *
                       ancestor.rest_world.conjugate() * joint.parent_rest_world;
      }
      Quat q = (parent_world.conjugate() * world[i]).normalized();
      // One hemisphere throughout: no sign flips between keys.
      const bool flip = i > 0                     ? q.dot(local[i - 1]) < 0.0
                        : !previous_local.empty() ? q.dot(previous_local[j]) < 0.0
                                                  : q.w() < 0.0;
      if (flip) q.coeffs() = -q.coeffs();
      local[i] = q;
    }
  }
  return out;
}

TrackFrames WithGazeOnHead(const TrackFrames& frames) {
  assert(frames.eye_yaw_deg.size() == frames.size() &&
         frames.eye_pitch_deg.size() == frames.size());
  TrackFrames carried = frames;
  for (size_t i = 0; i < frames.size(); ++i) {
    const Quat gaze =
        YawPitchRotation({DegToRad(frames.eye_yaw_deg[i]), DegToRad(frames.eye_pitch_deg[i])});
    carried.head_rotation[i] = (frames.head_rotation[i] * gaze).normalized();
    carried.left_eye_rotation[i] = Quat::Identity();
    carried.right_eye_rotation[i] = Quat::Identity();
    carried.eye_yaw_deg[i] = 0.0;
    carried.eye_pitch_deg[i] = 0.0;
  }
  return carried;
}

Quat RestRelativeRotation(const RetargetJoint& joint, const Quat& local) {
  // rest_local = parent_rest^-1 * rest, so rest_local^-1 * local = rest^-1 * parent_rest * local.
  return (joint.rest_world.conjugate() * joint.parent_rest_world * local).normalized();
}

}  // namespace gazebake
