#pragma once
// The attention: which target the eyes go to next and how long they rest there
// (MODEL.md §3-§4 for one viewer; docs/model.md, "Scenes and conversation",
// for a scene). With one viewer it is the model's fixation sequence, draw for
// draw. In a scene it alternates glances at a face with looks away (aversion,
// another person, an object), driven by who speaks and by objects that start
// to move; within a face, the model's sequence picks the regions.
#include <cstdint>
#include <optional>
#include <vector>

#include "gazebake/fixation_sequence.h"
#include "gazebake/model.h"
#include "gazebake/random.h"
#include "gazebake/scene.h"
#include "gazebake/trajectory.h"

namespace gazebake {

// When a target starts to move after holding exactly still (keyframes equal
// in position and rotation) for at least `still_s`, within [t_begin, t_end).
// Before its first keyframe a trajectory holds its first pose.
std::vector<double> MotionOnsets(const ViewerTrajectory& trajectory, double still_s, double t_begin,
                                 double t_end);

class Attention {
 public:
  // `motion_onsets[i]`: MotionOnsets of scene target i (used for objects).
  // Preconditions: ValidateModel, ValidateScene; the scene's targets outlive this.
  Attention(const GazeModel& model, const Scene& scene,
            const std::vector<std::vector<double>>& motion_onsets, double t_start, uint64_t seed);

  // The target the eyes rest on first (the head starts facing it).
  int initial_target() const { return episode_.target; }
  // The next target, for a fixation whose saccade starts at t.
  FixationTarget Next(double t);

 private:
  enum class Look { kFace, kObject, kAversion };
  struct Episode {
    Look look = Look::kFace;
    int target = 0;
    bool on_partner = true;  // a glance at the partner (else a look away)
    Aversion aversion = Aversion::kNone;
    YawPitch away;
    double end_s = 0.0;
  };
  // What can cut a glance short: attention moves to a new speaker, the
  // character starts to speak, or a moving object draws a glance.
  // (kUtteranceEnd: the character's look at a listener as it ends an utterance.)
  enum class Cause { kNewSpeaker, kOwnUtterance, kObjectMotion, kUtteranceEnd };
  struct Interrupt {
    double t = 0.0;
    Cause cause = Cause::kNewSpeaker;
    int target = 0;  // kUtteranceEnd: -1 for any listener
  };
  enum class Mode { kListening, kSpeaking, kIdle };

  void StartEpisode(double t, const Interrupt* cause);
  Mode ModeAt(double t) const;
  // The person the character listens to at t (after the latency), or -1.
  int SpeakerAt(double t) const;
  double Length(double mean_s);
  double OffMean(Mode mode) const;
  double GlanceMean(Mode mode) const;
  void Avert(Episode& episode, Mode mode);
  int AnyPerson();

  const ConversationAttention* law_ = nullptr;  // null: the paper's one viewer
  const Scene* scene_ = nullptr;
  FixationSequence regions_;
  Rng rng_;
  std::optional<ConversationTimeline> timeline_;
  std::vector<Interrupt> interrupts_;
  size_t next_interrupt_ = 0;
  std::vector<int> persons_;
  Episode episode_;
  int partner_ = 0;
  // Any of the law's turn-taking rules is on: a new speaker's interrupt names
  // whom to look at (it may come before the timeline hears them).
  bool turn_taking_ = false;
};

}  // namespace gazebake
