#pragma once
// What gazebake knows of glTF extensions it passes through undecoded.
#include <nlohmann/json.hpp>

namespace gazebake::io {

// A buffer without bytes of its own: an EXT_meshopt_compression fallback
// (no uri, "fallback": true), which loaders that decode the extension never read.
bool IsMeshoptFallbackBuffer(const nlohmann::ordered_json& buffer);

}  // namespace gazebake::io
