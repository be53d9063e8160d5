#pragma once
// Reading whole files, and writing them atomically (temporary file, then rename).
#include <cstddef>
#include <string>
#include <vector>

#include "gazebake/status.h"

namespace gazebake::io {

// The largest input file gazebake reads (2 GiB, the largest GLB a 32-bit length
// can describe is 4 GiB); larger files are refused before they are read.
constexpr size_t kMaxInputBytes = size_t(2) << 30;

// Reads a regular file whole. Directories, FIFOs, devices and sockets are refused
// without blocking, and so are files over kMaxInputBytes.
Result<std::string> ReadTextFile(const std::string& path);

// Writes `content` to a temporary file beside `path`, then renames it over `path`.
// On any failure nothing is left behind and an existing `path` is unchanged.
Status WriteFileAtomically(const std::string& path, const std::string& content);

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
  // Renames every staged file into place, in the order added. If a rename fails,
  // the files already renamed stay (they are complete) and the rest are removed.
  [[nodiscard]] Status Commit();

 private:
  struct Staged {
    std::string temporary;
    std::string path;
  };
  std::vector<Staged> staged_;
  bool committed_ = false;
};

// Checks that `path` can be created or replaced: its directory exists and is
// writable, and it is not itself a directory. Creates nothing.
Status CheckOutputPath(const std::string& path);

// An error when `output` is, or would replace, any of `inputs` (compared by device
// and inode when both exist, else by their resolved absolute paths).
Status CheckOutputIsNotAnInput(const std::string& output, const std::vector<std::string>& inputs);

}  // namespace gazebake::io
