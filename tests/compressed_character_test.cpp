// Compressed characters as users have them: copies written by glTF-Transform's
// CLI (npm @gltf-transform/cli: `meshopt`, `draco`, `quantize`) of the demo
// head and of three-vrm's VRM cube (../shared/data, not ours), and the Khronos
// sample engine assimp-testmodels ships with Draco. gazebake decodes none of
// it: each bakes into its own container, a .gltf and a .vrma; the validator
// adds no issue; every byte outside the new animation is the input's; and the
// bake is the uncompressed character's, byte for byte.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>

#include "test_support.h"

namespace gazebake {
namespace {

using nlohmann::ordered_json;
using testing::ReadFile;
using testing::RunCli;
using testing::RunShell;
using testing::SourcePath;
using testing::TempDir;

const std::string kDemo = SourcePath("examples/character/demo_head.glb");
const std::string kWalk = SourcePath("examples/walkaround.json");
// The Khronos 2CylinderEngine, Draco-compressed, from Debian's assimp-testmodels.
const std::string kDracoEngine = "/usr/share/assimp/models/glTF2/draco/2CylinderEngine.gltf";

struct GlbParts {
  ordered_json json;
  std::string bin;
};

GlbParts ReadGlbParts(const std::string& path) {
  testing::GlbSplit split = testing::SplitGlb(ReadFile(path));
  return {ordered_json::parse(split.json), std::move(split.bin)};
}

// The validator's messages as "code pointer" lines (the counts line left out).
std::set<std::string> ValidatorMessages(const std::string& path, std::string* counts) {
  const std::string report = testing::Validate(path);
  std::set<std::string> messages;
  size_t start = 0;
  bool first = true;
  while (start < report.size()) {
    const size_t end = report.find('\n', start);
    const std::string line = report.substr(start, end - start);
    if (first) {
      *counts = line;
    } else if (!line.empty()) {
      // "info CODE /pointer: text": the severity, code and pointer.
      messages.insert(line.substr(0, line.find(':')));
    }
    first = false;
    start = end == std::string::npos ? report.size() : end + 1;
  }
  return messages;
}

// What the output may add to the input's validator messages: none, except
// that an object the input left unused (a buffer) may now be used.
void ExpectValidatorAddsNothing(const std::string& input, const std::string& output) {
  std::string input_counts;
  std::string output_counts;
  const std::set<std::string> before = ValidatorMessages(input, &input_counts);
  const std::set<std::string> after = ValidatorMessages(output, &output_counts);
  EXPECT_EQ(output_counts.rfind("errors=0 warnings=0", 0), 0u) << output << ": " << output_counts;
  for (const std::string& message : after) {
    EXPECT_TRUE(before.contains(message)) << output << " adds: " << message;
  }
}

// Every byte outside the new animation is the input's: the JSON with the
// animation, its accessors and buffer views taken away, and buffer 0's new
// length, equals the input's; the BIN chunk begins with the input's.
void ExpectOnlyTheAnimationAdded(const std::string& input, const std::string& output) {
  const GlbParts in = ReadGlbParts(input);
  GlbParts out = ReadGlbParts(output);
  ASSERT_TRUE(out.json.contains("animations"));
  ASSERT_EQ(out.json["animations"].size(),
            in.json.value("animations", ordered_json::array()).size() + 1);
  out.json["animations"].erase(out.json["animations"].size() - 1);
  if (out.json["animations"].empty() && !in.json.contains("animations"))
    out.json.erase("animations");
  for (const char* array : {"accessors", "bufferViews"}) {
    const size_t kept = in.json.contains(array) ? in.json[array].size() : 0;
    ASSERT_GE(out.json[array].size(), kept);
    while (out.json[array].size() > kept) out.json[array].erase(out.json[array].size() - 1);
  }
  ASSERT_FALSE(out.json["buffers"].empty());
  out.json["buffers"][0]["byteLength"] = in.json["buffers"][0]["byteLength"];
  EXPECT_EQ(out.json, in.json) << output << ": the JSON outside the animation changed";
  ASSERT_GE(out.bin.size(), in.bin.size());
  EXPECT_TRUE(out.bin.compare(0, in.bin.size(), in.bin) == 0)
      << output << ": the input's BIN bytes changed";
  EXPECT_EQ(out.json["extensionsUsed"], in.json["extensionsUsed"]);
  EXPECT_EQ(out.json["extensionsRequired"], in.json["extensionsRequired"]);
}

class CompressedCharacters : public ::testing::TestWithParam<std::string> {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir;
    const std::string cube = testing::CopyVrmCube(*dir_);
    const std::string cli = SourcePath("tools/validator/node_modules/.bin/gltf-transform");
    ASSERT_TRUE(std::filesystem::exists(cli)) << "run tools/install-deps.sh --test";
    for (const auto& [name, source] :
         std::vector<std::pair<std::string, std::string>>{{"demo", kDemo}, {"cube", cube}}) {
      for (const char* command : {"meshopt", "draco", "quantize"}) {
        const std::string out = dir_->Path(name + "_" + command + ".glb");
        const testing::CliResult made =
            RunShell("'" + cli + "' " + command + " '" + source + "' '" + out + "'");
        ASSERT_EQ(made.exit_code, 0) << made.out;
      }
    }
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }
  static TempDir* dir_;
};
TempDir* CompressedCharacters::dir_ = nullptr;

// "demo_meshopt": the uncompressed character it was made from.
std::string Uncompressed(const std::string& name, const TempDir& dir) {
  return name.rfind("demo", 0) == 0 ? kDemo : dir.Path("cube.gltf");
}

TEST_P(CompressedCharacters, BakesIntoEveryContainerChangingNothingElse) {
  const std::string name = GetParam();
  const std::string input = dir_->Path(name + ".glb");
  // The file really is what it says (the compression's extension required).
  const std::string extension = name.ends_with("meshopt") ? "EXT_meshopt_compression"
                                : name.ends_with("draco") ? "KHR_draco_mesh_compression"
                                                          : "KHR_mesh_quantization";
  const GlbParts in = ReadGlbParts(input);
  ASSERT_TRUE(in.json.contains("extensionsRequired"));
  EXPECT_NE(in.json["extensionsRequired"].dump().find(extension), std::string::npos);

  // paper: glTF-Transform drops the cube's VRMC_vrm, so its spine is found by
  // name and a turning torso would be retargeted differently; paper's torso
  // stays still, so the two bakes can be compared to the float.
  // And without VRMC_vrm there is no lookAt origin for a .vrma to aim from:
  // both takes aim from the eye bones (--vrma-aim eyes).
  auto bake = [&](const std::string& character, const std::string& out) {
    const testing::CliResult run =
        RunCli({"bake", "--viewer", kWalk, "--seed", "3", "--model", "paper", "--character",
                character, "--out", out, "--vrma-aim", "eyes"});
    EXPECT_EQ(run.exit_code, 0) << run.err;
  };
  for (const char* container : {".glb", ".gltf"}) {
    const std::string out = dir_->Path(name + "_out" + container);
    bake(input, out);
    ExpectValidatorAddsNothing(input, out);
  }
  // A .vrma carries the humanoid and the take: the take (its BIN chunk) is the
  // uncompressed character's, to the byte. (glTF-Transform drops the cube's
  // VRMC_vrm, so its humanoid is then found by name and written differently.)
  const std::string plain_vrma = dir_->Path(name + "_plain.vrma");
  const std::string vrma = dir_->Path(name + "_out.vrma");
  bake(Uncompressed(name, *dir_), plain_vrma);
  bake(input, vrma);
  std::string counts;
  ValidatorMessages(vrma, &counts);
  EXPECT_EQ(counts.rfind("errors=0 warnings=0", 0), 0u) << vrma << ": " << counts;
  EXPECT_TRUE(ReadGlbParts(vrma).bin == ReadGlbParts(plain_vrma).bin)
      << vrma << ": the take differs from the uncompressed character's";
  if (name.rfind("demo", 0) == 0) {
    EXPECT_TRUE(ReadFile(vrma) == ReadFile(plain_vrma)) << vrma;
  }
  ExpectOnlyTheAnimationAdded(input, dir_->Path(name + "_out.glb"));

  // The bake is the uncompressed character's: the same rest pose and rig.
  const std::string compressed_track = dir_->Path(name + "_track.json");
  const std::string plain_track = dir_->Path(name + "_plain_track.json");
  bake(input, compressed_track);
  bake(Uncompressed(name, *dir_), plain_track);

  // Played in three.js (GLTFLoader decoding meshopt, and Draco through
  // Google's decoder: tests/vrm_runtime/draco_node.mjs), the compressed bake
  // moves the eyes and head exactly as the uncompressed one.
  const std::string plain_glb = dir_->Path(name + "_plain.glb");
  bake(Uncompressed(name, *dir_), plain_glb);
  nlohmann::json request = {{"clip", "gaze"},
                            {"times", nlohmann::json::array()},
                            {"nodes", {"LeftEye", "RightEye", "Head"}},
                            {"morphs", nlohmann::json::array()}};
  for (int k = 1; k <= 40; ++k) request["times"].push_back(k * 0.97);
  const std::string checks = dir_->Path(name + "_checks.json");
  std::ofstream(checks) << request.dump();
  auto play = [&](const std::string& file) {
    const testing::CliResult run =
        RunShell("node '" + SourcePath("tests/vrm_runtime/play_gltf.mjs") + "' --gltf '" + file +
                 "' --checks '" + checks + "'");
    EXPECT_EQ(run.exit_code, 0) << run.out;
    return ordered_json::parse(run.out.substr(run.out.rfind('{', run.out.find("\"samples\""))));
  };
  const ordered_json compressed = play(dir_->Path(name + "_out.glb"));
  const ordered_json plain = play(plain_glb);
  double worst = 0.0;
  for (size_t k = 0; k < plain["samples"].size(); ++k) {
    for (const char* node : {"LeftEye", "RightEye", "Head"}) {
      for (const char* what : {"since_rest", "position"}) {
        const ordered_json& a = compressed["samples"][k]["nodes"][node][what];
        const ordered_json& b = plain["samples"][k]["nodes"][node][what];
        for (size_t c = 0; c < a.size(); ++c) {
          worst = std::max(worst, std::fabs(a[c].get<double>() - b[c].get<double>()));
        }
      }
    }
  }
  EXPECT_LT(worst, 1e-6) << "the compressed bake plays differently in three.js";
  EXPECT_TRUE(ReadFile(compressed_track) == ReadFile(plain_track))
      << compressed_track << " differs from the uncompressed character's bake";
}

INSTANTIATE_TEST_SUITE_P(GltfTransform, CompressedCharacters,
                         ::testing::Values("demo_meshopt", "demo_draco", "demo_quantize",
                                           "cube_meshopt", "cube_draco", "cube_quantize"));

// A Draco file from elsewhere (the Khronos sample, as assimp-testmodels ships
// it): its indices accessors have no buffer view, which tinygltf alone refuses.
TEST(CompressedCharacter, KhronosDracoEngineBakesWithARigFile) {
  const TempDir dir;
  dir.Write("rig.json",
            R"({"format": "gazebake-rig", "version": 1, "left_eye": {"node": 1},
                "right_eye": {"node": 2}, "head": {"node": 0}})");
  const std::string out = dir.Path("engine.gltf");
  const testing::CliResult run = RunCli({"bake", "--viewer", kWalk, "--character", kDracoEngine,
                                         "--rig", dir.Path("rig.json"), "--out", out});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  ExpectValidatorAddsNothing(kDracoEngine, out);
  const ordered_json document = ordered_json::parse(ReadFile(out));
  EXPECT_EQ(document["extensionsRequired"], ordered_json::array({"KHR_draco_mesh_compression"}));
}

// A meshopt .gltf (its .bin beside it) into a GLB: the .bin's bytes go into
// the BIN chunk and the fallback buffer, which has none, stays a buffer of
// its own that the compressed views still name.
TEST(CompressedCharacter, MeshoptGltfIntoGlbKeepsItsFallbackBuffer) {
  const TempDir dir;
  const std::string cli = SourcePath("tools/validator/node_modules/.bin/gltf-transform");
  const std::string input = dir.Path("head.gltf");
  const testing::CliResult made = RunShell("'" + cli + "' meshopt '" + kDemo + "' '" + input + "'");
  ASSERT_EQ(made.exit_code, 0) << made.out;
  const std::string out = dir.Path("head.glb");
  const testing::CliResult run =
      RunCli({"bake", "--viewer", kWalk, "--character", input, "--out", out});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  ExpectValidatorAddsNothing(input, out);
  const ordered_json in = ordered_json::parse(ReadFile(input));
  const GlbParts glb = ReadGlbParts(out);
  ASSERT_EQ(glb.json["buffers"].size(), 2u);
  EXPECT_FALSE(glb.json["buffers"][0].contains("uri"));
  EXPECT_EQ(glb.json["buffers"][1], in["buffers"][1]) << "the fallback buffer";
  const std::string bin = ReadFile(dir.Path("head.bin"));
  EXPECT_TRUE(glb.bin.compare(0, bin.size(), bin) == 0);
  for (size_t i = 0; i < in["bufferViews"].size(); ++i) {
    EXPECT_EQ(glb.json["bufferViews"][i], in["bufferViews"][i]) << "bufferViews[" << i << "]";
  }
}

// A glTF viewer whose camera animation is meshopt-compressed is refused by
// name (gazebake decodes no compressed data), not read as zeros.
TEST(CompressedCharacter, CompressedViewerAnimationIsRefusedByName) {
  const TempDir dir;
  const std::string cli = SourcePath("tools/validator/node_modules/.bin/gltf-transform");
  const std::string viewer = dir.Path("camera.glb");
  const testing::CliResult made = RunShell(
      "'" + cli + "' meshopt '" + SourcePath("examples/camera_orbit.gltf") + "' '" + viewer + "'");
  ASSERT_EQ(made.exit_code, 0) << made.out;
  const GlbParts parts = ReadGlbParts(viewer);
  ASSERT_NE(parts.json.dump().find("\"fallback\":true"), std::string::npos)
      << "gltf-transform did not compress the camera's animation";
  const std::string out = dir.Path("out.json");
  const testing::CliResult run =
      RunCli({"bake", "--viewer", viewer, "--viewer-node", "ViewerCamera", "--out", out});
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.err.find("camera.glb"), std::string::npos) << run.err;
  EXPECT_NE(run.err.find("is compressed (EXT_meshopt_compression)"), std::string::npos) << run.err;
  EXPECT_FALSE(std::filesystem::exists(out));
}

}  // namespace
}  // namespace gazebake
