// The gazebake binary, run as a user would: exit codes, messages, files.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "gazebake_io/model_io.h"
#include "test_support.h"

namespace gazebake {
namespace {

using testing::ReadFile;
using testing::RunCli;
using testing::SourcePath;
using testing::TempDir;

const std::string kWalk = SourcePath("examples/walkaround.json");

TEST(Cli, BakesATrackAndSaysWhere) {
  const TempDir dir;
  const std::string out = dir.Path("track.json");
  const auto result =
      RunCli({"bake", "--model", "paper", "--viewer", kWalk, "--seed", "3", "--out", out});
  ASSERT_EQ(result.exit_code, 0) << result.err;
  EXPECT_NE(result.out.find("wrote " + out), std::string::npos) << result.out;
  const auto track = nlohmann::json::parse(ReadFile(out));
  EXPECT_EQ(track["format"], "gazebake-track");
  EXPECT_EQ(track["version"], 1);
  EXPECT_EQ(track["seed"], 3);
  EXPECT_EQ(track["model"], "paper");
  EXPECT_EQ(track["fps"], 30);
  const auto& frames = track["frames"];
  const size_t n = frames["t"].size();
  EXPECT_EQ(n, 1201u);
  for (const char* key : {"eye_yaw_deg", "eye_pitch_deg", "head_yaw_deg", "head_pitch_deg", "blink",
                          "left_eye_rotation", "right_eye_rotation", "head_rotation"}) {
    EXPECT_EQ(frames[key].size(), n) << key;
  }
  EXPECT_EQ(frames["head_rotation"][0].size(), 4u);
  EXPECT_EQ(track["events"][0]["type"], "fixation");
  EXPECT_EQ(track["events"][0]["region"], "PFR");
}

TEST(Cli, SameSeedGivesByteIdenticalFiles) {
  const TempDir dir;
  ASSERT_EQ(
      RunCli({"bake", "--viewer", kWalk, "--seed", "9", "--out", dir.Path("a.json")}).exit_code, 0);
  ASSERT_EQ(
      RunCli({"bake", "--viewer", kWalk, "--seed", "9", "--out", dir.Path("b.json")}).exit_code, 0);
  EXPECT_EQ(ReadFile(dir.Path("a.json")), ReadFile(dir.Path("b.json")));
}

// Golden file: any change to the model, the numbers or the format shows here.
// Regenerate deliberately with tools/update-golden.sh and explain why in the commit.
TEST(Cli, MatchesTheGoldenTrack) {
  const TempDir dir;
  const auto result = RunCli({"bake", "--model", "paper", "--viewer", kWalk, "--seed", "7",
                              "--duration", "10", "--fps", "24", "--out", dir.Path("golden.json")});
  ASSERT_EQ(result.exit_code, 0) << result.err;
  const std::string expected = ReadFile(SourcePath("tests/golden/walkaround_seed7_10s_24fps.json"));
  ASSERT_FALSE(expected.empty());
  EXPECT_TRUE(ReadFile(dir.Path("golden.json")) == expected)
      << "the track differs from tests/golden/walkaround_seed7_10s_24fps.json";
}

// One golden track per other preset, so a change to the simulator (its split
// into parts, say) shows for every model, not only `paper`.
class CliPresetGolden : public ::testing::TestWithParam<const char*> {};

TEST_P(CliPresetGolden, MatchesItsGoldenTrack) {
  const TempDir dir;
  const std::string model = GetParam();
  const auto result = RunCli({"bake", "--viewer", kWalk, "--model", model, "--seed", "7",
                              "--duration", "10", "--fps", "24", "--out", dir.Path("golden.json")});
  ASSERT_EQ(result.exit_code, 0) << result.err;
  const std::string golden = "tests/golden/" + model + "_walkaround_seed7_10s_24fps.json";
  const std::string expected = ReadFile(SourcePath(golden));
  ASSERT_FALSE(expected.empty());
  EXPECT_TRUE(ReadFile(dir.Path("golden.json")) == expected) << "the track differs from " << golden;
}

INSTANTIATE_TEST_SUITE_P(Presets, CliPresetGolden,
                         ::testing::Values("natural", "simple", "face-tracking", "random"),
                         [](const ::testing::TestParamInfo<const char*>& param_info) {
                           std::string name = param_info.param;
                           for (char& c : name) {
                             if (c == '-') c = '_';
                           }
                           return name;
                         });

// A head file describing the default character bakes the golden track exactly.
TEST(Cli, AHeadFileDescribesTheCharacter) {
  const TempDir dir;
  dir.Write("head.json",
            R"({"format":"gazebake-head","version":1,"head_pivot":[0,1.52,0],)"
            R"("left_eye":[0.032,1.6,0.07],"right_eye":[-0.032,1.6,0.07],"body_forward":[0,0,1]})");
  const auto result =
      RunCli({"bake", "--model", "paper", "--viewer", kWalk, "--head", dir.Path("head.json"),
              "--seed", "7", "--duration", "10", "--fps", "24", "--out", dir.Path("t.json")});
  ASSERT_EQ(result.exit_code, 0) << result.err;
  EXPECT_TRUE(ReadFile(dir.Path("t.json")) ==
              ReadFile(SourcePath("tests/golden/walkaround_seed7_10s_24fps.json")));
  dir.Write("bad.json", R"({"format":"gazebake-head","version":1,"head_pivot":[0,1.52,0],)"
                        R"("left_eye":[0,1.6,0.07],"right_eye":[0,1.6,0.07]})");
  const auto bad = RunCli(
      {"bake", "--viewer", kWalk, "--head", dir.Path("bad.json"), "--out", dir.Path("u.json")});
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("bad.json: right_eye: at the same place as left_eye"), std::string::npos)
      << bad.err;
  EXPECT_FALSE(std::filesystem::exists(dir.Path("u.json")));
}

TEST(Cli, ModelShowPrintsAnEditableModelFile) {
  for (const std::string& name : PresetNames()) {
    const auto result = RunCli({"model", "show", name});
    ASSERT_EQ(result.exit_code, 0) << result.err;
    const auto parsed = io::ParseModelJson(result.out, "stdout");
    ASSERT_TRUE(parsed.ok()) << parsed.status().message();
    EXPECT_EQ(parsed.value().name, name);
  }
  const auto unknown = RunCli({"model", "show", "nope"});
  EXPECT_EQ(unknown.exit_code, 2);
  EXPECT_NE(unknown.err.find("unknown model preset 'nope'"), std::string::npos);
}

TEST(Cli, AModelFileBakes) {
  const TempDir dir;
  dir.Write("mine.json", RunCli({"model", "show", "simple"}).out);
  const auto result = RunCli(
      {"bake", "--viewer", kWalk, "--model", dir.Path("mine.json"), "--out", dir.Path("t.json")});
  ASSERT_EQ(result.exit_code, 0) << result.err;
  EXPECT_EQ(nlohmann::json::parse(ReadFile(dir.Path("t.json")))["model"], "simple");
}

struct BadRun {
  std::string name;
  std::vector<std::string> args;  // "{dir}" is replaced by the test's folder
  std::string expected;           // in stderr
};

// gtest prints a parameter's bytes unless told how to name it.
void PrintTo(const BadRun& run, std::ostream* os) { *os << run.name; }

class CliBadInput : public ::testing::TestWithParam<BadRun> {};

TEST_P(CliBadInput, ExitsWithTwoSaysWhyAndWritesNothing) {
  const TempDir dir;
  dir.Write("bad_header.csv", "time,x\n0,0\n");
  dir.Write("backwards.csv",
            "t,px,py,pz,qx,qy,qz,qw\n0,0,1.6,1,0,0,0,1\n1,0,1.6,1,0,0,0,1\n0.5,0,1.6,1,0,0,0,1\n");
  dir.Write("nan.csv", "t,px,py,pz,qx,qy,qz,qw\n0,0,1.6,1,0,0,0,1\nnan,0,1.6,1,0,0,0,1\n");
  dir.Write("zero_q.csv", "t,px,py,pz,qx,qy,qz,qw\n0,0,1.6,1,0,0,0,1\n1,0,1.6,1,0,0,0,0\n");
  dir.Write("bad_row.json",
            io::ModelToJson(PaperModel())
                .replace(io::ModelToJson(PaperModel()).find("\"PUP\": 0.1,"), 11, "\"PUP\": 0.5,"));
  const std::vector<std::string> args = testing::InDir(GetParam().args, dir);
  const size_t files_before = testing::CountFiles(dir.Path(""));

  const auto result = RunCli(args);
  EXPECT_EQ(result.exit_code, 2) << result.err;
  EXPECT_NE(result.err.find(GetParam().expected), std::string::npos)
      << "stderr: " << result.err << "\nwanted: " << GetParam().expected;
  EXPECT_FALSE(std::filesystem::exists(dir.Path("out.json")));
  const size_t files_after = testing::CountFiles(dir.Path(""));
  EXPECT_EQ(files_after, files_before) << "a failed run left a file behind";
}

INSTANTIATE_TEST_SUITE_P(
    Cli, CliBadInput,
    ::testing::Values(
        BadRun{"MissingViewer",
               {"bake", "--viewer", "{dir}/none.csv", "--out", "{dir}/out.json"},
               "none.csv: cannot open"},
        BadRun{"BadHeader",
               {"bake", "--viewer", "{dir}/bad_header.csv", "--out", "{dir}/out.json"},
               "bad_header.csv:1: expected the header t,px,py,pz,qx,qy,qz,qw"},
        BadRun{"NonIncreasingTime",
               {"bake", "--viewer", "{dir}/backwards.csv", "--out", "{dir}/out.json"},
               "backwards.csv:4: time 0.5"},
        BadRun{"NanTime",
               {"bake", "--viewer", "{dir}/nan.csv", "--out", "{dir}/out.json"},
               "nan.csv:3: time is not finite"},
        BadRun{"ZeroQuaternion",
               {"bake", "--viewer", "{dir}/zero_q.csv", "--out", "{dir}/out.json"},
               "zero_q.csv:3: rotation is a zero quaternion"},
        BadRun{"UnknownModel",
               {"bake", "--viewer", kWalk, "--model", "wise", "--out", "{dir}/out.json"},
               "unknown model 'wise'"},
        BadRun{
            "InvalidModelFile",
            {"bake", "--viewer", kWalk, "--model", "{dir}/bad_row.json", "--out", "{dir}/out.json"},
            "bad_row.json: sequence.transitions.PUP: row sums to"},
        BadRun{"OutputDirectoryMissing",
               {"bake", "--viewer", kWalk, "--out", "{dir}/no/such/dir/out.json"},
               "does not exist"},
        BadRun{"WrongOutputExtension",
               {"bake", "--viewer", kWalk, "--out", "{dir}/out.txt"},
               "the output must be a track (.json)"},
        BadRun{"DurationPastTheEnd",
               {"bake", "--viewer", kWalk, "--duration", "100", "--out", "{dir}/out.json"},
               "after the viewer trajectory ends"},
        BadRun{
            "BadFps", {"bake", "--viewer", kWalk, "--fps", "0", "--out", "{dir}/out.json"}, "fps"},
        BadRun{"MissingOut", {"bake", "--viewer", kWalk}, "--out is required"},
        BadRun{"NoSubcommand", {}, "no command given"},
        BadRun{"NotANumber",
               {"bake", "--viewer", kWalk, "--seed", "abc", "--out", "{dir}/out.json"},
               "--seed"}),
    [](const ::testing::TestParamInfo<BadRun>& param_info) { return param_info.param.name; });

TEST(Cli, AFailedRunLeavesAnExistingOutputUnchanged) {
  const TempDir dir;
  dir.Write("out.json", "precious");
  const auto result =
      RunCli({"bake", "--viewer", kWalk, "--model", "nope", "--out", dir.Path("out.json")});
  EXPECT_EQ(result.exit_code, 2);
  EXPECT_EQ(ReadFile(dir.Path("out.json")), "precious");
}

TEST(Cli, RefusesToOverwriteTheViewerFile) {
  const TempDir dir;
  const std::string viewer = ReadFile(kWalk);
  dir.Write("walk.json", viewer);
  const auto result =
      RunCli({"bake", "--viewer", dir.Path("walk.json"), "--out", dir.Path("walk.json")});
  EXPECT_EQ(result.exit_code, 2);
  EXPECT_NE(result.err.find("is an input of this run"), std::string::npos) << result.err;
  EXPECT_EQ(ReadFile(dir.Path("walk.json")), viewer);
}

// A disk that fills up while a track streams to it (a 2 MB tmpfs, mounted by
// the test: it needs root, as CI has, and fails rather than skips without):
// a clear error, exit 2, an existing output unchanged and no space left taken.
TEST(Cli, ADiskThatFillsUpMidBakeLeavesNothingBehind) {
  // Outputs written as the bake runs, their parts in scratch files: a track,
  // a GLB and a VRM Animation with every key (several megabytes each).
  struct Case {
    const char* file;
    std::vector<std::string> args;
  };
  const std::string demo = testing::SourcePath("examples/character/demo_head.glb");
  const std::vector<Case> cases = {
      {"take.json", {"--fps", "250"}},
      {"take.glb", {"--fps", "1000", "--keys", "all", "--character", demo}},
      {"take.vrma", {"--fps", "1000", "--keys", "all", "--character", demo}}};
  for (const Case& c : cases) {
    const TempDir dir;
    const std::string disk = dir.Path("disk");
    std::filesystem::create_directory(disk);
    ASSERT_EQ(testing::RunShell("mount -t tmpfs -o size=2m tmpfs '" + disk + "' 2>&1").exit_code, 0)
        << "needs root to mount a small tmpfs";
    const std::string out = disk + "/" + c.file;
    { std::ofstream(out) << "precious"; }
    std::vector<std::string> args = {"bake", "--viewer", kWalk, "--out", out};
    args.insert(args.end(), c.args.begin(), c.args.end());
    const auto result = RunCli(args);
    const std::string left = testing::RunShell("ls -A '" + disk + "'").out;
    const std::string used = testing::RunShell("df --output=used -B1 '" + disk + "' | tail -1").out;
    const std::string kept = ReadFile(out);
    testing::RunShell("umount '" + disk + "'");
    EXPECT_EQ(result.exit_code, 2) << c.file;
    EXPECT_NE(result.err.find("No space left on device"), std::string::npos) << result.err;
    EXPECT_NE(result.err.find(out), std::string::npos) << result.err;
    EXPECT_EQ(left, std::string(c.file) + "\n");
    EXPECT_EQ(kept, "precious") << c.file;
    EXPECT_LT(std::stoll(used), 64 * 1024) << c.file << ": scratch files left their space taken";
  }
}

}  // namespace
}  // namespace gazebake

namespace gazebake {
namespace {

// An input within the limits may still need more memory than the process is
// allowed: under address-space caps from 25 to 250 MB (the binary and its
// libraries, cairo's and libsndfile's codecs among them, map 21 MB before
// main runs: below that the loader refuses it), `stats` and `preview`
// of a 180,000-frame track (27 MB) end with exit 2 and one line naming the
// track (or, for cairo drawing the preview, the picture), or succeed; never an
// abort (exit 134, as before the memory reserve: the unwinding itself
// allocated in nlohmann's destructor).
TEST(Cli, OutOfMemoryIsOneLineNamingTheInputNeverAnAbort) {
  if (testing::BuiltWithAddressSanitizer()) GTEST_SKIP() << "no address-space limit under ASan";
  const testing::TempDir dir;
  dir.Write("still.csv", "t,px,py,pz,qx,qy,qz,qw\n0,0,1.65,1.2,0,0,0,1\n600,0,1.65,1.2,0,0,0,1\n");
  const std::string track = dir.Path("big.json");
  ASSERT_EQ(testing::RunCli({"bake", "--viewer", dir.Path("still.csv"), "--model", "paper", "--fps",
                             "300", "--out", track})
                .exit_code,
            0);
  size_t refused = 0;
  for (const char* cap_kb : {"25000", "30000", "40000", "60000", "100000", "250000"}) {
    for (const std::vector<std::string>& command :
         {std::vector<std::string>{"stats", track},
          std::vector<std::string>{"preview", track, "-o", dir.Path("p.svg")}}) {
      std::vector<std::string> args = {
          "-c", std::string("ulimit -v ") + cap_kb + " && exec \"$0\" \"$@\"", GAZEBAKE_CLI};
      args.insert(args.end(), command.begin(), command.end());
      const testing::CliResult result = testing::RunProgram("/bin/sh", args);
      ASSERT_TRUE(result.exit_code == 0 || result.exit_code == 2)
          << command[0] << " under " << cap_kb << " kB: exit " << result.exit_code << "\n"
          << result.err;
      if (result.exit_code == 0) {
        std::filesystem::remove(dir.Path("p.svg"));  // a refused run must not make one
        continue;
      }
      ++refused;
      EXPECT_FALSE(std::filesystem::exists(dir.Path("p.svg")));
      const std::string drawing =
          "gazebake: error: " + dir.Path("p.svg") + ": drawing failed (out of memory)\n";
      if (command[0] == "preview" && result.err == drawing) continue;
      EXPECT_EQ(result.err, "gazebake: error: out of memory working on " + track +
                                " (see docs/development.md, \"Limits\")\n")
          << command[0] << " under " << cap_kb << " kB";
    }
  }
  EXPECT_GE(refused, 6u);  // the smaller caps are too small for either command
}

}  // namespace
}  // namespace gazebake
