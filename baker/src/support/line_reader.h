#pragma once
// The lines of a line-based input (viewer CSV, headset traces), from text in
// memory or streamed from a file a piece at a time, so that reading a file
// never holds its text; and the FNV-1a hash of the bytes read (a track's
// viewer_hash).
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "gazebake/status.h"
#include "gazebake_io/file_io.h"
#include "gazebake_io/model_io.h"

namespace gazebake::io {

class LineReader {
 public:
  explicit LineReader(std::string_view text) : text_(text) {}
  explicit LineReader(InputFile file) : file_(std::move(file)) {}
  // The next line, without its '\n'; false at the end, or when a read fails
  // (status()). A line longer than kMaxLineBytes comes back cut to
  // kMaxLineBytes + 1 bytes: the caller refuses it by its length, and the
  // reader never holds more of it. The view lasts until the next call.
  bool Next(std::string_view& line);
  const Status& status() const { return status_; }
  // "%016llx" of the FNV-1a 64 hash of the file's bytes read so far (all of
  // them once Next returned false with an OK status); streamed files only.
  std::string HashHex() const;

 private:
  bool Fill();

  std::string_view text_;  // in memory
  size_t position_ = 0;
  std::optional<InputFile> file_;  // streamed
  std::vector<char> piece_;
  size_t piece_position_ = 0;
  bool at_end_ = false;
  std::string line_;  // a line that spans pieces, or is cut
  uint64_t hash_ = kFnv1aStart;
  Status status_ = Status::Ok();
};

}  // namespace gazebake::io
