#pragma once
// Helpers shared by the tests: trajectories, temporary folders, running the CLI.
#include <filesystem>
#include <string>
#include <vector>

#include "gazebake/simulation.h"
#include "gazebake/trajectory.h"
#include "gazebake_io/gltf_character.h"

namespace gazebake::testing {

std::string SourcePath(const std::string& relative);

// A viewer standing still 1.2 m in front of the default character, looking at it.
RawTrajectory StillViewer(double duration_s);
// examples/walkaround.json.
RawTrajectory Walkaround();

GazeTrack Bake(const GazeModel& model, const RawTrajectory& raw, uint64_t seed,
               double duration_s = -1.0, double fps = 30.0);

// A fresh, empty folder removed at destruction.
class TempDir {
 public:
  TempDir();
  ~TempDir();
  std::string Path(const std::string& name) const { return (path_ / name).string(); }
  void Write(const std::string& name, const std::string& content) const;

 private:
  std::filesystem::path path_;
};

struct CliResult {
  int exit_code = -1;
  std::string out;
  std::string err;
  // The process's peak resident memory (the kernel's ru_maxrss, in KiB); 0
  // where it is not measured (RunShell).
  long peak_rss_kb = 0;
};
// Runs the gazebake binary with `args` (no shell quoting needed: each is passed as is).
CliResult RunCli(const std::vector<std::string>& args);
// The same, killing the run after `timeout_s` (then exit_code is -1 and
// timed_out is set); `elapsed_s` is the wall time it took.
struct TimedCliResult : CliResult {
  bool timed_out = false;
  double elapsed_s = 0.0;
};
TimedCliResult RunCliWithTimeout(const std::vector<std::string>& args, double timeout_s);
// Any program (an absolute path), as RunCli runs the CLI.
CliResult RunProgram(const std::string& program, const std::vector<std::string>& args);
TimedCliResult RunProgramWithTimeout(const std::string& program,
                                     const std::vector<std::string>& args, double timeout_s);

std::string ReadFile(const std::string& path);
// The bytes of a base64 data: URI (as glTF files embed buffers).
std::string DataUriBytes(const std::string& uri);
// A GLB's JSON chunk text and BIN chunk bytes (empty without one): a 12-byte
// header, then each chunk after its length and type.
struct GlbSplit {
  std::string json;
  std::string bin;
};
GlbSplit SplitGlb(const std::string& bytes);

// Built with AddressSanitizer, a process cannot run under an address-space
// limit (the sanitizer reserves terabytes of shadow memory at start), and its
// resident memory says little about the product's.
constexpr bool BuiltWithAddressSanitizer() {
#if defined(__SANITIZE_ADDRESS__)
  return true;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
  return true;
#else
  return false;
#endif
#else
  return false;
#endif
}

// Runs a shell command line, with stderr joined to stdout.
CliResult RunShell(const std::string& command);

// The Khronos glTF-Validator's verdict on a file (npm gltf-validator, installed
// by tools/install-deps.sh --test): its counts line, prefixed by "FAILED " and
// followed by its messages unless there are no errors and no warnings.
std::string Validate(const std::string& path);

// A character file, loaded; throws (failing the test) when it does not load.
io::GltfCharacter LoadCharacter(const std::string& path);
// Copies three-vrm's VRM 1.0 cube (../shared/data) into `dir` with a 1x1 PNG
// for its thumbnail, which the shared copy lacks; the .gltf's path.
std::string CopyVrmCube(const TempDir& dir);

// `args` with each "{dir}" replaced by the folder's path (for parameterised runs).
std::vector<std::string> InDir(const std::vector<std::string>& args, const TempDir& dir);
// Regular files in `folder` and below.
size_t CountFiles(const std::string& folder);

// Two bakes' events, field for field to the bit.
bool SameEvents(const std::vector<GazeEvent>& a, const std::vector<GazeEvent>& b);
// Every channel of every frame, to the bit (gtest failures where not).
void ExpectSameFrames(const TrackFrames& a, const TrackFrames& b);

}  // namespace gazebake::testing
