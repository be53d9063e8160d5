#pragma once
// Reading whole files, and writing them atomically (temporary file, then rename).
#include <string>

#include "gazebake/status.h"

namespace gazebake::io {

Result<std::string> ReadTextFile(const std::string& path);

// Writes `content` to a temporary file beside `path`, then renames it over `path`.
// On any failure nothing is left behind and an existing `path` is unchanged.
Status WriteFileAtomically(const std::string& path, const std::string& content);

// True when both paths name the same existing file.
bool SameFile(const std::string& a, const std::string& b);

}  // namespace gazebake::io
