#pragma once
// Output frames at the bake's frame rate, interpolated between the internal
// steps: the schedule of events is in seconds and never depends on the frame rate.
#include <limits>
#include <optional>

#include "gazebake/simulation.h"
#include "gazebake/track.h"
#include "parts/geometry.h"
#include "parts/lids.h"
#include "parts/viewer_in_body.h"

namespace gazebake::parts {

// What is kept of each internal step for interpolating output frames.
struct StepSample {
  double t = 0.0;
  YawPitch head;  // relative to the body
  double head_roll = 0.0;
  double torso_yaw = 0.0;
  Vec3 gaze_point;
  int target = 0;  // the scene target of the gaze (gaze_face_x/y are on its face)
  bool averted = false;
};

class FrameSampler {
 public:
  // Frames carry the torso and lid channels only when the model has them, the
  // gaze's target only with `scene_channels`.
  // With `reserve_all`, room for every frame of the bake is reserved at once.
  FrameSampler(const Geometry& geometry, const BakeSettings& settings, const GazeModel& model,
               Lids& lids, const TargetsInBody& targets, bool scene_channels, TrackFrames& frames,
               bool reserve_all);

  // Every frame due between two steps (all that remain after the final one).
  void Emit(const StepSample& a, const StepSample& b, bool final_step);
  // Every frame due through `held.t`, for steps that all hold `held` with the
  // viewer still: a frame from the same inputs as the last one repeats it
  // (only its time and the lids' closure are new).
  void EmitHeld(const StepSample& held);
  // Frames out so far (taken or not).
  size_t emitted() const { return static_cast<size_t>(next_frame_); }
  // Moves the frames out into `out` (its old contents dropped, its capacity
  // kept for the next chunk).
  void TakeFrames(TrackFrames& out);
  // The time of the next frame to emit (infinity when all are out).
  double NextFrameTime() const {
    return next_frame_ < frame_count_
               ? settings_.start_s + static_cast<double>(next_frame_) / settings_.fps
               : std::numeric_limits<double>::infinity();
  }

 private:
  void EmitFrame(double t, YawPitch head, double roll, double torso_yaw, const Vec3& gaze_point,
                 int target, bool averted);
  // The last frame again at t, with the closure at t.
  void RepeatFrame(double t);
  struct FrameInputs {
    YawPitch head;
    double roll = 0.0;
    double torso_yaw = 0.0;
    Vec3 gaze_point = Vec3::Constant(std::numeric_limits<double>::quiet_NaN());
    int target = 0;
    bool averted = false;
    bool operator==(const FrameInputs& o) const {
      return head.yaw == o.head.yaw && head.pitch == o.head.pitch && roll == o.roll &&
             torso_yaw == o.torso_yaw && gaze_point == o.gaze_point && target == o.target &&
             averted == o.averted;
    }
  };
  FrameInputs last_inputs_;

  const Geometry& geometry_;
  const BakeSettings& settings_;
  Lids& lids_;
  const TargetsInBody& targets_;
  TrackFrames& frames_;
  bool scene_channels_ = false;
  bool torso_channel_ = false;
  bool roll_channel_ = false;
  std::optional<FollowingLids> lid_follow_;
  long long next_frame_ = 0;
  long long frame_count_ = 0;
};

}  // namespace gazebake::parts
