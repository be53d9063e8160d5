// Any container in, any container out (.gltf, .glb, .vrm), nodes with a
// `matrix`, and what `inspect` says about them: validated by the Khronos
// glTF-Validator, and the output's JSON compared with the input's.
#include <algorithm>

#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "gazebake_io/gltf_character.h"
#include "test_support.h"

namespace gazebake {
namespace {

using io::GltfCharacter;
using nlohmann::ordered_json;
using testing::ReadFile;
using testing::RunCli;
using testing::SourcePath;
using testing::TempDir;

const std::string kDemo = SourcePath("examples/character/demo_head.glb");
const std::string kWalk = SourcePath("examples/walkaround.json");
// Debian's assimp-testmodels: a model we did not write, every node a matrix.
const std::string kEngine =
    "/usr/share/assimp/models/glTF2/2CylinderEngine-glTF-Binary/2CylinderEngine.glb";

void ExpectValid(const std::string& path) {
  const std::string report = testing::Validate(path);
  EXPECT_EQ(report.rfind("errors=0 warnings=0", 0), 0u) << path << ":\n" << report;
}

// The bytes a buffer view covers: from the GLB's BIN chunk or the buffer's file.
std::string ViewBytes(const GltfCharacter& file, size_t view_index) {
  const ordered_json& view = file.json["bufferViews"][view_index];
  const size_t buffer = view["buffer"].get<size_t>();
  const size_t offset = view.value("byteOffset", size_t{0});
  const size_t length = view["byteLength"].get<size_t>();
  const std::string data = file.buffer_bytes[buffer].empty()
                               ? std::string(file.bin.begin(), file.bin.end())
                               : file.buffer_bytes[buffer];
  return data.substr(offset, length);
}

// The image's bytes, wherever the file keeps them.
std::string ImageBytes(const GltfCharacter& file, size_t image_index) {
  const ordered_json& image = file.json["images"][image_index];
  if (image.contains("bufferView")) return ViewBytes(file, image["bufferView"].get<size_t>());
  return ReadFile(
      (std::filesystem::path(file.path).parent_path() / image["uri"].get<std::string>()).string());
}

// Input and output agree outside what a bake and a container change may
// touch: the appended animation, accessors and buffer views; where buffers
// live (buffers, views' buffer and byteOffset, images' uri/bufferView/mimeType).
// Every original buffer view and image has the same bytes.
void ExpectSameOutsideTheBake(const GltfCharacter& input, const GltfCharacter& output) {
  ordered_json in = input.json;
  ordered_json out = output.json;
  ASSERT_EQ(out["animations"].size(), in.value("animations", ordered_json::array()).size() + 1);
  for (size_t i = 0; i < in["bufferViews"].size(); ++i) {
    EXPECT_EQ(ViewBytes(input, i), ViewBytes(output, i)) << "bufferViews[" << i << "]";
  }
  if (in.contains("images")) {
    for (size_t i = 0; i < in["images"].size(); ++i) {
      EXPECT_EQ(ImageBytes(input, i), ImageBytes(output, i)) << "images[" << i << "]";
    }
  }
  out["animations"].erase(out["animations"].size() - 1);
  if (out["animations"].empty() && !in.contains("animations")) out.erase("animations");
  out["accessors"].erase(out["accessors"].begin() + ptrdiff_t(in["accessors"].size()),
                         out["accessors"].end());
  out["bufferViews"].erase(out["bufferViews"].begin() + ptrdiff_t(in["bufferViews"].size()),
                           out["bufferViews"].end());
  for (ordered_json* document : {&in, &out}) {
    document->erase("buffers");
    for (ordered_json& view : (*document)["bufferViews"]) {
      view.erase("buffer");
      view.erase("byteOffset");
    }
    if (document->contains("images")) {
      for (ordered_json& image : (*document)["images"]) {
        for (const char* key : {"uri", "bufferView", "mimeType"}) image.erase(key);
      }
    }
  }
  EXPECT_EQ(out, in);
}

std::string Bake(const std::string& character, const std::string& out,
                 const std::vector<std::string>& more = {}) {
  std::vector<std::string> args = {"bake",       "--character", character, "--viewer", kWalk,
                                   "--duration", "5",           "--out",   out};
  args.insert(args.end(), more.begin(), more.end());
  // The paper's model unless the test names another.
  if (std::find(more.begin(), more.end(), "--model") == more.end()) {
    args.insert(args.end(), {"--model", "paper"});
  }
  const testing::CliResult run = RunCli(args);
  return run.exit_code == 0 ? "" : run.err;
}

TEST(GltfContainers, GltfToGlbAndVrmStandAlone) {
  const TempDir in_dir;
  const TempDir out_dir;
  const std::string cube = testing::CopyVrmCube(in_dir);
  for (const char* name : {"cube.glb", "cube.vrm"}) {
    const std::string out = out_dir.Path(name);
    ASSERT_EQ(Bake(cube, out), "");
    ExpectValid(out);
    const GltfCharacter output = testing::LoadCharacter(out);
    EXPECT_TRUE(output.is_glb);
    // One buffer, the BIN chunk; images inside it: nothing beside the file.
    ASSERT_EQ(output.json["buffers"].size(), 1u);
    EXPECT_FALSE(output.json["buffers"][0].contains("uri"));
    EXPECT_TRUE(output.json["images"][0].contains("bufferView"));
    EXPECT_EQ(output.json["images"][0]["mimeType"], "image/png");
    ExpectSameOutsideTheBake(testing::LoadCharacter(cube), output);
  }
  EXPECT_EQ(testing::CountFiles(out_dir.Path("")), 2u) << "a GLB needs nothing beside it";
}

TEST(GltfContainers, GlbToGltfWritesItsBinaryBeside) {
  const TempDir dir;
  const std::string out = dir.Path("demo.gltf");
  ASSERT_EQ(Bake(kDemo, out), "");
  ExpectValid(out);
  const GltfCharacter input = testing::LoadCharacter(kDemo);
  const GltfCharacter output = testing::LoadCharacter(out);
  EXPECT_FALSE(output.is_glb);
  EXPECT_EQ(output.json["buffers"][0]["uri"], "demo.bin");
  EXPECT_EQ(ReadFile(dir.Path("demo.bin")), std::string(input.bin.begin(), input.bin.end()));
  ExpectSameOutsideTheBake(input, output);
  // And back: the .gltf (external .bin, data: buffer) into a GLB again.
  const std::string glb = dir.Path("again.glb");
  ASSERT_EQ(Bake(out, glb, {"--animation-name", "second"}), "");
  ExpectValid(glb);
  ExpectSameOutsideTheBake(output, testing::LoadCharacter(glb));
}

TEST(GltfContainers, VrmToGltfKeepsTheVrmExtension) {
  const TempDir in_dir;
  const TempDir out_dir;
  const std::string vrm = out_dir.Path("cube.vrm");
  ASSERT_EQ(Bake(testing::CopyVrmCube(in_dir), vrm), "");
  const std::string gltf = out_dir.Path("cube_again.gltf");
  ASSERT_EQ(Bake(vrm, gltf, {"--animation-name", "second"}), "");
  ExpectValid(gltf);
  const GltfCharacter output = testing::LoadCharacter(gltf);
  EXPECT_EQ(output.json["extensions"]["VRMC_vrm"],
            testing::LoadCharacter(vrm).json["extensions"]["VRMC_vrm"]);
  ExpectSameOutsideTheBake(testing::LoadCharacter(vrm), output);
}

// 2CylinderEngine: every node has a `matrix`; a rig file maps three of them
// (node 1 and its two children, as a head holds its eyes).
TEST(GltfContainers, MatrixNodesAreWrittenAsTranslationRotationScale) {
  ASSERT_TRUE(std::filesystem::exists(kEngine)) << "install assimp-testmodels";
  const TempDir dir;
  dir.Write("rig.json",
            R"({"format": "gazebake-rig", "version": 1, "left_eye": {"node": 2},
                "right_eye": {"node": 3}, "head": {"node": 1}})");
  const auto inspect = RunCli({"inspect", kEngine, "--rig", dir.Path("rig.json")});
  ASSERT_EQ(inspect.exit_code, 0) << inspect.err;
  EXPECT_NE(inspect.out.find("rig found from: " + dir.Path("rig.json")), std::string::npos);
  EXPECT_NE(inspect.out.find("note: node 2 has a matrix: a bake writes it as translation, "
                             "rotation and scale"),
            std::string::npos)
      << inspect.out;

  const std::string out = dir.Path("engine.glb");
  ASSERT_EQ(Bake(kEngine, out, {"--rig", dir.Path("rig.json")}), "");
  ExpectValid(out);
  const GltfCharacter input = testing::LoadCharacter(kEngine);
  const GltfCharacter output = testing::LoadCharacter(out);
  for (int node : {1, 2, 3}) {
    const ordered_json& written = output.json["nodes"][size_t(node)];
    EXPECT_FALSE(written.contains("matrix")) << node;
    // The same transform: T * R * S is the input's matrix.
    const ordered_json& t = written["translation"];
    const ordered_json& r = written["rotation"];
    const ordered_json& s = written["scale"];
    Eigen::Affine3d trs =
        Eigen::Translation3d(t[0], t[1], t[2]) * Quat(r[3].get<double>(), r[0], r[1], r[2]) *
        Eigen::Scaling(s[0].get<double>(), s[1].get<double>(), s[2].get<double>());
    const std::vector<double>& m = input.nodes[size_t(node)].matrix;
    for (int column = 0; column < 4; ++column) {
      for (int row = 0; row < 3; ++row) {
        EXPECT_NEAR(trs.matrix()(row, column), m[size_t(column * 4 + row)], 1e-9)
            << "node " << node << " (" << row << ", " << column << ")";
      }
    }
  }
  // Nodes the bake does not drive keep their matrices.
  EXPECT_TRUE(output.json["nodes"][5].contains("matrix"));
}

// The engine again, baked with the `natural` model and reduced keys, and with
// every key: the glTF-Validator finds nothing in either (the input has nothing).
TEST(GltfContainers, NaturalAndReducedBakesOfAModelWeDidNotWriteValidate) {
  ASSERT_TRUE(std::filesystem::exists(kEngine)) << "install assimp-testmodels";
  const TempDir dir;
  dir.Write("rig.json",
            R"({"format": "gazebake-rig", "version": 1, "left_eye": {"node": 3},
                "right_eye": {"node": 2}, "head": {"node": 1}, "neck": {"node": 0}})");
  for (const char* keys : {"reduced", "all"}) {
    const std::string out = dir.Path(std::string("natural_") + keys + ".glb");
    ASSERT_EQ(
        Bake(kEngine, out, {"--rig", dir.Path("rig.json"), "--model", "natural", "--keys", keys}),
        "");
    ExpectValid(out);
  }
}

// assimp-testmodels' simple_skin: node 0 is the skinned mesh, whose own
// transform glTF ignores. A rig that maps a part to it is refused, naming the
// field, and nothing is written (the validator warns of such a channel:
// ANIMATION_CHANNEL_TARGET_NODE_SKIN).
TEST(GltfContainers, ARigMappingASkinnedMeshNodeIsRefused) {
  const std::string skin = "/usr/share/assimp/models/glTF2/simple_skin/simple_skin.gltf";
  ASSERT_TRUE(std::filesystem::exists(skin)) << "install assimp-testmodels";
  const TempDir dir;
  dir.Write("rig.json",
            R"({"format": "gazebake-rig", "version": 1, "left_eye": {"node": 2},
                "right_eye": {"node": 0}, "head": {"node": 1}})");
  const std::string out = dir.Path("skin.gltf");
  const std::string error = Bake(skin, out, {"--rig", dir.Path("rig.json")});
  EXPECT_NE(error.find(dir.Path("rig.json") + ": right_eye.node: node 0"), std::string::npos)
      << error;
  EXPECT_NE(error.find("is a skinned mesh"), std::string::npos) << error;
  EXPECT_FALSE(std::filesystem::exists(out));
  EXPECT_EQ(testing::CountFiles(dir.Path("")), 1u);  // the rig file alone
}

TEST(GltfContainers, InspectNamesUnnamedAnimations) {
  const TempDir dir;
  ASSERT_EQ(Bake(kDemo, dir.Path("baked.gltf")), "");
  ordered_json document = testing::LoadCharacter(dir.Path("baked.gltf")).json;
  document["animations"][0].erase("name");
  dir.Write("unnamed.gltf", document.dump());
  const auto inspect = RunCli({"inspect", dir.Path("unnamed.gltf")});
  ASSERT_EQ(inspect.exit_code, 0) << inspect.err;
  EXPECT_NE(inspect.out.find("animation: (unnamed #0)"), std::string::npos) << inspect.out;
}

}  // namespace
}  // namespace gazebake

namespace gazebake {
namespace {

// At 24 fps the blink's 30 ms closed phase falls between frames: the weights
// channel has keys there too, so every blink reaches 1 (and key reduction keeps
// them: the closed hold plays exactly).
TEST(GltfBlinks, EveryBlinkClosesFullyAtAnyFrameRate) {
  const TempDir dir;
  for (const char* out : {"b.glb", "b.json"}) {
    ASSERT_EQ(RunCli({"bake", "--model", "paper", "--character", kDemo, "--viewer", kWalk, "--fps",
                      "24", "--seed", "3", "--out", dir.Path(out)})
                  .exit_code,
              0);
  }
  ExpectValid(dir.Path("b.glb"));
  const GltfCharacter file = testing::LoadCharacter(dir.Path("b.glb"));
  const ordered_json& animation = file.json["animations"].back();
  const ordered_json* weights = nullptr;
  for (const ordered_json& channel : animation["channels"]) {
    if (channel["target"]["path"] == "weights")
      weights = &animation["samplers"][channel["sampler"].get<size_t>()];
  }
  ASSERT_NE(weights, nullptr);
  auto floats = [&](size_t accessor_index) {
    const ordered_json& accessor = file.json["accessors"][accessor_index];
    const ordered_json& view = file.json["bufferViews"][accessor["bufferView"].get<size_t>()];
    const size_t count = accessor["count"].get<size_t>() * (accessor["type"] == "VEC4" ? 4 : 1);
    std::vector<float> values(count);
    std::memcpy(values.data(), file.bin.data() + view.value("byteOffset", size_t{0}),
                count * sizeof(float));
    return values;
  };
  const std::vector<float> times = floats((*weights)["input"].get<size_t>());
  const std::vector<float> values = floats((*weights)["output"].get<size_t>());
  ASSERT_EQ(values.size(), times.size());  // the demo's eyelids have one morph target
  const auto track = nlohmann::json::parse(ReadFile(dir.Path("b.json")));
  size_t blinks = 0;
  for (const auto& event : track["events"]) {
    if (event["type"] != "blink" || event.contains("truncated")) continue;
    ++blinks;
    float peak = 0.0f;
    for (size_t i = 0; i < times.size(); ++i) {
      if (times[i] >= event["t0"].get<double>() && times[i] <= event["t1"].get<double>()) {
        peak = std::max(peak, values[i]);
      }
    }
    EXPECT_FLOAT_EQ(peak, 1.0f) << "blink at t=" << event["t0"];
  }
  EXPECT_GT(blinks, 5u);
}

}  // namespace
}  // namespace gazebake

namespace gazebake::io {
namespace {

// The demo character as a .gltf whose buffer is at `uri`, written into `dir`.
void WriteDemoGltf(const testing::TempDir& dir, const std::string& name, const std::string& uri) {
  const std::string glb =
      testing::ReadFile(testing::SourcePath("examples/character/demo_head.glb"));
  const testing::GlbSplit split = testing::SplitGlb(glb);
  nlohmann::json document = nlohmann::json::parse(split.json);
  document["buffers"][0]["uri"] = uri;
  dir.Write(name, document.dump());
  dir.Write("demo.bin", split.bin);
}

// Inside the folder is read, below it too (the control for the refusals).
TEST(ContainedUris, ABufferBesideOrBelowTheFileIsRead) {
  const testing::TempDir dir;
  WriteDemoGltf(dir, "c.gltf", "demo.bin");
  ASSERT_TRUE(LoadGltfCharacter(dir.Path("c.gltf")).ok());
  std::filesystem::create_directories(dir.Path("assets"));
  WriteDemoGltf(dir, "below.gltf", "assets/d%65mo.bin");  // percent-encoded "e"
  std::filesystem::rename(dir.Path("demo.bin"), dir.Path("assets/demo.bin"));
  const auto below = LoadGltfCharacter(dir.Path("below.gltf"));
  EXPECT_TRUE(below.ok()) << below.status().message();
}

// A symbolic link in the folder that points out of it is refused by name;
// the same file reached directly is read.
TEST(ContainedUris, ASymbolicLinkOutOfTheFolderIsRefused) {
  const testing::TempDir dir;
  std::filesystem::create_directories(dir.Path("character"));
  WriteDemoGltf(dir, "character/c.gltf", "link.bin");
  std::filesystem::create_symlink("../demo.bin", dir.Path("character/link.bin"));
  const auto loaded = LoadGltfCharacter(dir.Path("character/c.gltf"));
  ASSERT_FALSE(loaded.ok());
  EXPECT_EQ(loaded.status().message(),
            dir.Path("character/c.gltf") +
                ": buffers[0].uri: 'link.bin' resolves outside the file's folder (a symbolic "
                "link); gazebake reads only files in the folder of the glTF file or below it "
                "(copy the file there, pack the character as a GLB, or pass "
                "--allow-outside-uris)");
  std::filesystem::remove(dir.Path("character/link.bin"));
  std::filesystem::create_symlink(dir.Path("demo.bin"), dir.Path("character/link.bin"));
  EXPECT_FALSE(LoadGltfCharacter(dir.Path("character/c.gltf")).ok());
  std::filesystem::remove(dir.Path("character/link.bin"));
  std::filesystem::copy_file(dir.Path("demo.bin"), dir.Path("character/link.bin"));
  EXPECT_TRUE(LoadGltfCharacter(dir.Path("character/c.gltf")).ok());
}

// tinygltf also looks for a buffer in the working folder; that is outside too.
TEST(ContainedUris, AMissingBufferIsNotLookedForInTheWorkingFolder) {
  const testing::TempDir dir;
  const testing::TempDir elsewhere;
  std::filesystem::create_directories(dir.Path("c"));
  WriteDemoGltf(dir, "c/c.gltf", "demo.bin");  // demo.bin lands in dir, not dir/c
  const std::filesystem::path was = std::filesystem::current_path();
  std::filesystem::current_path(dir.Path(""));
  const auto loaded = LoadGltfCharacter(dir.Path("c/c.gltf"));
  std::filesystem::current_path(was);
  ASSERT_FALSE(loaded.ok());
  EXPECT_NE(loaded.status().message().find("demo.bin"), std::string::npos)
      << loaded.status().message();
}

// --allow-outside-uris: a file reference out of the folder ("..", a symbolic
// link) is read; the refusal above is the control.
TEST(ContainedUris, TheFlagLetsAFileOutsideTheFolderBeRead) {
  const testing::TempDir dir;
  std::filesystem::create_directories(dir.Path("character"));
  WriteDemoGltf(dir, "character/up.gltf", "../demo.bin");
  EXPECT_FALSE(LoadGltfCharacter(dir.Path("character/up.gltf")).ok());
  const auto up = LoadGltfCharacter(dir.Path("character/up.gltf"), OutsideUris::kAllowed);
  ASSERT_TRUE(up.ok()) << up.status().message();
  WriteDemoGltf(dir, "character/link.gltf", "link.bin");
  std::filesystem::create_symlink("../demo.bin", dir.Path("character/link.bin"));
  EXPECT_TRUE(LoadGltfCharacter(dir.Path("character/link.gltf"), OutsideUris::kAllowed).ok());
  // The same character, its buffer read from outside: the same nodes and bytes.
  WriteDemoGltf(dir, "beside.gltf", "demo.bin");
  const auto beside = LoadGltfCharacter(dir.Path("beside.gltf"));
  ASSERT_TRUE(beside.ok());
  EXPECT_EQ(up.value().nodes.size(), beside.value().nodes.size());
  EXPECT_TRUE(up.value().buffer_bytes == beside.value().buffer_bytes);
}

// Through the command line: bake, inspect and batch take the flag, a batch's
// manifest records it, and its rerun reads as the batch did; the same
// manifest without it is refused by the URI.
TEST(ContainedUris, TheFlagReachesEveryCommandAndTheManifest) {
  const testing::TempDir dir;
  std::filesystem::create_directories(dir.Path("character"));
  WriteDemoGltf(dir, "character/c.gltf", "../demo.bin");
  const std::string character = dir.Path("character/c.gltf");
  const std::string walk = SourcePath("examples/walkaround.json");
  const testing::CliResult refused =
      RunCli({"bake", "--viewer", walk, "--character", character, "--out", dir.Path("a.glb")});
  EXPECT_EQ(refused.exit_code, 2);
  EXPECT_NE(refused.err.find("or pass --allow-outside-uris)"), std::string::npos) << refused.err;
  const testing::CliResult baked =
      RunCli({"bake", "--viewer", walk, "--character", character, "--duration", "2", "--out",
              dir.Path("a.glb"), "--allow-outside-uris"});
  ASSERT_EQ(baked.exit_code, 0) << baked.err;
  EXPECT_EQ(testing::Validate(dir.Path("a.glb")).rfind("errors=0 ", 0), 0u);
  EXPECT_EQ(RunCli({"inspect", character}).exit_code, 2);
  EXPECT_EQ(RunCli({"inspect", character, "--allow-outside-uris"}).exit_code, 0);

  const testing::CliResult batch =
      RunCli({"batch", "--viewer", walk, "--character", character, "--duration", "2", "--seeds",
              "1-2", "--out", dir.Path("take_{seed}.glb"), "--manifest", dir.Path("m.json"),
              "--allow-outside-uris"});
  ASSERT_EQ(batch.exit_code, 0) << batch.err;
  nlohmann::json manifest = nlohmann::json::parse(ReadFile(dir.Path("m.json")));
  EXPECT_EQ(manifest["options"]["allow_outside_uris"], true);
  const std::string take = ReadFile(dir.Path("take_1.glb"));
  std::filesystem::remove(dir.Path("take_1.glb"));
  const testing::CliResult rerun = RunCli({"rerun", dir.Path("m.json"), "--seeds", "1"});
  ASSERT_EQ(rerun.exit_code, 0) << rerun.err;
  EXPECT_TRUE(ReadFile(dir.Path("take_1.glb")) == take);
  // A glTF viewer whose buffer is outside its folder, for bake and view.
  nlohmann::json camera = nlohmann::json::parse(ReadFile(SourcePath("examples/camera_orbit.gltf")));
  dir.Write("cam.bin", testing::DataUriBytes(camera["buffers"][0]["uri"].get<std::string>()));
  camera["buffers"][0]["uri"] = "../cam.bin";
  dir.Write("character/cam.gltf", camera.dump());
  const std::vector<std::string> view = {
      "view",          dir.Path("a.glb"), "--viewer", dir.Path("character/cam.gltf"),
      "--viewer-node", "ViewerCamera",    "-o",       dir.Path("a.html")};
  EXPECT_EQ(RunCli(view).exit_code, 2);
  std::vector<std::string> allowed = view;
  allowed.push_back("--allow-outside-uris");
  const testing::CliResult viewed = RunCli(allowed);
  EXPECT_EQ(viewed.exit_code, 0) << viewed.err;

  manifest["options"]["allow_outside_uris"] = false;
  dir.Write("m.json", manifest.dump(2));
  const testing::CliResult without = RunCli({"rerun", dir.Path("m.json"), "--seeds", "1"});
  EXPECT_EQ(without.exit_code, 2);
  EXPECT_NE(without.err.find("'../demo.bin' leaves the file's folder (..)"), std::string::npos)
      << without.err;
}

}  // namespace
}  // namespace gazebake::io
