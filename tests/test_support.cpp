#include "test_support.h"

#include <gtest/gtest.h>

#include <fcntl.h>
#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "gazebake_io/viewer_io.h"

extern char** environ;

namespace gazebake::testing {

std::string SourcePath(const std::string& relative) {
  return std::string(GAZEBAKE_SOURCE_DIR) + "/" + relative;
}

RawTrajectory StillViewer(double duration_s) {
  RawTrajectory raw;
  const Vec3 position(0.0, 1.65, 1.2);
  raw.keyframes.push_back({0.0, position, Quat::Identity()});
  raw.keyframes.push_back({duration_s, position, Quat::Identity()});
  return raw;
}

RawTrajectory Walkaround() {
  auto raw = io::ReadViewerFile(SourcePath("examples/walkaround.json"));
  if (!raw.ok()) throw std::runtime_error(raw.status().message());
  return raw.value();
}

GazeTrack Bake(const GazeModel& model, const RawTrajectory& raw, uint64_t seed, double duration_s,
               double fps) {
  const ViewerTrajectory viewer(raw);
  BakeSpec spec;
  spec.model = model;
  spec.settings.seed = seed;
  spec.settings.fps = fps;
  spec.settings.start_s = viewer.StartTime();
  spec.settings.duration_s = duration_s > 0 ? duration_s : viewer.EndTime() - viewer.StartTime();
  const Status status = ValidateBake(spec, viewer);
  if (!status.ok()) throw std::runtime_error(status.message());
  return RunBake(spec, viewer);
}

TempDir::TempDir() {
  std::string pattern = (std::filesystem::temp_directory_path() / "gazebake-test-XXXXXX").string();
  if (mkdtemp(pattern.data()) == nullptr) throw std::runtime_error("mkdtemp failed");
  path_ = pattern;
}

TempDir::~TempDir() {
  std::error_code error;
  std::filesystem::remove_all(path_, error);
}

void TempDir::Write(const std::string& name, const std::string& content) const {
  std::ofstream out(path_ / name, std::ios::binary);
  out << content;
}

GlbSplit SplitGlb(const std::string& bytes) {
  auto u32 = [&](size_t at) {
    uint32_t v = 0;
    std::memcpy(&v, bytes.data() + at, 4);
    return v;
  };
  GlbSplit split;
  if (bytes.size() < 20) return split;
  const uint32_t json_length = u32(12);
  split.json = bytes.substr(20, json_length);
  const size_t bin_at = 20 + size_t(json_length);
  if (bin_at + 8 <= bytes.size()) split.bin = bytes.substr(bin_at + 8, u32(bin_at));
  return split;
}

std::string DataUriBytes(const std::string& uri) {
  const std::string base64 = uri.substr(uri.find(',') + 1);
  const char* alphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string bytes;
  int bits = 0;
  uint32_t accumulated = 0;
  for (const char c : base64) {
    const char* at = std::strchr(alphabet, c);
    if (c == '=' || c == '\0' || at == nullptr) break;
    accumulated = (accumulated << 6) | uint32_t(at - alphabet);
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      bytes.push_back(static_cast<char>((accumulated >> bits) & 0xFF));
    }
  }
  return bytes;
}

std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream content;
  content << in.rdbuf();
  return content.str();
}

std::vector<std::string> InDir(const std::vector<std::string>& args, const TempDir& dir) {
  std::vector<std::string> out;
  for (std::string arg : args) {
    for (size_t at = arg.find("{dir}"); at != std::string::npos; at = arg.find("{dir}")) {
      arg.replace(at, 5, dir.Path(""));
    }
    out.push_back(arg);
  }
  return out;
}

CliResult RunShell(const std::string& command) {
  CliResult result;
  FILE* pipe = popen((command + " 2>&1").c_str(), "r");
  if (pipe == nullptr) return result;
  char buffer[512];
  while (fgets(buffer, sizeof(buffer), pipe) != nullptr) result.out += buffer;
  const int status = pclose(pipe);
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return result;
}

std::string Validate(const std::string& path) {
  const CliResult result =
      RunShell("node '" + SourcePath("tools/validator/validate.js") + "' '" + path + "'");
  return (result.exit_code == 0 ? "" : "FAILED ") + result.out;
}

size_t CountFiles(const std::string& folder) {
  size_t files = 0;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(folder)) {
    files += entry.is_regular_file();
  }
  return files;
}

TimedCliResult RunCliWithTimeout(const std::vector<std::string>& args, double timeout_s) {
  return RunProgramWithTimeout(GAZEBAKE_CLI, args, timeout_s);
}

CliResult RunProgram(const std::string& program, const std::vector<std::string>& args) {
  return RunProgramWithTimeout(program, args, 86400.0);
}

TimedCliResult RunProgramWithTimeout(const std::string& program,
                                     const std::vector<std::string>& args, double timeout_s) {
  const TempDir capture;
  const std::string out_path = capture.Path("stdout");
  const std::string err_path = capture.Path("stderr");
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, out_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC,
                                   0644);
  posix_spawn_file_actions_addopen(&actions, 2, err_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC,
                                   0644);
  std::vector<std::string> argv_storage = {program};
  argv_storage.insert(argv_storage.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& arg : argv_storage) argv.push_back(arg.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  TimedCliResult result;
  const auto start = std::chrono::steady_clock::now();
  if (posix_spawn(&pid, program.c_str(), &actions, nullptr, argv.data(), environ) != 0) {
    posix_spawn_file_actions_destroy(&actions);
    throw std::runtime_error("cannot start " + program);
  }
  posix_spawn_file_actions_destroy(&actions);
  int status = 0;
  struct rusage usage {};
  for (;;) {
    // wait4: the child's own resource figures come with its status.
    if (wait4(pid, &status, WNOHANG, &usage) == pid) break;
    const double elapsed =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (elapsed > timeout_s) {
      kill(pid, SIGKILL);
      wait4(pid, &status, 0, &usage);
      result.timed_out = true;
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  result.elapsed_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  result.exit_code = !result.timed_out && WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  result.peak_rss_kb = usage.ru_maxrss;
  result.out = ReadFile(out_path);
  result.err = ReadFile(err_path);
  return result;
}

CliResult RunCli(const std::vector<std::string>& args) {
  // A day: tests that bake for real may take long under the sanitizers.
  return RunCliWithTimeout(args, 86400.0);
}

io::GltfCharacter LoadCharacter(const std::string& path) {
  auto loaded = io::LoadGltfCharacter(path);
  if (!loaded.ok()) throw std::runtime_error(loaded.status().message());
  return std::move(loaded).value();
}

std::string CopyVrmCube(const TempDir& dir) {
  for (const char* name :
       {"cube.gltf", "cube_mesh.bin", "cube_mesh_morph_x.bin", "cube_mesh_morph_y.bin"}) {
    dir.Write(name, ReadFile(SourcePath("../shared/data/three-vrm-cube/") + name));
  }
  // A 1x1 PNG.
  const unsigned char png[] = {
      0x89, 0x50, 0x4E, 0x47, 0x0D, 0x0A, 0x1A, 0x0A, 0x00, 0x00, 0x00, 0x0D, 0x49, 0x48,
      0x44, 0x52, 0x00, 0x00, 0x00, 0x01, 0x00, 0x00, 0x00, 0x01, 0x08, 0x06, 0x00, 0x00,
      0x00, 0x1F, 0x15, 0xC4, 0x89, 0x00, 0x00, 0x00, 0x0D, 0x49, 0x44, 0x41, 0x54, 0x78,
      0x9C, 0x63, 0xF8, 0xCF, 0xC0, 0xF0, 0x1F, 0x00, 0x05, 0x00, 0x01, 0xFF, 0x89, 0x99,
      0x3D, 0x1D, 0x00, 0x00, 0x00, 0x00, 0x49, 0x45, 0x4E, 0x44, 0xAE, 0x42, 0x60, 0x82};
  dir.Write("thumbnail.png", std::string(reinterpret_cast<const char*>(png), sizeof(png)));
  return dir.Path("cube.gltf");
}

namespace {

// The same bits (so -0.0 differs from 0.0, and a NaN equals itself).
bool SameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

template <typename T>
bool SameBits(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() &&
         (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}

bool SameBits(const std::vector<Quat>& a, const std::vector<Quat>& b) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i) {
    if (std::memcmp(a[i].coeffs().data(), b[i].coeffs().data(), 4 * sizeof(double)) != 0)
      return false;
  }
  return true;
}

// A field added to GazeEvent must be added to the comparison below: this
// size changes with it. (TrackFrames' channels come from ForEachTrackChannel.)
static_assert(sizeof(GazeEvent) == 120, "compare the new GazeEvent field in SameEvents");

}  // namespace

bool SameEvents(const std::vector<GazeEvent>& a, const std::vector<GazeEvent>& b) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i) {
    const GazeEvent& x = a[i];
    const GazeEvent& y = b[i];
    if (x.type != y.type || !SameBits(x.t0, y.t0) || !SameBits(x.t1, y.t1) ||
        x.truncated != y.truncated || x.region != y.region ||
        !SameBits(x.eye_rotation.yaw, y.eye_rotation.yaw) ||
        !SameBits(x.eye_rotation.pitch, y.eye_rotation.pitch) || x.from != y.from || x.to != y.to ||
        x.cause != y.cause || !SameBits(x.length_scale, y.length_scale) ||
        !SameBits(x.closure, y.closure) || x.target != y.target || x.aversion != y.aversion ||
        x.from_target != y.from_target || x.to_target != y.to_target ||
        x.from_aversion != y.from_aversion || x.to_aversion != y.to_aversion) {
      return false;
    }
  }
  return true;
}

void ExpectSameFrames(const TrackFrames& a, const TrackFrames& b) {
  ASSERT_EQ(a.size(), b.size());
  ForEachTrackChannel(
      [](const char* name, const auto& x, const auto& y) { EXPECT_TRUE(SameBits(x, y)) << name; },
      a, b);
}

}  // namespace gazebake::testing
