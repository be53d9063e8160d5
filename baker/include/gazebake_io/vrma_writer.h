#pragma once
// VRM Animation 1.0 (`.vrma`, the VRMC_vrm_animation extension): the gaze as
// avatar runtimes play it (three-vrm, UniVRM). A .vrma is a GLB holding a
// humanoid skeleton in the VRM T-pose, and an animation of
//  - the `neck` and `head` humanoid bones (rotations),
//  - the `lookAt` node: the gaze direction relative to the head, which the
//    runtime turns into yaw and pitch for the avatar's own lookAt (eye bones
//    or look expressions, through the avatar's range maps),
//  - the `blink` preset expression (a node's translation x is the weight).
// VRM Animation has no eye bones and one gaze direction for both eyes: the
// eyes' vergence is not carried (docs/characters.md says what that costs).
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "gazebake/character.h"
#include "gazebake/model.h"
#include "gazebake/status.h"
#include "gazebake/track.h"
#include "gazebake_io/file_io.h"
#include "gazebake_io/gltf_animation_writer.h"
#include "gazebake_io/gltf_character.h"
#include "gazebake_io/rig.h"

namespace gazebake::io {

// The skeleton a .vrma carries: VRM humanoid bone names with their rest
// positions in the body frame (+Z forward, +Y up, metres), parents before
// children, and the lookAt origin relative to the head bone.
struct VrmaSkeleton {
  std::vector<std::pair<std::string, Vec3>> bones;
  Vec3 look_at_offset = Vec3::Zero();
  double neck_share = 0.0;  // of the head's rotation the neck bone takes
  // A character without eyes: the head carries the gaze (WithGazeOnHead) and
  // the lookAt stays at rest.
  bool head_carries_gaze = false;
};

// The humanoid of a VRM 1.0 or 0.x character (its bones' rest positions), or,
// for any other character, a default humanoid placed under its head and eyes;
// `head` is the one the bake aims (CharacterHeadFromRig, its eyes perhaps
// moved to the lookAt origin): the lookAt sits between its eyes.
VrmaSkeleton VrmaSkeletonFromCharacter(const GltfCharacter& character, const Rig& rig,
                                       const CharacterHead& head);
// A default humanoid whose head and eyes are `head`'s (no character file).
VrmaSkeleton VrmaSkeletonFromHead(const CharacterHead& head);

struct VrmaOptions {
  std::string name = "gaze";
  double start_s = 0.0;               // trajectory time of the animation's time 0
  nlohmann::ordered_json provenance;  // written to the animation's extras.gazebake
  KeyOptions keys;
};

// A .vrma written a chunk of frames at a time (a bake too long to hold):
// Append each chunk in order, with the closed-blink keys learnt since the
// last call and the time up to which every closed key has been given; End;
// then Bytes (in memory) or WriteTo (with `spill_beside`: the keys kept in
// scratch files beside that path). The same bytes as WriteVrma.
class VrmaWriter {
 public:
  VrmaWriter(const VrmaSkeleton& skeleton, const VrmaOptions& options, const std::string& out_path,
             const std::string& spill_beside);
  ~VrmaWriter();
  VrmaWriter(const VrmaWriter&) = delete;
  VrmaWriter& operator=(const VrmaWriter&) = delete;
  // Errors: a scratch file cannot be written; the skeleton has no head.
  Status Append(const TrackFrames& frames, const std::vector<ClosedBlinkKey>& closed,
                double closed_known_through);
  Status End();
  Result<std::string> Bytes() const;  // without spill_beside
  Status WriteTo(OutputFile& out) const;
  struct State;

 private:
  std::unique_ptr<State> state_;
};

// The .vrma file's bytes. The blink track has a key per frame and keys where
// each blink is fully closed (so it reaches 1 at any frame rate); `blinks`
// gives the blink shape. Errors: over 4 GiB.
Result<std::string> WriteVrma(const VrmaSkeleton& skeleton, const GazeTrack& track,
                              const BlinkModel& blinks, const VrmaOptions& options,
                              const std::string& out_path);

}  // namespace gazebake::io
