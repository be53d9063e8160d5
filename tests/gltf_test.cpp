// Baking into glTF characters, checked from the output files themselves.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "gazebake/face_layout.h"
#include "gazebake_io/bake_job.h"
#include "gazebake_io/gltf_animation_writer.h"
#include "gazebake_io/viewer_io.h"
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

std::vector<float> ReadFloats(const GltfCharacter& file, int accessor_index) {
  const ordered_json& accessor = file.json["accessors"][size_t(accessor_index)];
  const ordered_json& view = file.json["bufferViews"][accessor["bufferView"].get<size_t>()];
  EXPECT_EQ(view["buffer"], 0);
  const size_t components = accessor["type"] == "VEC4" ? 4 : 1;
  const size_t count = accessor["count"].get<size_t>() * components;
  std::vector<float> values(count);
  std::memcpy(values.data(), file.bin.data() + view["byteOffset"].get<size_t>(),
              count * sizeof(float));
  return values;
}

using testing::Validate;

ordered_json WithoutGazeAnimation(ordered_json document, const ordered_json& input) {
  // Remove what the bake appended: the last animation, accessors, buffer views and
  // the BIN buffer's new length.
  document["animations"].erase(document["animations"].size() - 1);
  if (document["animations"].empty() && !input.contains("animations")) document.erase("animations");
  document["accessors"].erase(document["accessors"].begin() + ptrdiff_t(input["accessors"].size()),
                              document["accessors"].end());
  document["bufferViews"].erase(
      document["bufferViews"].begin() + ptrdiff_t(input["bufferViews"].size()),
      document["bufferViews"].end());
  return document;
}

TEST(GltfBake, DemoHeadIsDetectedAndBakesAValidGlbThatPreservesEverything) {
  const TempDir dir;
  const std::string out = dir.Path("demo_gaze.glb");
  const auto result = RunCli({"bake", "--model", "paper", "--character", kDemo, "--viewer", kWalk,
                              "--seed", "4", "--out", out});
  ASSERT_EQ(result.exit_code, 0) << result.err;
  EXPECT_EQ(Validate(out), "errors=0 warnings=0 infos=0 hints=0\n");

  const GltfCharacter input = testing::LoadCharacter(kDemo);
  const GltfCharacter output = testing::LoadCharacter(out);
  // Preservation: the input's binary bytes are the output's first bytes...
  ASSERT_GE(output.bin.size(), input.bin.size());
  EXPECT_TRUE(std::equal(input.bin.begin(), input.bin.end(), output.bin.begin()));
  // ...and outside the added animation its JSON is the input's, but for the length.
  ordered_json stripped = WithoutGazeAnimation(output.json, input.json);
  EXPECT_GT(stripped["buffers"][0]["byteLength"].get<size_t>(),
            input.json["buffers"][0]["byteLength"].get<size_t>());
  stripped["buffers"][0]["byteLength"] = input.json["buffers"][0]["byteLength"];
  EXPECT_EQ(stripped, input.json);

  const ordered_json& animation = output.json["animations"].back();
  EXPECT_EQ(animation["name"], "gaze");
  EXPECT_EQ(animation["extras"]["gazebake"]["seed"], 4);
  EXPECT_EQ(animation["extras"]["gazebake"]["model"], "paper");
  EXPECT_EQ(animation["extras"]["gazebake"]["model_hash"].get<std::string>().size(), 16u);
  EXPECT_EQ(animation["extras"]["gazebake"]["viewer_hash"].get<std::string>().size(), 16u);
  std::set<std::pair<std::string, std::string>> targets;
  for (const auto& channel : animation["channels"]) {
    const int node = channel["target"]["node"].get<int>();
    targets.insert({input.nodes[size_t(node)].name, channel["target"]["path"].get<std::string>()});
  }
  const std::set<std::pair<std::string, std::string>> expected = {{"LeftEye", "rotation"},
                                                                  {"RightEye", "rotation"},
                                                                  {"Head", "rotation"},
                                                                  {"Neck", "rotation"},
                                                                  {"Eyelids", "weights"}};
  EXPECT_EQ(targets, expected);
  // No sign flips between consecutive rotation keys.
  for (const auto& sampler : animation["samplers"]) {
    const ordered_json& accessor = output.json["accessors"][sampler["output"].get<size_t>()];
    if (accessor["type"] != "VEC4") continue;
    const std::vector<float> q = ReadFloats(output, sampler["output"].get<int>());
    for (size_t k = 4; k < q.size(); k += 4) {
      const float dot =
          q[k] * q[k - 4] + q[k + 1] * q[k - 3] + q[k + 2] * q[k - 2] + q[k + 3] * q[k - 1];
      ASSERT_GT(dot, 0.0f) << k / 4;
    }
  }
}

// The eyes in the file point at the fixated region: evaluated from the output's
// own nodes and keys, not from the track.
TEST(GltfBake, EyesInTheFilePointAtTheFixatedRegion) {
  const TempDir dir;
  const std::string glb = dir.Path("demo.glb");
  const std::string track_path = dir.Path("demo.json");
  for (const std::string& out : {glb, track_path}) {
    // Every frame keyed: the aim is compared frame by frame with the track.
    const auto r = RunCli({"bake", "--model", "paper", "--character", kDemo, "--viewer", kWalk,
                           "--seed", "8", "--keys", "all", "--out", out});
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
  EXPECT_EQ(Validate(glb), "errors=0 warnings=0 infos=0 hints=0\n");
  const GltfCharacter file = testing::LoadCharacter(glb);
  const auto track = nlohmann::json::parse(ReadFile(track_path));
  const ViewerTrajectory viewer(io::ReadViewerFile(kWalk).value());
  const FaceLayout layout = DefaultFaceLayout();
  const ordered_json& animation = file.json["animations"].back();
  const std::vector<float> times = ReadFloats(file, animation["samplers"][0]["input"].get<int>());
  std::map<int, std::vector<float>> rotations;
  for (const auto& channel : animation["channels"]) {
    if (channel["target"]["path"] != "rotation") continue;
    const int sampler = channel["sampler"].get<int>();
    rotations[channel["target"]["node"].get<int>()] =
        ReadFloats(file, animation["samplers"][size_t(sampler)]["output"].get<int>());
  }
  // World transform of a node at key k, from the file's TRS and keys.
  std::function<Eigen::Affine3d(int, size_t)> world = [&](int node, size_t k) {
    const ordered_json& n = file.json["nodes"][size_t(node)];
    Eigen::Affine3d local = Eigen::Affine3d::Identity();
    if (n.contains("translation")) {
      local.translate(Vec3(n["translation"][0], n["translation"][1], n["translation"][2]));
    }
    Quat q = Quat::Identity();
    if (n.contains("rotation"))
      q = Quat(n["rotation"][3], n["rotation"][0], n["rotation"][1], n["rotation"][2]);
    if (rotations.contains(node)) {
      const auto& r = rotations[node];
      q = Quat(r[4 * k + 3], r[4 * k], r[4 * k + 1], r[4 * k + 2]);
    }
    local.rotate(q);
    const int parent = file.nodes[size_t(node)].parent;
    return parent < 0 ? local : world(parent, k) * local;
  };
  int head = -1, left = -1, right = -1;
  for (size_t i = 0; i < file.nodes.size(); ++i) {
    if (file.nodes[i].name == "Head") head = int(i);
    if (file.nodes[i].name == "LeftEye") left = int(i);
    if (file.nodes[i].name == "RightEye") right = int(i);
  }
  double worst = 0.0, worst_t = 0.0;
  size_t checked = 0;
  const auto& frame_t = track["frames"]["t"];
  size_t k = 0;
  for (const auto& event : track["events"]) {
    if (event["type"] != "fixation" || event.contains("truncated")) continue;
    const Region region = *RegionFromCode(event["region"].get<std::string>());
    for (; k < frame_t.size() && frame_t[k].get<double>() <= event["t1"].get<double>(); ++k) {
      const double t = frame_t[k].get<double>();
      if (t < event["t0"].get<double>()) continue;
      ASSERT_NEAR(times[k], t, 1e-5);
      const ViewerPose pose = viewer.Sample(t);
      const Vec3 target = pose.position + pose.rotation * layout.Offset(region);
      const Eigen::Affine3d head_world = world(head, k);
      const Quat head_rotation(head_world.rotation());
      bool reachable = true;
      for (int eye : {left, right}) {
        const Vec3 centre = world(eye, k).translation();
        const Vec3 wanted = (target - centre).normalized();
        if (RadToDeg(AngleBetween(head_rotation.conjugate() * wanted, Vec3::UnitZ())) > 19.5)
          reachable = false;
      }
      if (!reachable) continue;
      for (int eye : {left, right}) {
        const Eigen::Affine3d eye_world = world(eye, k);
        // The demo's eyes look along their local +Z at rest.
        const Vec3 forward = Quat(eye_world.rotation()) * Vec3::UnitZ();
        const double error = RadToDeg(AngleBetween(forward, target - eye_world.translation()));
        ++checked;
        if (error > worst) {
          worst = error;
          worst_t = t;
        }
      }
    }
  }
  EXPECT_GT(checked, 1000u);
  // Bounded by the model's aim error (at most the 0.1 degree saccade threshold;
  // measured 0.068 here) plus float32 keys.
  EXPECT_LT(worst, 0.1) << "worst at t=" << worst_t;
}

TEST(GltfBake, VrmCubeIsDetectedAndKeepsItsVrmExtension) {
  const TempDir in_dir;
  const TempDir out_dir;
  const std::string cube = testing::CopyVrmCube(in_dir);
  const GltfCharacter input = testing::LoadCharacter(cube);
  const io::RigDetection detection = io::DetectRig(input);
  EXPECT_TRUE(detection.missing.empty());
  EXPECT_EQ(detection.rig.source, "VRM 1.0 (VRMC_vrm)");
  EXPECT_EQ(input.nodes[size_t(detection.rig.left_eye.node)].name, "LeftEye");
  ASSERT_EQ(detection.rig.blinks.size(), 2u);
  EXPECT_DOUBLE_EQ(detection.rig.blinks[0].weight, -0.75);
  EXPECT_EQ(detection.rig.blinks[0].target, 1);

  const std::string out = out_dir.Path("cube_gaze.gltf");
  const auto result =
      RunCli({"bake", "--model", "paper", "--character", cube, "--viewer", kWalk, "--out", out});
  ASSERT_EQ(result.exit_code, 0) << result.err;
  // Written elsewhere, the .gltf gets its external files beside it.
  EXPECT_EQ(ReadFile(out_dir.Path("cube_mesh.bin")), ReadFile(in_dir.Path("cube_mesh.bin")));
  const std::string report = Validate(out);
  EXPECT_NE(report.find("errors=0 warnings=0"), std::string::npos) << report;
  const GltfCharacter output = testing::LoadCharacter(out);
  EXPECT_EQ(output.json["extensions"]["VRMC_vrm"], input.json["extensions"]["VRMC_vrm"]);
  EXPECT_EQ(output.json["extensionsUsed"], input.json["extensionsUsed"]);
  // Outside the animation and its new buffer, the JSON is the input's.
  ordered_json stripped = WithoutGazeAnimation(output.json, input.json);
  stripped["buffers"].erase(stripped["buffers"].size() - 1);
  EXPECT_EQ(stripped, input.json);
}

// The natural preset's channels in a VRM: the torso turns the humanoid's
// chest (here its spine, the cube having no chest) and the lids follow the
// eyes' pitch through the lookUp/lookDown expressions' morphs; a paper bake
// of the same file drives neither.
TEST(GltfBake, NaturalDrivesTheTorsoAndTheLidMorphsOfAVrmAndThePaperDrivesNeither) {
  const TempDir in_dir;
  const TempDir out_dir;
  const std::string cube = testing::CopyVrmCube(in_dir);
  ordered_json document = ordered_json::parse(ReadFile(cube));
  ordered_json& preset = document["extensions"]["VRMC_vrm"]["expressions"]["preset"];
  preset["lookUp"] = {{"morphTargetBinds", {{{"node", 16}, {"index", 0}, {"weight", 1.0}}}}};
  preset["lookDown"] = {{"morphTargetBinds", {{{"node", 16}, {"index", 1}, {"weight", 1.0}}}}};
  { std::ofstream(cube, std::ios::binary) << document.dump(2); }
  const io::RigDetection detection = io::DetectRig(testing::LoadCharacter(cube));
  ASSERT_TRUE(detection.rig.torso.has_value());
  const int spine = detection.rig.torso->node;
  EXPECT_EQ(document["nodes"][size_t(spine)]["name"], "Spine");
  ASSERT_EQ(detection.rig.lid_up.size(), 1u);
  ASSERT_EQ(detection.rig.lid_down.size(), 1u);

  const std::string track_path = out_dir.Path("natural.json");
  const std::string out = out_dir.Path("natural.glb");
  for (const std::string& path : {track_path, out}) {
    // The track of the same bake: the character's own head.
    const auto result = RunCli({"bake", "--character", cube, "--viewer", kWalk, "--model",
                                "natural", "--seed", "3", "--keys", "all", "--out", path});
    ASSERT_EQ(result.exit_code, 0) << result.err;
  }
  const std::string report = Validate(out);
  EXPECT_NE(report.find("errors=0 warnings=0"), std::string::npos) << report;
  const nlohmann::json track = nlohmann::json::parse(ReadFile(track_path));
  const std::vector<double> times = track["frames"]["t"];
  const std::vector<double> lids = track["frames"]["lid_pitch_deg"];
  const std::vector<double> torso = track["frames"]["torso_yaw_deg"];
  // The walkaround goes behind the character: the torso turns to its limit.
  EXPECT_NEAR(*std::max_element(torso.begin(), torso.end()), 40.0, 0.5);

  const GltfCharacter output = testing::LoadCharacter(out);
  const ordered_json& animation = output.json["animations"].back();
  bool torso_keyed = false, face_keyed = false;
  for (const ordered_json& channel : animation["channels"]) {
    const int node = channel["target"]["node"];
    const ordered_json& sampler = animation["samplers"][channel["sampler"].get<size_t>()];
    if (node == spine && channel["target"]["path"] == "rotation") {
      torso_keyed = true;
      // The spine's turn at each frame is the torso's yaw (its rest is upright).
      const std::vector<float> q = ReadFloats(output, sampler["output"]);
      double worst = 0.0;
      for (size_t i = 0; i < times.size(); ++i) {
        const Quat turn(q[4 * i + 3], q[4 * i], q[4 * i + 1], q[4 * i + 2]);
        const double yaw = RadToDeg(2.0 * std::atan2(turn.y(), turn.w()));
        worst = std::max(worst, std::fabs(yaw - torso[i]));
      }
      EXPECT_LT(worst, 1e-3);
    }
    if (node == 16 && channel["target"]["path"] == "weights") {
      face_keyed = true;
      const std::vector<float> key_times = ReadFloats(output, sampler["input"]);
      const std::vector<float> weights = ReadFloats(output, sampler["output"]);
      ASSERT_EQ(weights.size(), 2 * key_times.size());
      size_t frame = 0, checked = 0;
      double lowest_down = 1.0, highest_down = 0.0;
      for (size_t k = 0; k < key_times.size(); ++k) {
        while (frame + 1 < times.size() && times[frame] < key_times[k] - 1e-4) ++frame;
        if (std::fabs(times[frame] - key_times[k]) > 1e-4) continue;
        EXPECT_NEAR(weights[2 * k], std::clamp(lids[frame] / 20.0, 0.0, 1.0), 1e-4);
        EXPECT_NEAR(weights[2 * k + 1], std::clamp(-lids[frame] / 20.0, 0.0, 1.0), 1e-4);
        lowest_down = std::min<double>(lowest_down, weights[2 * k + 1]);
        highest_down = std::max<double>(highest_down, weights[2 * k + 1]);
        ++checked;
      }
      EXPECT_GE(checked, times.size());            // every frame (a blink key may sit beside one)
      EXPECT_GT(highest_down - lowest_down, 0.1);  // the lids do move
    }
  }
  EXPECT_TRUE(torso_keyed);
  EXPECT_TRUE(face_keyed);

  const std::string paper = out_dir.Path("paper.gltf");
  ASSERT_EQ(
      RunCli({"bake", "--model", "paper", "--character", cube, "--viewer", kWalk, "--out", paper})
          .exit_code,
      0);
  const GltfCharacter paper_output = testing::LoadCharacter(paper);
  for (const ordered_json& channel : paper_output.json["animations"].back()["channels"]) {
    EXPECT_NE(channel["target"]["node"], spine);
    EXPECT_NE(channel["target"]["node"], 16);
  }
}

// VRM 0.x: humanoid bones as a list, the blink as a blend-shape group binding
// meshes (weights 0-100), and characters facing -Z.
TEST(GltfBake, Vrm0IsDetected) {
  GltfCharacter demo = testing::LoadCharacter(kDemo);
  ordered_json document = demo.json;
  document["extensionsUsed"] = {"VRM"};
  document["extensions"]["VRM"] = {
      {"humanoid",
       {{"humanBones",
         {{{"bone", "head"}, {"node", 3}},
          {{"bone", "neck"}, {"node", 2}},
          {{"bone", "leftEye"}, {"node", 4}},
          {{"bone", "rightEye"}, {"node", 5}}}}}},
      {"blendShapeMaster",
       {{"blendShapeGroups",
         {{{"presetName", "joy"}, {"binds", ordered_json::array()}},
          {{"presetName", "blink"}, {"binds", {{{"mesh", 2}, {"index", 0}, {"weight", 80}}}}}}}}}};
  demo.json = document;
  const io::RigDetection detection = io::DetectRig(demo);
  EXPECT_EQ(detection.rig.source, "VRM 0.x (VRM)");
  EXPECT_TRUE(detection.missing.empty());
  EXPECT_EQ(detection.rig.head.node, 3);
  EXPECT_EQ(detection.rig.left_eye.node, 4);
  ASSERT_TRUE(detection.rig.neck.has_value());
  EXPECT_EQ(detection.rig.neck->node, 2);
  EXPECT_EQ(detection.rig.body_forward, -Vec3::UnitZ());
  ASSERT_EQ(detection.rig.blinks.size(), 1u);
  EXPECT_EQ(detection.rig.blinks[0].node, 6);  // the node using mesh 2
  EXPECT_DOUBLE_EQ(detection.rig.blinks[0].weight, 0.8);
}

TEST(GltfBake, ReplaceSwapsTheAnimationInPlace) {
  const TempDir dir;
  const std::string first = dir.Path("first.glb");
  const std::string second = dir.Path("second.glb");
  ASSERT_EQ(RunCli({"bake", "--character", kDemo, "--viewer", kWalk, "--out", first}).exit_code, 0);
  const auto refused = RunCli({"bake", "--character", first, "--viewer", kWalk, "--out", second});
  EXPECT_EQ(refused.exit_code, 2);
  EXPECT_FALSE(std::filesystem::exists(second));
  const auto replaced = RunCli({"bake", "--character", first, "--viewer", kWalk, "--seed", "2",
                                "--replace", "--out", second});
  ASSERT_EQ(replaced.exit_code, 0) << replaced.err;
  const GltfCharacter output = testing::LoadCharacter(second);
  ASSERT_EQ(output.json["animations"].size(), 1u);
  EXPECT_EQ(output.json["animations"][0]["extras"]["gazebake"]["seed"], 2);
  // The old animation's accessors stay (unused), which the validator reports as information only.
  const std::string report = Validate(second);
  EXPECT_NE(report.find("errors=0 warnings=0"), std::string::npos) << report;
  const auto named = RunCli({"bake", "--character", first, "--viewer", kWalk, "--animation-name",
                             "gaze_b", "--out", dir.Path("third.glb")});
  ASSERT_EQ(named.exit_code, 0) << named.err;
  EXPECT_EQ(testing::LoadCharacter(dir.Path("third.glb")).json["animations"].size(), 2u);
}

TEST(GltfBake, InspectReportsTheRigAndWhatIsMissing) {
  const auto demo = RunCli({"inspect", kDemo});
  ASSERT_EQ(demo.exit_code, 0) << demo.err;
  EXPECT_NE(demo.out.find("left eye: node 4 'LeftEye'"), std::string::npos) << demo.out;
  EXPECT_NE(demo.out.find("blink: node 6 'Eyelids' morph target 0 'Blink'"), std::string::npos);
  EXPECT_EQ(demo.out.find("missing"), std::string::npos);

  // A file with no eyes: the head carries the gaze (inspect and the track say
  // so); with no head either, inspect says what to map and bake refuses.
  const TempDir dir;
  std::string text = ReadFile(kDemo);
  for (const std::string from : {"LeftEye", "RightEye"}) {
    size_t at = text.find("\"" + from + "\"");
    ASSERT_NE(at, std::string::npos);
    text.replace(at + 1, from.size(), from == "LeftEye" ? "LeftOrb" : "RightOrb");  // same length
  }
  dir.Write("noeyes.glb", text);
  const auto report = RunCli({"inspect", dir.Path("noeyes.glb")});
  EXPECT_NE(report.out.find(
                "eyes: none: the head carries the gaze, aimed from (0, 1.6, 0.07) [8 cm above"),
            std::string::npos)
      << report.out;
  EXPECT_EQ(report.out.find("missing"), std::string::npos) << report.out;
  const auto eyeless = RunCli({"bake", "--character", dir.Path("noeyes.glb"), "--viewer", kWalk,
                               "--out", dir.Path("eyeless.json")});
  ASSERT_EQ(eyeless.exit_code, 0) << eyeless.err;
  EXPECT_NE(ReadFile(dir.Path("eyeless.json")).find("\"head_carries_gaze\": true"),
            std::string::npos);
  const size_t head_at = text.find("\"Head\"");
  ASSERT_NE(head_at, std::string::npos);
  text.replace(head_at + 1, 4, "Hat_");
  dir.Write("nohead.glb", text);
  const auto headless = RunCli({"inspect", dir.Path("nohead.glb")});
  EXPECT_NE(headless.out.find("missing: left eye, right eye, head"), std::string::npos)
      << headless.out;
  const auto bake = RunCli({"bake", "--character", dir.Path("nohead.glb"), "--viewer", kWalk,
                            "--out", dir.Path("out.glb")});
  EXPECT_EQ(bake.exit_code, 2);
  EXPECT_NE(bake.err.find("found no left eye, right eye, head"), std::string::npos) << bake.err;
  EXPECT_NE(bake.err.find("--rig"), std::string::npos);
  EXPECT_FALSE(std::filesystem::exists(dir.Path("out.glb")));
}

TEST(GltfBake, ARigFileMapsNodesByNameOrIndex) {
  const TempDir dir;
  dir.Write("rig.json", R"({"format":"gazebake-rig","version":1,
    "left_eye":{"node":"LeftEye"},"right_eye":{"node":5},"head":{"node":"Head"},
    "neck":{"node":"Neck","share":0.5},"blink":[{"node":"Eyelids","target":"Blink","weight":0.9}]})");
  const auto result = RunCli({"bake", "--character", kDemo, "--rig", dir.Path("rig.json"),
                              "--viewer", kWalk, "--duration", "5", "--out", dir.Path("out.glb")});
  ASSERT_EQ(result.exit_code, 0) << result.err;
  EXPECT_EQ(Validate(dir.Path("out.glb")), "errors=0 warnings=0 infos=0 hints=0\n");
}

// Blender's own glTF importer finds the animation: keys on the eye and head
// objects and on the blink shape key, at the frames of the animation's times.
TEST(GltfBake, BlenderImportsTheAnimation) {
  const TempDir dir;
  const std::string out = dir.Path("demo.glb");
  const auto result = RunCli({"bake", "--character", kDemo, "--viewer", kWalk, "--duration", "6",
                              "--fps", "24", "--keys", "all", "--out", out});
  ASSERT_EQ(result.exit_code, 0) << result.err;
  EXPECT_EQ(Validate(out), "errors=0 warnings=0 infos=0 hints=0\n");
  nlohmann::json expect;
  expect["animation"] = "gaze";
  expect["nodes"] = {"LeftEye", "RightEye", "Head", "Neck"};
  expect["shape_key"] = "Blink";
  for (int i = 0; i <= 6 * 24; ++i) expect["times"].push_back(i / 24.0);
  // The blink's keys: the frames and the closed phases (the weights sampler's input).
  const GltfCharacter baked = testing::LoadCharacter(out);
  for (const auto& channel : baked.json["animations"].back()["channels"]) {
    if (channel["target"]["path"] != "weights") continue;
    const auto& sampler =
        baked.json["animations"].back()["samplers"][channel["sampler"].get<size_t>()];
    for (float t : ReadFloats(baked, sampler["input"].get<int>()))
      expect["blink_times"].push_back(t);
  }
  ASSERT_GT(expect["blink_times"].size(), expect["times"].size());
  // What the nodes' world rotations must be as Blender plays the import: the
  // track of the same bake, its rule written out here. A node's world
  // orientation is the gaze's turn (the head's rotation, then the eye's, in
  // the body's frame; the demo faces +Z, so the body's is identity) times
  // its own rest orientation. (The neck and head share the head's turn, so
  // the head's world orientation is the whole of it.)
  const std::string track_path = dir.Path("demo.json");
  ASSERT_EQ(RunCli({"bake", "--character", kDemo, "--viewer", kWalk, "--duration", "6", "--fps",
                    "24", "--out", track_path})
                .exit_code,
            0);
  auto track = io::LoadTrack(track_path);
  ASSERT_TRUE(track.ok()) << track.status().message();
  const TrackFrames& frames = track.value().track.frames;
  ASSERT_EQ(frames.size(), expect["times"].size());
  for (const char* node : {"LeftEye", "RightEye", "Head"}) {
    const auto found = std::find_if(baked.nodes.begin(), baked.nodes.end(),
                                    [&](const io::GltfNodeInfo& n) { return n.name == node; });
    ASSERT_NE(found, baked.nodes.end()) << node;
    nlohmann::json rotations = nlohmann::json::array();
    for (size_t i = 0; i < frames.size(); ++i) {
      Quat turn = frames.head_rotation[i];
      if (std::string(node) == "LeftEye") turn = turn * frames.left_eye_rotation[i];
      if (std::string(node) == "RightEye") turn = turn * frames.right_eye_rotation[i];
      const Quat world = (turn * found->rest_rotation).normalized();
      rotations.push_back({world.w(), world.x(), world.y(), world.z()});
    }
    expect["world_rotations"][node] = rotations;
  }
  // The bound: float32 keys and the import's own arithmetic (0.01 degree);
  // the script also checks that the same rotations turned by 0.05 degree fail it.
  expect["world_tolerance_deg"] = 0.01;
  dir.Write("expect.json", expect.dump());
  const auto blender = testing::RunShell("blender -b --factory-startup --python '" +
                                         SourcePath("tests/blender/check_gltf_import.py") +
                                         "' -- '" + out + "' '" + dir.Path("expect.json") + "'");
  EXPECT_EQ(blender.exit_code, 0) << blender.out;
  EXPECT_NE(blender.out.find("PASS"), std::string::npos) << blender.out;
  for (const char* node : {"LeftEye", "RightEye", "Head"}) {
    const size_t at = blender.out.find(std::string("ok: ") + node + " world rotation within");
    ASSERT_NE(at, std::string::npos) << node << ": no world rotations checked\n" << blender.out;
    std::printf("%s\n", blender.out.substr(at, blender.out.find('\n', at) - at).c_str());
  }
}

struct BadCharacterRun {
  std::string name;
  std::vector<std::string> args;  // {dir} is the test folder
  std::string expected;
};
void PrintTo(const BadCharacterRun& run, std::ostream* os) { *os << run.name; }

class GltfBadInput : public ::testing::TestWithParam<BadCharacterRun> {};

TEST_P(GltfBadInput, ExitsWithTwoSaysWhyAndWritesNothing) {
  const TempDir dir;
  const std::string demo = ReadFile(kDemo);
  dir.Write("demo.glb", demo);
  dir.Write("garbage.glb", "this is not a glb file at all, just text");
  dir.Write("truncated.glb", demo.substr(0, demo.size() / 2));
  std::string bad_json = demo;
  bad_json[30] = '}';
  dir.Write("bad_json.glb", bad_json);
  dir.Write(
      "no_node.json",
      R"({"format":"gazebake-rig","version":1,"left_eye":{"node":"EyeL"},"right_eye":{"node":"RightEye"},"head":{"node":"Head"}})");
  dir.Write(
      "bad_morph.json",
      R"({"format":"gazebake-rig","version":1,"left_eye":{"node":"LeftEye"},"right_eye":{"node":"RightEye"},"head":{"node":"Head"},"blink":[{"node":"Eyelids","target":3}]})");
  dir.Write(
      "bad_morph_name.json",
      R"({"format":"gazebake-rig","version":1,"left_eye":{"node":"LeftEye"},"right_eye":{"node":"RightEye"},"head":{"node":"Head"},"blink":[{"node":"Eyelids","target":"Wink"}]})");
  dir.Write(
      "no_mesh.json",
      R"({"format":"gazebake-rig","version":1,"left_eye":{"node":"LeftEye"},"right_eye":{"node":"RightEye"},"head":{"node":"Head"},"blink":[{"node":"Neck","target":0}]})");
  {
    // The demo head with its left eye's TRS as a sheared matrix, as a .gltf.
    GltfCharacter sheared = testing::LoadCharacter(kDemo);
    ordered_json& eye = sheared.json["nodes"][4];
    const ordered_json translation = eye.value("translation", ordered_json::array({0, 0, 0}));
    eye.erase("translation");
    eye.erase("rotation");
    eye.erase("scale");
    eye["matrix"] = {
        1, 0, 0, 0, 0.3, 1, 0, 0, 0, 0, 1, 0, translation[0], translation[1], translation[2], 1};
    sheared.json["buffers"][0]["uri"] = "sheared.bin";
    dir.Write("sheared.bin", std::string(sheared.bin.begin(), sheared.bin.end()));
    dir.Write("sheared.gltf", sheared.json.dump());
  }
  const std::vector<std::string> args = testing::InDir(GetParam().args, dir);
  const size_t files_before = testing::CountFiles(dir.Path(""));
  const auto result = RunCli(args);
  EXPECT_EQ(result.exit_code, 2) << result.err;
  EXPECT_NE(result.err.find(GetParam().expected), std::string::npos)
      << "stderr: " << result.err << "\nwanted: " << GetParam().expected;
  const size_t files_after = testing::CountFiles(dir.Path(""));
  EXPECT_EQ(files_after, files_before) << "a failed run left a file behind";
  EXPECT_EQ(ReadFile(dir.Path("demo.glb")), demo) << "the input changed";
}

INSTANTIATE_TEST_SUITE_P(
    Gltf, GltfBadInput,
    ::testing::Values(
        BadCharacterRun{"NotAGlb",
                        {"bake", "--character", "{dir}/garbage.glb", "--viewer", kWalk, "--out",
                         "{dir}/out.glb"},
                        "garbage.glb: not a GLB file"},
        BadCharacterRun{"TruncatedGlb",
                        {"bake", "--character", "{dir}/truncated.glb", "--viewer", kWalk, "--out",
                         "{dir}/out.glb"},
                        "truncated.glb: truncated"},
        BadCharacterRun{"BadJsonChunk",
                        {"bake", "--character", "{dir}/bad_json.glb", "--viewer", kWalk, "--out",
                         "{dir}/out.glb"},
                        "bad_json.glb:"},
        BadCharacterRun{"RigNodeMissing",
                        {"bake", "--character", "{dir}/demo.glb", "--rig", "{dir}/no_node.json",
                         "--viewer", kWalk, "--out", "{dir}/out.glb"},
                        "no_node.json: left_eye.node: no node named 'EyeL'"},
        BadCharacterRun{"MorphIndexOutOfRange",
                        {"bake", "--character", "{dir}/demo.glb", "--rig", "{dir}/bad_morph.json",
                         "--viewer", kWalk, "--out", "{dir}/out.glb"},
                        "bad_morph.json: blink[0].target: morph target 3 is out of range"},
        BadCharacterRun{"MorphNameUnknown",
                        {"bake", "--character", "{dir}/demo.glb", "--rig",
                         "{dir}/bad_morph_name.json", "--viewer", kWalk, "--out", "{dir}/out.glb"},
                        "blink[0].target: no morph target named 'Wink'"},
        BadCharacterRun{"BlinkNodeWithoutMesh",
                        {"bake", "--character", "{dir}/demo.glb", "--rig", "{dir}/no_mesh.json",
                         "--viewer", kWalk, "--out", "{dir}/out.glb"},
                        "blink[0].node: node 2 'Neck' has no mesh"},
        BadCharacterRun{
            "OutputIsInput",
            {"bake", "--character", "{dir}/demo.glb", "--viewer", kWalk, "--out", "{dir}/demo.glb"},
            "is an input of this run"},
        BadCharacterRun{
            "VrmFromAPlainGlb",
            {"bake", "--character", "{dir}/demo.glb", "--viewer", kWalk, "--out", "{dir}/out.vrm"},
            "is not a VRM (no VRMC_vrm or VRM extension); write a .glb"},
        BadCharacterRun{"ShearedEyeMatrix",
                        {"bake", "--character", "{dir}/sheared.gltf", "--viewer", kWalk, "--out",
                         "{dir}/out.glb"},
                        "sheared.gltf: nodes[4] 'LeftEye'.matrix: it has shear"},
        BadCharacterRun{"CharacterOutWithoutCharacter",
                        {"bake", "--viewer", kWalk, "--out", "{dir}/out.glb"},
                        "needs --character"},
        BadCharacterRun{"UnknownCharacterFormat",
                        {"bake", "--character", "{dir}/no_node.json", "--viewer", kWalk, "--out",
                         "{dir}/out.json"},
                        "unknown character format '.json'"},
        BadCharacterRun{"InspectGarbage", {"inspect", "{dir}/garbage.glb"}, "not a GLB file"}),
    [](const ::testing::TestParamInfo<BadCharacterRun>& param_info) {
      return param_info.param.name;
    });

TEST(GltfBake, AnimationNameCollisionIsAnError) {
  const TempDir dir;
  ASSERT_EQ(RunCli({"bake", "--character", kDemo, "--viewer", kWalk, "--out", dir.Path("a.glb")})
                .exit_code,
            0);
  const auto again = RunCli(
      {"bake", "--character", dir.Path("a.glb"), "--viewer", kWalk, "--out", dir.Path("b.glb")});
  EXPECT_EQ(again.exit_code, 2);
  EXPECT_NE(again.err.find("already has an animation named 'gaze' (use --replace"),
            std::string::npos)
      << again.err;
  EXPECT_FALSE(std::filesystem::exists(dir.Path("b.glb")));
}

}  // namespace
}  // namespace gazebake
