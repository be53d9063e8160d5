#pragma once
// The rig of a glTF character: which nodes are the eyes, head and neck, and
// which morph targets blink; detected (VRM, node names) or from a rig file.
#include <optional>
#include <string>
#include <vector>

#include "gazebake/character.h"
#include "gazebake/status.h"
#include "gazebake_io/gltf_character.h"

namespace gazebake::io {

// One animated node of the rig: its local forward and up axes (in its own space)
// default to the body's forward and up at rest.
struct RigNode {
  int node = -1;
  std::optional<Vec3> forward;
  std::optional<Vec3> up;
};

struct BlinkBind {
  int node = -1;    // a node with a mesh
  int target = -1;  // morph target index
  double weight = 1.0;
};

// Where each part of a rig came from ("VRM 1.0 humanoid", "node names",
// "morph target names", "rig file r.json", ...), for `gazebake inspect`;
// empty for a part the rig does not have.
struct RigSources {
  std::string left_eye;
  std::string right_eye;
  std::string head;
  std::string neck;
  std::string torso;
  std::string blink;
  std::string lids;
  std::string facing;
};

struct Rig {
  std::string source;  // how it was found: "VRM 1.0", "VRM 0.x", "node names", or the rig file
  RigSources from;     // part by part
  RigNode left_eye;
  RigNode right_eye;
  RigNode head;
  std::optional<RigNode> neck;
  double neck_share = 0.0;  // of the head's rotation
  // The chest: turned by models whose torso turns (optional; without it the
  // head and neck carry the torso's turn too).
  std::optional<RigNode> torso;
  std::vector<BlinkBind> blinks;
  // Upper-lid follow (models with FollowingLids): morphs that raise and lower
  // the lids, at full weight when the lids' offset is lid_range_deg.
  std::vector<BlinkBind> lid_up;
  std::vector<BlinkBind> lid_down;
  double lid_range_deg = 20.0;
  Vec3 body_forward = Vec3::UnitZ();  // world; up is +Y
};

// What detection found, and what it could not; for `gazebake inspect`.
struct RigDetection {
  Rig rig;
  std::vector<std::string> missing;  // e.g. "left eye"; empty when the rig is complete
  std::vector<std::string> notes;
  // Parts of the file that say something impossible (e.g. a VRM blink bound to
  // a morph target the mesh does not have): the rig cannot be used.
  std::vector<std::string> problems;
};

RigDetection DetectRig(const GltfCharacter& character);
// The rig file format "gazebake-rig" (docs/characters.md). Version 2 adds to
// detection (the parts it names replace the detected ones), version 1
// replaces it. The result is complete (missing is empty); its notes say what
// detection found that the file displaced.
Result<RigDetection> ParseRigJson(const std::string& text, const std::string& source,
                                  const GltfCharacter& character);
Result<RigDetection> LoadRig(const std::string& path, const GltfCharacter& character);
// A human-readable report of the file and its rig.
std::string InspectReport(const GltfCharacter& character, const RigDetection& detection);

// The character's head for the simulation, from the rest pose.
CharacterHead CharacterHeadFromRig(const GltfCharacter& character, const Rig& rig);

}  // namespace gazebake::io
