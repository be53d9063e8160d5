#pragma once
// What a bake produces: timed events and per-frame poses (docs/track-format.md).
#include <optional>
#include <vector>

#include "gazebake/fixation_sequence.h"
#include "gazebake/gaze_math.h"
#include "gazebake/regions.h"

namespace gazebake {

enum class EventType { kFixation, kSaccade, kBlink, kHeadShift };
enum class BlinkCause { kSpontaneous, kGazeShift };

struct GazeEvent {
  EventType type = EventType::kFixation;
  double t0 = 0.0;  // seconds, trajectory time
  double t1 = 0.0;
  // Cut short by the end of the bake.
  bool truncated = false;
  // kFixation: the region; empty when the target is an eye rotation (model "random").
  std::optional<Region> region;
  // kFixation without a region: the eye rotation relative to the head.
  YawPitch eye_rotation;
  // kSaccade: from and to regions (empty for eye-rotation targets).
  std::optional<Region> from;
  std::optional<Region> to;
  // kBlink
  BlinkCause cause = BlinkCause::kSpontaneous;
  double length_scale = 1.0;  // the blink's phases, each scaled by this
  double closure = 1.0;       // how far the lids close (1: fully)
  // Scenes. kFixation: the target looked at (averted: looked away from) and
  // the aversion, whose offset from the face is eye_rotation. kSaccade: the
  // targets (and aversions) it goes from and to.
  int target = 0;
  Aversion aversion = Aversion::kNone;
  int from_target = 0;
  int to_target = 0;
  Aversion from_aversion = Aversion::kNone;
  Aversion to_aversion = Aversion::kNone;
};

// Arrays of equal length, one entry per output frame.
// A blink as it starts: what its shape over time follows from.
struct BlinkStart {
  double t0 = 0.0;
  double length_scale = 1.0;  // GazeEvent::length_scale
  double closure = 1.0;       // GazeEvent::closure
};

struct TrackFrames {
  std::vector<double> t;
  std::vector<double> eye_yaw_deg;  // cyclopean gaze relative to the head's forward
  std::vector<double> eye_pitch_deg;
  // The head relative to the body's forward (with a turning torso, its yaw
  // includes the torso's: relative to the torso it is head_yaw - torso_yaw).
  std::vector<double> head_yaw_deg;
  std::vector<double> head_pitch_deg;
  std::vector<double> blink;  // 0 open, 1 closed
  // Where the gaze lands on the viewer's face: the gaze point in the face
  // layout's frame (metres; +X the viewer's right, +Y up, origin between the eyes).
  std::vector<double> gaze_face_x;
  std::vector<double> gaze_face_y;
  std::vector<Quat> left_eye_rotation;  // local to the head, rest looking along +Z
  std::vector<Quat> right_eye_rotation;
  std::vector<Quat> head_rotation;  // local to the body
  // Channels of models that have them (TurningTorso, FollowingLids): one entry
  // per frame, or empty.
  std::vector<double> torso_yaw_deg;  // the torso relative to the body, about its up axis
  std::vector<Quat> torso_rotation;   // local to the body
  std::vector<double> lid_pitch_deg;  // the upper lids' offset from rest (+ up), degrees
  // The head's roll about its forward (GradedHead idle roll; + tilts its top
  // toward the character's right); head_rotation includes it.
  std::vector<double> head_roll_deg;
  // Scenes: the target of the gaze per frame (the scene's index of the target
  // looked at or, in an aversion, looked away from), and whether it is an
  // aversion; gaze_face_x/y are on that target's face. Empty without a scene.
  std::vector<int> gaze_target;
  std::vector<int> gaze_averted;  // 1 in an aversion, else 0

  size_t size() const { return t.size(); }
};

// f(name, a.channel, b.channel, ...) for every channel of the frames given, in
// the order tracks write them (docs/track-format.md). The one list of the
// channels: the sampler, the track writer and reader and the tests'
// comparisons go through it, so a channel added here reaches all of them.
template <typename F, typename... Frames>
void ForEachTrackChannel(F&& f, Frames&... frames) {
  f("t", frames.t...);
  f("eye_yaw_deg", frames.eye_yaw_deg...);
  f("eye_pitch_deg", frames.eye_pitch_deg...);
  f("head_yaw_deg", frames.head_yaw_deg...);
  f("head_pitch_deg", frames.head_pitch_deg...);
  f("blink", frames.blink...);
  f("gaze_face_x", frames.gaze_face_x...);
  f("gaze_face_y", frames.gaze_face_y...);
  f("left_eye_rotation", frames.left_eye_rotation...);
  f("right_eye_rotation", frames.right_eye_rotation...);
  f("head_rotation", frames.head_rotation...);
  f("head_roll_deg", frames.head_roll_deg...);
  f("torso_yaw_deg", frames.torso_yaw_deg...);
  f("torso_rotation", frames.torso_rotation...);
  f("lid_pitch_deg", frames.lid_pitch_deg...);
  f("gaze_target", frames.gaze_target...);
  f("gaze_averted", frames.gaze_averted...);
}
// A channel added to TrackFrames but not to ForEachTrackChannel changes this.
static_assert(sizeof(TrackFrames) == 17 * sizeof(std::vector<double>),
              "add the new TrackFrames channel to ForEachTrackChannel");

struct GazeTrack {
  std::vector<GazeEvent> events;  // ordered by t0
  TrackFrames frames;
  // Internal steps the simulation took (steps in which nothing could change
  // are skipped; BakeSettings::skip_still_steps). Not written to files.
  long long simulated_steps = 0;
};

}  // namespace gazebake
