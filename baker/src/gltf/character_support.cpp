#include "gltf/character_support.h"

#include <cctype>

namespace gazebake::io {

// Lower case, letters and digits only, after any "prefix:" (e.g. mixamorig:).
std::string NormalisedName(const std::string& name) {
  const size_t colon = name.rfind(':');
  const std::string tail = colon == std::string::npos ? name : name.substr(colon + 1);
  std::string out;
  for (char c : tail) {
    if (std::isalnum(static_cast<unsigned char>(c))) {
      out.push_back(static_cast<char>(std::tolower(static_cast<unsigned char>(c))));
    }
  }
  return out;
}

// Orthonormal frame with +Z along `forward` and +Y toward `up`.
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

// Rotation taking the body frame (+Z forward, +Y up) to the world.
Quat BodyRotation(const Vec3& body_forward) { return Quat(LookFrame(body_forward, Vec3::UnitY())); }

std::string NodeLabel(const GltfCharacter& character, int node) {
  const std::string& name = character.nodes[size_t(node)].name;
  return "node " + std::to_string(node) + (name.empty() ? "" : " '" + name + "'");
}

}  // namespace gazebake::io
