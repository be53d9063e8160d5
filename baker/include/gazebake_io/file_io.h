#pragma once
// Reading whole files, and writing them atomically (temporary file, then rename).
#include <cstddef>
#include <functional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "gazebake/status.h"

namespace gazebake::io {

// The largest input file gazebake reads (2 GiB, the largest GLB a 32-bit length
// can describe is 4 GiB); larger files are refused before they are read.
constexpr size_t kMaxInputBytes = size_t(2) << 30;

// Reads a regular file whole. Directories, FIFOs, devices and sockets are refused
// without blocking, and so are files over kMaxInputBytes.
Result<std::string> ReadTextFile(const std::string& path);

// The piece a reader that streams takes at a time (LoadTrack, the line-based
// viewer formats).
constexpr size_t kReadPieceBytes = size_t(1) << 20;

// The same file read a piece at a time, for readers that stream (LoadTrack):
// opened with ReadTextFile's checks; Read fills at most `size` bytes, 0 at the
// end, and fails on a read error or once the file grows past kMaxInputBytes.
class InputFile {
 public:
  static Result<InputFile> Open(const std::string& path);
  InputFile(InputFile&& other) noexcept;
  InputFile& operator=(InputFile&&) = delete;
  InputFile(const InputFile&) = delete;
  ~InputFile();
  Result<size_t> Read(char* data, size_t size);
  const std::string& path() const { return path_; }
  size_t size_at_open() const { return size_at_open_; }

 private:
  InputFile(int fd, std::string path) : fd_(fd), path_(std::move(path)) {}
  int fd_ = -1;
  std::string path_;
  size_t size_at_open_ = 0;
  size_t total_ = 0;
};

// Writes `content` to a temporary file beside `path`, then renames it over `path`.
// On any failure nothing is left behind and an existing `path` is unchanged.
Status WriteFileAtomically(const std::string& path, const std::string& content);

// An output being written, piece by piece, to its temporary file.
class OutputFile {
 public:
  OutputFile(int fd, std::string path) : fd_(fd), path_(std::move(path)) {}
  [[nodiscard]] Status Write(std::string_view bytes);

 private:
  int fd_;
  std::string path_;  // the output's, for messages
};

// Outputs written together: each goes to a temporary file beside its path, and
// Commit() renames them all into place. Whatever is not committed (a failure, or
// destruction before Commit) is removed, so a failed run leaves no output behind
// and never changes a file that existed before it.
class StagedOutputs {
 public:
  StagedOutputs() = default;
  StagedOutputs(const StagedOutputs&) = delete;
  StagedOutputs& operator=(const StagedOutputs&) = delete;
  ~StagedOutputs();

  // Writes `content` for `path` (not yet visible at `path`). Thread-compatible:
  // callers serialise calls on one object.
  [[nodiscard]] Status Add(const std::string& path, const std::string& content);
  // The same, for content that `write` writes piece by piece (an output too
  // large to hold); an error from it stages nothing.
  [[nodiscard]] Status AddWritten(const std::string& path,
                                  const std::function<Status(OutputFile&)>& write);
  // Renames every staged file into place, in the order added, all or none:
  // every target is checked first (CheckOutputPath), and if a rename still
  // fails part-way, the outputs already renamed are put back as they were
  // (replaced files restored, new ones removed) and the rest are removed.
  [[nodiscard]] Status Commit();

 private:
  struct Staged {
    std::string temporary;
    std::string path;
  };
  std::vector<Staged> staged_;
  bool committed_ = false;
};

// Scratch bytes kept on disk rather than in memory (an output's parts made
// before they can be put in order), in an unnamed file beside `beside_path`:
// it never appears in a listing and goes when closed, however the run ends.
class SpillFile {
 public:
  static Result<SpillFile> Create(const std::string& beside_path);
  SpillFile(SpillFile&& other) noexcept;
  SpillFile& operator=(SpillFile&&) = delete;
  SpillFile(const SpillFile&) = delete;
  ~SpillFile();
  [[nodiscard]] Status Append(std::string_view bytes);
  // Everything appended, from the start, onto `out`.
  [[nodiscard]] Status CopyTo(OutputFile& out);

 private:
  SpillFile(int fd, std::string path) : fd_(fd), path_(std::move(path)) {}
  Status Flush();
  static constexpr size_t kBufferBytes = size_t(1) << 20;
  int fd_ = -1;
  std::string path_;    // the output's, for messages
  std::string buffer_;  // appended, not yet written
};

// Checks that `path` can be created or replaced: its directory exists and is
// writable, it is not itself a directory, and an existing file there is not
// write-protected (nor another user's in a sticky folder). Creates nothing.
Status CheckOutputPath(const std::string& path);

// Whether `path` (existing or not; symbolic links followed as far as they
// exist) lies in `folder` or below it.
bool IsInsideFolder(const std::string& path, const std::string& folder);

// An error when `output` is, or would replace, any of `inputs` (compared by device
// and inode when both exist, else by their resolved absolute paths).
Status CheckOutputIsNotAnInput(const std::string& output, const std::vector<std::string>& inputs);

}  // namespace gazebake::io
