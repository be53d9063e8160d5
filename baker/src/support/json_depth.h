#pragma once
// A bound on JSON nesting, checked on the text before any parser sees it (kept
// apart from json_fields.h so that tinygltf's own JSON copy can use it too).
#include <string>
#include <string_view>

#include "gazebake/status.h"

namespace gazebake::io {

// The deepest nesting of arrays and objects gazebake reads. Deeper documents are
// refused before parsing: readers, comparisons and writers of JSON recurse.
constexpr int kMaxJsonDepth = 100;

// Fails, naming the line, when `text` nests arrays and objects deeper than
// `max_depth` (strings are skipped; the text need not be valid JSON).
Status CheckJsonDepth(std::string_view text, const std::string& source,
                      int max_depth = kMaxJsonDepth);

}  // namespace gazebake::io
