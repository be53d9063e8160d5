#pragma once
// The GLB container (glTF 2.0 binary): a header, a JSON chunk and an optional
// BIN chunk; and base64 for data: URIs.
#include <cstdint>
#include <functional>
#include <optional>
#include <string>

#include "gazebake/status.h"
#include "gazebake_io/file_io.h"

namespace gazebake::io {

struct GlbChunks {
  std::string json;
  std::optional<std::string> bin;  // the first BIN chunk, whole
};

// Errors name `path`: no GLB header, version not 2, truncation, no JSON chunk first.
Result<GlbChunks> ReadGlb(const std::string& data, const std::string& path);
// Header, JSON padded with spaces, BIN padded with zeros. Errors: over 4 GiB
// (a GLB's 32-bit length cannot describe it).
Result<std::string> WriteGlb(const std::string& json, const std::optional<std::string>& bin,
                             const std::string& path);

// The same written piece by piece: the header and JSON chunk, then the BIN
// chunk's `bin_size` bytes from `write_bin`, then its padding. Errors: as
// WriteGlb; from `write_bin` or the output.
Status WriteGlbPieces(OutputFile& out, std::string json, size_t bin_size,
                      const std::function<Status(OutputFile&)>& write_bin, const std::string& path);
std::string Base64(const std::string& bytes);
// Decodes a base64 `data:` URI's payload; nullopt when `uri` is not one or is malformed.
std::optional<std::string> DecodeDataUri(const std::string& uri);

}  // namespace gazebake::io
