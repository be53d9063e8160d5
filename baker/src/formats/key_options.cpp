#include "gazebake_io/key_options.h"

#include <cstdio>
#include <string>

namespace gazebake::io {

namespace {
std::string Shortest(double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%g", value);
  return text;
}
}  // namespace

Status ValidateKeyOptions(const KeyOptions& keys) {
  // Beyond these an "error" would be a different animation, not a reduced one.
  constexpr double kLargestRotationErrorDeg = 10.0;
  constexpr double kLargestWeightError = 0.5;
  if (!(keys.max_rotation_error_deg > 0.0 &&
        keys.max_rotation_error_deg <= kLargestRotationErrorDeg)) {
    return Status::Error("--max-error-deg: " + Shortest(keys.max_rotation_error_deg) +
                         " is not in (0, 10] degrees");
  }
  if (!(keys.max_weight_error > 0.0 && keys.max_weight_error <= kLargestWeightError)) {
    return Status::Error("--max-weight-error: " + Shortest(keys.max_weight_error) +
                         " is not in (0, 0.5]");
  }
  return Status::Ok();
}

nlohmann::ordered_json KeysProvenance(const KeyOptions& keys) {
  if (!keys.reduce) return "all";
  return {{"max_error_deg", keys.max_rotation_error_deg},
          {"max_weight_error", keys.max_weight_error}};
}

}  // namespace gazebake::io
