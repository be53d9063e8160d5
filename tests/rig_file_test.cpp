// Rig files add to detection (version 2): the parts they name replace the
// detected ones and everything else stays as detected, each part saying where
// it came from; version 1 files replace detection, as they always have.
// Tested on a VRM 0.x avatar we did not make (VRM Add-on for Blender's test
// armature, tests/data/third_party) and on the demo head.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "test_support.h"

namespace gazebake {
namespace {

using testing::ReadFile;
using testing::RunCli;
using testing::SourcePath;
using testing::TempDir;

const std::string kVrm0 = SourcePath("tests/data/third_party/basic_armature_vrm0.vrm");
const std::string kDemo = SourcePath("examples/character/demo_head.glb");
const std::string kWalk = SourcePath("examples/walkaround.json");

std::string Inspect(const std::string& character, const std::string& rig) {
  const testing::CliResult run = RunCli({"inspect", character, "--rig", rig});
  EXPECT_EQ(run.exit_code, 0) << run.err;
  return run.out;
}

// The line of an inspect report that starts with `prefix` (after its indent).
std::string Line(const std::string& report, const std::string& prefix) {
  const size_t at = report.find("  " + prefix);
  if (at == std::string::npos) return "";
  return report.substr(at + 2, report.find('\n', at) - at - 2);
}

TEST(RigFile, Version2OnAVrm0AvatarKeepsItsFacingNeckAndTorso) {
  const TempDir dir;
  dir.Write("rig.json", R"({"format": "gazebake-rig", "version": 2,
                             "left_eye": {"node": "eye.L"}, "right_eye": {"node": "eye.R"}})");
  const std::string report = Inspect(kVrm0, dir.Path("rig.json"));
  EXPECT_NE(Line(report, "left eye:").find("[rig file "), std::string::npos) << report;
  EXPECT_NE(Line(report, "head:").find("[VRM 0.x humanoid]"), std::string::npos) << report;
  EXPECT_NE(Line(report, "neck:").find("[VRM 0.x humanoid]"), std::string::npos) << report;
  EXPECT_NE(Line(report, "torso:").find("[VRM 0.x humanoid]"), std::string::npos) << report;
  EXPECT_NE(Line(report, "body forward:").find("-1) [VRM 0.x (faces -Z)]"), std::string::npos)
      << report;

  // Naming the nodes detection found changes nothing: the bake is the
  // detected rig's, byte for byte.
  const std::string detected = dir.Path("detected.json");
  const std::string with_file = dir.Path("with_file.json");
  for (const auto& [out, rig] :
       {std::pair{detected, std::string()}, std::pair{with_file, dir.Path("rig.json")}}) {
    std::vector<std::string> args = {"bake",    "--viewer", kWalk, "--character", kVrm0, "--model",
                                     "natural", "--out",    out};
    if (!rig.empty()) args.insert(args.end(), {"--rig", rig});
    const testing::CliResult run = RunCli(args);
    ASSERT_EQ(run.exit_code, 0) << run.err;
  }
  EXPECT_TRUE(ReadFile(detected) == ReadFile(with_file));

  // Version 1 replaces detection (kept so earlier bakes rerun to the same
  // bytes): the same nodes face +Z, with no neck or torso.
  dir.Write("v1.json", R"({"format": "gazebake-rig", "version": 1, "left_eye": {"node": "eye.L"},
                           "right_eye": {"node": "eye.R"}, "head": {"node": "head"}})");
  const std::string v1 = Inspect(kVrm0, dir.Path("v1.json"));
  EXPECT_NE(Line(v1, "body forward:").find("(0, 0, 1)"), std::string::npos) << v1;
  EXPECT_EQ(Line(v1, "neck:"), "") << v1;
  // ... and says what it left out, in inspect and in every bake with it.
  const std::string dropped =
      "is of version 1, which replaces detection: it leaves out the neck node 4 'neck' [VRM 0.x "
      "humanoid], the torso node 3 'chest' [VRM 0.x humanoid], the lookAt origin a .vrma aims "
      "from [VRM 0.x firstPersonBoneOffset], the facing (0, 0, -1) [VRM 0.x (faces -Z)] (a "
      "version 2 file adds to detection";
  EXPECT_NE(v1.find(dropped), std::string::npos) << v1;
  const testing::CliResult baked =
      RunCli({"bake", "--viewer", kWalk, "--character", kVrm0, "--rig", dir.Path("v1.json"),
              "--duration", "1", "--out", dir.Path("v1.glb")});
  ASSERT_EQ(baked.exit_code, 0) << baked.err;
  EXPECT_NE(baked.err.find(dropped), std::string::npos) << baked.err;
  // A version 1 file that names the parts it can drops only what it cannot name.
  dir.Write("v1_all.json",
            R"({"format": "gazebake-rig", "version": 1, "left_eye": {"node": "eye.L"},
                               "right_eye": {"node": "eye.R"}, "head": {"node": "head"},
                               "neck": {"node": "neck"}, "torso": {"node": "chest"},
                               "body_forward": [0, 0, -1]})");
  const std::string all = Inspect(kVrm0, dir.Path("v1_all.json"));
  EXPECT_NE(all.find("replaces detection: it leaves out the lookAt origin a .vrma aims from [VRM "
                     "0.x firstPersonBoneOffset] (a version 2"),
            std::string::npos)
      << all;
}

TEST(RigFile, Version2ReplacesOnlyWhatItNames) {
  const TempDir dir;
  dir.Write("rig.json", R"({"format": "gazebake-rig", "version": 2,
                             "blink": [{"node": "Eyelids", "target": "Blink", "weight": 0.5}]})");
  const std::string report = Inspect(kDemo, dir.Path("rig.json"));
  EXPECT_NE(Line(report, "blink:").find("weight 0.5 [rig file "), std::string::npos) << report;
  EXPECT_NE(Line(report, "left eye:").find("'LeftEye'"), std::string::npos) << report;
  EXPECT_NE(Line(report, "left eye:").find("[node names]"), std::string::npos) << report;
  EXPECT_NE(Line(report, "neck:").find("[node names]"), std::string::npos) << report;
  // One blink bind, the file's: the detected one is replaced, not added to.
  EXPECT_EQ(report.find("blink:", report.find("blink:") + 1), std::string::npos) << report;
}

TEST(RigFile, Version2HeadOnTheDetectedNeckLeavesTheNeckOutWithANote) {
  const TempDir dir;
  dir.Write("rig.json", R"({"format": "gazebake-rig", "version": 2, "head": {"node": "Neck"}})");
  const std::string report = Inspect(kDemo, dir.Path("rig.json"));
  EXPECT_NE(Line(report, "head:").find("'Neck'"), std::string::npos) << report;
  EXPECT_EQ(Line(report, "neck:"), "") << report;
  EXPECT_NE(report.find("note: the detected neck (node 2 'Neck') is the rig file's head: the "
                        "neck is left out"),
            std::string::npos)
      << report;
}

// A character without eye nodes: the rig file names where the gaze starts,
// and the head carries it from there.
TEST(RigFile, AGazeOriginPlacesTheFaceOfAnEyelessHead) {
  const TempDir dir;
  std::string glb = ReadFile(kDemo);
  for (const std::string from : {"LeftEye", "RightEye"}) {
    const size_t at = glb.find("\"" + from + "\"");
    ASSERT_NE(at, std::string::npos);
    glb.replace(at + 1, from.size(), from == "LeftEye" ? "LeftOrb" : "RightOrb");  // same length
  }
  dir.Write("eyeless.glb", glb);
  dir.Write("rig.json", R"({"format": "gazebake-rig", "version": 2,
                             "gaze_origin": {"node": "Head", "offset": [0, 0.1, 0.12]}})");
  const std::string report = Inspect(dir.Path("eyeless.glb"), dir.Path("rig.json"));
  // The head's pivot is at (0, 1.52, 0), the body faces +Z.
  EXPECT_NE(
      report.find("eyes: none: the head carries the gaze, aimed from (0, 1.62, 0.12) [rig file "),
      std::string::npos)
      << report;
  const testing::CliResult run =
      RunCli({"bake", "--viewer", kWalk, "--character", dir.Path("eyeless.glb"), "--rig",
              dir.Path("rig.json"), "--out", dir.Path("out.json")});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_NE(ReadFile(dir.Path("out.json")).find("\"head_carries_gaze\": true"), std::string::npos);
  // The page draws gaze rays from eye nodes: an eyeless bake is refused by
  // name (its track views), nothing written.
  const testing::CliResult baked =
      RunCli({"bake", "--viewer", kWalk, "--character", dir.Path("eyeless.glb"), "--rig",
              dir.Path("rig.json"), "--out", dir.Path("out.glb")});
  ASSERT_EQ(baked.exit_code, 0) << baked.err;
  const testing::CliResult view =
      RunCli({"view", dir.Path("out.glb"), "--rig", dir.Path("rig.json"), "--viewer", kWalk, "-o",
              dir.Path("page.html")});
  EXPECT_EQ(view.exit_code, 2);
  EXPECT_NE(view.err.find("out.glb: has no eyes (its head carries the gaze)"), std::string::npos)
      << view.err;
  EXPECT_FALSE(std::filesystem::exists(dir.Path("page.html")));
}

}  // namespace
}  // namespace gazebake
