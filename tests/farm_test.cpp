// A batch on a real scheduler: the Slurm job-array recipe
// (tools/farm/slurm-batch.sh) on a one-node cluster this test starts
// (tools/farm/local-slurm.sh: munged, slurmctld, slurmd), against the same
// batch on one machine. Needs root and Debian's slurm-wlm and munge
// (tools/install-deps.sh --test); without them the test fails, it never skips.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "test_support.h"

namespace gazebake {
namespace {

using testing::ReadFile;
using testing::RunShell;
using testing::SourcePath;
using testing::TempDir;

std::string Quoted(const std::string& text) { return "'" + text + "'"; }

// Starts the cluster on construction, stops it however the test ends.
class LocalSlurm {
 public:
  explicit LocalSlurm(const std::string& dir) : dir_(dir) {
    const testing::CliResult started =
        RunShell(Quoted(SourcePath("tools/farm/local-slurm.sh")) + " start " + Quoted(dir_));
    ok_ = started.exit_code == 0;
    log_ = started.out;
  }
  ~LocalSlurm() {
    RunShell(Quoted(SourcePath("tools/farm/local-slurm.sh")) + " stop " + Quoted(dir_));
  }
  bool ok() const { return ok_; }
  const std::string& log() const { return log_; }
  std::string Conf() const { return dir_ + "/slurm.conf"; }

 private:
  std::string dir_;
  bool ok_ = false;
  std::string log_;
};

TEST(Farm, SlurmJobArrayOfShardsGivesTheBytesOfOneMachine) {
  const TempDir dir;
  const LocalSlurm slurm(dir.Path("slurm"));
  ASSERT_TRUE(slurm.ok()) << slurm.log();
  std::filesystem::create_directories(dir.Path("farm/takes"));
  std::filesystem::create_directories(dir.Path("one/takes"));
  // Eleven GLB variants in three shards of 4, 4 and 3 (--vary: the model
  // differs per variant too).
  const std::string batch_args =
      " batch --viewer " + Quoted(SourcePath("examples/walkaround.json")) + " --character " +
      Quoted(SourcePath("examples/character/demo_head.glb")) +
      " --duration 5 --fps 30 --vary --seeds 20-30 --out 'takes/take_{seed}.glb'";
  const testing::CliResult farm =
      RunShell("cd " + Quoted(dir.Path("farm")) + " && SLURM_CONF=" + Quoted(slurm.Conf()) + " " +
               Quoted(SourcePath("tools/farm/slurm-batch.sh")) +
               " --shards 3 --manifest m.json --wait -- " + Quoted(GAZEBAKE_CLI) + batch_args);
  ASSERT_EQ(farm.exit_code, 0) << farm.out << ReadFile(dir.Path("farm/m.merge.log"));
  EXPECT_NE(farm.out.find("array job"), std::string::npos) << farm.out;
  const testing::CliResult one = RunShell("cd " + Quoted(dir.Path("one")) + " && " +
                                          Quoted(GAZEBAKE_CLI) + batch_args + " --manifest m.json");
  ASSERT_EQ(one.exit_code, 0) << one.out;

  // Each array task baked its shard.
  for (int k = 1; k <= 3; ++k) {
    const nlohmann::json shard =
        nlohmann::json::parse(ReadFile(dir.Path("farm/m.shard-" + std::to_string(k) + ".json")));
    EXPECT_EQ(shard["shard"], (nlohmann::json{{"index", k}, {"count", 3}}));
    EXPECT_EQ(shard["variants"].size(), k < 3 ? 4u : 3u);
  }
  EXPECT_EQ(testing::CountFiles(dir.Path("farm/takes")), 11u);
  EXPECT_EQ(ReadFile(dir.Path("farm/m.json")), ReadFile(dir.Path("one/m.json")));
  for (int seed = 20; seed <= 30; ++seed) {
    const std::string name = "takes/take_" + std::to_string(seed) + ".glb";
    EXPECT_EQ(ReadFile(dir.Path("farm/" + name)), ReadFile(dir.Path("one/" + name))) << name;
  }
}

TEST(Farm, TheRecipeRefusesWhatItSetsItself) {
  for (const char* extra : {" --shard 1/2", " --manifest x.json"}) {
    const testing::CliResult run =
        RunShell(Quoted(SourcePath("tools/farm/slurm-batch.sh")) +
                 " --shards 2 --manifest m.json -- gazebake batch --seeds 1-2" + extra);
    EXPECT_EQ(run.exit_code, 2) << run.out;
    EXPECT_NE(run.out.find("the recipe sets"), std::string::npos) << run.out;
  }
  const testing::CliResult no_shards = RunShell(Quoted(SourcePath("tools/farm/slurm-batch.sh")) +
                                                " --manifest m.json -- gazebake batch");
  EXPECT_EQ(no_shards.exit_code, 2);
  EXPECT_NE(no_shards.out.find("usage"), std::string::npos) << no_shards.out;
}

}  // namespace
}  // namespace gazebake
