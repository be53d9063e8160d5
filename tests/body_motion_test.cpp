// Animated bodies: the bake aims from where the head really is. The demo
// character's root (the neck's parent) turns 20° and walks half a metre while
// the viewer walks around it; the eyes, evaluated from the output's own nodes
// under both animations, stay on the fixated region.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <functional>
#include <nlohmann/json.hpp>

#include "gazebake/face_layout.h"
#include "gazebake/regions.h"
#include "gazebake/trajectory.h"
#include "gazebake_io/gltf_character.h"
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
constexpr double kEnd = 40.0;       // the walkaround's length
const Vec3 kWalked(0.5, 0.0, 0.0);  // the root's translation at kEnd
constexpr double kTurnDeg = 20.0;   // the root's turn about +Y at kEnd

// The root's pose at t: the body animation (linear from rest to walked and turned).
Eigen::Affine3d RootAt(double t) {
  const double u = std::clamp(t / kEnd, 0.0, 1.0);
  Eigen::Affine3d pose = Eigen::Affine3d::Identity();
  pose.translate(u * kWalked);
  pose.rotate(Eigen::AngleAxisd(DegToRad(u * kTurnDeg), Vec3::UnitY()));
  return pose;
}

// The demo head as a .gltf with a second animation, "walk", on its root.
std::string WalkingDemo(const TempDir& dir) {
  GltfCharacter demo = testing::LoadCharacter(kDemo);
  ordered_json document = demo.json;
  std::string bin(demo.bin.begin(), demo.bin.end());
  while (bin.size() % 4) bin.push_back('\0');
  auto add = [&](const std::vector<float>& values, const char* type, bool min_max) {
    const size_t offset = bin.size();
    bin.append(reinterpret_cast<const char*>(values.data()), values.size() * sizeof(float));
    document["bufferViews"].push_back(
        {{"buffer", 0}, {"byteOffset", offset}, {"byteLength", values.size() * sizeof(float)}});
    ordered_json accessor = {{"bufferView", document["bufferViews"].size() - 1},
                             {"componentType", 5126},
                             {"count", std::string(type) == "SCALAR" ? values.size()
                                       : std::string(type) == "VEC3" ? values.size() / 3
                                                                     : values.size() / 4},
                             {"type", type}};
    if (min_max) {
      accessor["min"] = {values.front()};
      accessor["max"] = {values.back()};
    }
    document["accessors"].push_back(accessor);
    return document["accessors"].size() - 1;
  };
  const Quat turned(Eigen::AngleAxisd(DegToRad(kTurnDeg), Vec3::UnitY()));
  const size_t times = add({0.0f, float(kEnd)}, "SCALAR", true);
  const size_t moves = add({0, 0, 0, float(kWalked.x()), 0, 0}, "VEC3", false);
  const size_t turns =
      add({0, 0, 0, 1, float(turned.x()), float(turned.y()), float(turned.z()), float(turned.w())},
          "VEC4", false);
  document["animations"] = ordered_json::array(
      {{{"name", "walk"},
        {"samplers",
         {{{"input", times}, {"output", moves}, {"interpolation", "LINEAR"}},
          {{"input", times}, {"output", turns}, {"interpolation", "LINEAR"}}}},
        {"channels",
         {{{"sampler", 0}, {"target", {{"node", 0}, {"path", "translation"}}}},
          {{"sampler", 1}, {"target", {{"node", 0}, {"path", "rotation"}}}}}}}});
  document["buffers"][0]["byteLength"] = bin.size();
  document["buffers"][0]["uri"] = "walking.bin";
  dir.Write("walking.bin", bin);
  dir.Write("walking.gltf", document.dump());
  return dir.Path("walking.gltf");
}

// The worst angle between an eye's forward and its line to the fixated region,
// at every frame inside a fixation, with the root walking as "walk" says.
double WorstAim(const std::string& baked, const std::string& track_path, size_t& checked) {
  const GltfCharacter file = testing::LoadCharacter(baked);
  const auto track = nlohmann::json::parse(ReadFile(track_path));
  const ViewerTrajectory viewer(io::ReadViewerFile(kWalk).value());
  const FaceLayout layout = DefaultFaceLayout();
  const ordered_json& animation = file.json["animations"].back();
  std::map<int, std::vector<float>> rotations;
  for (const auto& channel : animation["channels"]) {
    if (channel["target"]["path"] != "rotation") continue;
    const ordered_json& accessor =
        file.json["accessors"]
                 [animation["samplers"][channel["sampler"].get<size_t>()]["output"].get<size_t>()];
    const ordered_json& view = file.json["bufferViews"][accessor["bufferView"].get<size_t>()];
    std::vector<float> values(accessor["count"].get<size_t>() * 4);
    const std::string data = file.buffer_bytes[view["buffer"].get<size_t>()].empty()
                                 ? std::string(file.bin.begin(), file.bin.end())
                                 : file.buffer_bytes[view["buffer"].get<size_t>()];
    std::memcpy(values.data(), data.data() + view.value("byteOffset", size_t{0}),
                values.size() * sizeof(float));
    rotations[channel["target"]["node"].get<int>()] = values;
  }
  std::function<Eigen::Affine3d(int, size_t, double)> world = [&](int node, size_t k, double t) {
    if (node == 0) return RootAt(t);
    const ordered_json& n = file.json["nodes"][size_t(node)];
    Eigen::Affine3d local = Eigen::Affine3d::Identity();
    if (n.contains("translation")) {
      local.translate(Vec3(n["translation"][0], n["translation"][1], n["translation"][2]));
    }
    Quat q = Quat::Identity();
    if (rotations.contains(node)) {
      const auto& r = rotations[node];
      q = Quat(r[4 * k + 3], r[4 * k], r[4 * k + 1], r[4 * k + 2]);
    }
    local.rotate(q);
    return world(file.nodes[size_t(node)].parent, k, t) * local;
  };
  double worst = 0.0;
  checked = 0;
  const auto& frame_t = track["frames"]["t"];
  size_t k = 0;
  for (const auto& event : track["events"]) {
    if (event["type"] != "fixation" || event.contains("truncated")) continue;
    const Region region = *RegionFromCode(event["region"].get<std::string>());
    for (; k < frame_t.size() && frame_t[k].get<double>() <= event["t1"].get<double>(); ++k) {
      const double t = frame_t[k].get<double>();
      if (t < event["t0"].get<double>()) continue;
      const ViewerPose pose = viewer.Sample(t);
      const Vec3 target = pose.position + pose.rotation * layout.Offset(region);
      const Quat head(world(3, k, t).rotation());
      bool reachable = true;
      for (int eye : {4, 5}) {
        const Vec3 wanted = target - world(eye, k, t).translation();
        reachable &= RadToDeg(AngleBetween(head.conjugate() * wanted, Vec3::UnitZ())) < 19.5;
      }
      if (!reachable) continue;
      for (int eye : {4, 5}) {
        const Eigen::Affine3d eye_world = world(eye, k, t);
        const Vec3 forward = Quat(eye_world.rotation()) * Vec3::UnitZ();
        worst = std::max(worst, RadToDeg(AngleBetween(forward, target - eye_world.translation())));
        ++checked;
      }
    }
  }
  return worst;
}

TEST(BodyMotion, BodyAnimationKeepsTheEyesOnTheViewer) {
  const TempDir dir;
  const std::string walking = WalkingDemo(dir);
  for (const char* out : {"moving.glb", "moving.json", "still.glb", "still.json"}) {
    // Every frame keyed: the aim is compared frame by frame with the track.
    std::vector<std::string> args = {"bake",     "--model", "paper",      "--character", walking,
                                     "--viewer", kWalk,     "--seed",     "8",           "--keys",
                                     "all",      "--out",   dir.Path(out)};
    if (std::string(out).rfind("moving", 0) == 0)
      args.insert(args.end(), {"--body-animation", "walk"});
    const auto run = RunCli(args);
    ASSERT_EQ(run.exit_code, 0) << run.err;
  }
  size_t checked = 0;
  const double moving = WorstAim(dir.Path("moving.glb"), dir.Path("moving.json"), checked);
  EXPECT_GT(checked, 1000u);
  EXPECT_LT(moving, 0.5) << "eyes miss the region on a walking, turning body";
  // The same bake from the rest pose misses: the test can fail.
  const double still = WorstAim(dir.Path("still.glb"), dir.Path("still.json"), checked);
  EXPECT_GT(still, 5.0);
  std::printf("worst aim: %.3f deg with the body's motion, %.1f deg without\n", moving, still);
}

TEST(BodyMotion, CharacterMotionFileKeepsTheEyesOnTheViewer) {
  const TempDir dir;
  const std::string walking = WalkingDemo(dir);
  // The root's world pose as JSON keyframes, a key every second.
  ordered_json keys = ordered_json::array();
  for (int t = 0; t <= int(kEnd); ++t) {
    const Eigen::Affine3d pose = RootAt(t);
    const Quat q(pose.rotation());
    keys.push_back(
        {{"t", t},
         {"position", {pose.translation().x(), pose.translation().y(), pose.translation().z()}},
         {"rotation", {q.x(), q.y(), q.z(), q.w()}}});
  }
  dir.Write("motion.json", ordered_json{{"keyframes", keys}}.dump());
  for (const char* out : {"file.glb", "file.json"}) {
    const auto run = RunCli({"bake", "--model", "paper", "--character", walking, "--viewer", kWalk,
                             "--seed", "8", "--keys", "all", "--character-motion",
                             dir.Path("motion.json"), "--out", dir.Path(out)});
    ASSERT_EQ(run.exit_code, 0) << run.err;
  }
  size_t checked = 0;
  EXPECT_LT(WorstAim(dir.Path("file.glb"), dir.Path("file.json"), checked), 0.5);
  EXPECT_GT(checked, 1000u);
}

TEST(BodyMotion, BadMotionIsAnErrorNamingTheFile) {
  const TempDir dir;
  const std::string walking = WalkingDemo(dir);
  dir.Write("motion.json",
            R"({"keyframes": [{"t": 1, "position": [0, 0, 0], "rotation": [0, 0, 0, 0]}]})");
  const std::vector<std::pair<std::vector<std::string>, std::string>> cases = {
      {{"--body-animation", "run"}, "walking.gltf: no animation named 'run'"},
      {{"--character-motion", dir.Path("motion.json")}, "motion.json"},
      {{"--character-motion", dir.Path("motion.json"), "--body-animation", "walk"}, "give one"}};
  for (const auto& [extra, expected] : cases) {
    std::vector<std::string> args = {"bake",     "--model", "paper", "--character",      walking,
                                     "--viewer", kWalk,     "--out", dir.Path("out.glb")};
    args.insert(args.end(), extra.begin(), extra.end());
    const auto run = RunCli(args);
    EXPECT_EQ(run.exit_code, 2);
    EXPECT_NE(run.err.find(expected), std::string::npos) << run.err;
    EXPECT_FALSE(std::filesystem::exists(dir.Path("out.glb")));
  }
  const auto no_character = RunCli(
      {"bake", "--viewer", kWalk, "--body-animation", "walk", "--out", dir.Path("out.json")});
  EXPECT_NE(no_character.err.find("--body-animation: needs --character"), std::string::npos)
      << no_character.err;
}

}  // namespace
}  // namespace gazebake
