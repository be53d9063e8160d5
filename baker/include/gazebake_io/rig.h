#pragma once
// The rig of a glTF character: which nodes are the eyes, head and neck, and
// which morph targets blink; detected (VRM, node names) or from a rig file.
#include <optional>
#include <string>
#include <vector>

#include "gazebake/character.h"
#include "gazebake/retarget.h"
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

// Eyes moved by morph targets: ARKit-style shapes per eye (eyeLookOutLeft,
// ...), or the four shapes of a VRM lookAt of type expression (VRM 1.0) or
// BlendShape (VRM 0.x), which read the cyclopean gaze through the file's range
// maps. A shape's weight is min(angle, input_max_deg) / input_max_deg *
// output_scale, times the bind's weight, added to the target's default.
enum class LookDirection { kLeft, kRight, kUp, kDown };  // the character's left, right, up, down
enum class LookEye { kBoth, kLeft, kRight };             // kBoth: the cyclopean gaze
struct LookShape {
  BlinkBind bind;
  LookDirection direction = LookDirection::kLeft;
  LookEye eye = LookEye::kBoth;
  double input_max_deg = 90.0;
  double output_scale = 1.0;
};
// The angle at which an ARKit eye shape reaches full weight: about the eye's
// mechanical range (people move the eyes up to some 45-55° from the
// primary position, Guitton & Volle 1987), so a shape at 1 is an eye at its limit.
inline constexpr double kArkitEyeShapeRangeDeg = 45.0;
// Eyes without nodes: the model's two eyes stand this far apart about the
// gaze origin (an adult's interpupillary distance, about 63 mm: Dodgson 2004).
inline constexpr double kEyesWithoutNodesApartM = 0.064;
// A VRM lookAt origin farther than this from the eye bones' midpoint gets a
// notice: 2 cm is about 1 degree of parallax at 1 m.
inline constexpr double kLookAtOriginNoticeM = 0.02;
// Where a head without eyes looks from, relative to its pivot in the body's
// frame (up, forward): where the default character's eyes are.
inline const Vec3 kFacePointFromHeadPivot = Vec3(0.0, 0.08, 0.07);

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
  std::string look_shapes;
  std::string gaze_origin;
  std::string look_at_origin;
  std::string facing;
};

struct Rig {
  std::string source;  // how it was found: "VRM 1.0", "VRM 0.x", "node names", or the rig file
  RigSources from;     // part by part
  // The eyes, when they have no nodes (blend-shape eyes): where they aim from
  // (world, rest pose; VRM's head + lookAt offset). Eye shapes move them.
  std::optional<Vec3> gaze_origin;
  std::vector<LookShape> look_shapes;
  // No eyes at all (no nodes, no shapes, not a VRM whose lookAt moves them):
  // the head carries the gaze (WithGazeOnHead), aimed from gaze_origin.
  bool head_carries_gaze = false;
  // A VRM whose lookAt moves the eyes by shapes and has no eye bones: the
  // runtime's lookAt (a .vrma's) or the shapes move the eyes from gaze_origin.
  bool eyes_by_look_at = false;
  // A VRM with eye bones: where its runtime's lookAt aims from (world, rest
  // pose; the head + offsetFromHeadBone / firstPersonBoneOffset). A .vrma's
  // gaze is aimed from here unless the bake asks for the eye bones
  // (BakeOptions::vrma_aim).
  std::optional<Vec3> look_at_origin;
  // The one-line notice a bake into a .vrma prints when look_at_origin stands
  // apart from the eye bones (empty: they are close, or there is no origin).
  std::string look_at_origin_notice;
  // One-line notices every bake with this rig prints (e.g. what a version 1
  // rig file left out of detection).
  std::vector<std::string> notices;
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
  double lid_range_deg = kDefaultLidRangeDeg;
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
// The same head with its eyes moved together, keeping their spacing, so that
// their midpoint is `world_origin` (rest pose): the gaze then aims from there.
CharacterHead WithEyesAbout(CharacterHead head, const Vec3& world_origin);

}  // namespace gazebake::io
