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

// "SOURCE:LINE:COLUMN: JSON nested deeper than N levels".
std::string NestedTooDeep(const std::string& source, const std::string& line_column, int max_depth);

// CheckJsonDepth's scan a piece of text at a time (for readers that stream).
class JsonDepthScan {
 public:
  explicit JsonDepthScan(int max_depth = kMaxJsonDepth) : max_depth_(max_depth) {}
  // The offset in `piece` of the bracket that nests deeper than max_depth, or
  // npos; the scan goes on from where the last piece ended.
  size_t Feed(std::string_view piece);

 private:
  int max_depth_;
  int depth_ = 0;
  bool in_string_ = false;
  bool escaped_ = false;  // the last piece ended inside a string on a backslash
};

}  // namespace gazebake::io
