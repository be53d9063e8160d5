#pragma once
// Which glTF a file is (private to baker/): gazebake reads glTF 2.0.
#include <string>

#include "gazebake/status.h"

namespace gazebake::io {

// A file's asset.version and asset.minVersion (either may be empty: not
// given) are glTF 2.0's: another major version, or a minimum above 2.0, is
// refused by name (glTF 1.0 files parse, but mean other things).
Status CheckGltfVersion(const std::string& version, const std::string& min_version,
                        const std::string& path);
// A GLB file's header (magic, version, length: little-endian 32-bit each)
// says version 2. A file too short to hold the field passes: its reader
// reports the truncation.
Status CheckGlbVersion(const std::string& glb_bytes, const std::string& path);

}  // namespace gazebake::io
