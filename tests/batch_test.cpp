// `gazebake batch`, `rerun` and `merge-manifests`, run as a user would.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "gazebake/variation.h"
#include "gazebake_io/batch_job.h"
#include "gazebake_io/model_io.h"
#include "gazebake_io/progress_line.h"
#include "test_support.h"

namespace gazebake {
namespace {

using testing::ReadFile;
using testing::RunCli;
using testing::SourcePath;
using testing::TempDir;

const std::string kWalk = SourcePath("examples/walkaround.json");
const std::string kDemo = SourcePath("examples/character/demo_head.glb");

std::vector<std::string> BatchArgs(const TempDir& dir, const std::string& folder,
                                   std::vector<std::string> extra) {
  std::filesystem::create_directories(dir.Path(folder));
  std::vector<std::string> args = {"batch",
                                   "--viewer",
                                   kWalk,
                                   "--duration",
                                   "8",
                                   "--seeds",
                                   "3-9",
                                   "--out",
                                   dir.Path(folder + "/take_{seed}.json"),
                                   "--manifest",
                                   dir.Path(folder + "/manifest.json")};
  args.insert(args.end(), extra.begin(), extra.end());
  return args;
}

std::map<std::string, std::string> FilesIn(const std::string& folder) {
  std::map<std::string, std::string> files;
  for (const auto& entry : std::filesystem::directory_iterator(folder)) {
    files[entry.path().filename().string()] = ReadFile(entry.path().string());
  }
  return files;
}

// The manifest records output paths, which name the folder: compare without them.
std::string ManifestWithout(const std::string& text, const std::string& folder) {
  std::string out = text;
  for (size_t at = out.find(folder); at != std::string::npos; at = out.find(folder, at)) {
    out.replace(at, folder.size(), "<dir>");
  }
  return out;
}

TEST(BatchProgress, TheLineGivesCountRateAndTimeLeft) {
  EXPECT_EQ(io::ProgressLine(0, 1000, 0.0), "[                        ] 0/1000 variants");
  EXPECT_EQ(io::ProgressLine(250, 1000, 5.0),
            "[######                  ] 250/1000 variants  50.0/s  ETA 0:15");
  EXPECT_EQ(io::ProgressLine(3, 7200, 2.0),
            "[                        ] 3/7200 variants  1.50/s  ETA 1:19:58");
  EXPECT_EQ(io::ProgressLine(40, 40, 0.5),
            "[########################] 40/40 variants  80.0/s  done in 0:01");
}

// On a terminal (a pseudo-terminal from util-linux `script`) the batch draws
// its progress line; with --quiet, or when stderr is not a terminal (a log, a
// farm's capture), it does not.
TEST(BatchProgress, DrawnOnATerminalOnlyAndNotWithQuiet) {
  const TempDir dir;
  const std::string batch = "'" + std::string(GAZEBAKE_CLI) + "' batch --viewer '" + kWalk +
                            "' --duration 2 --seeds 1-6 --out '" + dir.Path("t_{seed}.json") + "'";
  const testing::CliResult shown = testing::RunShell("script -qec \"" + batch + "\" /dev/null");
  EXPECT_EQ(shown.exit_code, 0) << shown.out;
  EXPECT_NE(shown.out.find("] 6/6 variants"), std::string::npos) << shown.out;
  EXPECT_NE(shown.out.find("done in"), std::string::npos) << shown.out;
  const testing::CliResult quiet =
      testing::RunShell("script -qec \"" + batch + " --quiet\" /dev/null");
  EXPECT_EQ(quiet.exit_code, 0) << quiet.out;
  EXPECT_EQ(quiet.out.find("] 6/6"), std::string::npos) << quiet.out;
  EXPECT_NE(quiet.out.find("wrote 6 variants"), std::string::npos) << quiet.out;
  const testing::CliResult logged = RunCli({"batch", "--viewer", kWalk, "--duration", "2",
                                            "--seeds", "1-6", "--out", dir.Path("u_{seed}.json")});
  EXPECT_EQ(logged.exit_code, 0);
  EXPECT_EQ(logged.err, "");
}

TEST(Batch, ThreadCountDoesNotChangeAByte) {
  const TempDir dir;
  for (const char* jobs : {"1", "2", "3"}) {
    const auto result = RunCli(BatchArgs(dir, std::string("jobs") + jobs, {"--jobs", jobs}));
    ASSERT_EQ(result.exit_code, 0) << result.err;
  }
  const auto one = FilesIn(dir.Path("jobs1"));
  ASSERT_EQ(one.size(), 8u);  // 7 variants and the manifest
  for (const char* other : {"jobs2", "jobs3"}) {
    const auto files = FilesIn(dir.Path(other));
    ASSERT_EQ(files.size(), one.size());
    for (const auto& [name, bytes] : one) {
      if (name == "manifest.json") {
        EXPECT_EQ(ManifestWithout(files.at(name), dir.Path(other)),
                  ManifestWithout(bytes, dir.Path("jobs1")));
      } else {
        EXPECT_TRUE(files.at(name) == bytes) << other << "/" << name;
      }
    }
  }
  // Each variant is the single bake of its seed.
  const auto single = RunCli({"bake", "--viewer", kWalk, "--duration", "8", "--seed", "5", "--out",
                              dir.Path("single.json")});
  ASSERT_EQ(single.exit_code, 0) << single.err;
  EXPECT_TRUE(ReadFile(dir.Path("single.json")) == one.at("take_5.json"));
}

TEST(Batch, ShardsCombineIntoTheWholeBatch) {
  const TempDir dir;
  ASSERT_EQ(RunCli(BatchArgs(dir, "whole", {"--jobs", "2"})).exit_code, 0);
  std::vector<std::string> manifests;
  for (const char* shard : {"1/3", "2/3", "3/3"}) {
    std::vector<std::string> args = BatchArgs(dir, "shards", {"--shard", shard, "--jobs", "1"});
    const std::string manifest = dir.Path(std::string("shard") + shard[0] + ".json");
    *(std::find(args.begin(), args.end(), "--manifest") + 1) = manifest;
    const auto result = RunCli(args);
    ASSERT_EQ(result.exit_code, 0) << result.err;
    manifests.push_back(manifest);
  }
  std::vector<std::string> merge = {"merge-manifests", "--out", dir.Path("shards/manifest.json")};
  merge.insert(merge.end(), manifests.begin(), manifests.end());
  const auto merged = RunCli(merge);
  ASSERT_EQ(merged.exit_code, 0) << merged.err;
  const auto whole = FilesIn(dir.Path("whole"));
  const auto shards = FilesIn(dir.Path("shards"));
  ASSERT_EQ(whole.size(), shards.size());
  for (const auto& [name, bytes] : whole) {
    if (name == "manifest.json") {
      EXPECT_EQ(ManifestWithout(shards.at(name), dir.Path("shards")),
                ManifestWithout(bytes, dir.Path("whole")));
    } else {
      EXPECT_TRUE(shards.at(name) == bytes) << name;
    }
  }
  // A missing shard is an error.
  const auto partial =
      RunCli({"merge-manifests", "--out", dir.Path("partial.json"), manifests[0], manifests[2]});
  EXPECT_EQ(partial.exit_code, 2);
  EXPECT_NE(partial.err.find("shards missing: 2 of 3"), std::string::npos) << partial.err;
  EXPECT_FALSE(std::filesystem::exists(dir.Path("partial.json")));
}

TEST(Batch, RerunningOneVariantFromTheManifestReproducesIt) {
  const TempDir dir;
  ASSERT_EQ(RunCli(BatchArgs(dir, "first", {"--vary"})).exit_code, 0);
  std::filesystem::create_directories(dir.Path("again"));
  const auto rerun = RunCli({"rerun", dir.Path("first/manifest.json"), "--seeds", "6", "--out",
                             dir.Path("again/take_{seed}.json")});
  ASSERT_EQ(rerun.exit_code, 0) << rerun.err;
  EXPECT_TRUE(ReadFile(dir.Path("again/take_6.json")) == ReadFile(dir.Path("first/take_6.json")));
  EXPECT_FALSE(std::filesystem::exists(dir.Path("again/take_5.json")));
  // The manifest names each file's hash, so a copy can be checked against it.
  const auto manifest = nlohmann::json::parse(ReadFile(dir.Path("first/manifest.json")));
  EXPECT_EQ(manifest["variants"][3]["seed"], 6);
  EXPECT_EQ(manifest["variants"][3]["output_hash"].get<std::string>().size(), 16u);
}

TEST(Batch, VariationMakesVariantsDifferInCharacter) {
  const ModelVariation a = DrawVariation(1, VariationSpread{});
  const ModelVariation b = DrawVariation(2, VariationSpread{});
  const ModelVariation again = DrawVariation(1, VariationSpread{});
  EXPECT_EQ(a.duration_scale, again.duration_scale);
  EXPECT_NE(a.duration_scale, b.duration_scale);
  EXPECT_NE(a.eye_preference, b.eye_preference);
  const GazeModel varied = ApplyVariation(PaperModel(), a);
  EXPECT_TRUE(ValidateModel(varied).ok()) << ValidateModel(varied).message();
  EXPECT_DOUBLE_EQ(
      std::get<MarkovSequence>(varied.sequence).durations[0].mean_s,
      std::get<MarkovSequence>(PaperModel().sequence).durations[0].mean_s * a.duration_scale);
  EXPECT_DOUBLE_EQ(varied.blinks.interval_mean_s, 3.5 * a.blink_interval_scale);
  // A larger eye preference makes steps to the eyes likelier, from every region.
  ModelVariation eyes;
  eyes.eye_preference = 2.0;
  const GazeModel eyes_model = ApplyVariation(PaperModel(), eyes);
  for (int row = 0; row < kRegionCount; ++row) {
    EXPECT_GT(
        std::get<MarkovSequence>(eyes_model.sequence).transitions[row][RegionIndex(Region::kPLE)],
        std::get<MarkovSequence>(PaperModel().sequence)
            .transitions[row][RegionIndex(Region::kPLE)]);
  }
  // Factors spread as documented: exp(N(0, 0.2)) for durations.
  double sum_log = 0.0, sum_log2 = 0.0;
  for (uint64_t seed = 0; seed < 4000; ++seed) {
    const double l = std::log(DrawVariation(seed, VariationSpread{}).duration_scale);
    sum_log += l;
    sum_log2 += l * l;
  }
  EXPECT_NEAR(sum_log / 4000, 0.0, 4 * 0.2 / std::sqrt(4000.0));
  EXPECT_NEAR(std::sqrt(sum_log2 / 4000), 0.2, 0.01);
}

TEST(Batch, SingleFileHoldsEveryVariantAsANamedAnimation) {
  const TempDir dir;
  const auto result =
      RunCli({"batch", "--viewer", kWalk, "--duration", "5", "--character", kDemo, "--seeds",
              "1,4,9", "--single-file", dir.Path("takes.glb"), "--manifest", dir.Path("m.json")});
  ASSERT_EQ(result.exit_code, 0) << result.err;
  const auto character = io::LoadGltfCharacter(dir.Path("takes.glb"));
  ASSERT_TRUE(character.ok()) << character.status().message();
  EXPECT_EQ(character.value().animation_names,
            (std::vector<std::string>{"gaze_1", "gaze_4", "gaze_9"}));
  // Every variant names the one file and its hash (computed once for all).
  const auto manifest = nlohmann::json::parse(ReadFile(dir.Path("m.json")));
  ASSERT_EQ(manifest["variants"].size(), 3u);
  for (const auto& variant : manifest["variants"]) {
    EXPECT_EQ(variant["output"], dir.Path("takes.glb"));
    EXPECT_EQ(variant["output_hash"], io::Fnv1aHex(ReadFile(dir.Path("takes.glb"))));
  }
}

struct BadBatch {
  std::string name;
  std::vector<std::string> args;
  std::string expected;
};
void PrintTo(const BadBatch& run, std::ostream* os) { *os << run.name; }
class BatchBadInput : public ::testing::TestWithParam<BadBatch> {};

TEST_P(BatchBadInput, ExitsWithTwoSaysWhyAndLeavesNothing) {
  const TempDir dir;
  std::filesystem::create_directories(dir.Path("s0"));
  std::filesystem::create_directory_symlink("/sys/kernel",
                                            dir.Path("s1"));  // not writable, even for root
  const std::vector<std::string> args = testing::InDir(GetParam().args, dir);
  const auto result = RunCli(args);
  EXPECT_EQ(result.exit_code, 2) << result.err;
  EXPECT_NE(result.err.find(GetParam().expected), std::string::npos)
      << "stderr: " << result.err << "\nwanted: " << GetParam().expected;
  EXPECT_EQ(testing::CountFiles(dir.Path("")), 0u) << "a failed batch left files behind";
}

const std::vector<std::string> kBase = {"batch", "--viewer", kWalk, "--duration", "3"};
std::vector<std::string> With(std::vector<std::string> extra) {
  std::vector<std::string> args = kBase;
  args.insert(args.end(), extra.begin(), extra.end());
  return args;
}

INSTANTIATE_TEST_SUITE_P(
    Batch, BatchBadInput,
    ::testing::Values(
        BadBatch{"EmptySeeds", With({"--seeds", "", "--out", "{dir}/t_{seed}.json"}), "--seeds"},
        BadBatch{"ReversedRange", With({"--seeds", "9-3", "--out", "{dir}/t_{seed}.json"}),
                 "the range is reversed"},
        BadBatch{"BadSeed", With({"--seeds", "1,x", "--out", "{dir}/t_{seed}.json"}),
                 "'x' is not a whole number"},
        BadBatch{"DuplicateSeed", With({"--seeds", "1,2,1", "--out", "{dir}/t_{seed}.json"}),
                 "seed 1 is listed twice"},
        BadBatch{"ShardZero",
                 With({"--seeds", "1-3", "--shard", "0/3", "--out", "{dir}/t_{seed}.json"}),
                 "--shard '0/3'"},
        BadBatch{"ShardPastCount",
                 With({"--seeds", "1-3", "--shard", "4/3", "--out", "{dir}/t_{seed}.json"}),
                 "expected K/N"},
        BadBatch{"ShardText",
                 With({"--seeds", "1-3", "--shard", "a/b", "--out", "{dir}/t_{seed}.json"}),
                 "expected K/N"},
        BadBatch{"PatternWithoutSeed", With({"--seeds", "1-3", "--out", "{dir}/t.json"}),
                 "need {seed} in the pattern"},
        BadBatch{"MissingDirectory", With({"--seeds", "1-3", "--out", "{dir}/none/t_{seed}.json"}),
                 "does not exist"},
        BadBatch{"UnwritableDirectory",
                 With({"--seeds", "0-1", "--jobs", "1", "--out", "{dir}/s{seed}/t.json"}),
                 "cannot create a file"},
        BadBatch{"SingleFileAndPattern",
                 With({"--seeds", "1-3", "--single-file", "{dir}/a.glb", "--out",
                       "{dir}/t_{seed}.json"}),
                 "--single-file writes one file"}),
    [](const ::testing::TestParamInfo<BadBatch>& param_info) { return param_info.param.name; });

// The same bakes from a build by another compiler (tools/test.sh builds one with
// Clang and passes it as GAZEBAKE_REFERENCE_CLI): byte-identical files.
TEST(Batch, AnotherCompilersBuildGivesTheSameBytes) {
  const std::string reference = GAZEBAKE_REFERENCE_CLI;
  if (reference.empty()) GTEST_SKIP() << "configure with -DGAZEBAKE_REFERENCE_CLI=<other gazebake>";
  const TempDir dir;
  struct Case {
    std::vector<std::string> args;
    std::string out;
  };
  const std::vector<Case> cases = {
      {{"bake", "--viewer", kWalk, "--seed", "11"}, "paper.json"},
      {{"bake", "--viewer", kWalk, "--seed", "12", "--model", "random"}, "random.json"},
      {{"bake", "--viewer", SourcePath("examples/hmd_session/user1_session.csv"), "--seed", "13",
        "--duration", "60"},
       "session.json"},
      {{"bake", "--viewer", kWalk, "--seed", "14", "--character", kDemo}, "demo.glb"},
  };
  for (const Case& c : cases) {
    std::vector<std::string> ours = c.args;
    ours.insert(ours.end(), {"--out", dir.Path("ours_" + c.out)});
    ASSERT_EQ(RunCli(ours).exit_code, 0);
    std::vector<std::string> theirs = c.args;
    theirs.insert(theirs.end(), {"--out", dir.Path("theirs_" + c.out)});
    const std::string command = [&] {
      std::string line = "'" + reference + "'";
      for (const std::string& arg : theirs) line += " '" + arg + "'";
      return line + " > /dev/null";
    }();
    ASSERT_EQ(std::system(command.c_str()), 0) << command;
    EXPECT_TRUE(ReadFile(dir.Path("ours_" + c.out)) == ReadFile(dir.Path("theirs_" + c.out)))
        << c.out;
  }
}

}  // namespace
}  // namespace gazebake
