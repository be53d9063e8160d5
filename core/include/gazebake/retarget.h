#pragma once
// Retargeting: the rotations that give a rig's joints (glTF nodes, Blender
// bones) the orientations a bake asks of the neck, head and eyes. One place
// for this math: the glTF writer and the bone rotations the track carries for
// the Blender add-on (docs/characters.md) both come from here.
#include <vector>

#include "gazebake/gaze_math.h"
#include "gazebake/track.h"

namespace gazebake {

enum class RigPart { kTorso, kNeck, kHead, kLeftEye, kRightEye };

// The lids' shapes (glTF morph targets, VRM lookUp/lookDown, Blender shape
// keys) for the lids' offset `lid_deg` (+ up): each at full weight when the
// offset reaches range_deg, within [0, 1]. Every writer weighs them so.
struct LidShapeWeights {
  double up = 0.0;
  double down = 0.0;
};
inline constexpr double kDefaultLidRangeDeg = 20.0;  // about the eyes' range
LidShapeWeights LidShapes(double lid_deg, double range_deg);

// Orthonormal frame (columns x, y, z) with +Z along `forward` and +Y toward `up`.
Eigen::Matrix3d LookFrame(const Vec3& forward, const Vec3& up);

// Rotation taking the body frame (+Z forward, +Y up) to the world.
Quat BodyRotation(const Vec3& body_forward);

// The world orientation of `part`'s gaze frame (+Z where it looks, +Y its up)
// at frame i: the body's rotation, then the torso's (identity for a track
// without a torso channel), the head's (for the neck, the neck's share of the
// head's rotation relative to the torso), then the eye's.
Quat PartGazeOrientation(RigPart part, const Quat& body, const TrackFrames& frames, size_t i,
                         double neck_share);

// For a character without eyes (head-only gaze): the frames with the head
// carrying the gaze. Each frame's head rotation becomes the head's turn
// composed with the cyclopean gaze relative to it (so the face points where
// the eyes would look, from where they would look: the head keeps its own law,
// shifts and VOR, and the eyes' saccades and pursuit ride on it); the eyes are
// then at rest in the head (their rotations identity, their angles 0).
TrackFrames WithGazeOnHead(const TrackFrames& frames);

struct RetargetJoint {
  RigPart part = RigPart::kHead;
  Quat rest_world = Quat::Identity();         // the joint's rest orientation, local to world
  Quat parent_rest_world = Quat::Identity();  // its parent's; identity for a root
  // Index of an earlier joint in the list: the nearest ancestor that is driven
  // too (a parent in between moves with it); -1 for none.
  int driven_ancestor = -1;
  // The part's gaze axes in the joint's local frame: where it looks and its up.
  Vec3 forward = Vec3::UnitZ();
  Vec3 up = Vec3::UnitY();
};

// The gaze axes a joint has when its rest pose looks along the body's forward.
RetargetJoint WithRestAxes(RetargetJoint joint, const Quat& body);

struct RetargetedJoint {
  std::vector<Quat> world;  // per frame: the joint's orientation, local to world
  std::vector<Quat> local;  // per frame: its rotation relative to its parent, one hemisphere
};

// Per joint, per frame of `frames`, the orientation asked of it and the local
// rotation that gives it under its driven ancestor's new orientation.
std::vector<RetargetedJoint> Retarget(const std::vector<RetargetJoint>& joints, const Quat& body,
                                      const TrackFrames& frames, double neck_share);
// The same for frames that continue earlier ones (a bake retargeted a chunk at
// a time): `previous_local` holds each joint's local rotation on the frame
// before frames[0], so the hemisphere carries on from it; the chunks then give
// the whole's rotations to the bit. Empty: frames[0] is the first frame.
std::vector<RetargetedJoint> Retarget(const std::vector<RetargetJoint>& joints, const Quat& body,
                                      const TrackFrames& frames, double neck_share,
                                      const std::vector<Quat>& previous_local);

// A local rotation as the rotation from the joint's rest pose, in its rest
// frame (a Blender pose bone's rotation_quaternion): rest_local^-1 * local.
Quat RestRelativeRotation(const RetargetJoint& joint, const Quat& local);

}  // namespace gazebake
