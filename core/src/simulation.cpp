#include "gazebake/simulation.h"

#include "gazebake/limits.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstring>
#include <limits>
#include <memory>
#include <string>

#include "gazebake/attention.h"
#include "gazebake/fixation_sequence.h"
#include "parts/eyes.h"
#include "parts/frame_sampler.h"
#include "parts/geometry.h"
#include "parts/head.h"
#include "parts/lids.h"
#include "parts/torso.h"
#include "parts/viewer_in_body.h"

namespace gazebake {
namespace {

// Tolerance on the bake window against the trajectory's ends, for times that
// went through decimal text.
constexpr double kTimeSlack = 1e-9;

std::string Seconds(double t) { return std::to_string(t) + " s"; }

std::vector<FaceLayout> LayoutsOf(const Scene& scene) {
  std::vector<FaceLayout> layouts;
  for (const SceneTarget& target : scene.targets) {
    layouts.push_back(target.kind == TargetKind::kPerson ? target.layout : PointLayout());
  }
  return layouts;
}

std::vector<std::vector<double>> MotionOnsetsOf(const BakeSpec& spec, const Scene& scene,
                                                const TargetTrajectories& targets) {
  std::vector<std::vector<double>> onsets(targets.size());
  const auto* law = std::get_if<ConversationAttention>(&spec.model.attention);
  if (law == nullptr) return onsets;
  const double end_s = spec.settings.start_s + spec.settings.duration_s;
  for (size_t i = 0; i < targets.size(); ++i) {
    if (scene.targets[i].kind != TargetKind::kObject) continue;
    onsets[i] = MotionOnsets(*targets[i], law->motion_still_s, spec.settings.start_s, end_s);
  }
  return onsets;
}

// The bake's internal steps: step k is at t_start + k * dt (from the index,
// not accumulated, so rounding does not drift), the last at the end.
struct StepClock {
  double t_start = 0.0;
  double t_end = 0.0;
  double dt = 0.0;
  long long steps = 0;
  double At(long long k) const {
    return k == steps ? t_end : t_start + static_cast<double>(k) * dt;
  }
};

StepClock ClockOf(const BakeSettings& settings) {
  StepClock clock;
  clock.t_start = settings.start_s;
  clock.t_end = settings.start_s + settings.duration_s;
  clock.dt = 1.0 / settings.simulation_rate_hz;
  clock.steps = std::max(
      1LL,
      static_cast<long long>(std::ceil(settings.duration_s * settings.simulation_rate_hz - 1e-9)));
  return clock;
}

}  // namespace

Scene SceneOf(const BakeSpec& spec) {
  if (spec.scene) return *spec.scene;
  Scene scene;
  SceneTarget viewer;
  viewer.id = "viewer";
  viewer.layout = spec.layout;
  scene.targets.push_back(viewer);
  return scene;
}

bool HasSceneChannels(const BakeSpec& spec) {
  return std::holds_alternative<ConversationAttention>(spec.model.attention) ||
         (spec.scene && spec.scene->targets.size() > 1);
}

// The bake as parts with one job each, stepped in a fixed order at the
// internal rate: lids (spontaneous blinks), torso, head (trigger, then turn),
// eyes (fixations and saccades to the attention's targets), then the frames due.
// Parts talk through the calls below and log events to one list, in the
// order they happen (a blink at a head shift's start comes before the shift).
class Simulator {
 public:
  // Frames are reserved for the whole bake, or left to grow chunk by chunk.
  // Steps are taken from `shared` where it is given and fits.
  Simulator(const BakeSpec& spec, const TargetTrajectories& targets, bool reserve_all_frames,
            const SharedSteps* shared = nullptr)
      : spec_(spec),
        shared_(shared != nullptr && shared->Fits(spec, targets) ? shared : nullptr),
        scene_(SceneOf(spec)),
        geometry_(spec.character, LayoutsOf(scene_), spec.model),
        targets_(targets, spec.body_motion),
        attention_(spec.model, scene_, MotionOnsetsOf(spec, scene_, targets), spec.settings.start_s,
                   spec.settings.seed),
        lids_(spec.model.blinks, spec.model.blink_variation, spec.settings.seed,
              scene_.conversation),
        torso_(geometry_, spec.model.torso),
        head_(geometry_, spec.model.head, spec.model.head_coordination, spec.settings.seed),
        eyes_(geometry_, spec.model, spec.settings.seed, attention_, targets_),
        frames_(geometry_, spec.settings, spec.model, lids_, targets_, HasSceneChannels(spec),
                track_.frames, reserve_all_frames) {}

  // Starts the bake: the first frame is out.
  void Begin();
  // Steps on until at least `frames` frames are out or the bake has ended;
  // whether it has ended.
  bool StepUntil(size_t frames);
  size_t frames_emitted() const { return frames_.emitted(); }
  // Moves the frames out.
  void TakeFrames(TrackFrames& out) { frames_.TakeFrames(out); }
  // BakeRun::TakeEvents.
  double TakeEvents(std::vector<GazeEvent>& out);
  const std::vector<BlinkStart>& blinks() const { return lids_.started(); }
  // After the last step: the events, sorted; the steps taken.
  GazeTrack Finish();

 private:
  parts::StepSample Sample(double t) const {
    return {t,
            head_.angles(),
            head_.roll(),
            head_.torso_yaw(),
            eyes_.GazePoint(head_.pose()),
            attended(),
            eyes_.target().averted};
  }
  // The scene target the eyes are on (or averted from): the one the parts see.
  int attended() const { return eyes_.target().target; }
  // Geometry::FaceDirection, kept while the viewer holds still (the same
  // bits in, the same bits out: a still viewer's step skips two atan2).
  const YawPitch& FaceOf(const ViewerPose& viewer, int target) {
    auto same_bits = [](const double* a, const double* b, size_t n) {
      return std::memcmp(a, b, n * sizeof(double)) == 0;
    };
    if (target != face_target_ ||
        !same_bits(viewer.position.data(), face_viewer_.position.data(), 3) ||
        !same_bits(viewer.rotation.coeffs().data(), face_viewer_.rotation.coeffs().data(), 4)) {
      face_target_ = target;
      face_viewer_ = viewer;
      face_ = geometry_.FaceDirection(viewer, target);
    }
    return face_;
  }
  // The steps from k + 1 through `last` can be skipped (last == k: none), the
  // viewer holding still through them or not.
  struct StillSteps {
    long long last = 0;
    bool viewer_still = false;
  };
  StillSteps LastStillStep(long long k, long long steps, double t_start, double dt);
  // Emits the frames of the skipped steps; the sample at the last of them.
  parts::StepSample SkipStillSteps(const parts::StepSample& previous, const StillSteps& skip,
                                   double t_start, double dt, const ViewerPose& viewer);
  // With the head at rest and the viewer moving: until when the eyes' target
  // surely stays inside the eye range (so no head shift can start).
  double TargetInRangeUntil(double t, const ViewerPose& viewer) const;

  const BakeSpec& spec_;
  const SharedSteps* const shared_;  // or null
  const Scene scene_;
  GazeTrack track_;
  // Where the stepping is: the next step's index, the last computed sample and its step's time.
  long long k_ = 1;
  StepClock clock_;
  parts::StepSample previous_;
  double previous_t_ = 0.0;
  const parts::Geometry geometry_;
  parts::TargetsInBody targets_;
  Attention attention_;
  parts::Lids lids_;
  parts::Torso torso_;
  parts::Head head_;
  parts::Eyes eyes_;
  parts::FrameSampler frames_;
  // FaceOf's last answer.
  int face_target_ = -1;
  ViewerPose face_viewer_;
  YawPitch face_;
};

namespace {

// A blink that would end after the bake ends at its end.
void TruncateBlink(GazeEvent& event, double t_end) {
  if (event.type == EventType::kBlink && event.t1 > t_end) {
    event.t1 = t_end;
    event.truncated = true;
  }
}

void SortByStart(std::vector<GazeEvent>& events) {
  std::stable_sort(events.begin(), events.end(),
                   [](const GazeEvent& a, const GazeEvent& b) { return a.t0 < b.t0; });
}

}  // namespace

GazeTrack Simulator::Finish() {
  const double t_end = clock_.t_end;
  std::vector<GazeEvent>& events = track_.events;
  eyes_.Finish(t_end, events);
  head_.Finish(t_end, events);
  for (GazeEvent& event : events) TruncateBlink(event, t_end);
  SortByStart(events);
  return std::move(track_);
}

double Simulator::TakeEvents(std::vector<GazeEvent>& out) {
  // Later steps log events that start after the last step's time (blinks at
  // their start) or end those under way (which started at their OpenSince).
  const double before = std::min({eyes_.OpenSince(), head_.OpenSince(), previous_t_});
  std::vector<GazeEvent>& events = track_.events;
  // Sorted as the whole list would be: stable, so ties keep the order logged
  // (the rest stay in order among themselves, ahead of events logged later).
  SortByStart(events);
  const auto final_end = std::find_if(events.begin(), events.end(),
                                      [&](const GazeEvent& event) { return !(event.t0 < before); });
  for (auto event = events.begin(); event != final_end; ++event) {
    TruncateBlink(*event, clock_.t_end);
    out.push_back(*event);
  }
  events.erase(events.begin(), final_end);
  return before;
}

// The last step index after k before which nothing in the bake can change but
// as a function of time: the head is at rest (a fixed point of its step), the
// torso does not turn, no spontaneous blink is due, the eyes hold a fixation
// or are in a saccade (StillUntil), and the viewer holds exactly still or the
// target surely stays in the eye range. Such steps would recompute the same
// state, or the same function of their time, bit for bit, so skipping them
// changes no output. Never the final step (it closes the frames).
Simulator::StillSteps Simulator::LastStillStep(long long k, long long steps, double t_start,
                                               double dt) {
  const double t = t_start + static_cast<double>(k) * dt;
  const StillSteps none{k, false};
  // Cheapest tests first: most steps of a moving scene fail one of them.
  if (!spec_.settings.skip_still_steps || torso_.turns()) return none;
  double until = std::min(eyes_.StillUntil(t), lids_.NextSpontaneous());
  if (!(until > t + dt)) return none;
  if (!head_.AtRest(dt)) return none;
  const parts::ViewerInBody& viewer = targets_[attended()];
  const double viewer_until = viewer.StillUntil(t);
  if (viewer_until > t + dt) {
    until = std::min(until, viewer_until);
  } else {
    // A moving viewer: the head's trigger is the only thing that could
    // change, and not while the target stays inside the eye range.
    until = std::min(until, TargetInRangeUntil(t, viewer.At(t)));
    if (!(until > t + dt)) return none;
  }
  // The last step strictly before `until` (events at `until` are taken by
  // the step whose time reaches it, as without skipping).
  const double steps_to = std::ceil((until - t_start) / dt) - 1.0;
  const long long last = steps_to < static_cast<double>(steps - 1)
                             ? std::max(k, static_cast<long long>(steps_to))
                             : steps - 1;
  return {last, viewer_until >= t_start + static_cast<double>(last) * dt};
}

double Simulator::TargetInRangeUntil(double t, const ViewerPose& viewer) const {
  const FixationTarget& target = eyes_.target();
  if (targets_.body_moves() || !target.is_region || head_.tracks_face()) return t;
  const parts::HeadPose& head = head_.pose();
  const Vec3 to_target = geometry_.TargetPoint(target, viewer, head) - head.cyclopean;
  const double distance = to_target.norm();
  const Vec3 in_head = head.world.conjugate() * (to_target / distance);
  const double margin =
      geometry_.head_trigger().half_angle - std::atan2(in_head.head<2>().norm(), in_head.z());
  if (!(margin > 0.0)) return t;
  // The target point moves at most `speed`; seen from the eyes, its direction
  // turns by at most speed * h / (distance - speed * h) in h seconds.
  const FaceLayout& layout = geometry_.layout(target.target);
  const double lever = (layout.tracked_to_origin + layout.Offset(target.region)).norm();
  constexpr double kHorizonS = 0.5;  // how far ahead one bound looks
  const double speed = targets_[target.target].trajectory().MaxPointSpeed(t, t + kHorizonS, lever);
  if (!(speed > 0.0)) return t + kHorizonS;
  // Nine tenths of the time the bound allows: rounding never decides.
  const double allowed = 0.9 * margin * distance / (speed * (1.0 + margin));
  return t + std::min(kHorizonS, allowed);
}

parts::StepSample Simulator::SkipStillSteps(const parts::StepSample& previous,
                                            const StillSteps& skip, double t_start, double dt,
                                            const ViewerPose& viewer) {
  auto at = [&](long long j) { return t_start + static_cast<double>(j) * dt; };
  const long long last = skip.last;
  const bool viewer_still = skip.viewer_still;
  if (!eyes_.InSaccade() && viewer_still) {
    // (The eyes' state is as the last skipped step would leave it.)
    // A held fixation: every skipped step's sample is this one.
    parts::StepSample held = previous;
    held.t = at(last);
    frames_.EmitHeld(held);
    return held;
  }
  // A saccade, or a moving viewer: each frame due is interpolated between
  // the two steps around it, computed as those steps compute them (the head
  // holds; the viewer is where it is at each step).
  auto sample = [&](long long j) {
    parts::StepSample s = previous;
    s.t = at(j);
    s.gaze_point =
        eyes_.GazePointAt(s.t, viewer_still ? viewer : targets_[attended()].At(s.t), head_.pose());
    return s;
  };
  for (double frame_t = frames_.NextFrameTime(); frame_t <= at(last);
       frame_t = frames_.NextFrameTime()) {
    // The step that emits it: the first whose time reaches it.
    long long j = static_cast<long long>(std::ceil((frame_t - t_start) / dt));
    while (j > 0 && at(j - 1) >= frame_t) --j;
    while (at(j) < frame_t) ++j;
    frames_.Emit(sample(j - 1), sample(j), false);
  }
  const ViewerPose last_viewer = viewer_still ? viewer : targets_[attended()].At(at(last));
  eyes_.SkippedTo(at(last), last_viewer, head_.pose());
  return sample(last);
}

void Simulator::Begin() {
  clock_ = ClockOf(spec_.settings);
  const double t_start = clock_.t_start;
  // Start settled: the head faces the viewer (within its limits), the eyes rest
  // on the first target.
  const int initial = attention_.initial_target();
  const ViewerPose first =
      shared_ != nullptr ? shared_->Pose(initial, 0) : targets_[initial].StepAt(t_start);
  torso_.Start(first, initial);
  head_.SetTorso(torso_.yaw(), torso_.yaw_limit());
  head_.Start(t_start, first, initial);
  eyes_.Start(t_start, first, head_.pose());
  lids_.Start(t_start);
  previous_ = Sample(t_start);
  frames_.Emit(previous_, previous_, false);
  previous_t_ = t_start;
  k_ = 1;
}

bool Simulator::StepUntil(size_t frames) {
  const BakeSettings& settings = spec_.settings;
  const double t_start = clock_.t_start;
  const double dt = clock_.dt;
  const long long steps = clock_.steps;
  std::vector<GazeEvent>& events = track_.events;
  for (; k_ <= steps && frames_.emitted() < frames; ++k_) {
    const long long k = k_;
    const double t = clock_.At(k);
    ++track_.simulated_steps;
    // A light step computes only what later steps read: no frame is due in
    // it or the next (whose frames interpolate from this step), and the eyes
    // have no event in either (a saccade starts from the gaze of the step
    // before it), so the head's pose and the gaze wait for a step that reads
    // them. Every bit comes out as with every step computed in full. Only
    // while the head turns: a head at rest may let the steps be skipped.
    const bool light = settings.skip_still_steps && head_.shifting() && k + 1 < steps &&
                       frames_.NextFrameTime() > clock_.At(k + 1) &&
                       eyes_.StillUntil(t) > clock_.At(k + 1);
    const int attended_at_start = attended();
    const ViewerPose viewer = shared_ != nullptr ? shared_->Pose(attended_at_start, k)
                                                 : targets_[attended_at_start].StepAt(t);
    // A turning torso reads the face's direction every step: computed once
    // for it and the head's trigger (which computes the same otherwise).
    const YawPitch* face = shared_ != nullptr ? &shared_->Face(attended_at_start, k)
                           : torso_.turns()   ? &FaceOf(viewer, attended_at_start)
                                              : nullptr;
    lids_.Advance(t, events);
    torso_.Move(t - previous_t_, viewer, attended_at_start, face);
    head_.SetTorso(torso_.yaw(), torso_.yaw_limit());
    const std::optional<double> gaze_shift = head_.Trigger(t, viewer, eyes_.target(), face);
    if (gaze_shift && spec_.model.blinks.on_gaze_shift) lids_.GazeShift(t, *gaze_shift, events);
    head_.Move(t, t - previous_t_, !light, events);
    previous_t_ = t;
    if (light) continue;
    const auto saccade = eyes_.Advance(t, viewer, head_.pose(), events);
    if (saccade) {
      // The head plans its share toward the target the saccade goes to.
      const int to = attended();
      head_.GazeShiftStarted(saccade->t, saccade->size_deg,
                             to == attended_at_start ? viewer : targets_[to].At(t), eyes_.target());
    }
    const parts::StepSample current = Sample(t);
    frames_.Emit(previous_, current, k == steps);
    previous_ = current;
    // Steps in which nothing can change are skipped: the frames they hold
    // are the state as it is, and the step after is taken as ever.
    // (Not on a step that started a saccade: the next step's head trigger
    // is the first to see its target.)
    const StillSteps skip = saccade ? StillSteps{k, false} : LastStillStep(k, steps, t_start, dt);
    if (skip.last > k) {
      previous_ = SkipStillSteps(previous_, skip, t_start, dt, viewer);
      previous_t_ = previous_.t;
      k_ = skip.last;
    }
  }
  return k_ > steps;
}

ViewerPose CharacterEyesAsViewer(const CharacterHead& character, YawPitch head, double torso_yaw,
                                 double roll) {
  const GazeModel model;
  const parts::Geometry geometry(character, DefaultFaceLayout(), model);
  const parts::HeadPose pose = geometry.PoseFor(head, torso_yaw, roll);
  // The character looks along its head's +Z; a viewer along its own -Z.
  const Quat turn(Eigen::AngleAxisd(kPi, Vec3::UnitY()));
  return {pose.cyclopean, (pose.world * turn).normalized()};
}

ViewerPose InBodyFrame(const ViewerPose& viewer, const ViewerPose& body, const ViewerPose& rest) {
  // rest * body^-1 * viewer, as rigid transforms.
  const Quat back = rest.rotation * body.rotation.conjugate();
  return {rest.position + back * (viewer.position - body.position),
          (back * viewer.rotation).normalized()};
}

Status ValidateBake(const BakeSpec& spec, const ViewerTrajectory& viewer) {
  return ValidateBake(spec, TargetTrajectories{&viewer});
}

Status ValidateBake(const BakeSpec& spec, const TargetTrajectories& targets) {
  if (Status s = ValidateModel(spec.model); !s.ok()) return Status::Error("model: " + s.message());
  const Scene scene = SceneOf(spec);
  if (spec.scene) {
    if (Status s = ValidateScene(scene); !s.ok()) return Status::Error("scene: " + s.message());
    if (scene.targets.size() > 1 &&
        !std::holds_alternative<ConversationAttention>(spec.model.attention)) {
      return Status::Error(
          "model: looks at one viewer only; a scene of several targets needs a model with "
          "conversational attention (attentive, shy, confident, distracted, tired, or "
          "attention.law \"conversation\")");
    }
  }
  if (targets.empty() || targets.size() != scene.targets.size() || targets.front() == nullptr) {
    return Status::Error("scene: " + std::to_string(scene.targets.size()) + " targets but " +
                         std::to_string(targets.size()) + " trajectories");
  }
  const ViewerTrajectory& viewer = *targets.front();
  // The bake's window lies within the viewer's trajectory, or in a scene
  // within the span of all the targets' (each holds its end poses beyond its own).
  double span_start = viewer.StartTime(), span_end = viewer.EndTime();
  for (const ViewerTrajectory* target : targets) {
    if (target == nullptr) return Status::Error("scene: a target without a trajectory");
    span_start = std::min(span_start, target->StartTime());
    span_end = std::max(span_end, target->EndTime());
  }
  if (Status s = ValidateFaceLayout(spec.layout); !s.ok()) {
    return Status::Error("face layout: " + s.message());
  }
  const CharacterHead& character = spec.character;
  if (!(character.neck_share >= 0.0 && character.neck_share <= 1.0)) {
    return Status::Error("neck share: outside [0, 1]");
  }
  if ((character.left_eye_offset - character.right_eye_offset).norm() < 1e-4) {
    return Status::Error("character: the eyes are at the same place");
  }
  const BakeSettings& settings = spec.settings;
  if (!std::isfinite(settings.fps) || settings.fps < 1.0 || settings.fps > 1000.0) {
    return Status::Error("fps: " + std::to_string(settings.fps) + " is outside [1, 1000]");
  }
  if (!std::isfinite(settings.simulation_rate_hz) || settings.simulation_rate_hz < 100.0 ||
      settings.simulation_rate_hz > 100000.0) {
    return Status::Error("simulation rate: outside [100, 100000] Hz");
  }
  if (!std::isfinite(settings.start_s)) return Status::Error("start: not a finite time");
  if (!std::isfinite(settings.duration_s) || settings.duration_s <= 0.0) {
    return Status::Error("duration: must be a positive time, got " + Seconds(settings.duration_s));
  }
  if (settings.start_s < span_start - kTimeSlack) {
    return Status::Error("start: " + Seconds(settings.start_s) +
                         " is before the viewer trajectory begins (" + Seconds(span_start) + ")");
  }
  if (settings.start_s + settings.duration_s > span_end + kTimeSlack) {
    return Status::Error("duration: the bake ends at " +
                         Seconds(settings.start_s + settings.duration_s) +
                         ", after the viewer trajectory ends (" + Seconds(span_end) + ")");
  }
  if (settings.duration_s > kMaxBakeDurationS) {
    return Status::Error("duration: " + Seconds(settings.duration_s) +
                         " is longer than one bake may be (" + Seconds(kMaxBakeDurationS) + ")");
  }
  const double frames = std::floor(settings.duration_s * settings.fps) + 1.0;
  if (frames > double(kMaxBakeFrames)) {
    return Status::Error("duration: " + Seconds(settings.duration_s) + " at " +
                         std::to_string(settings.fps) + " fps is " + std::to_string(frames) +
                         " frames, more than one bake may have (" + std::to_string(kMaxBakeFrames) +
                         "; split it with --start/--duration)");
  }
  if (settings.duration_s * settings.simulation_rate_hz > 1e9) {
    return Status::Error("duration: too long to simulate (more than 1e9 steps)");
  }
  std::optional<ViewerTrajectory> motion;
  if (spec.body_motion) {
    if (Status s = ValidateTrajectory(spec.body_motion->poses); !s.ok()) {
      return Status::Error("character motion: " + s.message());
    }
    const ViewerPose& rest = spec.body_motion->rest;
    if (!rest.position.allFinite() || !rest.rotation.coeffs().allFinite() ||
        std::fabs(rest.rotation.norm() - 1.0) > 1e-6) {
      return Status::Error("character motion: the rest pose is not a rigid transform");
    }
    motion.emplace(spec.body_motion->poses);
  }
  // The viewer must stay clear of the character's eyes: from inside the head
  // every direction is as good as any other.
  const Vec3 eyes =
      character.head_pivot +
      character.body_rotation * (0.5 * (character.left_eye_offset + character.right_eye_offset));
  const double end_s = settings.start_s + settings.duration_s;
  // The closest a target comes over the window: at its ends, at every key of
  // its own and of the body's motion within it, and in between, where a
  // target moves in a straight line (exact for a still body; with body motion
  // the path between two keys is taken as the straight line joining them).
  struct Closest {
    double t = 0.0;
    double distance = std::numeric_limits<double>::infinity();
  };
  auto closest = [&](const ViewerTrajectory& target) {
    auto seen = [&](double t) {
      return motion ? InBodyFrame(target.Sample(t), motion->Sample(t), spec.body_motion->rest)
                    : target.Sample(t);
    };
    std::vector<double> times = {settings.start_s, end_s};
    for (const ViewerKeyframe& key : target.keyframes()) {
      if (key.t > settings.start_s && key.t < end_s) times.push_back(key.t);
    }
    if (motion) {
      for (const ViewerKeyframe& key : motion->keyframes()) {
        if (key.t > settings.start_s && key.t < end_s) times.push_back(key.t);
      }
    }
    std::sort(times.begin(), times.end());
    for (size_t i = 0; i < times.size(); ++i) {
      const Vec3 from = seen(times[i]).position;
      if (const double distance = (from - eyes).norm(); distance < kMinViewerDistanceM) {
        return Closest{times[i], distance};
      }
      if (i + 1 == times.size() || !(times[i + 1] > times[i])) continue;
      const Vec3 step = seen(times[i + 1]).position - from;
      const double length2 = step.squaredNorm();
      if (!(length2 > 0.0)) continue;
      const double u = std::clamp((eyes - from).dot(step) / length2, 0.0, 1.0);
      const double distance = (from + u * step - eyes).norm();
      if (distance < kMinViewerDistanceM) {
        return Closest{times[i] + u * (times[i + 1] - times[i]), distance};
      }
    }
    return Closest{};
  };
  const std::string closer_than =
      " m from the character's eyes (closer than " + std::to_string(kMinViewerDistanceM) + " m)";
  if (const Closest c = closest(viewer); c.distance < kMinViewerDistanceM) {
    return Status::Error("viewer: at t = " + Seconds(c.t) + " the viewer is " +
                         std::to_string(c.distance) + closer_than);
  }
  // Every other target too (each holds its end poses outside its keys).
  for (size_t i = 1; i < targets.size(); ++i) {
    if (const Closest c = closest(*targets[i]); c.distance < kMinViewerDistanceM) {
      return Status::Error("scene: target '" + scene.targets[i].id + "' at t = " + Seconds(c.t) +
                           " is " + std::to_string(c.distance) + closer_than);
    }
  }
  return Status::Ok();
}

GazeTrack RunBake(const BakeSpec& spec, const ViewerTrajectory& viewer) {
  return RunBake(spec, TargetTrajectories{&viewer});
}

namespace {

GazeTrack RunWholeBake(const BakeSpec& spec, const TargetTrajectories& targets,
                       const SharedSteps* shared) {
  Simulator simulator(spec, targets, /*reserve_all_frames=*/true, shared);
  simulator.Begin();
  simulator.StepUntil(std::numeric_limits<size_t>::max());
  return simulator.Finish();
}

}  // namespace

GazeTrack RunBake(const BakeSpec& spec, const TargetTrajectories& targets) {
  return RunWholeBake(spec, targets, nullptr);
}

GazeTrack RunBake(const BakeSpec& spec, const TargetTrajectories& targets,
                  const SharedSteps& shared) {
  return RunWholeBake(spec, targets, &shared);
}

namespace {

bool SameMotion(const std::optional<BodyMotion>& a, const std::optional<BodyMotion>& b) {
  if (a.has_value() != b.has_value()) return false;
  if (!a) return true;
  if (!SamePose(a->rest, b->rest) || a->poses.keyframes.size() != b->poses.keyframes.size())
    return false;
  for (size_t i = 0; i < a->poses.keyframes.size(); ++i) {
    const ViewerKeyframe& ka = a->poses.keyframes[i];
    const ViewerKeyframe& kb = b->poses.keyframes[i];
    if (ka.t != kb.t || !SamePose(ka, kb)) return false;
  }
  return true;
}

// What FaceDirection reads of a layout.
bool SameFace(const FaceLayout& a, const FaceLayout& b) {
  return a.tracked_to_origin == b.tracked_to_origin &&
         a.Offset(Region::kPN) == b.Offset(Region::kPN);
}

}  // namespace

size_t SharedSteps::BytesFor(const BakeSpec& spec, const TargetTrajectories& targets) {
  const StepClock clock = ClockOf(spec.settings);
  return targets.size() * static_cast<size_t>(clock.steps + 1) *
         (sizeof(ViewerPose) + sizeof(YawPitch));
}

SharedSteps::SharedSteps(const BakeSpec& spec, const TargetTrajectories& targets)
    : targets_(targets),
      body_motion_(spec.body_motion),
      settings_(spec.settings),
      character_(spec.character),
      layouts_(LayoutsOf(SceneOf(spec))) {
  const StepClock clock = ClockOf(spec.settings);
  steps_ = clock.steps;
  const parts::Geometry geometry(spec.character, layouts_, spec.model);
  const size_t size = targets.size() * static_cast<size_t>(steps_ + 1);
  poses_.reserve(size);
  faces_.reserve(size);
  // Each target as a bake's steps sample it (ViewerInBody::StepAt), at the steps' times.
  parts::TargetsInBody in_body(targets, body_motion_);
  for (size_t i = 0; i < targets.size(); ++i) {
    parts::ViewerInBody& target = in_body[static_cast<int>(i)];
    for (long long k = 0; k <= steps_; ++k) {
      poses_.push_back(target.StepAt(clock.At(k)));
      faces_.push_back(geometry.FaceDirection(poses_.back(), static_cast<int>(i)));
    }
  }
}

bool SharedSteps::Fits(const BakeSpec& spec, const TargetTrajectories& targets) const {
  const BakeSettings& s = spec.settings;
  if (targets != targets_ || s.start_s != settings_.start_s ||
      s.duration_s != settings_.duration_s || s.simulation_rate_hz != settings_.simulation_rate_hz)
    return false;
  if (spec.character.body_rotation.coeffs() != character_.body_rotation.coeffs() ||
      spec.character.head_pivot != character_.head_pivot ||
      !SameMotion(spec.body_motion, body_motion_))
    return false;
  const std::vector<FaceLayout> layouts = LayoutsOf(SceneOf(spec));
  if (layouts.size() != layouts_.size()) return false;
  for (size_t i = 0; i < layouts.size(); ++i) {
    if (!SameFace(layouts[i], layouts_[i])) return false;
  }
  return true;
}

BakeRun::BakeRun(const BakeSpec& spec, const ViewerTrajectory& viewer)
    : BakeRun(spec, TargetTrajectories{&viewer}) {}

BakeRun::BakeRun(const BakeSpec& spec, const TargetTrajectories& targets)
    : simulator_(std::make_unique<Simulator>(spec, targets, /*reserve_all_frames=*/false)) {
  simulator_->Begin();
}

BakeRun::~BakeRun() = default;

bool BakeRun::NextFrames(size_t at_least, TrackFrames& frames) {
  assert(!finished_);
  const size_t out = simulator_->frames_emitted();
  const size_t target = at_least > std::numeric_limits<size_t>::max() - out
                            ? std::numeric_limits<size_t>::max()
                            : out + at_least;
  if (!ended_) ended_ = simulator_->StepUntil(target);
  simulator_->TakeFrames(frames);
  return !ended_;
}

double BakeRun::TakeEvents(std::vector<GazeEvent>& out) { return simulator_->TakeEvents(out); }

const std::vector<BlinkStart>& BakeRun::BlinksSoFar() const { return simulator_->blinks(); }

GazeTrack BakeRun::Finish() {
  assert(ended_ && !finished_);
  finished_ = true;
  return simulator_->Finish();
}

}  // namespace gazebake
