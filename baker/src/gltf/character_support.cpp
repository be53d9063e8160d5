#include "gltf/character_support.h"

#include <cctype>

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

std::string NodeLabel(const GltfCharacter& character, int node) {
  const std::string& name = character.nodes[size_t(node)].name;
  return "node " + std::to_string(node) + (name.empty() ? "" : " '" + name + "'");
}

}  // namespace gazebake::io
