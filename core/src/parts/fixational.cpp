#include "parts/fixational.h"

#include <cmath>
#include <type_traits>

namespace gazebake::parts {

double Microsaccades::NextInterval() {
  // A Poisson process after a refractory time, with rate_hz on average.
  const double mean_wait = 1.0 / law_.rate_hz - law_.refractory_s;
  return law_.refractory_s - mean_wait * std::log1p(-rng_.Uniform01());
}

Eigen::Vector2d Microsaccades::RandomDirection() {
  const double angle = rng_.Uniform(-kPi, kPi);
  return {std::cos(angle), std::sin(angle)};
}

void Microsaccades::StartFixation(double t) {
  base_.setZero();
  drift_ = law_.drift_deg_s * RandomDirection();
  segment_start_ = t;
  next_jump_ = t + NextInterval();
  jumping_ = false;
}

Eigen::Vector2d Microsaccades::Drifted(double t) const {
  Eigen::Vector2d offset = base_ + drift_ * (t - segment_start_);
  const double norm = offset.norm();
  if (norm > law_.max_offset_deg) offset *= law_.max_offset_deg / norm;
  return offset;
}

Eigen::Vector2d Microsaccades::OffsetAt(double t) {
  for (;;) {
    if (jumping_ && t >= jump_start_ + jump_duration_) {
      // Landed: drift on from there in a new direction.
      jumping_ = false;
      base_ = jump_to_;
      segment_start_ = jump_start_ + jump_duration_;
      drift_ = law_.drift_deg_s * RandomDirection();
      next_jump_ = segment_start_ + NextInterval();
      continue;
    }
    if (!jumping_ && t >= next_jump_) {
      // A jump back toward the target, within 60 degrees of straight back.
      jump_from_ = Drifted(next_jump_);
      const double size = rng_.Uniform(law_.size_min_deg, law_.size_max_deg);
      const double back = jump_from_.norm() > 1e-9 ? std::atan2(-jump_from_.y(), -jump_from_.x())
                                                   : rng_.Uniform(-kPi, kPi);
      const double angle = back + rng_.Uniform(-kPi / 3.0, kPi / 3.0);
      jump_to_ = jump_from_ + size * Eigen::Vector2d(std::cos(angle), std::sin(angle));
      const double norm = jump_to_.norm();
      if (norm > law_.max_offset_deg) jump_to_ *= law_.max_offset_deg / norm;
      jumping_ = true;
      jump_start_ = next_jump_;
      // A microsaccade is a small saccade: about 21 ms + 2.2 ms/deg.
      jump_duration_ = 0.021 + 0.0022 * (jump_to_ - jump_from_).norm();
      continue;
    }
    break;
  }
  if (!jumping_) return Drifted(t);
  const double u = (t - jump_start_) / jump_duration_;
  const double s = u * u * (3.0 - 2.0 * u);
  return jump_from_ + s * (jump_to_ - jump_from_);
}

FixationalMotionPart::FixationalMotionPart(const FixationalMotion& law, uint64_t seed) {
  std::visit(
      [&](const auto& l) {
        using Law = std::decay_t<decltype(l)>;
        if constexpr (std::is_same_v<Law, MicrosaccadeFixation>) {
          microsaccades_.emplace(l, seed);
        } else {
          static_assert(std::is_same_v<Law, StillFixation>, "a fixational law without a part");
        }
      },
      law);
}

}  // namespace gazebake::parts
