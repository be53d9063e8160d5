// Reduced keys in the files a bake writes: the key error (docs/key-reduction.md)
// of every driven joint's world rotation and every morph weight, measured at
// 1 kHz against the same bake with a key on every frame; and gltf-transform's
// `resample` on the dense file as the baseline.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>

#include "gazebake/key_reduction.h"
#include "gazebake_io/gltf_character.h"
#include "test_support.h"

namespace gazebake {
namespace {

using io::GltfCharacter;
using nlohmann::ordered_json;
using testing::RunCli;
using testing::SourcePath;
using testing::TempDir;

const std::string kDemo = SourcePath("examples/character/demo_head.glb");
const std::string kSession = SourcePath("examples/hmd_session/user1_session.csv");
const std::string kWalk = SourcePath("examples/walkaround.json");

std::vector<float> AccessorFloats(const GltfCharacter& file, size_t index) {
  const ordered_json& accessor = file.json["accessors"][index];
  const ordered_json& view = file.json["bufferViews"][accessor["bufferView"].get<size_t>()];
  const std::string type = accessor["type"].get<std::string>();
  const size_t width = type == "VEC4" ? 4 : type == "VEC3" ? 3 : 1;
  std::vector<float> values(accessor["count"].get<size_t>() * width);
  EXPECT_EQ(view.value("byteStride", width * 4), width * 4);  // tightly packed
  std::memcpy(values.data(),
              file.bin.data() + view.value("byteOffset", size_t{0}) +
                  accessor.value("byteOffset", size_t{0}),
              values.size() * sizeof(float));
  return values;
}

// One animation of a GLB as a player sees it: per node, its rotation keys and
// its weights keys (LINEAR: slerp and lerp).
struct PlayedAnimation {
  struct Rotations {
    std::vector<double> t;
    std::vector<Quat> q;
  };
  struct Weights {
    std::vector<double> t;
    std::vector<double> w;
    size_t width = 0;
  };
  std::map<int, Rotations> rotations;
  std::map<int, Weights> weights;
  size_t keys = 0;  // over all channels
  std::vector<int> parents;
  std::vector<Quat> rest_local;  // undriven nodes hold these
};

PlayedAnimation ReadAnimation(const std::string& path) {
  const GltfCharacter file = testing::LoadCharacter(path);
  PlayedAnimation played;
  const ordered_json& animation = file.json["animations"].back();
  for (const ordered_json& channel : animation["channels"]) {
    const ordered_json& sampler = animation["samplers"][channel["sampler"].get<size_t>()];
    EXPECT_EQ(sampler["interpolation"], "LINEAR");
    const std::vector<float> times = AccessorFloats(file, sampler["input"].get<size_t>());
    const std::vector<float> values = AccessorFloats(file, sampler["output"].get<size_t>());
    const int node = channel["target"]["node"].get<int>();
    played.keys += times.size();
    if (channel["target"]["path"] == "rotation") {
      PlayedAnimation::Rotations& r = played.rotations[node];
      for (size_t i = 0; i < times.size(); ++i) {
        r.t.push_back(times[i]);
        r.q.emplace_back(values[4 * i + 3], values[4 * i], values[4 * i + 1], values[4 * i + 2]);
      }
    } else if (channel["target"]["path"] == "weights") {
      PlayedAnimation::Weights& w = played.weights[node];
      w.t.assign(times.begin(), times.end());
      w.w.assign(values.begin(), values.end());
      w.width = values.size() / times.size();
    }
  }
  for (size_t i = 0; i < file.nodes.size(); ++i) {
    const int parent = file.nodes[i].parent;
    played.parents.push_back(parent);
    played.rest_local.push_back(parent < 0 ? file.nodes[i].rest_rotation
                                           : file.nodes[size_t(parent)].rest_rotation.conjugate() *
                                                 file.nodes[i].rest_rotation);
  }
  return played;
}

Quat WorldRotation(const PlayedAnimation& played, int node, double time) {
  Quat world = Quat::Identity();
  for (int n = node; n >= 0; n = played.parents[size_t(n)]) {
    const auto driven = played.rotations.find(n);
    const Quat local =
        driven == played.rotations.end()
            ? played.rest_local[size_t(n)]
            : PlayRotation(driven->second.t, driven->second.q, RotationBlend::kSlerp, time);
    world = local * world;
  }
  return world;
}

struct ChannelError {
  KeyError error;
  int node = -1;
};

// The worst key error over every driven node's world rotation, at 1 kHz.
ChannelError WorstRotationError(const PlayedAnimation& dense, const PlayedAnimation& other,
                                double duration_s) {
  ChannelError worst;
  for (const auto& [node, keys] : dense.rotations) {
    for (double t = 0.0; t <= duration_s; t += 0.001) {
      const double error =
          RotationAngleDeg(WorldRotation(dense, node, t), WorldRotation(other, node, t));
      if (error > worst.error.worst) worst = {{error, t}, node};
    }
  }
  return worst;
}

ChannelError WorstWeightError(const PlayedAnimation& dense, const PlayedAnimation& other,
                              double duration_s) {
  ChannelError worst;
  std::vector<double> times;
  for (double t = 0.0; t <= duration_s; t += 0.001) times.push_back(t);
  for (const auto& [node, keys] : dense.weights) {
    const PlayedAnimation::Weights& mine = other.weights.at(node);
    const KeyError error = LinearKeyError(keys.t, keys.w, mine.t, mine.w, keys.width, times);
    if (error.worst > worst.error.worst) worst = {error, node};
  }
  return worst;
}

// Float32 key times shift the played curve by up to ~1e-7 of a segment.
constexpr double kSlack = 1.0001;

struct Bakes {
  PlayedAnimation dense, reduced;
};

Bakes BakeBoth(const TempDir& dir, const std::vector<std::string>& args,
               const std::vector<std::string>& reduction = {}) {
  for (const bool all : {true, false}) {
    std::vector<std::string> run = args;
    run.insert(run.end(), {"--out", dir.Path(all ? "dense.glb" : "reduced.glb")});
    if (all) {
      run.insert(run.end(), {"--keys", "all"});
    } else {
      run.insert(run.end(), reduction.begin(), reduction.end());
    }
    const testing::CliResult result = RunCli(run);
    EXPECT_EQ(result.exit_code, 0) << result.err;
  }
  const std::string verdict = testing::Validate(dir.Path("reduced.glb"));
  EXPECT_EQ(verdict.rfind("errors=0 warnings=0 ", 0), 0u) << verdict;
  return {ReadAnimation(dir.Path("dense.glb")), ReadAnimation(dir.Path("reduced.glb"))};
}

struct BakeErrors {
  ChannelError rotation, weight;
};
// Both key errors of the reduced bake over [0, duration_s], printed with the key counts.
BakeErrors MeasureReduced(const Bakes& bakes, double duration_s) {
  const BakeErrors errors = {WorstRotationError(bakes.dense, bakes.reduced, duration_s),
                             WorstWeightError(bakes.dense, bakes.reduced, duration_s)};
  std::printf(
      "keys: %zu reduced of %zu dense; worst rotation error %.4f deg (node %d, t=%.3f s), "
      "worst weight error %.5f (node %d, t=%.3f s)\n",
      bakes.reduced.keys, bakes.dense.keys, errors.rotation.error.worst, errors.rotation.node,
      errors.rotation.error.at_t, errors.weight.error.worst, errors.weight.node,
      errors.weight.error.at_t);
  return errors;
}

TEST(GltfKeys, ARealHeadsetSessionStaysWithinTheStatedErrorAtEveryInstant) {
  // 60 s of a recorded headset session at 60 fps, the paper model, into the
  // demo head (neck, head, two eyes, a blink morph).
  const TempDir dir;
  const Bakes bakes =
      BakeBoth(dir, {"bake", "--character", kDemo, "--viewer", kSession, "--duration", "60",
                     "--fps", "60", "--seed", "1", "--model", "paper"});
  const auto [rotation, weight] = MeasureReduced(bakes, 60.0);
  EXPECT_LE(rotation.error.worst, kDefaultMaxRotationErrorDeg * kSlack);
  EXPECT_GT(rotation.error.worst, 0.5 * kDefaultMaxRotationErrorDeg);  // the budget is used
  EXPECT_LE(weight.error.worst, kDefaultMaxWeightError * kSlack);
  EXPECT_LT(bakes.reduced.keys, bakes.dense.keys / 7);
}

TEST(GltfKeys, EveryChannelKindOfANaturalBakeStaysWithinItsErrorAndTheErrorsAreSettable) {
  // natural into the VRM cube: torso (chest), neck, head, eyes, and a weights
  // channel with the blink and the lids' lookUp/lookDown morphs; tighter
  // errors than the defaults.
  const TempDir dir;
  const std::string cube = testing::CopyVrmCube(dir);
  const Bakes bakes = BakeBoth(
      dir, {"bake", "--character", cube, "--viewer", kWalk, "--model", "natural", "--seed", "6"},
      {"--max-error-deg", "0.02", "--max-weight-error", "0.002"});
  EXPECT_EQ(bakes.reduced.rotations.size(), 4u);  // chest, head, eyes (the cube has no neck)
  const auto [rotation, weight] = MeasureReduced(bakes, 40.0);
  EXPECT_LE(rotation.error.worst, 0.02 * kSlack);
  EXPECT_GT(rotation.error.worst, 0.01);
  EXPECT_LE(weight.error.worst, 0.002 * kSlack);
  EXPECT_GT(weight.error.worst, 0.0005);
  EXPECT_LT(bakes.reduced.keys, bakes.dense.keys / 3);
}

TEST(GltfKeys, ABakeLongerThanAKeyWindowStaysWithinTheErrorAcrossWindows) {
  // 40 s at 1000 fps: 40,001 frames, keyed in windows of 16,384 frames (two
  // whole windows and a part). Every channel keeps a key where each window
  // ends; the error holds across them, and the bake (streamed, its data in
  // scratch files) is byte for byte what a batch (in memory) writes, into a
  // GLB and into a VRM Animation.
  const TempDir dir;
  const std::vector<std::string> args = {"bake",  "--character", kDemo,    "--viewer", kWalk,
                                         "--fps", "1000",        "--seed", "2"};
  const Bakes bakes = BakeBoth(dir, args);
  const auto [rotation, weight] = MeasureReduced(bakes, 40.0);
  EXPECT_LE(rotation.error.worst, kDefaultMaxRotationErrorDeg * kSlack);
  // Key times are float32 (good to 2e-6 s near 40 s): keys are chosen at the
  // times the file keeps, so the error holds as they play (a blink's weight
  // moves up to about 1 per 0.07 s: chosen at exact times, keys 1 ms apart
  // played off by up to 3e-5).
  EXPECT_LE(weight.error.worst, kDefaultMaxWeightError * kSlack);
  EXPECT_LT(bakes.reduced.keys, bakes.dense.keys / 20);
  for (const double boundary : {16.384, 32.768}) {
    for (const auto& [node, keys] : bakes.reduced.rotations) {
      const bool kept = std::any_of(keys.t.begin(), keys.t.end(),
                                    [&](double t) { return std::fabs(t - boundary) < 1e-5; });
      EXPECT_TRUE(kept) << "node " << node << " has no key at " << boundary << " s";
    }
  }
  const testing::CliResult batch =
      RunCli({"batch", "--character", kDemo, "--viewer", kWalk, "--fps", "1000", "--seeds", "2",
              "--out", dir.Path("batch_{seed}.glb")});
  ASSERT_EQ(batch.exit_code, 0) << batch.err;
  EXPECT_EQ(testing::ReadFile(dir.Path("batch_2.glb")), testing::ReadFile(dir.Path("reduced.glb")));
  // A VRM Animation likewise: streamed, and in memory by a batch.
  std::vector<std::string> vrma = args;
  vrma.insert(vrma.end(), {"--out", dir.Path("take.vrma")});
  const testing::CliResult streamed = RunCli(vrma);
  ASSERT_EQ(streamed.exit_code, 0) << streamed.err;
  const testing::CliResult vrma_batch =
      RunCli({"batch", "--character", kDemo, "--viewer", kWalk, "--fps", "1000", "--seeds", "2",
              "--out", dir.Path("batch_{seed}.vrma")});
  ASSERT_EQ(vrma_batch.exit_code, 0) << vrma_batch.err;
  EXPECT_EQ(testing::ReadFile(dir.Path("batch_2.vrma")), testing::ReadFile(dir.Path("take.vrma")));
  const std::string verdict = testing::Validate(dir.Path("take.vrma"));
  EXPECT_EQ(verdict.rfind("errors=0 warnings=0 ", 0), 0u) << verdict;
}

TEST(GltfKeys, TheAddOnsBoneKeysOfABakeLongerThanAWindowAreABatchsWithAKeyAtEachWindowEnd) {
  // A track with the add-on's bones (a head file with `bones`), 40 s at
  // 1000 fps: written as the bake runs, byte for byte what a batch writes in
  // memory, every bone keeping the frame where each window ends.
  const TempDir dir;
  const std::string head = SourcePath("tests/fuzz/corpus/head/head_with_bones.json");
  const testing::CliResult streamed = RunCli(
      {"bake", "--head", head, "--viewer", kWalk, "--fps", "1000", "--out", dir.Path("take.json")});
  ASSERT_EQ(streamed.exit_code, 0) << streamed.err;
  const testing::CliResult batch =
      RunCli({"batch", "--head", head, "--viewer", kWalk, "--fps", "1000", "--seeds", "0", "--out",
              dir.Path("b_{seed}.json")});
  ASSERT_EQ(batch.exit_code, 0) << batch.err;
  const std::string track = testing::ReadFile(dir.Path("take.json"));
  EXPECT_EQ(testing::ReadFile(dir.Path("b_0.json")), track);
  const nlohmann::json bones = nlohmann::json::parse(track)["bones"];
  ASSERT_EQ(bones.size(), 4u);
  for (const nlohmann::json& bone : bones) {
    const std::vector<size_t> keys = bone["keys"].get<std::vector<size_t>>();
    EXPECT_TRUE(std::is_sorted(keys.begin(), keys.end()));
    EXPECT_EQ(std::adjacent_find(keys.begin(), keys.end()), keys.end()) << "a key twice";
    for (const size_t boundary : {size_t{16384}, size_t{32768}}) {
      EXPECT_TRUE(std::binary_search(keys.begin(), keys.end(), boundary)) << boundary;
    }
    EXPECT_EQ(keys.back(), 40000u);
  }
}

TEST(GltfKeys, ALongBakesBlinkKeysKeepFloat32TimesOfTheirOwn) {
  // Key times are float32 from the animation's start: 0.5 ms apart past
  // 4,096 s. A blink's closed keys fall between frames, some within a float
  // step of one; those are left out (the frame already is the key), so every
  // sampler's times increase strictly, as glTF requires (this bake wrote 5
  // equal times before).
  const TempDir dir;
  std::ofstream(dir.Path("still.csv"))
      << "t,px,py,pz,qx,qy,qz,qw\n0,0,1.65,1.2,0,0,0,1\n9000,0,1.65,1.2,0,0,0,1\n";
  const testing::CliResult result =
      RunCli({"bake", "--character", kDemo, "--viewer", dir.Path("still.csv"), "--seed", "1",
              "--out", dir.Path("long.glb")});
  ASSERT_EQ(result.exit_code, 0) << result.err;
  const std::string verdict = testing::Validate(dir.Path("long.glb"));
  EXPECT_EQ(verdict.rfind("errors=0 warnings=0 ", 0), 0u) << verdict;
  const GltfCharacter file = testing::LoadCharacter(dir.Path("long.glb"));
  const ordered_json& animation = file.json["animations"].back();
  for (const ordered_json& sampler : animation["samplers"]) {
    const std::vector<float> times = AccessorFloats(file, sampler["input"].get<size_t>());
    for (size_t i = 1; i < times.size(); ++i) {
      ASSERT_LT(times[i - 1], times[i]) << "key " << i;
    }
  }
}

TEST(GltfKeys, GuaranteedErrorAgainstGltfTransformResample) {
  // gltf-transform's `resample` (its defaults) on the same dense file is what a
  // pipeline would use today: it drops keys its neighbours nearly interpolate,
  // with no bound on how far the dropped ones add up.
  const TempDir dir;
  for (const auto& [viewer, duration] :
       {std::pair<std::string, double>{kSession, 60.0}, {kWalk, 40.0}}) {
    const Bakes bakes =
        BakeBoth(dir, {"bake", "--character", kDemo, "--viewer", viewer, "--duration",
                       std::to_string(duration), "--fps", "60", "--seed", "1", "--model", "paper"});
    const testing::CliResult resampled = testing::RunShell(
        "'" + SourcePath("tools/validator/node_modules/.bin/gltf-transform") + "' resample '" +
        dir.Path("dense.glb") + "' '" + dir.Path("resampled.glb") + "'");
    ASSERT_EQ(resampled.exit_code, 0) << resampled.out;
    const PlayedAnimation resample = ReadAnimation(dir.Path("resampled.glb"));
    const ChannelError ours = WorstRotationError(bakes.dense, bakes.reduced, duration);
    const ChannelError theirs = WorstRotationError(bakes.dense, resample, duration);
    const ChannelError theirs_weight = WorstWeightError(bakes.dense, resample, duration);
    std::printf(
        "%s: dense %zu keys; reduced %zu keys, worst %.4f deg; resample %zu keys, worst "
        "%.4f deg (node %d, t=%.3f s), weights %.5f\n",
        viewer.c_str(), bakes.dense.keys, bakes.reduced.keys, ours.error.worst, resample.keys,
        theirs.error.worst, theirs.node, theirs.error.at_t, theirs_weight.error.worst);
    EXPECT_LE(ours.error.worst, kDefaultMaxRotationErrorDeg * kSlack);
    EXPECT_GT(theirs.error.worst, 2.5 * ours.error.worst);
    EXPECT_LE(double(bakes.reduced.keys), 1.1 * double(resample.keys));
    // Allowed the error resample happened to reach, reduction needs far fewer keys.
    char allowed[32];
    std::snprintf(allowed, sizeof allowed, "%.4f", theirs.error.worst);
    const testing::CliResult same_error =
        RunCli({"bake", "--character", kDemo, "--viewer", viewer, "--duration",
                std::to_string(duration), "--fps", "60", "--seed", "1", "--model", "paper",
                "--max-error-deg", allowed, "--out", dir.Path("same_error.glb")});
    ASSERT_EQ(same_error.exit_code, 0) << same_error.err;
    const PlayedAnimation at_their_error = ReadAnimation(dir.Path("same_error.glb"));
    const ChannelError ours_there = WorstRotationError(bakes.dense, at_their_error, duration);
    std::printf("  at resample's error (%s deg): %zu keys, %.2f of resample's, worst %.4f deg\n",
                allowed, at_their_error.keys, double(at_their_error.keys) / double(resample.keys),
                ours_there.error.worst);
    // The same bake (paper, seed 1) held to the error resample reached (as
    // given, to 4 decimals): within it, with fewer keys than resample kept.
    EXPECT_LE(ours_there.error.worst, std::stod(allowed) * kSlack);
    EXPECT_LT(at_their_error.keys, resample.keys);
  }
}

}  // namespace
}  // namespace gazebake
