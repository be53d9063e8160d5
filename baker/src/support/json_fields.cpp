#include "support/json_fields.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "gazebake/limits.h"

namespace gazebake::io {

namespace {

std::string FormatNumber(double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%.10g", value);
  return text;
}

}  // namespace

std::string LineColumn(std::string_view text, size_t offset) {
  offset = std::min(offset, text.size());
  const size_t line =
      1 + static_cast<size_t>(std::count(text.begin(), text.begin() + offset, '\n'));
  const size_t line_start = offset == 0 ? std::string_view::npos : text.rfind('\n', offset - 1);
  const size_t column = line_start == std::string_view::npos ? offset + 1 : offset - line_start;
  return std::to_string(line) + ":" + std::to_string(column);
}

namespace {

template <typename Json>
Result<Json> ParseJsonAs(const std::string& text, const std::string& source) {
  if (Status s = CheckJsonDepth(text, source); !s.ok()) return s;
  return ParseReportingPlace<Json>(
      source, [&] { return Json::parse(text); },
      [&](size_t byte) { return LineColumn(text, byte); });
}

}  // namespace

size_t JsonDepthScan::Feed(std::string_view piece) {
  for (size_t i = 0; i < piece.size(); ++i) {
    const char c = piece[i];
    if (in_string_) {
      if (escaped_) {
        escaped_ = false;
      } else if (c == '\\') {
        escaped_ = true;
      } else if (c == '"') {
        in_string_ = false;
      }
      continue;
    }
    if (c == '"') {
      in_string_ = true;
    } else if (c == '[' || c == '{') {
      if (++depth_ > max_depth_) return i;
    } else if (c == ']' || c == '}') {
      --depth_;
    }
  }
  return std::string_view::npos;
}

Status CheckJsonDepth(std::string_view text, const std::string& source, int max_depth) {
  JsonDepthScan scan(max_depth);
  const size_t too_deep = scan.Feed(text);
  if (too_deep == std::string_view::npos) return Status::Ok();
  return Status::Error(NestedTooDeep(source, LineColumn(text, too_deep), max_depth));
}

std::string NestedTooDeep(const std::string& source, const std::string& line_column,
                          int max_depth) {
  return source + ":" + line_column + ": JSON nested deeper than " + std::to_string(max_depth) +
         " levels";
}

Result<nlohmann::json> ParseJsonText(const std::string& text, const std::string& source) {
  return ParseJsonAs<nlohmann::json>(text, source);
}

Result<nlohmann::ordered_json> ParseOrderedJsonText(const std::string& text,
                                                    const std::string& source) {
  return ParseJsonAs<nlohmann::ordered_json>(text, source);
}

JsonObject::JsonObject(const nlohmann::json& value, std::string source, std::string path)
    : value_(value), source_(std::move(source)), path_(std::move(path)) {}

std::string JsonObject::FieldName(const std::string& key) const {
  return path_.empty() ? key : path_ + "." + key;
}

Status JsonObject::Error(const std::string& key, const std::string& what) const {
  return Status::Error(source_ + ": " + FieldName(key) + ": " + what);
}

Status ExpectObject(const nlohmann::json& value, const std::string& source,
                    const std::string& path) {
  if (value.is_object()) return Status::Ok();
  return Status::Error(source + ": " + (path.empty() ? std::string("the document") : path) +
                       ": expected a JSON object");
}

Status JsonObject::Number(const std::string& key, double& out, bool required) const {
  const auto it = value_.find(key);
  if (it == value_.end()) return required ? Error(key, "missing") : Status::Ok();
  if (!it->is_number()) return Error(key, "expected a number");
  const double value = it->get<double>();
  if (!std::isfinite(value)) return Error(key, "not a finite number");
  out = value;
  return Status::Ok();
}

Status JsonObject::NumberIn(const std::string& key, double& out, double low, double high,
                            bool required) const {
  double value = out;
  if (Status s = Number(key, value, required); !s.ok()) return s;
  if (!Has(key)) return Status::Ok();
  if (value < low || value > high) {
    return Error(key, FormatNumber(value) + " is outside [" + FormatNumber(low) + ", " +
                          FormatNumber(high) + "]");
  }
  out = value;
  return Status::Ok();
}

Status JsonObject::Integer(const std::string& key, int64_t& out, int64_t low, int64_t high,
                           bool required) const {
  const auto it = value_.find(key);
  if (it == value_.end()) return required ? Error(key, "missing") : Status::Ok();
  int64_t value = 0;
  if (it->is_number_integer()) {
    if (it->is_number_unsigned() && it->get<uint64_t>() > uint64_t(INT64_MAX)) {
      return Error(key, "is outside [" + std::to_string(low) + ", " + std::to_string(high) + "]");
    }
    value = it->get<int64_t>();
  } else if (it->is_number_float()) {
    const double d = it->get<double>();
    if (!std::isfinite(d) || d != std::floor(d) || std::fabs(d) > 9.0e15) {
      return Error(key, "expected a whole number");
    }
    value = static_cast<int64_t>(d);
  } else {
    return Error(key, "expected a whole number");
  }
  if (value < low || value > high) {
    return Error(key, std::to_string(value) + " is outside [" + std::to_string(low) + ", " +
                          std::to_string(high) + "]");
  }
  out = value;
  return Status::Ok();
}

Status JsonObject::Unsigned(const std::string& key, uint64_t& out, bool required) const {
  const auto it = value_.find(key);
  if (it == value_.end()) return required ? Error(key, "missing") : Status::Ok();
  if (it->is_number_unsigned()) {
    out = it->get<uint64_t>();
    return Status::Ok();
  }
  if (it->is_number_integer()) return Error(key, "must not be negative");
  return Error(key, "expected a whole number from 0 to 18446744073709551615");
}

Status JsonObject::NumberArray(const std::string& key, std::vector<double>& out, size_t max_count,
                               bool required) const {
  const nlohmann::json* array = nullptr;
  if (Status s = Array(key, array, required); !s.ok()) return s;
  if (array == nullptr) return Status::Ok();
  if (array->size() > max_count) {
    return Error(key, "more than " + std::to_string(max_count) + " values");
  }
  std::vector<double> values;
  values.reserve(array->size());
  for (size_t i = 0; i < array->size(); ++i) {
    const nlohmann::json& element = (*array)[i];
    if (!element.is_number() || !std::isfinite(element.get<double>())) {
      return Error(key + "[" + std::to_string(i) + "]", "expected a finite number");
    }
    values.push_back(element.get<double>());
  }
  out = std::move(values);
  return Status::Ok();
}

Status JsonObject::Boolean(const std::string& key, bool& out, bool required) const {
  const auto it = value_.find(key);
  if (it == value_.end()) return required ? Error(key, "missing") : Status::Ok();
  if (!it->is_boolean()) return Error(key, "expected true or false");
  out = it->get<bool>();
  return Status::Ok();
}

Status JsonObject::String(const std::string& key, std::string& out, bool required) const {
  const auto it = value_.find(key);
  if (it == value_.end()) return required ? Error(key, "missing") : Status::Ok();
  if (!it->is_string()) return Error(key, "expected a string");
  out = it->get<std::string>();
  return Status::Ok();
}

Status JsonObject::Vector3(const std::string& key, Vec3& out, bool required) const {
  const auto it = value_.find(key);
  if (it == value_.end()) return required ? Error(key, "missing") : Status::Ok();
  if (!it->is_array() || it->size() != 3) return Error(key, "expected an array of 3 numbers");
  Vec3 value;
  for (int i = 0; i < 3; ++i) {
    const auto& element = (*it)[static_cast<size_t>(i)];
    if (!element.is_number() || !std::isfinite(element.get<double>())) {
      return Error(key, "expected an array of 3 finite numbers");
    }
    value[i] = element.get<double>();
  }
  // Positions are in metres and directions are normalised: nothing in gazebake
  // is 10 km away, and numbers like 1e300 would overflow the geometry.
  if (value.cwiseAbs().maxCoeff() > kMaxCoordinateM) {
    return Error(key, "a component is beyond ±10000 (metres expected)");
  }
  out = value;
  return Status::Ok();
}

Status JsonObject::UnitQuaternion(const std::string& key, Quat& out, bool required) const {
  const auto it = value_.find(key);
  if (it == value_.end()) return required ? Error(key, "missing") : Status::Ok();
  if (!it->is_array() || it->size() != 4) return Error(key, "expected [x, y, z, w]");
  double q[4];
  for (size_t i = 0; i < 4; ++i) {
    const auto& element = (*it)[i];
    if (!element.is_number() || !std::isfinite(element.get<double>())) {
      return Error(key, "expected 4 finite numbers [x, y, z, w]");
    }
    q[i] = element.get<double>();
  }
  const Quat value(q[3], q[0], q[1], q[2]);
  // Rounding in the writer is renormalised; anything further off is not a rotation.
  if (std::abs(value.norm() - 1.0) > 1e-3) return Error(key, "is not a unit quaternion");
  out = value.normalized();
  return Status::Ok();
}

Status JsonObject::Object(const std::string& key, const nlohmann::json*& out, bool required) const {
  const auto it = value_.find(key);
  if (it == value_.end()) return required ? Error(key, "missing") : Status::Ok();
  if (!it->is_object()) return Error(key, "expected a JSON object");
  out = &*it;
  return Status::Ok();
}

Status JsonObject::Array(const std::string& key, const nlohmann::json*& out, bool required) const {
  const auto it = value_.find(key);
  if (it == value_.end()) return required ? Error(key, "missing") : Status::Ok();
  if (!it->is_array()) return Error(key, "expected an array");
  out = &*it;
  return Status::Ok();
}

Status JsonObject::OnlyFields(const std::set<std::string>& known) const {
  for (const auto& item : value_.items()) {
    if (!known.contains(item.key())) return Error(item.key(), "unknown field");
  }
  return Status::Ok();
}

}  // namespace gazebake::io
