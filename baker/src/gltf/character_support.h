#pragma once
// Small helpers the glTF character code shares: names, labels, look frames.
#include <Eigen/Geometry>
#include <string>

#include "gazebake/character.h"
#include "gazebake_io/gltf_character.h"

namespace gazebake::io {

// Lower case, letters and digits only, after any "prefix:" (e.g. mixamorig:).
std::string NormalisedName(const std::string& name);

// Orthonormal frame with +Z along `forward` and +Y toward `up`.
Eigen::Matrix3d LookFrame(const Vec3& forward, const Vec3& up);

// Rotation taking the body frame (+Z forward, +Y up) to the world.
Quat BodyRotation(const Vec3& body_forward);

// "node 3 'Head'", for messages and reports.
std::string NodeLabel(const GltfCharacter& character, int node);

}  // namespace gazebake::io
