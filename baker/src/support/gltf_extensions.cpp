#include "support/gltf_extensions.h"

namespace gazebake::io {

bool IsMeshoptFallbackBuffer(const nlohmann::ordered_json& buffer) {
  if (!buffer.is_object() || buffer.contains("uri")) return false;
  const auto extensions = buffer.find("extensions");
  if (extensions == buffer.end() || !extensions->is_object()) return false;
  const auto meshopt = extensions->find("EXT_meshopt_compression");
  return meshopt != extensions->end() && meshopt->is_object() &&
         meshopt->value("fallback", nlohmann::ordered_json()) == true;
}

}  // namespace gazebake::io
