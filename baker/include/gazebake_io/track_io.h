#pragma once
// The track file "gazebake-track" versions 1 and 2 (docs/track-format.md): a public contract.
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "gazebake/retarget.h"
#include "gazebake/scene.h"
#include "gazebake/status.h"
#include "gazebake/track.h"
#include "gazebake_io/file_io.h"

namespace gazebake::io {

struct TrackHeader {
  uint64_t seed = 0;
  std::string model_name;
  std::string model_hash;
  std::string viewer_hash;
  double fps = 30.0;
  double start_s = 0.0;
  double duration_s = 0.0;
  double simulation_rate_hz = 1000.0;
  // The character has no eyes: its head carries the gaze (the frames keep the
  // gaze as eyes would make it; WithGazeOnHead gives what the head does).
  // Written only when true.
  bool head_carries_gaze = false;
  // Version 2: what the gaze is on. The scene's targets (ids, kinds,
  // saliences; layouts are not written) and conversation, and each target's
  // trajectory hash (FNV-1a 64 of its file's bytes). A track is version 2
  // exactly when the bake has scene channels (HasSceneChannels).
  std::optional<Scene> scene;
  std::vector<std::string> target_hashes;
  // A conversation detected from recordings (--speech): each speaker and the
  // FNV-1a 64 hash of its file's bytes, in the order given. Version 2 only.
  struct SpeechRecording {
    std::string speaker;
    std::string hash;
  };
  std::vector<SpeechRecording> speech;
};

// The names the track format (and the head file) give event types and rig
// parts; RigPartNamed is RigPartName's inverse (nullopt for another name).
const char* EventTypeName(EventType type);
const char* RigPartName(RigPart part);
std::optional<RigPart> RigPartNamed(std::string_view name);

// A rig bone's rotation per frame, when the head file names bones: from its
// rest pose in its own rest frame (a Blender pose bone's rotation), and, when
// asked for, its world orientation (gazebake axes).
struct TrackBone {
  std::string name;
  RigPart drives = RigPart::kHead;
  std::vector<Quat> rotation;
  std::vector<Quat> world_rotation;  // empty unless asked for
  // The frames an animation of `rotation` keeps (docs/key-reduction.md:
  // within the error, blended by components as Blender's F-curves do); empty:
  // every frame.
  std::vector<size_t> keys;
};

// Deterministic text: fixed key order and fixed decimals (times 1e-6 s, angles
// 1e-4 degrees, quaternions 1e-7), so equal tracks give equal bytes.
std::string TrackToJson(const GazeTrack& track, const TrackHeader& header,
                        const std::vector<TrackBone>& bones = {});

struct LoadedTrack {
  TrackHeader header;
  GazeTrack track;
  std::vector<TrackBone> bones;
};
// What a reader of a track keeps of its frames. Every array is read and
// checked either way (a file is accepted or refused whatever is kept); one not
// kept is left empty. frames.t is always kept. Commands keep what they use, so
// that memory follows what they need (docs/development.md, "Limits").
struct TrackKeep {
  bool eye_angles = true;   // eye_yaw_deg, eye_pitch_deg
  bool head_angles = true;  // head_yaw_deg, head_pitch_deg, head_roll_deg
  bool blink = true;
  bool gaze_face = true;  // gaze_face_x, gaze_face_y
  bool rotations = true;  // the eyes', head's and torso's quaternions
  bool torso_yaw = true;
  bool lids = true;   // lid_pitch_deg
  bool scene = true;  // gaze_target, gaze_averted
  bool bones = true;  // the bones' rotations (their names, parts and keys are always kept)

  // Only frames.t (and, as always, the header and the events).
  static TrackKeep TimesOnly() {
    TrackKeep keep;
    keep.eye_angles = keep.head_angles = keep.blink = keep.gaze_face = false;
    keep.rotations = keep.torso_yaw = keep.lids = keep.scene = keep.bones = false;
    return keep;
  }
};

// Reads a track file back (events and the frame arrays); errors name the field.
// LoadTrack streams the file: it holds neither its text nor a document of its
// frames, only what `keep` keeps.
Result<LoadedTrack> ParseTrackJson(const std::string& text, const std::string& source,
                                   const TrackKeep& keep = {});
Result<LoadedTrack> LoadTrack(const std::string& path, const TrackKeep& keep = {});

// A track without bones whose frames and events come in chunks (BakeRun),
// written holding none of them: each chunk's arrays and events go to scratch
// files beside the output, and Stage puts the file together, byte for byte
// what TrackToJson writes for the same track.
class TrackStreamWriter {
 public:
  explicit TrackStreamWriter(std::string out_path) : out_path_(std::move(out_path)) {}
  [[nodiscard]] Status Append(const TrackFrames& chunk);
  // Events in the track's order (BakeRun::TakeEvents); `scene` as the header's.
  [[nodiscard]] Status AppendEvents(const std::vector<GazeEvent>& events, const Scene* scene);
  // The add-on's bones, a chunk at a time (BoneTrackStream): each bone's
  // rotations of the chunk's frames and the keys decided with them; the
  // same bones, in the same order, every time.
  [[nodiscard]] Status AppendBones(const std::vector<TrackBone>& bones);
  // After the last chunk and the last events: the whole track, staged for
  // `staged`'s Commit.
  [[nodiscard]] Status Stage(const TrackHeader& header, StagedOutputs& staged);

 private:
  std::string out_path_;
  std::optional<SpillFile> events_spill_;
  size_t events_ = 0;
  struct BoneSpill {
    std::string name;
    RigPart drives = RigPart::kHead;
    bool world = false;
    size_t rows = 0, keys = 0;
    std::optional<SpillFile> rotation, world_rotation, key_list;
  };
  std::vector<BoneSpill> bones_;
  std::vector<SpillFile> spills_;  // one per array of "frames"
  std::vector<std::string> column_names_;
  size_t frames_ = 0;
  std::string text_;  // a chunk's text for one array (its room reused)
};

// Fixed-decimal formatting without a negative zero; trailing zeros removed
// (printf's "%.*f", trimmed). decimals in [0, 20].
std::string FormatFixed(double value, int decimals);
// The same, appended to `out`.
void AppendFixed(std::string& out, double value, int decimals);

}  // namespace gazebake::io
