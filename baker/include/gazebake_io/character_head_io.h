#pragma once
// A character's head without a character file (`--head`, format "gazebake-head"):
// where its head pivot and eyes are, which way it faces, an optional neck, and
// optionally the rig's bones that carry them, so the track gives each bone's
// rotation (docs/characters.md). Tools such as the Blender add-on describe
// their rig this way.
#include <string>
#include <vector>

#include "gazebake/character.h"
#include "gazebake/retarget.h"
#include "gazebake/status.h"
#include "gazebake_io/key_options.h"
#include "gazebake_io/track_io.h"

namespace gazebake::io {

// A bone the head file names: which part it carries, its rest orientation and
// its parent's (world, gazebake axes), and its nearest driven ancestor.
struct HeadBone {
  std::string name;
  RetargetJoint joint;          // driven_ancestor indexes HeadFile::bones
  bool world_rotation = false;  // the track also gives the bone's world orientation
};

struct HeadFile {
  CharacterHead head;
  std::vector<HeadBone> bones;  // parents before children
};

Result<HeadFile> ParseHeadFileJson(const std::string& text, const std::string& source);
Result<HeadFile> LoadHeadFile(const std::string& path);

// Each bone's rotation per frame of a bake of `head` (core Retarget).
// With `keys` reducing, each bone also says which frames an animation keeps
// (chosen a window of kKeyWindowFrames at a time, as a glTF's).
std::vector<TrackBone> BoneTracks(const std::vector<HeadBone>& bones, const CharacterHead& head,
                                  const TrackFrames& frames, const KeyOptions& keys = {false});

// The same a chunk of frames at a time: Append gives each bone's rotations of
// the chunk's frames and the keys (frame indices of the whole bake) decided
// with it; Finish the keys left. Together they are BoneTracks's.
class BoneTrackStream {
 public:
  BoneTrackStream(const std::vector<HeadBone>& bones, const CharacterHead& head,
                  const KeyOptions& keys);
  std::vector<TrackBone> Append(const TrackFrames& chunk);
  std::vector<TrackBone> Finish();

 private:
  std::vector<TrackBone> Empty() const;
  // Keys the window's first `frames` frames into `out`, then starts the next window.
  void CloseWindow(size_t frames, std::vector<TrackBone>& out);

  const std::vector<HeadBone>& bones_;
  std::vector<RetargetJoint> joints_;
  std::vector<int> parents_;
  CharacterHead head_;
  KeyOptions keys_;
  std::vector<Quat> last_local_, last_rotation_;
  // The window: frame times and each bone's rotations, from frame `first_frame_`.
  std::vector<double> t_;
  std::vector<std::vector<Quat>> rotations_;
  size_t first_frame_ = 0;
  bool first_window_ = true;
  bool started_ = false;
};

}  // namespace gazebake::io
