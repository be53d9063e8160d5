#pragma once
// The bake job: validated inputs in, a track out. Deterministic from the seed.
//
// The model runs in continuous time on a fixed internal step (simulation_rate_hz),
// independent of the output frame rate; event times are solved within a step
// where the rule allows it (fixation ends exactly, saccade ends by the exact
// exponential), and output frames interpolate between internal steps.
#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include "gazebake/character.h"
#include "gazebake/face_layout.h"
#include "gazebake/model.h"
#include "gazebake/scene.h"
#include "gazebake/status.h"
#include "gazebake/track.h"
#include "gazebake/trajectory.h"

namespace gazebake {

struct BakeSettings {
  uint64_t seed = 0;
  double start_s = 0.0;     // trajectory time of the first frame
  double duration_s = 0.0;  // the bake covers [start_s, start_s + duration_s]
  double fps = 30.0;
  double simulation_rate_hz = 1000.0;
  // Skip the internal steps in which nothing can change (the viewer, head and
  // eyes exactly still, no blink due): the output is the same bit for bit;
  // false takes every step (for tests and benchmarks of exactly that).
  bool skip_still_steps = true;
};

// The character's body in motion: the world pose over time of the node its
// head hangs from (the neck base), and that node's pose in the rest pose the
// CharacterHead describes. The model runs in the body's frame, so the viewer
// is seen from where the head really is; the track's rotations stay local
// (head to body, eyes to head) and play on the moving rig as they are.
// Before the first and after the last key the body holds its pose.
struct BodyMotion {
  RawTrajectory poses;
  ViewerPose rest;
};

struct BakeSpec {
  GazeModel model;
  FaceLayout layout = DefaultFaceLayout();  // the viewer's, without a scene
  CharacterHead character = DefaultCharacterHead();
  BakeSettings settings;
  std::optional<BodyMotion> body_motion;
  // Several people and things to look at, and who speaks when. Without one,
  // the scene is the one viewer (a person with `layout`), and a scene of one
  // person bakes as that viewer does.
  std::optional<Scene> scene;
};

// The trajectories of the scene's targets, in its order (without a scene: the
// viewer's alone). The first sets the bake's time window; the others hold their
// first and last poses outside their own.
using TargetTrajectories = std::vector<const ViewerTrajectory*>;

// The scene a bake runs: the spec's, or the one viewer as a person (id "viewer").
Scene SceneOf(const BakeSpec& spec);

// Whether the track says what the gaze is on (target ids, aversions): a scene
// of more than one target, or a model with conversational attention.
bool HasSceneChannels(const BakeSpec& spec);

// Another character's eyes as a viewer: for a character (standing as
// `character` says) whose head is at `head` (radians, relative to its body),
// its torso turned by `torso_yaw` and its head rolled by `roll`, the point
// between its eyes and its head's orientation turned to look along -Z (a
// viewer's forward). A bake of one character can so be a person of another's
// scene.
ViewerPose CharacterEyesAsViewer(const CharacterHead& character, YawPitch head, double torso_yaw,
                                 double roll);

// The viewer as the moving body sees it: its pose carried from the body's
// pose `body` back to the body's rest pose.
ViewerPose InBodyFrame(const ViewerPose& viewer, const ViewerPose& body, const ViewerPose& rest);

// Everything RunBake needs to hold, checked once. Messages name the setting or field.
Status ValidateBake(const BakeSpec& spec, const TargetTrajectories& targets);
Status ValidateBake(const BakeSpec& spec, const ViewerTrajectory& viewer);

// What every internal step of a bake computes first, whatever the seed and
// the model: each target's pose (as the body sees it) at the step's time, and
// the direction from the head's pivot to its face centre. Bakes that differ
// only in seed and model (a batch's variants) take it from one SharedSteps,
// made once and then only read (from any number of threads), instead of each
// computing it; the output is the same bit for bit either way.
class SharedSteps {
 public:
  // Precondition: ValidateBake(spec, targets).ok().
  SharedSteps(const BakeSpec& spec, const TargetTrajectories& targets);
  // The memory one would take, in bytes, for deciding whether to make it.
  static size_t BytesFor(const BakeSpec& spec, const TargetTrajectories& targets);
  // Whether a bake of `spec` over `targets` can take its steps from here: the
  // same trajectories (by address), body motion, time window, step rate,
  // character placement and face layouts. A bake it does not fit computes
  // its steps itself.
  bool Fits(const BakeSpec& spec, const TargetTrajectories& targets) const;

  const ViewerPose& Pose(int target, long long step) const { return poses_[Index(target, step)]; }
  const YawPitch& Face(int target, long long step) const { return faces_[Index(target, step)]; }

 private:
  size_t Index(int target, long long step) const {
    return static_cast<size_t>(target) * static_cast<size_t>(steps_ + 1) +
           static_cast<size_t>(step);
  }
  TargetTrajectories targets_;
  std::optional<BodyMotion> body_motion_;
  BakeSettings settings_;
  CharacterHead character_;
  std::vector<FaceLayout> layouts_;
  long long steps_ = 0;
  std::vector<ViewerPose> poses_;  // target by target, steps 0 through steps_
  std::vector<YawPitch> faces_;
};

// Precondition: ValidateBake(spec, targets).ok().
GazeTrack RunBake(const BakeSpec& spec, const TargetTrajectories& targets);
GazeTrack RunBake(const BakeSpec& spec, const ViewerTrajectory& viewer);
// The same, taking the steps from `shared` where it fits (SharedSteps::Fits).
GazeTrack RunBake(const BakeSpec& spec, const TargetTrajectories& targets,
                  const SharedSteps& shared);

class Simulator;

// The same bake in pieces, for outputs that need not hold every frame: each
// NextFrames runs on until at least `at_least` more frames are out (or the
// end) and moves them into `frames` (its contents replaced; its capacity
// reused). Chunk for chunk the frames, and the events at the end, are RunBake's
// to the bit. spec and viewer must outlive the run.
// Precondition: ValidateBake(spec, viewer).ok().
class BakeRun {
 public:
  BakeRun(const BakeSpec& spec, const TargetTrajectories& targets);
  BakeRun(const BakeSpec& spec, const ViewerTrajectory& viewer);
  BakeRun(const BakeRun&) = delete;
  BakeRun& operator=(const BakeRun&) = delete;
  ~BakeRun();
  // False once the bake has ended (`frames` then holds its last frames).
  bool NextFrames(size_t at_least, TrackFrames& frames);
  // Moves the events no later step can come before onto the end of `out`,
  // sorted as RunBake's, and gives the time they are all before: events are
  // logged when they end (a blink at its start), so those still under way
  // and those to come start no earlier. The events taken and then Finish's,
  // one after the other, are RunBake's events to the bit; a long bake need
  // not hold them all.
  double TakeEvents(std::vector<GazeEvent>& out);
  // Every blink started so far, in order (GazeEvent's t0, length_scale and
  // closure); every blink that starts before the last frame out is among them.
  const std::vector<BlinkStart>& BlinksSoFar() const;
  // After NextFrames returned false: the events (sorted, as RunBake's; those
  // not taken by TakeEvents) and the steps taken; the frames are empty.
  GazeTrack Finish();

 private:
  std::unique_ptr<Simulator> simulator_;
  bool ended_ = false;
  bool finished_ = false;
};

}  // namespace gazebake
