// A .vrma from a VRM with eye bones aims its lookAt from the VRM's own lookAt
// origin (the head + offsetFromHeadBone, or VRM 0.x's firstPersonBoneOffset),
// as VRM runtimes aim; `--vrma-aim eyes` aims from the eye bones, as gazebake
// did before, and a batch manifest from before the choice reruns so. Tested on
// a VRM we did not make: VRM Add-on for Blender's VRM 0.x test armature
// (tests/data/third_party), whose origin is 6 cm above its head bone and its
// eye bones 3.5 cm above it (2.46 cm apart).
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "test_support.h"

namespace gazebake {
namespace {

using testing::ReadFile;
using testing::RunCli;
using testing::SourcePath;
using testing::TempDir;

const std::string kVrm0 = SourcePath("tests/data/third_party/basic_armature_vrm0.vrm");
const std::string kWalk = SourcePath("examples/walkaround.json");
// The armature's head bone to its eye bones' midpoint, and to its
// firstPersonBoneOffset (Unity's axes; x and z are 0, so the same in glTF's
// and in the body's frame), read from the file.
const Vec3 kEyesFromHead(0.0, 0.035416603088378906, 0.0);
const Vec3 kOriginFromHead(0.0, 0.05999999865889549, 0.0);

std::vector<std::string> BakeArgs(const std::string& out, const std::vector<std::string>& more) {
  std::vector<std::string> args = {"bake", "--viewer",   kWalk, "--character", kVrm0, "--out",
                                   out,    "--duration", "4"};
  args.insert(args.end(), more.begin(), more.end());
  return args;
}

// A .vrma's JSON chunk.
nlohmann::json VrmaJson(const std::string& path) {
  const std::string bytes = ReadFile(path);
  EXPECT_GT(bytes.size(), 20u);
  if (bytes.size() <= 20) return nlohmann::json();
  return nlohmann::json::parse(testing::SplitGlb(bytes).json);
}

// The .vrma's lookAt node (a child of the head at the origin it aims from).
Vec3 LookAtTranslation(const nlohmann::json& vrma) {
  for (const nlohmann::json& node : vrma["nodes"]) {
    if (node.value("name", "") == "lookAt") {
      const nlohmann::json& t = node["translation"];
      return {t[0].get<double>(), t[1].get<double>(), t[2].get<double>()};
    }
  }
  ADD_FAILURE() << "the .vrma has no lookAt node";
  return Vec3::Zero();
}

TEST(LookAtOrigin, InspectShowsTheOriginAndHowFarTheEyeBonesStandFromIt) {
  const testing::CliResult run = RunCli({"inspect", kVrm0});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_NE(run.out.find("  lookAt origin: ("), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("a .vrma aims from here [VRM 0.x firstPersonBoneOffset]"),
            std::string::npos)
      << run.out;
  EXPECT_NE(run.out.find("2.46 cm from the eye bones' midpoint"), std::string::npos) << run.out;
}

TEST(LookAtOrigin, AVrmaAimsFromTheOriginAndSaysSoAndEyesAimsFromTheEyeBones) {
  const TempDir dir;
  const testing::CliResult origin = RunCli(BakeArgs(dir.Path("origin.vrma"), {}));
  ASSERT_EQ(origin.exit_code, 0) << origin.err;
  EXPECT_NE(origin.err.find("2.46 cm from the eye bones' midpoint"), std::string::npos)
      << origin.err;
  const nlohmann::json aimed = VrmaJson(dir.Path("origin.vrma"));
  EXPECT_LT((LookAtTranslation(aimed) - kOriginFromHead).norm(), 1e-6);
  EXPECT_EQ(aimed["animations"][0]["extras"]["gazebake"].value("aimed_from", ""),
            "VRM lookAt origin");

  const testing::CliResult eyes = RunCli(BakeArgs(dir.Path("eyes.vrma"), {"--vrma-aim", "eyes"}));
  ASSERT_EQ(eyes.exit_code, 0) << eyes.err;
  EXPECT_EQ(eyes.err.find("eye bones' midpoint"), std::string::npos) << eyes.err;
  const nlohmann::json from_eyes = VrmaJson(dir.Path("eyes.vrma"));
  EXPECT_LT((LookAtTranslation(from_eyes) - kEyesFromHead).norm(), 1e-6);
  EXPECT_FALSE(from_eyes["animations"][0]["extras"]["gazebake"].contains("aimed_from"));
  // The aims differ by the parallax: the lookAt's keys are not the same.
  EXPECT_NE(ReadFile(dir.Path("origin.vrma")), ReadFile(dir.Path("eyes.vrma")));
}

// Only a .vrma plays through the runtime's lookAt: a VRM or a track keys the
// eye bones, from the eyes, whatever --vrma-aim says, and prints no notice.
TEST(LookAtOrigin, OtherOutputsAimFromTheEyeBonesWhateverTheChoice) {
  const TempDir dir;
  for (const char* extension : {".vrm", ".json"}) {
    const std::string a = dir.Path(std::string("lookat") + extension);
    const std::string b = dir.Path(std::string("eyes") + extension);
    const testing::CliResult lookat = RunCli(BakeArgs(a, {"--vrma-aim", "lookat"}));
    ASSERT_EQ(lookat.exit_code, 0) << lookat.err;
    EXPECT_EQ(lookat.err.find("eye bones' midpoint"), std::string::npos) << lookat.err;
    ASSERT_EQ(RunCli(BakeArgs(b, {"--vrma-aim", "eyes"})).exit_code, 0);
    EXPECT_TRUE(ReadFile(a) == ReadFile(b)) << extension;
  }
}

// A manifest records the choice; one written before it existed has no
// `vrma_aim` and reruns from the eye bones, to the bytes it was baked to.
TEST(LookAtOrigin, AManifestFromBeforeTheChoiceRerunsFromTheEyeBones) {
  const TempDir dir;
  auto batch = [&](const std::string& name, const std::vector<std::string>& aim) {
    std::vector<std::string> args = {"batch",
                                     "--viewer",
                                     kWalk,
                                     "--character",
                                     kVrm0,
                                     "--duration",
                                     "3",
                                     "--seeds",
                                     "1-2",
                                     "--out",
                                     dir.Path(name + "_{seed}.vrma"),
                                     "--manifest",
                                     dir.Path(name + ".json")};
    args.insert(args.end(), aim.begin(), aim.end());
    const testing::CliResult run = RunCli(args);
    EXPECT_EQ(run.exit_code, 0) << run.err;
  };
  batch("eyes", {"--vrma-aim", "eyes"});
  batch("lookat", {});
  nlohmann::json eyes = nlohmann::json::parse(ReadFile(dir.Path("eyes.json")));
  nlohmann::json lookat = nlohmann::json::parse(ReadFile(dir.Path("lookat.json")));
  EXPECT_EQ(eyes["options"]["vrma_aim"], "eyes");
  EXPECT_EQ(lookat["options"]["vrma_aim"], "lookat");
  const std::string eyes_take = ReadFile(dir.Path("eyes_1.vrma"));
  const std::string lookat_take = ReadFile(dir.Path("lookat_1.vrma"));
  EXPECT_NE(eyes_take, lookat_take);

  // Both manifests as an earlier gazebake wrote them: without the field.
  for (nlohmann::json* manifest : {&eyes, &lookat}) {
    (*manifest)["options"].erase("vrma_aim");
    (*manifest)["options"]["out"] = dir.Path("old_{seed}.vrma");
    dir.Write("old.json", manifest->dump(2));
    const testing::CliResult rerun = RunCli({"rerun", dir.Path("old.json")});
    ASSERT_EQ(rerun.exit_code, 0) << rerun.err;
    EXPECT_TRUE(ReadFile(dir.Path("old_1.vrma")) == eyes_take)
        << "a manifest without vrma_aim does not rerun from the eye bones";
  }
  // A manifest of today reruns to its own bytes.
  lookat["options"]["vrma_aim"] = "lookat";
  lookat["options"]["out"] = dir.Path("again_{seed}.vrma");
  dir.Write("again.json", lookat.dump(2));
  ASSERT_EQ(RunCli({"rerun", dir.Path("again.json")}).exit_code, 0);
  EXPECT_TRUE(ReadFile(dir.Path("again_1.vrma")) == lookat_take);
}

}  // namespace
}  // namespace gazebake
