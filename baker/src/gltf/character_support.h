#pragma once
// Small helpers the glTF character code shares: names and labels.
#include <Eigen/Geometry>
#include <string>

#include "gazebake/character.h"
#include "gazebake/retarget.h"  // LookFrame, BodyRotation
#include "gazebake_io/gltf_character.h"

namespace gazebake::io {

// Lower case, letters and digits only, after any "prefix:" (e.g. mixamorig:).
std::string NormalisedName(const std::string& name);

// "node 3 'Head'", for messages and reports.
std::string NodeLabel(const GltfCharacter& character, int node);

}  // namespace gazebake::io
