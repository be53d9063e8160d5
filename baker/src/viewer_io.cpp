#include "gazebake_io/viewer_io.h"

#include <array>
#include <charconv>
#include <filesystem>
#include <string_view>

#include "gazebake_io/file_io.h"
#include "gazebake_io/json_fields.h"

namespace gazebake::io {
namespace {

constexpr std::array<std::string_view, 8> kCsvColumns = {"t",  "px", "py", "pz",
                                                         "qx", "qy", "qz", "qw"};

std::string_view Trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r'))
    s.remove_suffix(1);
  return s;
}

// Parses a decimal number, locale-independent; the whole field must be used.
bool ParseDouble(std::string_view text, double& out) {
  text = Trim(text);
  if (!text.empty() && text.front() == '+') text.remove_prefix(1);
  if (text.empty()) return false;
  const auto result = std::from_chars(text.data(), text.data() + text.size(), out);
  return result.ec == std::errc() && result.ptr == text.data() + text.size();
}

std::string Lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

}  // namespace

Result<RawTrajectory> ParseViewerCsv(const std::string& text, const std::string& source) {
  RawTrajectory raw;
  size_t position = 0;
  int line_number = 0;
  bool header_seen = false;
  while (position < text.size()) {
    size_t end = text.find('\n', position);
    if (end == std::string::npos) end = text.size();
    const std::string_view line = Trim(std::string_view(text).substr(position, end - position));
    position = end + 1;
    ++line_number;
    const std::string where = source + ":" + std::to_string(line_number);
    if (line.empty()) continue;
    std::array<std::string_view, 8> fields;
    size_t count = 0;
    size_t field_start = 0;
    for (;;) {
      const size_t comma = line.find(',', field_start);
      const std::string_view field =
          line.substr(field_start, comma == std::string_view::npos ? std::string_view::npos
                                                                   : comma - field_start);
      if (count < fields.size()) fields[count] = Trim(field);
      ++count;
      if (comma == std::string_view::npos) break;
      field_start = comma + 1;
    }
    if (!header_seen) {
      bool matches = count == kCsvColumns.size();
      for (size_t i = 0; matches && i < kCsvColumns.size(); ++i) {
        matches = fields[i] == kCsvColumns[i];
      }
      if (!matches) {
        return Status::Error(where + ": expected the header t,px,py,pz,qx,qy,qz,qw, got '" +
                             std::string(line) + "'");
      }
      header_seen = true;
      continue;
    }
    if (count != kCsvColumns.size()) {
      return Status::Error(where + ": expected 8 comma-separated values, got " +
                           std::to_string(count));
    }
    std::array<double, 8> values{};
    for (size_t i = 0; i < values.size(); ++i) {
      if (!ParseDouble(fields[i], values[i])) {
        return Status::Error(where + ": column " + std::string(kCsvColumns[i]) + ": '" +
                             std::string(fields[i]) + "' is not a number");
      }
    }
    ViewerKeyframe key;
    key.t = values[0];
    key.position = Vec3(values[1], values[2], values[3]);
    key.rotation = Quat(values[7], values[4], values[5], values[6]);
    raw.keyframes.push_back(key);
    raw.source_lines.push_back(where);
  }
  if (!header_seen) return Status::Error(source + ": empty file (expected a CSV header)");
  if (raw.keyframes.empty()) return Status::Error(source + ": no keyframes after the header");
  if (Status s = ValidateTrajectory(raw); !s.ok()) return s;
  return raw;
}

Result<RawTrajectory> ParseViewerJson(const std::string& text, const std::string& source) {
  Result<nlohmann::json> parsed = ParseJsonText(text, source);
  if (!parsed.ok()) return parsed.status();
  if (Status s = ExpectObject(parsed.value(), source, ""); !s.ok()) return s;
  const JsonObject root(parsed.value(), source, "");
  if (Status s = root.OnlyFields({"keyframes", "description"}); !s.ok()) return s;
  const nlohmann::json* keyframes = nullptr;
  if (Status s = root.Array("keyframes", keyframes, true); !s.ok()) return s;
  if (keyframes->empty()) return root.Error("keyframes", "the array is empty");
  RawTrajectory raw;
  for (size_t i = 0; i < keyframes->size(); ++i) {
    const std::string path = "keyframes[" + std::to_string(i) + "]";
    if (Status s = ExpectObject((*keyframes)[i], source, path); !s.ok()) return s;
    const JsonObject key_object((*keyframes)[i], source, path);
    if (Status s = key_object.OnlyFields({"t", "position", "rotation"}); !s.ok()) return s;
    ViewerKeyframe key;
    if (Status s = key_object.Number("t", key.t, true); !s.ok()) return s;
    if (Status s = key_object.Vector3("position", key.position, true); !s.ok()) return s;
    const nlohmann::json* rotation = nullptr;
    if (Status s = key_object.Array("rotation", rotation, true); !s.ok()) return s;
    if (rotation->size() != 4) return key_object.Error("rotation", "expected [x, y, z, w]");
    std::array<double, 4> q{};
    for (size_t j = 0; j < 4; ++j) {
      if (!(*rotation)[j].is_number()) {
        return key_object.Error("rotation", "expected 4 numbers [x, y, z, w]");
      }
      q[j] = (*rotation)[j].get<double>();
    }
    key.rotation = Quat(q[3], q[0], q[1], q[2]);
    raw.keyframes.push_back(key);
    raw.source_lines.push_back(source + ": " + path);
  }
  if (Status s = ValidateTrajectory(raw); !s.ok()) return s;
  return raw;
}

Status CheckViewerExtension(const std::string& path) {
  const std::string extension = Lower(std::filesystem::path(path).extension().string());
  if (extension == ".csv" || extension == ".json") return Status::Ok();
  return Status::Error(path + ": unknown viewer format '" + extension +
                       "' (use .csv or .json; see docs/viewer-formats.md)");
}

Result<RawTrajectory> ParseViewerText(const std::string& text, const std::string& path) {
  if (Status s = CheckViewerExtension(path); !s.ok()) return s;
  if (Lower(std::filesystem::path(path).extension().string()) == ".csv") {
    return ParseViewerCsv(text, path);
  }
  return ParseViewerJson(text, path);
}

Result<RawTrajectory> ReadViewerFile(const std::string& path) {
  if (Status s = CheckViewerExtension(path); !s.ok()) return s;
  Result<std::string> text = ReadTextFile(path);
  if (!text.ok()) return text.status();
  return ParseViewerText(text.value(), path);
}

}  // namespace gazebake::io
