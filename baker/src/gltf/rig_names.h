#pragma once
// The rig-name table (blender_addon/gazebake_blender/rig_names.json, compiled
// in): known rigs by the bones they are recognised by, then generic names. The
// Blender add-on reads the same file.
#include <set>
#include <string>
#include <vector>

namespace gazebake::io {

struct RigProfile {
  std::string name;
  std::vector<std::string> when;  // exact node/bone names that must all exist
  bool aim = false;               // eyes are driven by aim targets ("mode": "aim")
  std::string left_eye, right_eye, head, neck, torso;
  std::vector<std::string> neck_alternatives;
  std::vector<std::string> blink;      // exact morph target / shape key names
  std::vector<std::string> eye_bones;  // aim rigs: the bones the eyes are (left, right)
  std::string note;
};

struct RigNames {
  std::vector<RigProfile> profiles;  // in the order they are tried
  // Normalised names (NormalisedName).
  std::set<std::string> left_eye, right_eye, head, neck, torso, blink, blink_pair;
};

// Parses the compiled-in table; it is checked by the tests, so a malformed
// table is a programming error (asserted).
RigNames KnownRigNames();

}  // namespace gazebake::io
