#include "support/line_reader.h"

#include <algorithm>
#include <cstring>

#include "gazebake_io/model_io.h"
#include "gazebake_io/text_fields.h"

namespace gazebake::io {

bool LineReader::Fill() {
  piece_.resize(kReadPieceBytes);
  Result<size_t> got = file_->Read(piece_.data(), piece_.size());
  if (!got.ok()) {
    status_ = got.status();
    piece_.clear();
    at_end_ = true;
    return false;
  }
  piece_.resize(got.value());
  piece_position_ = 0;
  hash_ = Fnv1a(std::string_view(piece_.data(), piece_.size()), hash_);
  if (piece_.empty()) at_end_ = true;
  return !piece_.empty();
}

bool LineReader::Next(std::string_view& line) {
  if (!file_) return NextLine(text_, position_, line);
  line_.clear();
  bool any = false;  // bytes of a line seen (an empty last line is no line)
  for (;;) {
    if (piece_position_ == piece_.size()) {
      if (at_end_ || !Fill()) {
        if (!status_.ok()) return false;
        line = line_;
        return any;
      }
    }
    const char* begin = piece_.data() + piece_position_;
    const size_t left = piece_.size() - piece_position_;
    const char* newline = static_cast<const char*>(std::memchr(begin, '\n', left));
    const size_t take = newline ? static_cast<size_t>(newline - begin) : left;
    // Keep at most kMaxLineBytes + 1 bytes of a line; the rest is skipped.
    const size_t room = kMaxLineBytes + 1 - std::min(line_.size(), kMaxLineBytes + 1);
    line_.append(begin, std::min(take, room));
    any = true;
    piece_position_ += take;
    if (newline) {
      ++piece_position_;
      line = line_;
      return true;
    }
  }
}

std::string LineReader::HashHex() const { return io::HashHex(hash_); }

}  // namespace gazebake::io
