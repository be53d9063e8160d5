#include "gazebake/simulation.h"

#include "gazebake/limits.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "gazebake/blink.h"
#include "gazebake/fixation_sequence.h"
#include "gazebake/head_motion.h"
#include "gazebake/random.h"

namespace gazebake {
namespace {

// Tolerance on the bake window against the trajectory's ends, for times that
// went through decimal text.
constexpr double kTimeSlack = 1e-9;

std::string Seconds(double t) { return std::to_string(t) + " s"; }

// The character's head at one instant.
struct HeadPose {
  Quat world;  // head frame to world
  Vec3 pivot;
  Vec3 left_eye;
  Vec3 right_eye;
  Vec3 cyclopean;
};

// Where the eyes aim: a direction from the cyclopean point and a distance.
struct AimGoal {
  Vec3 direction;  // world, limited to the eye range
  double distance = 1.0;
};

// What is kept of each internal step for interpolating output frames.
struct StepSample {
  double t = 0.0;
  YawPitch head;
  Vec3 gaze_point;
};

class Simulator {
 public:
  Simulator(const BakeSpec& spec, const ViewerTrajectory& viewer)
      : spec_(spec),
        model_(spec.model),
        viewer_(viewer),
        cursor_(viewer),
        motion_(spec.body_motion
                    ? std::optional<ViewerTrajectory>(ViewerTrajectory(spec.body_motion->poses))
                    : std::nullopt),
        sequence_(spec.model.sequence, spec.settings.seed),
        blink_rng_(spec.settings.seed, RandomStream::kBlink),
        eye_range_(DegToRad(spec.model.eye_range_deg)),
        // remaining(t) = remaining(0) * exp(-rate * t), from (1 - fraction) per reference frame.
        saccade_decay_rate_(spec.model.saccade.reference_rate_hz *
                            -std::log1p(-spec.model.saccade.fraction_per_step)) {}

  GazeTrack Run();

 private:
  HeadPose PoseFor(YawPitch head) const;
  Vec3 FaceCentre(const ViewerPose& viewer) const;
  Vec3 TargetPoint(const FixationTarget& target, const ViewerPose& viewer,
                   const HeadPose& pose) const;
  AimGoal Aim(const Vec3& point, const HeadPose& pose) const;
  YawPitch HeadGoal(const ViewerPose& viewer) const;

  void Initialise(double t, const ViewerPose& viewer);
  void SpontaneousBlinks(double t_end_of_step);
  void TryBlink(double t, BlinkCause cause);
  void UpdateHead(double t, double dt, const ViewerPose& viewer);
  void StartSaccade(double t, const HeadPose& pose);
  void AdvanceEyes(double t_end, const ViewerPose& viewer, const HeadPose& pose);
  void EmitFrames(const StepSample& a, const StepSample& b, bool final_step);
  void EmitFrame(double t, YawPitch head, const Vec3& gaze_point);
  void Finish(double t_end);
  // The current fixation (or saccade) as an event ending at t1.
  void EmitFixation(double t1, bool truncated);
  void EmitSaccade(double t1, bool truncated);
  double BlinkAt(double t);

  const BakeSpec& spec_;
  const GazeModel& model_;
  const ViewerTrajectory& viewer_;
  TrajectoryCursor cursor_;                       // for the steps, whose times only increase
  const std::optional<ViewerTrajectory> motion_;  // the body's, when it moves
  // The viewer in the body's frame at t: by binary search, or (for the steps,
  // whose times only increase) by the cursors.
  ViewerPose ViewerAt(double t) const;
  ViewerPose StepViewerAt(double t);
  std::optional<TrajectoryCursor> motion_cursor_;
  FixationSequence sequence_;
  Rng blink_rng_;
  const Cone eye_range_;
  const double saccade_decay_rate_;

  GazeTrack track_;
  // Eyes
  enum class Phase { kFixation, kSaccade } phase_ = Phase::kFixation;
  FixationTarget target_;
  FixationTarget previous_target_;
  double fixation_start_ = 0.0;
  double fixation_end_ = 0.0;
  double saccade_start_ = 0.0;
  double saccade_end_ = 0.0;
  Quat saccade_offset_ = Quat::Identity();  // gaze = offset * target direction, shrinking
  double saccade_distance_offset_ = 0.0;
  Vec3 gaze_direction_ = Vec3::UnitZ();
  double gaze_distance_ = 1.0;
  // Head
  HeadState head_;
  HeadPose pose_;  // of head_.angles
  YawPitch head_goal_;
  bool head_shift_active_ = false;
  double head_shift_start_ = 0.0;
  // Blinks
  double next_spontaneous_ = 0.0;
  double last_blink_end_ = -1e300;
  std::vector<double> blink_starts_;
  size_t blink_cursor_ = 0;
  // Frames
  long long next_frame_ = 0;
  long long frame_count_ = 0;
};

HeadPose Simulator::PoseFor(YawPitch head) const {
  const CharacterHead& character = spec_.character;
  HeadPose pose;
  pose.world = character.body_rotation * YawPitchRotation(head);
  pose.pivot = character.head_pivot;
  if (character.neck_share > 0.0) {
    // The neck's part of the head's rotation, as a rotation in the world.
    const Quat head_in_world = pose.world * character.body_rotation.conjugate();
    const Quat neck_in_world = Quat::Identity().slerp(character.neck_share, head_in_world);
    pose.pivot =
        character.neck_pivot + neck_in_world * (character.head_pivot - character.neck_pivot);
  }
  pose.left_eye = pose.pivot + pose.world * character.left_eye_offset;
  pose.right_eye = pose.pivot + pose.world * character.right_eye_offset;
  pose.cyclopean = 0.5 * (pose.left_eye + pose.right_eye);
  return pose;
}

Vec3 Simulator::FaceCentre(const ViewerPose& viewer) const {
  const FaceLayout& layout = spec_.layout;
  return viewer.position +
         viewer.rotation * (layout.tracked_to_origin + layout.Offset(Region::kPN));
}

Vec3 Simulator::TargetPoint(const FixationTarget& target, const ViewerPose& viewer,
                            const HeadPose& pose) const {
  if (target.is_region) {
    const FaceLayout& layout = spec_.layout;
    return viewer.position +
           viewer.rotation * (layout.tracked_to_origin + layout.Offset(target.region));
  }
  // An eye rotation relative to the head, at the distance of the viewer's face.
  const double distance = (FaceCentre(viewer) - pose.cyclopean).norm();
  return pose.cyclopean + pose.world * (YawPitchDirection(target.head_direction) * distance);
}

AimGoal Simulator::Aim(const Vec3& point, const HeadPose& pose) const {
  const Vec3 offset = point - pose.cyclopean;
  AimGoal goal;
  goal.distance = std::max(offset.norm(), 1e-3);
  const Vec3 in_head = pose.world.conjugate() * (offset / goal.distance);
  goal.direction = pose.world * ClampToCone(in_head, eye_range_);
  return goal;
}

YawPitch Simulator::HeadGoal(const ViewerPose& viewer) const {
  const CharacterHead& character = spec_.character;
  const Vec3 in_body =
      character.body_rotation.conjugate() * (FaceCentre(viewer) - character.head_pivot);
  return ClampHeadAngles(DirectionYawPitch(in_body), model_.head);
}

void Simulator::Initialise(double t, const ViewerPose& viewer) {
  // Start settled: the head faces the viewer (within its limits), the eyes rest
  // on the first target.
  head_.angles = HeadGoal(viewer);
  head_.velocity = {};
  head_goal_ = head_.angles;
  pose_ = PoseFor(head_.angles);
  const HeadPose& pose = pose_;
  target_ = sequence_.Next();
  const AimGoal goal = Aim(TargetPoint(target_, viewer, pose), pose);
  gaze_direction_ = goal.direction;
  gaze_distance_ = goal.distance;
  phase_ = Phase::kFixation;
  fixation_start_ = t;
  fixation_end_ = t + target_.duration_s;
  if (model_.blinks.spontaneous)
    next_spontaneous_ = t + SampleBlinkInterval(blink_rng_, model_.blinks);
}

void Simulator::TryBlink(double t, BlinkCause cause) {
  const BlinkModel& blinks = model_.blinks;
  if (t < last_blink_end_ + blinks.refractory_s) return;
  GazeEvent event;
  event.type = EventType::kBlink;
  event.t0 = t;
  event.t1 = t + BlinkDuration(blinks);
  event.cause = cause;
  track_.events.push_back(event);
  blink_starts_.push_back(t);
  last_blink_end_ = event.t1;
  // Any blink restarts the spontaneous clock.
  if (blinks.spontaneous) {
    next_spontaneous_ = std::max(t + SampleBlinkInterval(blink_rng_, blinks),
                                 last_blink_end_ + blinks.refractory_s);
  }
}

void Simulator::SpontaneousBlinks(double t_end_of_step) {
  if (!model_.blinks.spontaneous) return;
  while (next_spontaneous_ <= t_end_of_step) TryBlink(next_spontaneous_, BlinkCause::kSpontaneous);
}

void Simulator::UpdateHead(double t, double dt, const ViewerPose& viewer) {
  const HeadModel& head = model_.head;
  const YawPitch live_goal = HeadGoal(viewer);
  const double goal_distance =
      std::hypot(live_goal.yaw - head_.angles.yaw, live_goal.pitch - head_.angles.pitch);
  // pose_ is still the head's pose before this step.
  const Vec3 to_target = (TargetPoint(target_, viewer, pose_) - pose_.cyclopean).normalized();
  const bool target_out_of_range = eye_range_.Excludes(pose_.world.conjugate() * to_target);

  if (!head_shift_active_) {
    const bool wanted = head.mode == HeadMode::kAlwaysTrackFace ? true : target_out_of_range;
    if (wanted && goal_distance > DegToRad(head.retarget_deg)) {
      head_shift_active_ = true;
      head_shift_start_ = t;
      // A large gaze shift (|θhead − θeye| beyond the eye range) brings a blink.
      if (target_out_of_range && model_.blinks.on_gaze_shift) TryBlink(t, BlinkCause::kGazeShift);
    }
  }
  // The goal follows the viewer during a shift (and always when tracking the face);
  // otherwise the head settles on the goal it last had.
  if (head_shift_active_ || head.mode == HeadMode::kAlwaysTrackFace) head_goal_ = live_goal;
  head_ = StepHead(head_, head_goal_, head, dt);
  pose_ = PoseFor(head_.angles);
  if (head_shift_active_) {
    const double remaining =
        std::hypot(head_goal_.yaw - head_.angles.yaw, head_goal_.pitch - head_.angles.pitch);
    if (remaining < DegToRad(head.settle_deg)) {
      head_shift_active_ = false;
      GazeEvent event;
      event.type = EventType::kHeadShift;
      event.t0 = head_shift_start_;
      event.t1 = t;
      track_.events.push_back(event);
    }
  }
}

void Simulator::StartSaccade(double t, const HeadPose& pose) {
  // The saccade is kept as the offset from the gaze to its (moving) target, and
  // that offset shrinks as remaining(t) = remaining(0) * exp(-rate * t). Measured
  // against the target, not the world, the rule holds exactly while the viewer
  // and the head move, so the saccade's end is known when it starts.
  const AimGoal goal = Aim(TargetPoint(target_, ViewerAt(t), pose), pose);
  saccade_start_ = t;
  saccade_offset_ = Quat::FromTwoVectors(goal.direction, gaze_direction_);
  saccade_distance_offset_ = gaze_distance_ - goal.distance;
  const double remaining = AngleBetween(goal.direction, gaze_direction_);
  const double threshold = DegToRad(model_.saccade.finish_threshold_deg);
  saccade_end_ =
      remaining > threshold ? t + std::log(remaining / threshold) / saccade_decay_rate_ : t;
  phase_ = Phase::kSaccade;
}

void Simulator::AdvanceEyes(double t_end, const ViewerPose& viewer, const HeadPose& pose) {
  for (;;) {
    if (phase_ == Phase::kFixation) {
      if (fixation_end_ > t_end) break;
      EmitFixation(fixation_end_, false);
      previous_target_ = target_;
      target_ = sequence_.Next();
      StartSaccade(fixation_end_, pose);
      continue;
    }
    if (saccade_end_ > t_end) break;
    if (saccade_end_ > saccade_start_) EmitSaccade(saccade_end_, false);
    phase_ = Phase::kFixation;
    fixation_start_ = saccade_end_;
    fixation_end_ = saccade_end_ + target_.duration_s;
  }
  // The gaze at t_end: on the target while resting (it stays on the target in the
  // world while the head moves: VOR), or offset from it by the shrinking saccade offset.
  const AimGoal goal = Aim(TargetPoint(target_, viewer, pose), pose);
  if (phase_ == Phase::kFixation) {
    gaze_direction_ = goal.direction;
    gaze_distance_ = goal.distance;
    return;
  }
  const double left = std::exp(-saccade_decay_rate_ * (t_end - saccade_start_));
  const Quat offset = Quat::Identity().slerp(left, saccade_offset_);
  // Limited to the eye range: the head may have turned under the eyes.
  gaze_direction_ =
      pose.world * ClampToCone(pose.world.conjugate() * (offset * goal.direction), eye_range_);
  gaze_distance_ = goal.distance + saccade_distance_offset_ * left;
}

ViewerPose Simulator::ViewerAt(double t) const {
  if (!motion_) return viewer_.Sample(t);
  return InBodyFrame(viewer_.Sample(t), motion_->Sample(t), spec_.body_motion->rest);
}

ViewerPose Simulator::StepViewerAt(double t) {
  if (!motion_) return cursor_.Sample(t);
  if (!motion_cursor_) motion_cursor_.emplace(*motion_);
  return InBodyFrame(cursor_.Sample(t), motion_cursor_->Sample(t), spec_.body_motion->rest);
}

double Simulator::BlinkAt(double t) {
  // Blinks never overlap (the refractory time is >= 0), so the latest one started decides.
  while (blink_cursor_ + 1 < blink_starts_.size() && blink_starts_[blink_cursor_ + 1] <= t) {
    ++blink_cursor_;
  }
  if (blink_starts_.empty() || blink_starts_[blink_cursor_] > t) return 0.0;
  return BlinkClosure(t - blink_starts_[blink_cursor_], model_.blinks);
}

void Simulator::EmitFrame(double t, YawPitch head, const Vec3& gaze_point) {
  const HeadPose pose = PoseFor(head);
  const Quat to_head = pose.world.conjugate();
  auto eye_direction = [&](const Vec3& eye) {
    return ClampToCone((to_head * (gaze_point - eye)).normalized(), eye_range_);
  };
  const YawPitch cyclopean = DirectionYawPitch(eye_direction(pose.cyclopean));
  TrackFrames& frames = track_.frames;
  frames.t.push_back(t);
  frames.eye_yaw_deg.push_back(RadToDeg(cyclopean.yaw));
  frames.eye_pitch_deg.push_back(RadToDeg(cyclopean.pitch));
  frames.head_yaw_deg.push_back(RadToDeg(head.yaw));
  frames.head_pitch_deg.push_back(RadToDeg(head.pitch));
  frames.blink.push_back(BlinkAt(t));
  const ViewerPose viewer = ViewerAt(t);
  const Vec3 face_origin = viewer.position + viewer.rotation * spec_.layout.tracked_to_origin;
  const Vec3 on_face = viewer.rotation.conjugate() * (gaze_point - face_origin);
  frames.gaze_face_x.push_back(on_face.x());
  frames.gaze_face_y.push_back(on_face.y());
  frames.left_eye_rotation.push_back(
      YawPitchRotation(DirectionYawPitch(eye_direction(pose.left_eye))));
  frames.right_eye_rotation.push_back(
      YawPitchRotation(DirectionYawPitch(eye_direction(pose.right_eye))));
  frames.head_rotation.push_back(YawPitchRotation(head));
}

void Simulator::EmitFrames(const StepSample& a, const StepSample& b, bool final_step) {
  const BakeSettings& settings = spec_.settings;
  while (next_frame_ < frame_count_) {
    const double t = settings.start_s + static_cast<double>(next_frame_) / settings.fps;
    if (t > b.t && !final_step) return;
    // Linear interpolation between internal steps (error bounded by the step; see docs).
    const double span = b.t - a.t;
    const double u = span > 0.0 ? std::clamp((t - a.t) / span, 0.0, 1.0) : 1.0;
    const YawPitch head = {a.head.yaw + u * (b.head.yaw - a.head.yaw),
                           a.head.pitch + u * (b.head.pitch - a.head.pitch)};
    EmitFrame(t, head, a.gaze_point + u * (b.gaze_point - a.gaze_point));
    ++next_frame_;
  }
}

void Simulator::EmitFixation(double t1, bool truncated) {
  GazeEvent fixation;
  fixation.type = EventType::kFixation;
  fixation.t0 = fixation_start_;
  fixation.t1 = t1;
  fixation.truncated = truncated;
  if (target_.is_region) {
    fixation.region = target_.region;
  } else {
    fixation.eye_rotation = target_.head_direction;
  }
  track_.events.push_back(fixation);
}

void Simulator::EmitSaccade(double t1, bool truncated) {
  GazeEvent event;
  event.type = EventType::kSaccade;
  event.t0 = saccade_start_;
  event.t1 = t1;
  event.truncated = truncated;
  if (previous_target_.is_region) event.from = previous_target_.region;
  if (target_.is_region) event.to = target_.region;
  track_.events.push_back(event);
}

void Simulator::Finish(double t_end) {
  if (phase_ == Phase::kFixation) {
    EmitFixation(t_end, true);
  } else if (t_end > saccade_start_) {
    EmitSaccade(t_end, true);
  }
  if (head_shift_active_) {
    GazeEvent event;
    event.type = EventType::kHeadShift;
    event.t0 = head_shift_start_;
    event.t1 = t_end;
    event.truncated = true;
    track_.events.push_back(event);
  }
  for (GazeEvent& event : track_.events) {
    if (event.type == EventType::kBlink && event.t1 > t_end) {
      event.t1 = t_end;
      event.truncated = true;
    }
  }
  std::stable_sort(track_.events.begin(), track_.events.end(),
                   [](const GazeEvent& a, const GazeEvent& b) { return a.t0 < b.t0; });
}

GazeTrack Simulator::Run() {
  const BakeSettings& settings = spec_.settings;
  const double t_start = settings.start_s;
  const double t_end = settings.start_s + settings.duration_s;
  const double dt = 1.0 / settings.simulation_rate_hz;
  const long long steps = std::max(
      1LL,
      static_cast<long long>(std::ceil(settings.duration_s * settings.simulation_rate_hz - 1e-9)));
  frame_count_ = static_cast<long long>(std::floor(settings.duration_s * settings.fps + 1e-9)) + 1;
  TrackFrames& frames = track_.frames;
  const size_t frame_capacity = static_cast<size_t>(frame_count_);
  for (auto* v :
       {&frames.t, &frames.eye_yaw_deg, &frames.eye_pitch_deg, &frames.head_yaw_deg,
        &frames.head_pitch_deg, &frames.blink, &frames.gaze_face_x, &frames.gaze_face_y}) {
    v->reserve(frame_capacity);
  }
  for (auto* v : {&frames.left_eye_rotation, &frames.right_eye_rotation, &frames.head_rotation}) {
    v->reserve(frame_capacity);
  }

  Initialise(t_start, StepViewerAt(t_start));
  StepSample previous{t_start, head_.angles, pose_.cyclopean + gaze_direction_ * gaze_distance_};
  EmitFrames(previous, previous, false);
  for (long long k = 1; k <= steps; ++k) {
    // Times from the step index, not accumulated, so rounding does not drift.
    const double t = k == steps ? t_end : t_start + static_cast<double>(k) * dt;
    const ViewerPose viewer = StepViewerAt(t);
    SpontaneousBlinks(t);
    UpdateHead(t, t - previous.t, viewer);
    AdvanceEyes(t, viewer, pose_);
    const StepSample current{t, head_.angles, pose_.cyclopean + gaze_direction_ * gaze_distance_};
    EmitFrames(previous, current, k == steps);
    previous = current;
  }
  Finish(t_end);
  return std::move(track_);
}

}  // namespace

ViewerPose InBodyFrame(const ViewerPose& viewer, const ViewerPose& body, const ViewerPose& rest) {
  // rest * body^-1 * viewer, as rigid transforms.
  const Quat back = rest.rotation * body.rotation.conjugate();
  return {rest.position + back * (viewer.position - body.position),
          (back * viewer.rotation).normalized()};
}

Status ValidateBake(const BakeSpec& spec, const ViewerTrajectory& viewer) {
  if (Status s = ValidateModel(spec.model); !s.ok()) return Status::Error("model: " + s.message());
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
  if (settings.start_s < viewer.StartTime() - kTimeSlack) {
    return Status::Error("start: " + Seconds(settings.start_s) +
                         " is before the viewer trajectory begins (" + Seconds(viewer.StartTime()) +
                         ")");
  }
  if (settings.start_s + settings.duration_s > viewer.EndTime() + kTimeSlack) {
    return Status::Error("duration: the bake ends at " +
                         Seconds(settings.start_s + settings.duration_s) +
                         ", after the viewer trajectory ends (" + Seconds(viewer.EndTime()) + ")");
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
  auto seen = [&](double t) {
    return motion ? InBodyFrame(viewer.Sample(t), motion->Sample(t), spec.body_motion->rest)
                  : viewer.Sample(t);
  };
  auto too_close = [&](double t) { return (seen(t).position - eyes).norm() < kMinViewerDistanceM; };
  std::vector<double> times = {settings.start_s, end_s};
  for (const ViewerKeyframe& key : viewer.keyframes()) {
    if (key.t > settings.start_s && key.t < end_s) times.push_back(key.t);
  }
  if (motion) {
    for (const ViewerKeyframe& key : motion->keyframes()) {
      if (key.t > settings.start_s && key.t < end_s) times.push_back(key.t);
    }
  }
  for (double t : times) {
    if (too_close(t)) {
      return Status::Error("viewer: at t = " + Seconds(t) + " the viewer is " +
                           std::to_string((seen(t).position - eyes).norm()) +
                           " m from the character's eyes (closer than " +
                           std::to_string(kMinViewerDistanceM) + " m)");
    }
  }
  return Status::Ok();
}

GazeTrack RunBake(const BakeSpec& spec, const ViewerTrajectory& viewer) {
  Simulator simulator(spec, viewer);
  return simulator.Run();
}

}  // namespace gazebake
