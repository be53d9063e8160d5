#include "gazebake_io/file_io.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <utility>

namespace gazebake::io {
namespace {

std::string Reason() { return std::strerror(errno); }

std::filesystem::path DirectoryOf(const std::string& path) {
  const std::filesystem::path target(path);
  return target.has_parent_path() ? target.parent_path() : std::filesystem::path(".");
}

// Writes all of `bytes` to `fd` (retrying short writes); false with errno set.
bool WriteAll(int fd, std::string_view bytes) {
  size_t written = 0;
  while (written < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + written, bytes.size() - written);
    if (n < 0) {
      if (errno == EINTR) continue;
      return false;
    }
    written += static_cast<size_t>(n);
  }
  return true;
}

// mkstemp of a hidden name beside `path`; the descriptor, or -1 with errno set.
int CreateBeside(const std::string& path, const char* suffix, std::string& created) {
  const std::filesystem::path target(path);
  const std::filesystem::path directory = DirectoryOf(path);
  // Appended rather than "." + name: GCC 12 -O3 warns falsely (-Wrestrict) on that.
  std::string hidden_name = ".";
  hidden_name.append(target.filename().string()).append(suffix);
  const std::string pattern = (directory / hidden_name).string();
  std::vector<char> name(pattern.begin(), pattern.end());
  name.push_back('\0');
  const int fd = mkstemp(name.data());
  created = name.data();
  return fd;
}

// Creates a temporary file beside `path` with what `write` writes; returns its name.
Result<std::string> WriteTemporary(const std::string& path,
                                   const std::function<Status(OutputFile&)>& write) {
  if (Status s = CheckOutputPath(path); !s.ok()) return s;
  std::string temporary;
  const int fd = CreateBeside(path, ".tmp-XXXXXX", temporary);
  if (fd < 0) {
    return Status::Error(path + ": cannot create a file in " + DirectoryOf(path).string() + " (" +
                         Reason() + ")");
  }
  auto fail = [&](const std::string& what) {
    const std::string reason = Reason();
    ::close(fd);
    std::remove(temporary.c_str());
    return Status::Error(path + ": " + what + " (" + reason + ")");
  };
  OutputFile file(fd, path);
  if (Status s = write(file); !s.ok()) {
    ::close(fd);
    std::remove(temporary.c_str());
    return s;
  }
  // mkstemp creates 0600; outputs get the usual permissions. Flushed to disk
  // with the others in Commit (one syncfs for all, not an fsync per file).
  if (::fchmod(fd, 0644) != 0) return fail("cannot set permissions");
  if (::close(fd) != 0) {
    const std::string reason = Reason();
    std::remove(temporary.c_str());
    return Status::Error(path + ": close failed (" + reason + ")");
  }
  return temporary;
}

// True when both paths name the same existing file (same device and inode).
bool SameFile(const std::string& a, const std::string& b) {
  std::error_code error;
  return std::filesystem::equivalent(a, b, error) && !error;
}

// An existing output that may be replaced: not write-protected (by its mode
// bits, which root's access() would ignore), and not another user's file in a
// sticky folder (where the rename would fail half-way through a commit).
Status CheckReplaceable(const std::string& path, const std::filesystem::path& directory) {
  struct stat info {};
  if (::lstat(path.c_str(), &info) != 0) return Status::Ok();  // created, not replaced
  if ((info.st_mode & (S_IWUSR | S_IWGRP | S_IWOTH)) == 0 || ::access(path.c_str(), W_OK) != 0) {
    return Status::Error(path + ": is write-protected; gazebake does not replace it");
  }
  struct stat folder {};
  const uid_t me = ::geteuid();
  if (::stat(directory.c_str(), &folder) == 0 && (folder.st_mode & S_ISVTX) != 0 && me != 0 &&
      info.st_uid != me && folder.st_uid != me) {
    return Status::Error(path + ": belongs to another user in a shared folder; not replaced");
  }
  return Status::Ok();
}

}  // namespace

Result<InputFile> InputFile::Open(const std::string& path) {
  // O_NONBLOCK: opening a FIFO must not wait for a writer; it is refused below.
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) return Status::Error(path + ": cannot open (" + Reason() + ")");
  InputFile file(fd, path);
  struct stat info {};
  if (::fstat(fd, &info) != 0) return Status::Error(path + ": cannot read (" + Reason() + ")");
  file.size_at_open_ = static_cast<size_t>(std::max<off_t>(info.st_size, 0));
  if (!S_ISREG(info.st_mode)) {
    return Status::Error(path + (S_ISDIR(info.st_mode) ? ": is a directory, not a file"
                                                       : ": is not a regular file"));
  }
  if (static_cast<unsigned long long>(info.st_size) > kMaxInputBytes) {
    return Status::Error(path + ": " + std::to_string(info.st_size) +
                         " bytes is larger than gazebake reads (" + std::to_string(kMaxInputBytes) +
                         " bytes)");
  }
  return file;
}

InputFile::InputFile(InputFile&& other) noexcept
    : fd_(other.fd_),
      path_(std::move(other.path_)),
      size_at_open_(other.size_at_open_),
      total_(other.total_) {
  other.fd_ = -1;
}

InputFile::~InputFile() {
  if (fd_ >= 0) ::close(fd_);
}

Result<size_t> InputFile::Read(char* data, size_t size) {
  for (;;) {
    const ssize_t n = ::read(fd_, data, size);
    if (n < 0) {
      if (errno == EINTR || errno == EAGAIN) continue;
      return Status::Error(path_ + ": read error (" + Reason() + ")");
    }
    total_ += static_cast<size_t>(n);
    // The file may have grown since it was opened.
    if (total_ > kMaxInputBytes) {
      return Status::Error(path_ + ": larger than gazebake reads (" +
                           std::to_string(kMaxInputBytes) + " bytes)");
    }
    return static_cast<size_t>(n);
  }
}

Result<std::string> ReadTextFile(const std::string& path) {
  Result<InputFile> file = InputFile::Open(path);
  if (!file.ok()) return file.status();
  InputFile input = std::move(file).value();
  std::string content(input.size_at_open(), '\0');
  size_t got = 0;
  for (;;) {
    // Read lets the file grow until it passes kMaxInputBytes.
    if (got == content.size()) content.resize(got + 65536);
    Result<size_t> n = input.Read(content.data() + got, content.size() - got);
    if (!n.ok()) return n.status();
    if (n.value() == 0) break;
    got += n.value();
  }
  content.resize(got);
  return content;
}

Status CheckOutputPath(const std::string& path) {
  if (path.empty()) return Status::Error("an output path is empty");
  std::error_code error;
  const std::filesystem::path target(path);
  if (std::filesystem::is_directory(target, error)) return Status::Error(path + ": is a directory");
  const std::filesystem::file_status status = std::filesystem::status(target, error);
  if (std::filesystem::exists(status) && !std::filesystem::is_regular_file(status)) {
    return Status::Error(path + ": exists and is not a regular file");
  }
  const std::filesystem::path directory = DirectoryOf(path);
  if (!std::filesystem::is_directory(directory, error)) {
    return Status::Error(path + ": the directory " + directory.string() + " does not exist");
  }
  if (::access(directory.c_str(), W_OK) != 0) {
    return Status::Error(path + ": the directory " + directory.string() + " is not writable");
  }
  return CheckReplaceable(path, directory);
}

Status WriteFileAtomically(const std::string& path, const std::string& content) {
  StagedOutputs outputs;
  if (Status s = outputs.Add(path, content); !s.ok()) return s;
  return outputs.Commit();
}

StagedOutputs::~StagedOutputs() {
  if (committed_) return;
  for (const Staged& staged : staged_) std::remove(staged.temporary.c_str());
}

Status OutputFile::Write(std::string_view bytes) {
  if (!WriteAll(fd_, bytes)) return Status::Error(path_ + ": write failed (" + Reason() + ")");
  return Status::Ok();
}

Status StagedOutputs::Add(const std::string& path, const std::string& content) {
  return AddWritten(path, [&](OutputFile& file) { return file.Write(content); });
}

Status StagedOutputs::AddWritten(const std::string& path,
                                 const std::function<Status(OutputFile&)>& write) {
  Result<std::string> temporary = WriteTemporary(path, write);
  if (!temporary.ok()) return temporary.status();
  staged_.push_back({temporary.value(), path});
  return Status::Ok();
}

Result<SpillFile> SpillFile::Create(const std::string& beside_path) {
  std::string name;
  const int fd = CreateBeside(beside_path, ".spill-XXXXXX", name);
  if (fd < 0) {
    return Status::Error(beside_path + ": cannot create a scratch file in " +
                         DirectoryOf(beside_path).string() + " (" + Reason() + ")");
  }
  // Unnamed from the start: nothing is left behind, whatever ends the run.
  std::remove(name.c_str());
  return SpillFile(fd, beside_path);
}

SpillFile::SpillFile(SpillFile&& other) noexcept
    : fd_(std::exchange(other.fd_, -1)),
      path_(std::move(other.path_)),
      buffer_(std::move(other.buffer_)) {}

SpillFile::~SpillFile() {
  if (fd_ >= 0) ::close(fd_);
}

Status SpillFile::Flush() {
  if (!WriteAll(fd_, buffer_)) {
    return Status::Error(path_ + ": cannot write a scratch file (" + Reason() + ")");
  }
  buffer_.clear();
  return Status::Ok();
}

Status SpillFile::Append(std::string_view bytes) {
  buffer_.append(bytes);
  return buffer_.size() >= kBufferBytes ? Flush() : Status::Ok();
}

Status SpillFile::CopyTo(OutputFile& out) {
  if (Status s = Flush(); !s.ok()) return s;
  if (::lseek(fd_, 0, SEEK_SET) != 0) {
    return Status::Error(path_ + ": cannot read back a scratch file (" + Reason() + ")");
  }
  std::string block(kBufferBytes, '\0');
  for (;;) {
    const ssize_t n = ::read(fd_, block.data(), block.size());
    if (n < 0) {
      if (errno == EINTR) continue;
      return Status::Error(path_ + ": cannot read back a scratch file (" + Reason() + ")");
    }
    if (n == 0) return Status::Ok();
    if (Status s = out.Write(std::string_view(block.data(), static_cast<size_t>(n))); !s.ok())
      return s;
  }
}

Status StagedOutputs::Commit() {
  committed_ = true;
  auto remove_temporaries = [&](size_t from) {
    for (size_t j = from; j < staged_.size(); ++j) std::remove(staged_[j].temporary.c_str());
  };
  // Every target checked again before any is touched: a run whose last output
  // cannot be replaced changes none.
  for (const Staged& staged : staged_) {
    if (Status s = CheckOutputPath(staged.path); !s.ok()) {
      remove_temporaries(0);
      return s;
    }
  }
  // Durable before visible: every staged file's data reaches the disk (one
  // syncfs per folder's file system flushes them all at once, where an fsync
  // per file made many-file batches wait on the disk for each), then the
  // renames, then the folders, so after a crash each path holds either its
  // old file or the complete new one.
  std::vector<std::string> folders;
  for (const Staged& staged : staged_) {
    const std::string folder = DirectoryOf(staged.path).string();
    if (std::find(folders.begin(), folders.end(), folder) == folders.end())
      folders.push_back(folder);
  }
  std::vector<int> folder_fds;
  auto close_folders = [&] {
    for (int fd : folder_fds) ::close(fd);
  };
  for (const std::string& folder : folders) {
    const int fd = ::open(folder.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (fd < 0 || ::syncfs(fd) != 0) {
      const std::string reason = Reason();
      if (fd >= 0) ::close(fd);
      close_folders();
      remove_temporaries(0);
      return Status::Error(staged_.front().path + ": cannot flush " + folder + " to disk (" +
                           reason + ")");
    }
    folder_fds.push_back(fd);
  }
  // Of several outputs, each file about to be replaced keeps a second name
  // (a hard link) until all are in place, so a rename failing part-way can put
  // back what was there. One output needs none: its rename is all or nothing.
  std::vector<std::string> kept(staged_.size());
  auto drop_kept = [&] {
    for (const std::string& name : kept) {
      if (!name.empty()) std::remove(name.c_str());
    }
  };
  if (staged_.size() > 1) {
    for (size_t i = 0; i < staged_.size(); ++i) {
      if (::access(staged_[i].path.c_str(), F_OK) != 0) continue;
      kept[i] = staged_[i].temporary + ".kept";
      if (::link(staged_[i].path.c_str(), kept[i].c_str()) != 0) {
        const std::string reason = Reason();
        kept[i].clear();
        drop_kept();
        close_folders();
        remove_temporaries(0);
        return Status::Error(staged_[i].path +
                             ": cannot keep the file to restore it if the run fails part-way (" +
                             reason + "); nothing was replaced");
      }
    }
  }
  for (size_t i = 0; i < staged_.size(); ++i) {
    if (std::rename(staged_[i].temporary.c_str(), staged_[i].path.c_str()) == 0) continue;
    const std::string reason = Reason();
    remove_temporaries(i);
    // Put back the files already replaced, and remove those that are new.
    for (size_t j = 0; j < i; ++j) {
      if (!kept[j].empty()) {
        std::rename(kept[j].c_str(), staged_[j].path.c_str());
        kept[j].clear();
      } else {
        std::remove(staged_[j].path.c_str());
      }
    }
    drop_kept();
    for (int fd : folder_fds) ::fsync(fd);
    close_folders();
    return Status::Error(
        staged_[i].path + ": cannot rename the finished file into place (" + reason + ")" +
        (i > 0
             ? "; the " + std::to_string(i) + " outputs already in place were put back as they were"
             : std::string()));
  }
  drop_kept();
  // The renames themselves (a folder that cannot be flushed still holds them).
  for (int fd : folder_fds) ::fsync(fd);
  close_folders();
  return Status::Ok();
}

bool IsInsideFolder(const std::string& path, const std::string& folder) {
  std::error_code error;
  const std::filesystem::path resolved = std::filesystem::weakly_canonical(path, error);
  if (error) return false;
  const std::filesystem::path root =
      std::filesystem::weakly_canonical(folder.empty() ? "." : folder, error);
  if (error) return false;
  const auto mismatch = std::mismatch(root.begin(), root.end(), resolved.begin(), resolved.end());
  return mismatch.first == root.end();
}

Status CheckOutputIsNotAnInput(const std::string& output, const std::vector<std::string>& inputs) {
  std::error_code error;
  const std::filesystem::path resolved_output = std::filesystem::weakly_canonical(output, error);
  for (const std::string& input : inputs) {
    if (input.empty()) continue;
    bool same = SameFile(output, input);
    if (!same) {
      std::error_code input_error;
      const std::filesystem::path resolved_input =
          std::filesystem::weakly_canonical(input, input_error);
      same = !error && !input_error && resolved_output == resolved_input;
    }
    if (same) return Status::Error(output + ": is an input of this run (" + input + ")");
  }
  return Status::Ok();
}

}  // namespace gazebake::io
