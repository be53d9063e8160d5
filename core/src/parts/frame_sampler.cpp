#include "parts/frame_sampler.h"

#include <algorithm>
#include <cmath>

namespace gazebake::parts {

FrameSampler::FrameSampler(const Geometry& geometry, const BakeSettings& settings,
                           const GazeModel& model, Lids& lids, const TargetsInBody& targets,
                           bool scene_channels, TrackFrames& frames, bool reserve_all)
    : geometry_(geometry),
      settings_(settings),
      lids_(lids),
      targets_(targets),
      frames_(frames),
      scene_channels_(scene_channels) {
  torso_channel_ = std::holds_alternative<TurningTorso>(model.torso);
  const auto* graded = std::get_if<GradedHead>(&model.head_coordination);
  roll_channel_ = graded != nullptr && graded->idle_roll_deg > 0.0;
  if (const auto* lids_law = std::get_if<FollowingLids>(&model.lid_follow)) lid_follow_ = *lids_law;
  frame_count_ = static_cast<long long>(std::floor(settings.duration_s * settings.fps + 1e-9)) + 1;
  if (!reserve_all) return;
  const size_t capacity = static_cast<size_t>(frame_count_);
  for (auto* v :
       {&frames.t, &frames.eye_yaw_deg, &frames.eye_pitch_deg, &frames.head_yaw_deg,
        &frames.head_pitch_deg, &frames.blink, &frames.gaze_face_x, &frames.gaze_face_y}) {
    v->reserve(capacity);
  }
  for (auto* v : {&frames.left_eye_rotation, &frames.right_eye_rotation, &frames.head_rotation}) {
    v->reserve(capacity);
  }
  if (torso_channel_) {
    frames.torso_yaw_deg.reserve(capacity);
    frames.torso_rotation.reserve(capacity);
  }
  if (lid_follow_) frames.lid_pitch_deg.reserve(capacity);
  if (roll_channel_) frames.head_roll_deg.reserve(capacity);
  if (scene_channels_) {
    frames.gaze_target.reserve(capacity);
    frames.gaze_averted.reserve(capacity);
  }
}

void FrameSampler::TakeFrames(TrackFrames& out) {
  std::swap(out, frames_);
  // The caller's old frames go; their room stays for the next chunk. (A
  // chunk's first frame is never a repeat: EmitHeld computes it afresh from
  // the same inputs, which gives the same bits.)
  ForEachTrackChannel([](const char*, auto& channel) { channel.clear(); }, frames_);
}

void FrameSampler::RepeatFrame(double t) {
  TrackFrames& frames = frames_;
  frames.t.push_back(t);
  frames.blink.push_back(lids_.ClosureAt(t));
  for (auto* v : {&frames.eye_yaw_deg, &frames.eye_pitch_deg, &frames.head_yaw_deg,
                  &frames.head_pitch_deg, &frames.gaze_face_x, &frames.gaze_face_y}) {
    v->push_back(v->back());
  }
  for (auto* v : {&frames.left_eye_rotation, &frames.right_eye_rotation, &frames.head_rotation}) {
    v->push_back(v->back());
  }
  if (roll_channel_) frames.head_roll_deg.push_back(frames.head_roll_deg.back());
  if (torso_channel_) {
    frames.torso_yaw_deg.push_back(frames.torso_yaw_deg.back());
    frames.torso_rotation.push_back(frames.torso_rotation.back());
  }
  if (lid_follow_) frames.lid_pitch_deg.push_back(frames.lid_pitch_deg.back());
  if (scene_channels_) {
    frames.gaze_target.push_back(frames.gaze_target.back());
    frames.gaze_averted.push_back(frames.gaze_averted.back());
  }
}

void FrameSampler::EmitHeld(const StepSample& held) {
  const FrameInputs inputs{held.head,       held.head_roll, held.torso_yaw,
                           held.gaze_point, held.target,    held.averted};
  while (next_frame_ < frame_count_) {
    const double t = settings_.start_s + static_cast<double>(next_frame_) / settings_.fps;
    if (t > held.t) return;
    if (inputs == last_inputs_ && !frames_.t.empty()) {
      RepeatFrame(t);
    } else {
      EmitFrame(t, held.head, held.head_roll, held.torso_yaw, held.gaze_point, held.target,
                held.averted);
    }
    ++next_frame_;
  }
}

void FrameSampler::EmitFrame(double t, YawPitch head, double roll, double torso_yaw,
                             const Vec3& gaze_point, int target, bool averted) {
  last_inputs_ = {head, roll, torso_yaw, gaze_point, target, averted};
  const HeadPose pose = geometry_.PoseFor(head, torso_yaw, roll);
  const Quat to_head = pose.world.conjugate();
  auto eye_direction = [&](const Vec3& eye) {
    return ClampToCone((to_head * (gaze_point - eye)).normalized(), geometry_.eye_limit());
  };
  const YawPitch cyclopean = DirectionYawPitch(eye_direction(pose.cyclopean));
  TrackFrames& frames = frames_;
  frames.t.push_back(t);
  frames.eye_yaw_deg.push_back(RadToDeg(cyclopean.yaw));
  frames.eye_pitch_deg.push_back(RadToDeg(cyclopean.pitch));
  frames.head_yaw_deg.push_back(RadToDeg(head.yaw));
  frames.head_pitch_deg.push_back(RadToDeg(head.pitch));
  frames.blink.push_back(lids_.ClosureAt(t));
  const ViewerPose viewer = targets_[target].At(t);
  const Vec3 face_origin =
      viewer.position + viewer.rotation * geometry_.layout(target).tracked_to_origin;
  const Vec3 on_face = viewer.rotation.conjugate() * (gaze_point - face_origin);
  frames.gaze_face_x.push_back(on_face.x());
  frames.gaze_face_y.push_back(on_face.y());
  frames.left_eye_rotation.push_back(
      YawPitchRotation(DirectionYawPitch(eye_direction(pose.left_eye))));
  frames.right_eye_rotation.push_back(
      YawPitchRotation(DirectionYawPitch(eye_direction(pose.right_eye))));
  if (roll_channel_) {
    frames.head_rotation.push_back(
        (YawPitchRotation(head) * Quat(Eigen::AngleAxisd(roll, Vec3::UnitZ()))).normalized());
    frames.head_roll_deg.push_back(RadToDeg(roll));
  } else {
    frames.head_rotation.push_back(YawPitchRotation(head));
  }
  if (torso_channel_) {
    frames.torso_yaw_deg.push_back(RadToDeg(torso_yaw));
    frames.torso_rotation.push_back(YawPitchRotation({torso_yaw, 0.0}));
  }
  // The upper lids in register with the eyes' pitch (Becker & Fuchs 1988).
  if (lid_follow_) {
    frames.lid_pitch_deg.push_back(lid_follow_->gain * RadToDeg(cyclopean.pitch) -
                                   lid_follow_->droop_deg);
  }
  if (scene_channels_) {
    frames.gaze_target.push_back(target);
    frames.gaze_averted.push_back(averted ? 1 : 0);
  }
}

void FrameSampler::Emit(const StepSample& a, const StepSample& b, bool final_step) {
  while (next_frame_ < frame_count_) {
    const double t = settings_.start_s + static_cast<double>(next_frame_) / settings_.fps;
    if (t > b.t && !final_step) return;
    // Linear interpolation between internal steps (error bounded by the step; see docs).
    const double span = b.t - a.t;
    const double u = span > 0.0 ? std::clamp((t - a.t) / span, 0.0, 1.0) : 1.0;
    const YawPitch head = {a.head.yaw + u * (b.head.yaw - a.head.yaw),
                           a.head.pitch + u * (b.head.pitch - a.head.pitch)};
    EmitFrame(t, head, a.head_roll + u * (b.head_roll - a.head_roll),
              a.torso_yaw + u * (b.torso_yaw - a.torso_yaw),
              a.gaze_point + u * (b.gaze_point - a.gaze_point), b.target, b.averted);
    ++next_frame_;
  }
}

}  // namespace gazebake::parts
