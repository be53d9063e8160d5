#pragma once
// The key options every animation output shares (docs/key-reduction.md).
#include <cstddef>
#include <nlohmann/json.hpp>

#include "gazebake/key_reduction.h"
#include "gazebake/status.h"

namespace gazebake::io {

// Which keys an animation carries (docs/key-reduction.md): by default only
// those needed to play within the stated key error of a key on every frame.
struct KeyOptions {
  bool reduce = true;  // false: a key on every frame (--keys all)
  double max_rotation_error_deg = kDefaultMaxRotationErrorDeg;
  double max_weight_error = kDefaultMaxWeightError;
};
// Keys are chosen in windows of this many frames: every channel keeps a key
// on each window's last frame, so a bake of any length is keyed a window at a
// time in bounded memory, and a bake keyed whole or chunk by chunk gets the
// same keys (4.6 minutes at 60 fps; a shorter bake is one window).
inline constexpr size_t kKeyWindowFrames = 16384;

// Beyond these an "error" would be a different animation, not a reduced one.
inline constexpr double kLargestRotationErrorDeg = 10.0;
inline constexpr double kLargestWeightError = 0.5;
bool RotationErrorInRange(double degrees);
bool WeightErrorInRange(double weight);
// Errors name the flag: an error that is not a positive number, or too large to mean anything.
Status ValidateKeyOptions(const KeyOptions& keys);
// How an animation's extras.gazebake records them: "all", or the two errors.
nlohmann::ordered_json KeysProvenance(const KeyOptions& keys);

}  // namespace gazebake::io
