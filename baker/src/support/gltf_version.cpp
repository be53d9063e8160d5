#include "support/gltf_version.h"

#include <algorithm>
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

}  // namespace

Status CheckGltfVersion(const std::string& version, const std::string& min_version,
                        const std::string& path) {
  if (!version.empty()) {
    const auto parsed = ParseGltfVersion(version);
    if (!parsed) {
      return Status::Error(path +
                           ": asset.version: expected <major>.<minor> (e.g. \"2.0\"), got \"" +
                           version.substr(0, 40) + "\"");
    }
    if (parsed->first != 2) {
      return Status::Error(path + ": asset.version is " + version +
                           ": gazebake reads glTF 2.0 files (re-export the file as glTF 2.0)");
    }
  }
  if (!min_version.empty()) {
    const auto parsed = ParseGltfVersion(min_version);
    if (!parsed) {
      return Status::Error(path +
                           ": asset.minVersion: expected <major>.<minor> (e.g. \"2.0\"), got \"" +
                           min_version.substr(0, 40) + "\"");
    }
    if (*parsed > std::pair{2, 0}) {
      return Status::Error(
          path + ": asset.minVersion is " + min_version +
          ": the file needs a reader of a later glTF than 2.0, which gazebake reads");
    }
  }
  return Status::Ok();
}

Status CheckGlbVersion(uint32_t version, const std::string& path) {
  if (version == 2) return Status::Ok();
  return Status::Error(path + ": GLB version " + std::to_string(version) +
                       (version == 1 ? " (glTF 1.0)" : "") +
                       ": gazebake reads GLB version 2 (glTF 2.0; re-export the file as glTF 2.0)");
}

}  // namespace gazebake::io
