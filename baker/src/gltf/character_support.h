#pragma once
// Small helpers the glTF character code shares: names and labels.
#include <Eigen/Geometry>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "gazebake/character.h"
#include "gazebake/retarget.h"  // LookFrame, BodyRotation
#include "gazebake_io/gltf_character.h"

namespace gazebake::io {

// Lower case, letters and digits only, after any "prefix:" (e.g. mixamorig:).
std::string NormalisedName(const std::string& name);
// The normalised names after each separator ('_', '.', '-', ' ', '|') of the
// part after any "prefix:", longest first: what a bone answers to when its
// whole name matches nothing ("mixamorig_Head" is "head", "CC_Base_L_Eye"
// "baseleye", "leye", "eye"). The add-on's core.prefix_free_names is the same rule.
std::vector<std::string> PrefixFreeNames(const std::string& name);
// A profile's node name as files spell it: exactly, or with the prefix's ':'
// written '_' ("mixamorig:Head" as "mixamorig_Head", after re-exports).
std::vector<std::string> ProfileNameSpellings(const std::string& name);

// "node 3 'Head'", for messages and reports.
std::string NodeLabel(const GltfCharacter& character, int node);
// " [VRM 1.0 humanoid]": where a rig part came from, after it in reports; ""
// for no source.
std::string SourceSuffix(const std::string& source);

// A JSON integer as an index below `count`, checked as the 64-bit integer it
// is (4294967299 is not 3); empty for anything else.
std::optional<int> IndexBelow(const nlohmann::json& value, size_t count);
std::optional<int> IndexBelow(const nlohmann::ordered_json& value, size_t count);

}  // namespace gazebake::io
