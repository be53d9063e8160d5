#include "support/gltf_version.h"

#include <algorithm>
#include <cstdint>
#include <optional>
#include <string_view>
#include <utility>

namespace gazebake::io {
namespace {

// "2.0" -> {2, 0}; nullopt for anything not <major>.<minor> in digits.
std::optional<std::pair<int, int>> ParseGltfVersion(const std::string& text) {
  const size_t dot = text.find('.');
  auto digits = [](std::string_view part) {
    return !part.empty() && part.size() <= 4 &&
           std::all_of(part.begin(), part.end(), [](char c) { return c >= '0' && c <= '9'; });
  };
  if (dot == std::string::npos) return std::nullopt;
  const std::string_view major(text.data(), dot);
  const std::string_view minor(text.data() + dot + 1, text.size() - dot - 1);
  if (!digits(major) || !digits(minor)) return std::nullopt;
  return std::pair{std::stoi(std::string(major)), std::stoi(std::string(minor))};
}

// asset.<field>, when given: <major>.<minor> into `out`.
Status ParseVersionField(const char* field, const std::string& text, const std::string& path,
                         std::optional<std::pair<int, int>>& out) {
  if (text.empty()) return Status::Ok();
  out = ParseGltfVersion(text);
  if (out) return Status::Ok();
  return Status::Error(path + ": asset." + field +
                       ": expected <major>.<minor> (e.g. \"2.0\"), got \"" + text.substr(0, 40) +
                       "\"");
}

}  // namespace

Status CheckGltfVersion(const std::string& version, const std::string& min_version,
                        const std::string& path) {
  std::optional<std::pair<int, int>> parsed;
  if (Status s = ParseVersionField("version", version, path, parsed); !s.ok()) return s;
  if (parsed && parsed->first != 2) {
    return Status::Error(path + ": asset.version is " + version +
                         ": gazebake reads glTF 2.0 files (re-export the file as glTF 2.0)");
  }
  std::optional<std::pair<int, int>> parsed_min;
  if (Status s = ParseVersionField("minVersion", min_version, path, parsed_min); !s.ok()) return s;
  if (parsed_min && *parsed_min > std::pair{2, 0}) {
    return Status::Error(
        path + ": asset.minVersion is " + min_version +
        ": the file needs a reader of a later glTF than 2.0, which gazebake reads");
  }
  return Status::Ok();
}

Status CheckGlbVersion(const std::string& glb_bytes, const std::string& path) {
  if (glb_bytes.size() < 8) return Status::Ok();
  uint32_t version = 0;
  for (int i = 3; i >= 0; --i) version = version << 8 | static_cast<uint8_t>(glb_bytes[4 + i]);
  if (version == 2) return Status::Ok();
  return Status::Error(path + ": GLB version " + std::to_string(version) +
                       (version == 1 ? " (glTF 1.0)" : "") +
                       ": gazebake reads GLB version 2 (glTF 2.0; re-export the file as glTF 2.0)");
}

}  // namespace gazebake::io
