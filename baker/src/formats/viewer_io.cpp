#include "gazebake_io/viewer_io.h"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <sstream>
#include <string_view>
#include <vector>

#include "gazebake_io/file_io.h"
#include "gazebake_io/model_io.h"
#include "gazebake_io/text_fields.h"
#include "support/json_fields.h"
#include "support/line_reader.h"

namespace gazebake::io {
namespace {

constexpr std::array<std::string_view, 8> kCsvColumns = {"t",  "px", "py", "pz",
                                                         "qx", "qy", "qz", "qw"};

std::string_view Trim(std::string_view s) { return TrimField(s); }

bool ParseDouble(std::string_view text, double& out) { return ParseDecimal(text, out); }

}  // namespace

namespace {

Result<RawTrajectory> ParseViewerCsvLines(LineReader& lines, const std::string& source) {
  RawTrajectory raw;
  raw.source = source;
  uint32_t line_number = 0;  // a 2 GiB file has at most 2^31 lines
  bool header_seen = false;
  for (std::string_view raw_line; lines.Next(raw_line);) {
    ++line_number;
    const std::string where = source + ":" + std::to_string(line_number);
    if (raw_line.size() > kMaxLineBytes) return Status::Error(LineTooLong(where));
    const std::string_view line = Trim(raw_line);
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
    raw.source_line.push_back(line_number);
  }
  if (!lines.status().ok()) return lines.status();
  if (!header_seen) return Status::Error(source + ": empty file (expected a CSV header)");
  if (raw.keyframes.empty()) return Status::Error(source + ": no keyframes after the header");
  if (Status s = ValidateTrajectory(raw); !s.ok()) return s;
  return raw;
}

}  // namespace

Result<RawTrajectory> ParseViewerCsv(const std::string& text, const std::string& source) {
  LineReader lines(text);
  return ParseViewerCsvLines(lines, source);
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
  raw.source = source;  // keyframe i is keyframes[i]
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
  }
  if (Status s = ValidateTrajectory(raw); !s.ok()) return s;
  return raw;
}

namespace {

std::string ExtensionOf(const std::string& path) {
  return LowerAscii(std::filesystem::path(path).extension().string());
}

// Unity is left-handed (+Z forward); mirroring in Z maps it to gazebake's frame,
// where the viewer looks along -Z: p -> (x, y, -z), q -> (-x, -y, z, w).
void MirrorUnity(RawTrajectory& raw) {
  for (ViewerKeyframe& key : raw.keyframes) {
    key.position.z() = -key.position.z();
    key.rotation = Quat(key.rotation.w(), -key.rotation.x(), -key.rotation.y(), key.rotation.z());
  }
}

// Corbillon et al.'s quaternions are head-to-world rotations in a frame with +X
// forward, +Y left, +Z up (identity: looking along +X). gazebake's viewer looks
// along -Z with +Y up and +X right, so forward -> -Z, left -> -X, up -> +Y:
// the same rotation in gazebake's frame is (w, -y, z, -x).
Quat FromCorbillonQuaternion(double w, double x, double y, double z) {
  return Quat(w, -y, z, -x).normalized();
}

// The trace's euler file holds the same rotations: its angles (a, b, c) satisfy
// (-x, -y, z, w) = Rx(a) Rz(b) Ry(c) for the quaternion file's (w, x, y, z)
// (checked on the recording to 1e-15).
Quat FromCorbillonEuler(double a, double b, double c) {
  const Quat mirrored = Quat(Eigen::AngleAxisd(a, Vec3::UnitX())) *
                        Quat(Eigen::AngleAxisd(b, Vec3::UnitZ())) *
                        Quat(Eigen::AngleAxisd(c, Vec3::UnitY()));
  return FromCorbillonQuaternion(mirrored.w(), -mirrored.x(), -mirrored.y(), mirrored.z());
}

}  // namespace

namespace {

Result<RawTrajectory> ParseCorbillonLines(LineReader& lines, const std::string& source,
                                          const Vec3& position) {
  std::string_view header_line;
  if (!lines.Next(header_line)) {
    return lines.status().ok() ? Status::Error(source + ": empty file") : lines.status();
  }
  if (header_line.size() > kMaxLineBytes) return Status::Error(LineTooLong(source + ":1"));
  std::istringstream header_stream{std::string(header_line)};
  std::vector<std::string> header;
  for (std::string word; header_stream >> word;) header.push_back(word);
  const bool euler =
      header == std::vector<std::string>{"timestamp", "viewpoint", "yaw", "pitch", "roll"};
  const bool quaternion =
      header == std::vector<std::string>{"timestamp", "viewpoint", "w", "x", "y", "z"};
  if (!euler && !quaternion) {
    return Status::Error(source +
                         ":1: expected the header 'timestamp viewpoint yaw pitch roll' or "
                         "'timestamp viewpoint w x y z'");
  }
  const size_t columns = header.size();
  RawTrajectory raw;
  raw.source = source;
  uint32_t line_number = 1;
  for (std::string_view line; lines.Next(line);) {
    ++line_number;
    const std::string where = source + ":" + std::to_string(line_number);
    if (line.size() > kMaxLineBytes) return Status::Error(LineTooLong(where));
    std::istringstream fields{std::string(line)};
    std::vector<std::string> words;
    for (std::string word; fields >> word;) words.push_back(word);
    if (words.empty()) continue;
    if (words.size() != columns) {
      return Status::Error(where + ": expected " + std::to_string(columns) + " values, got " +
                           std::to_string(words.size()));
    }
    std::vector<double> values(columns);
    for (size_t i = 0; i < columns; ++i) {
      if (!ParseDouble(words[i], values[i])) {
        return Status::Error(where + ": column " + header[i] + ": '" + words[i] +
                             "' is not a number");
      }
    }
    ViewerKeyframe key;
    key.t = values[0];
    key.position = position;
    if (euler) {
      key.rotation = FromCorbillonEuler(values[2], values[3], values[4]);
    } else {
      if (Quat(values[2], values[3], values[4], values[5]).norm() < 1e-6) {
        return Status::Error(where + ": rotation is a zero quaternion");
      }
      key.rotation = FromCorbillonQuaternion(values[2], values[3], values[4], values[5]);
    }
    raw.keyframes.push_back(key);
    raw.source_line.push_back(line_number);
  }
  if (!lines.status().ok()) return lines.status();
  if (raw.keyframes.empty()) return Status::Error(source + ": no samples after the header");
  if (Status s = ValidateTrajectory(raw); !s.ok()) return s;
  return raw;
}

}  // namespace

Result<RawTrajectory> ParseCorbillonTrace(const std::string& text, const std::string& source,
                                          const Vec3& position) {
  LineReader lines(text);
  return ParseCorbillonLines(lines, source, position);
}

Status CheckViewerSource(const ViewerSource& source) {
  const std::string extension = ExtensionOf(source.path);
  const bool text = extension == ".csv" || extension == ".json";
  const bool gltf = extension == ".glb" || extension == ".gltf";
  if (!text && !gltf && extension != ".txt") {
    return Status::Error(source.path + ": unknown viewer format '" + extension +
                         "' (use .csv, .json, .txt or .glb/.gltf; see docs/viewer-formats.md)");
  }
  if (source.convention == ViewerConvention::kUnity && !text) {
    return Status::Error(source.path + ": the Unity convention applies to .csv and .json viewers");
  }
  if (gltf && source.node.empty()) {
    return Status::Error(source.path + ": a glTF viewer needs --viewer-node (the node to follow)");
  }
  if (!gltf && !source.node.empty()) {
    return Status::Error(source.path + ": --viewer-node applies to .glb/.gltf viewers only");
  }
  return Status::Ok();
}

namespace {

bool IsLineBased(const std::string& extension) {
  return extension == ".csv" || extension == ".txt";
}

// A CSV or JSON viewer in gazebake's frame: a Unity-convention file mirrored.
Result<RawTrajectory> InGazebakeFrame(Result<RawTrajectory> raw, const ViewerSource& source) {
  if (!raw.ok() || source.convention != ViewerConvention::kUnity) return raw;
  RawTrajectory mirrored = std::move(raw).value();
  MirrorUnity(mirrored);
  return mirrored;
}

// A line-based viewer (.csv, .txt), from text in memory or a file.
Result<RawTrajectory> ParseLineViewer(LineReader& lines, const ViewerSource& source) {
  if (ExtensionOf(source.path) == ".txt") {
    return ParseCorbillonLines(lines, source.path, source.position);  // no convention
  }
  return InGazebakeFrame(ParseViewerCsvLines(lines, source.path), source);
}

}  // namespace

Result<RawTrajectory> ParseViewerBytes(const std::string& bytes, const ViewerSource& source) {
  if (Status s = CheckViewerSource(source); !s.ok()) return s;
  const std::string extension = ExtensionOf(source.path);
  if (IsLineBased(extension)) {
    LineReader lines(bytes);
    return ParseLineViewer(lines, source);
  }
  if (extension == ".glb" || extension == ".gltf") return ParseGltfViewer(bytes, source);
  return InGazebakeFrame(ParseViewerJson(bytes, source.path), source);
}

Result<HashedViewer> ReadHashedViewer(const ViewerSource& source) {
  if (Status s = CheckViewerSource(source); !s.ok()) return s;
  if (IsLineBased(ExtensionOf(source.path))) {
    // Line by line from the file: its text is never held.
    Result<InputFile> file = InputFile::Open(source.path);
    if (!file.ok()) return file.status();
    LineReader lines(std::move(file).value());
    Result<RawTrajectory> raw = ParseLineViewer(lines, source);
    if (!raw.ok()) return raw.status();
    return HashedViewer{std::move(raw).value(), lines.HashHex()};
  }
  Result<std::string> bytes = ReadTextFile(source.path);
  if (!bytes.ok()) return bytes.status();
  Result<RawTrajectory> raw = ParseViewerBytes(bytes.value(), source);
  if (!raw.ok()) return raw.status();
  return HashedViewer{std::move(raw).value(), Fnv1aHex(bytes.value())};
}

Result<RawTrajectory> ReadViewer(const ViewerSource& source) {
  Result<HashedViewer> viewer = ReadHashedViewer(source);
  if (!viewer.ok()) return viewer.status();
  return std::move(viewer).value().raw;
}

}  // namespace gazebake::io
