#include "parts/torso.h"

#include <algorithm>
#include <cmath>
#include <type_traits>

namespace gazebake::parts {

Torso::Torso(const Geometry& geometry, const TorsoLaw& law) : geometry_(geometry) {
  std::visit(
      [&](const auto& alternative) {
        using Law = std::decay_t<decltype(alternative)>;
        if constexpr (std::is_same_v<Law, TurningTorso>) {
          law_ = alternative;
          motion_.yaw_limit_deg = alternative.yaw_limit_deg;
          motion_.pitch_limit_deg = 0.0;
          motion_.max_speed_deg_s = alternative.max_speed_deg_s;
          motion_.max_acceleration_deg_s2 = alternative.max_acceleration_deg_s2;
          motion_.gain_per_s = alternative.gain_per_s;
        } else {
          static_assert(std::is_same_v<Law, StillTorso>, "a torso law without a part");
        }
      },
      law);
}

double Torso::yaw_limit() const { return law_ ? DegToRad(law_->yaw_limit_deg) : 0.0; }

double Torso::Goal(double face) const {
  const double onset = DegToRad(law_->onset_yaw_deg);
  const double excess = std::max(0.0, std::fabs(face) - onset);
  return std::copysign(std::min(excess, yaw_limit()), face);
}

void Torso::Start(const ViewerPose& viewer, int target) {
  if (!law_) return;
  goal_ = Goal(geometry_.FaceYaw(viewer, target));
  state_.angles = {goal_, 0.0};
  state_.velocity = {};
}

void Torso::Move(double dt, const ViewerPose& viewer, int target, const YawPitch* face) {
  if (!law_) return;
  const double goal = Goal(face != nullptr ? face->yaw : geometry_.FaceYaw(viewer, target));
  if (!turning_ && std::fabs(goal - state_.angles.yaw) > DegToRad(law_->retarget_deg)) {
    turning_ = true;
  }
  // During a turn the goal follows the viewer; between turns the torso
  // settles on the goal it last had.
  if (turning_) goal_ = goal;
  state_ = StepHead(state_, {goal_, 0.0}, motion_, dt);
  if (turning_ && std::fabs(goal_ - state_.angles.yaw) < DegToRad(law_->settle_deg)) {
    turning_ = false;
  }
}

}  // namespace gazebake::parts
