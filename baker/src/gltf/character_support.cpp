#include "gltf/character_support.h"

#include <cctype>
#include <string_view>

namespace gazebake::io {

// Lower case, letters and digits only, after any "prefix:" (e.g. mixamorig:).
std::string NormalisedName(const std::string& name) {
  const size_t colon = name.rfind(':');
  const std::string tail = colon == std::string::npos ? name : name.substr(colon + 1);
  std::string out;
  for (char c : tail) {
    if (std::isalnum(static_cast<unsigned char>(c))) {
      out.push_back(static_cast<char>(std::tolower(static_cast<unsigned char>(c))));
    }
  }
  return out;
}

std::vector<std::string> PrefixFreeNames(const std::string& name) {
  const size_t colon = name.rfind(':');
  const std::string tail = colon == std::string::npos ? name : name.substr(colon + 1);
  std::vector<std::string> names;
  for (size_t i = 0; i < tail.size(); ++i) {
    if (std::string_view("_.- |").find(tail[i]) == std::string_view::npos) continue;
    if (std::string rest = NormalisedName(tail.substr(i + 1)); !rest.empty()) {
      names.push_back(std::move(rest));
    }
  }
  return names;
}

std::vector<std::string> ProfileNameSpellings(const std::string& name) {
  std::vector<std::string> spellings = {name};
  if (std::string underscored = name; name.find(':') != std::string::npos) {
    for (char& c : underscored) {
      if (c == ':') c = '_';
    }
    spellings.push_back(std::move(underscored));
  }
  return spellings;
}

std::string SourceSuffix(const std::string& source) {
  return source.empty() ? std::string() : " [" + source + "]";
}

std::string NodeLabel(const GltfCharacter& character, int node) {
  const std::string& name = character.nodes[size_t(node)].name;
  return "node " + std::to_string(node) + (name.empty() ? "" : " '" + name + "'");
}

namespace {

template <typename Json>
std::optional<int> IndexBelowOf(const Json& value, size_t count) {
  if (!value.is_number_integer()) return std::nullopt;
  const bool in_range =
      value.is_number_unsigned()
          ? value.template get<uint64_t>() < count
          : value.template get<int64_t>() >= 0 && uint64_t(value.template get<int64_t>()) < count;
  if (!in_range) return std::nullopt;
  return static_cast<int>(value.template get<int64_t>());
}

}  // namespace

std::optional<int> IndexBelow(const nlohmann::json& value, size_t count) {
  return IndexBelowOf(value, count);
}
std::optional<int> IndexBelow(const nlohmann::ordered_json& value, size_t count) {
  return IndexBelowOf(value, count);
}

}  // namespace gazebake::io
