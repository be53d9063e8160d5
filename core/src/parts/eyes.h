#pragma once
// The eyes: resting on the attention's target (held there in the world while
// the head moves: VOR), and saccades between targets by the saccade law.
#include <algorithm>
#include <cmath>
#include <optional>
#include <type_traits>
#include <variant>
#include <vector>

#include "gazebake/attention.h"
#include "gazebake/fixation_sequence.h"
#include "gazebake/model.h"
#include "gazebake/random.h"
#include "gazebake/track.h"
#include "parts/fixational.h"
#include "parts/geometry.h"
#include "parts/viewer_in_body.h"

namespace gazebake::parts {

// The paper's saccade (MODEL.md §5): each reference frame the eyes cover a
// fixed fraction of what remains, so remaining(t) = remaining(0) * exp(-rate * t),
// and the saccade ends when what remains is below a threshold.
class ExponentialSaccade {
 public:
  explicit ExponentialSaccade(const ExponentialSaccadeLaw& law)
      // From (1 - fraction) per reference frame.
      : rate_(law.reference_rate_hz * -std::log1p(-law.fraction_per_step)),
        threshold_(DegToRad(law.finish_threshold_deg)) {}
  // Starts a saccade at t with `remaining` radians to go: when it ends.
  double Start(double t, double remaining) {
    return remaining > threshold_ ? t + std::log(remaining / threshold_) / rate_ : t;
  }
  // The fraction of the starting offset left `elapsed` seconds in.
  double Left(double elapsed) const { return std::exp(-rate_ * elapsed); }

 private:
  double rate_;
  double threshold_;
};

// A main-sequence saccade (MainSequenceSaccadeLaw): its duration and peak
// speed from the amplitude, and a speed profile shaped as a beta density
// t^a (1 - t)^b over the normalised time, peaking at the law's fraction, with
// a + b chosen so that the peak is the main sequence's. Its position is that
// density's integral, tabulated when the saccade starts.
class MainSequenceSaccade {
 public:
  MainSequenceSaccade(const MainSequenceSaccadeLaw& law, uint64_t seed) : law_(law) {
    if (law.duration_cv > 0.0) scatter_rng_.emplace(seed, RandomStream::kSaccadeScatter);
  }
  double Start(double t, double remaining);
  double Left(double elapsed) const;

  // For tests: the profile of the saccade under way.
  double duration() const { return duration_; }

 private:
  static constexpr int kTableIntervals = 512;
  const MainSequenceSaccadeLaw& law_;
  std::optional<Rng> scatter_rng_;  // each saccade's duration factor (duration_cv above 0)
  double duration_ = 0.0;
  std::vector<double> position_;  // covered fraction at k / kTableIntervals of the duration
};

// The saccade law a model names, as one type for the eyes.
class SaccadeMotion {
 public:
  SaccadeMotion(const SaccadeLaw& law, uint64_t seed);
  double Start(double t, double remaining) {
    return std::visit([&](auto& motion) { return motion.Start(t, remaining); }, motion_);
  }
  double Left(double elapsed) const {
    return std::visit([&](const auto& motion) { return motion.Left(elapsed); }, motion_);
  }

 private:
  std::variant<ExponentialSaccade, MainSequenceSaccade> motion_;
};

class Eyes {
 public:
  Eyes(const Geometry& geometry, const GazeModel& model, uint64_t seed, Attention& attention,
       TargetsInBody& targets)
      : geometry_(geometry),
        saccade_(model.saccade, seed),
        fixational_(model.fixational, seed),
        pursuit_(std::visit(
            [](const auto& law) -> std::optional<SmoothPursuit> {
              using Law = std::decay_t<decltype(law)>;
              if constexpr (std::is_same_v<Law, SmoothPursuit>) {
                return law;
              } else {
                static_assert(std::is_same_v<Law, LockedGaze>, "a pursuit law without a part");
                return std::nullopt;
              }
            },
            model.pursuit)),
        attention_(attention),
        targets_(targets) {}

  // Resting on the attention's first target (whose pose `viewer` is).
  void Start(double t, const ViewerPose& viewer, const HeadPose& head);
  // Through t_end with the head at `head` and the current target at `viewer`
  // (a target the eyes turn to on the way is sampled itself): fixations end and saccades start
  // and end (each logged), and the gaze is set for t_end.
  // Returns the last saccade started in that time: when, and its size in degrees.
  struct SaccadeStart {
    double t = 0.0;
    double size_deg = 0.0;
  };
  std::optional<SaccadeStart> Advance(double t_end, const ViewerPose& viewer, const HeadPose& head,
                                      std::vector<GazeEvent>& events);
  // The fixation or saccade under way at the end of the bake, logged as truncated.
  void Finish(double t_end, std::vector<GazeEvent>& events) const;
  // The start of the fixation or saccade under way (the event it will log).
  double OpenSince() const { return phase_ == Phase::kFixation ? fixation_start_ : saccade_start_; }

  const FixationTarget& target() const { return target_; }
  // While the viewer and the head hold still, and without pursuit or
  // fixational motion, the eyes' state changes only at the end of the
  // fixation or saccade under way: until then a fixation holds, and a
  // saccade's gaze is a function of time alone (SaccadeGazePoint). `now` when
  // the steps themselves move them.
  double StillUntil(double now) const {
    if (pursuit_ || !fixational_.Holds()) return now;
    return phase_ == Phase::kFixation ? fixation_end_ : saccade_end_;
  }
  bool InSaccade() const { return phase_ == Phase::kSaccade; }
  // The gaze point a step at t computes while StillUntil holds (a held
  // fixation on the target, or the saccade under way), for the viewer and
  // head then.
  Vec3 GazePointAt(double t, const ViewerPose& viewer, const HeadPose& head) const {
    Vec3 direction;
    double distance = 0.0;
    GazeAt(t, viewer, head, direction, distance);
    return head.cyclopean + direction * distance;
  }
  // After skipped steps: the gaze the last of them computed (a saccade starts
  // from it).
  void SkippedTo(double t, const ViewerPose& viewer, const HeadPose& head) {
    GazeAt(t, viewer, head, direction_, distance_);
  }
  void GazeAt(double t, const ViewerPose& viewer, const HeadPose& head, Vec3& direction,
              double& distance) const {
    const AimGoal goal = geometry_.Aim(geometry_.TargetPoint(target_, viewer, head), head);
    if (phase_ == Phase::kSaccade) {
      SaccadeGaze(t, goal, goal.direction, head, direction, distance);
    } else {
      direction = goal.direction;
      distance = goal.distance;
    }
  }
  // The point the eyes converge on, for the head at `head`.
  Vec3 GazePoint(const HeadPose& head) const { return head.cyclopean + direction_ * distance_; }

 private:
  void StartSaccade(double t, const HeadPose& head);
  // The saccade's gaze at t toward `aim` (the target's direction, or with
  // pursuit where the saccade's target has moved), within the eye range.
  void SaccadeGaze(double t, const AimGoal& goal, const Vec3& aim, const HeadPose& head,
                   Vec3& direction, double& distance) const;
  // `from` turned with the target's smooth motion since the last step (by
  // `gain` of it, saturating with speed where the law says so and `saturate`);
  // a jump (faster than the pursuit's top speed) is not followed.
  Vec3 FollowTarget(const Vec3& from, const Vec3& target_now, double dt, double gain,
                    bool saturate) const;
  void LogFixation(double t1, bool truncated, std::vector<GazeEvent>& events) const;
  void LogSaccade(double t1, bool truncated, std::vector<GazeEvent>& events) const;

  const Geometry& geometry_;
  SaccadeMotion saccade_;
  FixationalMotionPart fixational_;
  // Smooth pursuit: where the eyes look during a fixation and where the target
  // was, when they last moved, since when they have been behind, and whether a
  // saccade is a catch-up.
  const std::optional<SmoothPursuit> pursuit_;
  Vec3 pursuit_direction_ = Vec3::UnitZ();
  Vec3 pursuit_goal_ = Vec3::UnitZ();    // the target's direction at the last step
  Vec3 saccade_target_ = Vec3::UnitZ();  // with pursuit: where the saccade under way goes
  double pursuit_time_ = 0.0;
  bool pursuit_restart_ = true;
  std::optional<double> behind_since_;
  bool catch_up_ = false;
  // When a fixation that starts at `arrival` ends (its rest, or the attention's cut).
  double FixationEnd(double arrival) const {
    return std::max(arrival, std::min(arrival + target_.duration_s, target_.end_by_s));
  }

  Attention& attention_;
  TargetsInBody& targets_;
  enum class Phase { kFixation, kSaccade } phase_ = Phase::kFixation;
  FixationTarget target_;
  FixationTarget previous_target_;
  double fixation_start_ = 0.0;
  double fixation_end_ = 0.0;
  double saccade_start_ = 0.0;
  double saccade_end_ = 0.0;
  Quat saccade_offset_ = Quat::Identity();  // gaze = offset * target direction, shrinking
  double saccade_distance_offset_ = 0.0;
  double saccade_size_ = 0.0;  // radians, at its start
  Vec3 direction_ = Vec3::UnitZ();
  double distance_ = 1.0;
};

}  // namespace gazebake::parts
