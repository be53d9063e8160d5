#pragma once
// A JSON file as a stream of bytes for nlohmann's parser, so that a reader
// holds neither the file's text nor its whole document (LoadTrack).
#include <streambuf>
#include <string>
#include <vector>

#include "gazebake/status.h"
#include "gazebake_io/file_io.h"
#include "support/json_depth.h"

namespace gazebake::io {

// Reads through InputFile (ReadTextFile's checks and size limit) a piece at a
// time, bounding nesting as CheckJsonDepth does. When the bytes stop early (a
// read error, the size limit, nesting too deep) the parser sees the end and
// status() says why.
class JsonFileStream : public std::streambuf {
 public:
  explicit JsonFileStream(InputFile file, int max_depth = kMaxJsonDepth);
  const Status& status() const { return status_; }
  // "line:column" (1-based) of the file's byte `offset`, which is in the piece
  // read last (where a parser stops on an error) or before it.
  std::string LineColumn(size_t offset) const;

 protected:
  int_type underflow() override;

 private:
  InputFile file_;
  JsonDepthScan depth_;
  int max_depth_;
  std::vector<char> piece_;
  size_t piece_start_ = 0;        // the file offset of piece_[0]
  size_t lines_before_ = 0;       // newlines before the piece
  size_t line_start_before_ = 0;  // the offset just after the last of them
  Status status_ = Status::Ok();
};

}  // namespace gazebake::io
