#include "support/json_stream.h"

#include <algorithm>
#include <string_view>
#include <utility>

namespace gazebake::io {

JsonFileStream::JsonFileStream(InputFile file, int max_depth)
    : file_(std::move(file)), depth_(max_depth), max_depth_(max_depth) {}

JsonFileStream::int_type JsonFileStream::underflow() {
  if (gptr() < egptr()) return traits_type::to_int_type(*gptr());
  if (!status_.ok()) return traits_type::eof();
  // The piece before this one: its newlines count toward positions after it.
  const char* begin = piece_.data();
  const char* end = begin + piece_.size();
  for (const char* p = begin; p != end; ++p) {
    if (*p == '\n') {
      ++lines_before_;
      line_start_before_ = piece_start_ + static_cast<size_t>(p - begin) + 1;
    }
  }
  piece_start_ += piece_.size();
  piece_.resize(kReadPieceBytes);
  Result<size_t> got = file_.Read(piece_.data(), piece_.size());
  if (!got.ok()) {
    status_ = got.status();
    piece_.clear();
    return traits_type::eof();
  }
  piece_.resize(got.value());
  const size_t too_deep = depth_.Feed(std::string_view(piece_.data(), piece_.size()));
  if (too_deep != std::string_view::npos) {
    // The bytes before the bracket still reach the parser; positions name it.
    status_ =
        Status::Error(NestedTooDeep(file_.path(), LineColumn(piece_start_ + too_deep), max_depth_));
    piece_.resize(too_deep);
  }
  if (piece_.empty()) return traits_type::eof();
  setg(piece_.data(), piece_.data(), piece_.data() + piece_.size());
  return traits_type::to_int_type(*gptr());
}

std::string JsonFileStream::LineColumn(size_t offset) const {
  size_t line = lines_before_ + 1;
  size_t line_start = line_start_before_;
  if (offset >= piece_start_) {
    const size_t in_piece = std::min(offset - piece_start_, piece_.size());
    for (size_t i = 0; i < in_piece; ++i) {
      if (piece_[i] == '\n') {
        ++line;
        line_start = piece_start_ + i + 1;
      }
    }
  } else {
    line_start = std::min(line_start, offset);
  }
  return std::to_string(line) + ":" + std::to_string(offset - line_start + 1);
}

}  // namespace gazebake::io
