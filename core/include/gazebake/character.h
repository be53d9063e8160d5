#pragma once
// The character's head in its rest pose, in world space.
#include "gazebake/gaze_math.h"

namespace gazebake {

struct CharacterHead {
  // The body's frame: its +Z is the character's forward, +Y its up.
  Quat body_rotation = Quat::Identity();
  // The point the head rotates about (the top of the neck).
  Vec3 head_pivot = Vec3(0.0, 1.52, 0.0);
  // Eye centres relative to the pivot, in the body frame, head at rest.
  // The character's left is +X.
  Vec3 left_eye_offset = Vec3(0.032, 0.08, 0.07);
  Vec3 right_eye_offset = Vec3(-0.032, 0.08, 0.07);
  // Optional neck: when neck_share > 0 the neck turns by that fraction of the
  // head's rotation about neck_pivot, carrying the head pivot with it, and the
  // head turns the rest.
  Vec3 neck_pivot = Vec3(0.0, 1.45, 0.0);
  double neck_share = 0.0;
  // The point a torso turns about (the base of the chest), for models whose
  // torso turns (TurningTorso); it carries the neck and head with it.
  Vec3 torso_pivot = Vec3(0.0, 1.2, 0.0);
};

// Where a torso turns when nothing says: this far below the head's pivot.
inline constexpr double kTorsoBelowHeadM = 0.32;

// A character standing at the origin, facing +Z, eyes 1.60 m above the ground.
inline CharacterHead DefaultCharacterHead() { return CharacterHead{}; }

}  // namespace gazebake
