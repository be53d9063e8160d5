#include "gazebake_io/key_options.h"

#include <string>

#include "gazebake_io/text_fields.h"

namespace gazebake::io {

bool RotationErrorInRange(double degrees) {
  return degrees > 0.0 && degrees <= kLargestRotationErrorDeg;
}
bool WeightErrorInRange(double weight) { return weight > 0.0 && weight <= kLargestWeightError; }

Status ValidateKeyOptions(const KeyOptions& keys) {
  if (!RotationErrorInRange(keys.max_rotation_error_deg)) {
    return Status::Error("--max-error-deg: " + FormatSetting(keys.max_rotation_error_deg) +
                         " is not in (0, 10] degrees");
  }
  if (!WeightErrorInRange(keys.max_weight_error)) {
    return Status::Error("--max-weight-error: " + FormatSetting(keys.max_weight_error) +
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
