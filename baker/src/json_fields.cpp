#include "gazebake_io/json_fields.h"

#include <algorithm>
#include <cmath>

namespace gazebake::io {

Result<nlohmann::json> ParseJsonText(const std::string& text, const std::string& source) {
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& error) {
    const size_t byte = std::min(error.byte == 0 ? 0 : error.byte - 1, text.size());
    const size_t line =
        1 + static_cast<size_t>(std::count(text.begin(), text.begin() + byte, '\n'));
    const size_t line_start = text.rfind('\n', byte == 0 ? 0 : byte - 1);
    const size_t column = line_start == std::string::npos ? byte + 1 : byte - line_start;
    return Status::Error(source + ":" + std::to_string(line) + ":" + std::to_string(column) +
                         ": invalid JSON");
  }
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
  out = value;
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
