#pragma once
// `gazebake stats`: a bake measured as an eye-movement scientist would, with
// the reference each figure is compared with (docs/stats.md). Pure analysis
// of a loaded track; nothing here reads or writes files.
#include <optional>
#include <string>
#include <vector>

#include "gazebake/scene.h"
#include "gazebake_io/track_io.h"

namespace gazebake::io {

struct StatsMeasure {
  std::string key;              // stable name for scripts (--json)
  std::string label;            // for people, with its unit
  std::optional<double> value;  // empty: not measurable from this track (see note)
  size_t count = 0;             // how many events or samples it comes from
  std::string reference;        // the human reference and its source
  std::string note;             // why a value is missing, or how it was measured
};

struct TrackStats {
  std::vector<StatsMeasure> measures;
};

// The gaze in the body's frame at frame i: the head's rotation applied to the
// cyclopean eye direction (both from the track's angles).
Vec3 GazeInBody(const TrackFrames& frames, size_t i);

TrackStats MeasureTrack(const LoadedTrack& track);
// What MeasureTrack and StatsText read of a track: every channel but the
// rotations and the bones (for LoadTrack).
TrackKeep StatsTrackKeep();

// A scene bake measured against its conversation (docs/stats.md, "Scenes").
// A glance is a run of fixations on one person's face, not averted, with only
// saccades between them; it is "at the speaker" when it starts while the
// character listens to that person.
struct ConversationMeasures {
  // While the character listens (from listen_after_s into each utterance by
  // another person to its end, the character silent): the share of frames
  // whose gaze is on the speaker's face.
  double speaker_share = 0.0;
  size_t listening_frames = 0;
  // While the character speaks: aversions started per minute, and the share
  // of its utterances whose first look (within listen_after_s of the start)
  // is an aversion.
  double speaking_min = 0.0;
  size_t speaking_aversions = 0;
  double aversion_rate_per_min = 0.0;
  size_t utterances = 0;
  double start_aversion_share = 0.0;
  // Mean length of glances at the speaker while listening, and at a listener
  // while speaking (seconds), from the start of the saccade there to the end
  // of the last fixation; the Kaplan-Meier mean, as glances that end as an
  // utterance starts were cut short by it (those followed by a look at an
  // object are left out: its motion may have cut them). How many complete.
  double listening_glance_s = 0.0;
  size_t listening_glances = 0;
  double speaking_glance_s = 0.0;
  size_t speaking_glances = 0;
  // Over the whole track: the share of frames averted, and per target (the
  // scene's order) the share of frames on it (averted frames on none).
  double averted_share = 0.0;
  std::vector<double> target_share;
  // Turn-taking (docs/stats.md, "Scenes"). Blinks started per minute while the
  // character speaks, and while it listens (another person speaking, the
  // character silent); a blink starts where the lids pass 0.2 closed.
  double speaking_blinks_per_min = 0.0;
  double listening_blinks_per_min = 0.0;
  size_t speaking_blinks = 0, listening_blinks = 0;
  // The share of the last second of the character's utterances spent on a
  // person's face (the speaker's look at a listener as it ends).
  double end_look_share = 0.0;
  size_t end_look_frames = 0;
  // Of the turns passed from one person to another while the character is
  // silent (not already on the new speaker 0.65 s before the turn), the share
  // whose gaze reaches the new speaker before the turn starts.
  double anticipated_turn_share = 0.0;
  size_t turns = 0;
};
// Precondition: the frames have the scene channels (gaze_target, gaze_averted).
ConversationMeasures MeasureConversation(const GazeTrack& track, const Scene& scene,
                                         double listen_after_s = 0.5);

// A table for a terminal, and the same as JSON (fixed key order).
std::string StatsText(const TrackStats& stats, const LoadedTrack& track, const std::string& path);
std::string StatsJson(const TrackStats& stats, const std::string& path);

}  // namespace gazebake::io
