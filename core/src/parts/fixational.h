#pragma once
// Movement within fixations (FixationalMotion): nothing for the paper's
// model; for microsaccades, a slow drift off the target and small jumps back
// toward it at random times, as an offset of the gaze from the target in the
// head's yaw and pitch. Its schedule is in seconds, from its own random stream.
#include <optional>
#include <variant>

#include "gazebake/gaze_math.h"
#include "gazebake/model.h"
#include "gazebake/random.h"

namespace gazebake::parts {

class Microsaccades {
 public:
  Microsaccades(const MicrosaccadeFixation& law, uint64_t seed)
      : law_(law), rng_(seed, RandomStream::kFixational) {}
  // A fixation starts at t, on the target.
  void StartFixation(double t);
  // The offset (yaw, pitch in degrees) at t; t only increases within a fixation.
  Eigen::Vector2d OffsetAt(double t);

 private:
  double NextInterval();
  Eigen::Vector2d RandomDirection();
  Eigen::Vector2d Drifted(double t) const;

  const MicrosaccadeFixation& law_;
  Rng rng_;
  Eigen::Vector2d base_ = Eigen::Vector2d::Zero();   // the offset at segment_start_
  Eigen::Vector2d drift_ = Eigen::Vector2d::Zero();  // degrees per second
  double segment_start_ = 0.0;
  double next_jump_ = 0.0;
  bool jumping_ = false;
  double jump_start_ = 0.0;
  double jump_duration_ = 0.0;
  Eigen::Vector2d jump_from_ = Eigen::Vector2d::Zero();
  Eigen::Vector2d jump_to_ = Eigen::Vector2d::Zero();
};

class FixationalMotionPart {
 public:
  FixationalMotionPart(const FixationalMotion& law, uint64_t seed);
  void StartFixation(double t) {
    if (microsaccades_) microsaccades_->StartFixation(t);
  }
  bool Holds() const { return !microsaccades_.has_value(); }
  // Empty when the eyes hold the target exactly.
  std::optional<Eigen::Vector2d> OffsetAt(double t) {
    if (!microsaccades_) return std::nullopt;
    return microsaccades_->OffsetAt(t);
  }

 private:
  std::optional<Microsaccades> microsaccades_;
};

}  // namespace gazebake::parts
