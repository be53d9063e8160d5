// The Blender add-on inside every Blender gazebake supports: Debian 12's own
// (3.4) and, when CMake is given GAZEBAKE_BLENDER_CHROOTS (tools/test.sh makes
// them with tools/blender-chroots.sh), the Blenders of Debian 13 "trixie" (4.3)
// and "sid" (5.x) in chroots that see this machine's /tmp and this repository.
#include <unistd.h>

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <sstream>

#include "gazebake_io/gltf_character.h"
#include "test_support.h"

namespace gazebake {
namespace {

using testing::RunShell;
using testing::SourcePath;
using testing::TempDir;

struct Blender {
  std::string name;    // for the test's name
  std::string prefix;  // what runs a command with it ("" or "chroot DIR ")
};
void PrintTo(const Blender& blender, std::ostream* os) { *os << blender.name; }

std::vector<Blender> Blenders() {
  std::vector<Blender> all = {{"Debian12", ""}};
  std::istringstream chroots(GAZEBAKE_BLENDER_CHROOTS);
  std::string dir;
  while (std::getline(chroots, dir, ':')) {  // CMake's list, ':'-joined
    if (dir.empty()) continue;
    std::string name = dir.substr(dir.find_last_of('/') + 1);
    name[0] = char(std::toupper(static_cast<unsigned char>(name[0])));
    // chroot needs root: through sudo when the tests run as another user.
    all.push_back({name, std::string(geteuid() == 0 ? "" : "sudo -n ") + "chroot '" + dir + "' "});
  }
  return all;
}

class BlenderAddon : public ::testing::TestWithParam<Blender> {
 protected:
  // `blender ARGS` in this Blender, with PATH reduced to the system's own folders.
  testing::CliResult Run(const std::string& args, const std::string& env = "") const {
    return RunShell(GetParam().prefix + "env PATH=/usr/bin:/bin " + env + " " + args);
  }
  std::string Version() const { return Run("blender --version").out; }
  // A headless script of tests/blender/ given the add-on, the baker and a fresh
  // work folder (SCRIPT -- ADDON_DIR BAKER WORK_DIR), as most tests here run.
  testing::CliResult RunScript(const std::string& script) const {
    const TempDir dir;
    return Run("blender -b --factory-startup --python '" + SourcePath("tests/blender/" + script) +
               "' -- '" + SourcePath("blender_addon") + "' '" + GAZEBAKE_CLI + "' '" +
               dir.Path("") + "'");
  }
};

// The script ended with PASS on a line of its own and exit code 0.
void ExpectPassed(const testing::CliResult& blender) {
  EXPECT_EQ(blender.exit_code, 0) << blender.out;
  EXPECT_NE(blender.out.find("\nPASS"), std::string::npos) << blender.out;
}

// The add-on's reading of the baker's answers (tests/blender/test_baker_answers.py,
// fake bakers): every bad answer one BakeError, a chatty baker never blocking.
TEST_P(BlenderAddon, TurnsEveryBadAnswerOfTheBakerIntoOneError) {
  const TempDir dir;
  const auto blender = Run("blender -b --factory-startup --python '" +
                           SourcePath("tests/blender/test_baker_answers.py") + "' -- '" +
                           SourcePath("blender_addon") + "' '" + dir.Path("") + "'");
  EXPECT_EQ(blender.exit_code, 0) << blender.out;
  EXPECT_NE(blender.out.find("\nPASS"), std::string::npos) << blender.out;
}

// Headless (tests/blender/test_addon.py): curves on the chosen bones, the eyes'
// aim, blinks, nothing of the user's animation lost (NLA track, push-down, save
// and reopen), the add-on's track equal to the CLI's, the error paths.
TEST_P(BlenderAddon, BakesWithoutLosingAnimation) {
  const auto blender = RunScript("test_addon.py");
  ExpectPassed(blender);
}

// A chest that twists and an armature that walks (tests/blender/test_body_motion.py):
// the eyes aim from where the head really is.
TEST_P(BlenderAddon, AimsFromTheMovingBody) {
  const auto blender = RunScript("test_body_motion.py");
  ExpectPassed(blender);
}

// Blender's own Rigify human (tests/blender/test_rigify.py): the metarig and a
// rig generated from it, every field found, the eyes on the region through the
// rig's own constraints, the head turning toward a viewer behind.
TEST_P(BlenderAddon, DrivesRigifyMetarigAndGeneratedRig) {
  const auto blender = RunScript("test_rigify.py");
  ExpectPassed(blender);
}

// The natural preset on a rig with a chest (tests/blender/test_natural.py): the
// chest keyed with the torso's turn, the head where the track says, the lid
// shape keys following the lid offsets; a paper bake leaves chest and lids alone.
TEST_P(BlenderAddon, NaturalTurnsTheChestAndMovesTheLids) {
  const auto blender = RunScript("test_natural.py");
  ExpectPassed(blender);
  // Its face has a blink shape key: no warning about blinks.
  EXPECT_EQ(blender.out.find("wrote no blinks"), std::string::npos) << blender.out;
}

// A scene (tests/blender/test_scene.py): the viewer and another person, a
// ball, who speaks from timeline markers or a file; the eyes look at the
// speaker through the rig; a target twice and a paper model are refused.
TEST_P(BlenderAddon, BakesAConversationWithTheViewerAnotherPersonAndABall) {
  const auto blender = RunScript("test_scene.py");
  ExpectPassed(blender);
}

// Speaking: Sound Strips (tests/blender/test_speech_strips.py): the sequencer's
// recordings named after a person or self give who speaks when, placed and
// cut as their strips are; a missing recording is refused, naming it.
TEST_P(BlenderAddon, DetectsWhoSpeaksFromTheSequencersSoundStrips) {
  const auto blender = RunScript("test_speech_strips.py");
  ExpectPassed(blender);
}

// Keys = Your Action (tests/blender/test_key_into_action.py): keys replaced over
// the frame range only, no new action or track, saved and reopened.
TEST_P(BlenderAddon, KeysIntoTheUsersActionOverTheRangeOnly) {
  const auto blender = RunScript("test_key_into_action.py");
  ExpectPassed(blender);
}

// Sampling (tests/blender/test_sampling.py): the scene evaluated at some frames
// and the rest interpolated, every sample within the stated tolerances of
// evaluating every frame, on a rig with a step, a nod between the evaluated
// frames and a noise modifier; without the key check the nod is missed.
TEST_P(BlenderAddon, SamplesSomeFramesWithinTheToleranceOfEveryFrame) {
  const auto blender = RunScript("test_sampling.py");
  ExpectPassed(blender);
}

// One undo step undoes a bake: this needs a window, so it runs under Xvfb.
// Rotation modes (tests/blender/test_rotation_modes.py): a head keyed in Euler,
// quaternions or axis-angle, baked over part of its action, as its own NLA
// track and into the action: outside the bake, and everywhere with the gaze
// muted or deleted, every bone plays as before within 1e-5. Without a blink
// shape or lid bones, the bake warns that it wrote no blinks.
TEST_P(BlenderAddon, KeepsTheUsersAnimationInEveryRotationMode) {
  const auto blender = RunScript("test_rotation_modes.py");
  ExpectPassed(blender);
  // Its rig has no blink shape key or lid bones: each bake says so, in one line.
  EXPECT_NE(blender.out.find("Warning: Bake Gaze: wrote no blinks: choose a Blink Mesh"),
            std::string::npos)
      << blender.out;
}

// Gaze over the user's animation (tests/blender/test_gaze_over_animation.py):
// a chest sway, a neck lean and a +-30 degree head turn kept; the chest and
// neck exactly, the head within the head law's limits of the user's, the
// eyes on the fixated region (p95 within 0.5 degrees); Replace as the control.
TEST_P(BlenderAddon, LaysTheGazeOverTheUsersAnimation) {
  const auto blender = RunScript("test_gaze_over_animation.py");
  ExpectPassed(blender);
  EXPECT_NE(blender.out.find("kept your animation of Head, Neck;"), std::string::npos)
      << blender.out;
}

// Names with a quote or a backslash (tests/blender/test_bone_names.py): the
// bones and the blink shape key they name are driven (their data paths escaped).
TEST_P(BlenderAddon, DrivesBonesAndShapeKeysWhoseNamesHoldQuotes) {
  ExpectPassed(RunScript("test_bone_names.py"));
}

TEST_P(BlenderAddon, OneUndoStepUndoesTheBake) {
  const TempDir dir;
  const auto blender =
      Run("timeout 150 xvfb-run -a -s '-screen 0 1280x720x24' blender "
          "--factory-startup --python '" +
          SourcePath("tests/blender/test_addon_undo.py") + "' -- '" + SourcePath("") + "' '" +
          GAZEBAKE_CLI + "' '" + dir.Path("") + "'");
  EXPECT_EQ(blender.exit_code, 0) << blender.out;
  EXPECT_NE(blender.out.find("UNDO_OK"), std::string::npos) << blender.out;
}

// From the panel the bake is modal (progress in the status bar); Esc cancels it
// and leaves the scene as it was (tests/blender/test_addon_cancel.py, under Xvfb
// with simulated events).
TEST_P(BlenderAddon, EscCancelsAModalBakeAndChangesNothing) {
  const TempDir dir;
  const auto blender =
      Run("timeout 150 xvfb-run -a -s '-screen 0 1280x720x24' blender "
          "--factory-startup --enable-event-simulate --python '" +
          SourcePath("tests/blender/test_addon_cancel.py") + "' -- '" + SourcePath("") + "' '" +
          GAZEBAKE_CLI + "' '" + dir.Path("") + "'");
  EXPECT_EQ(blender.exit_code, 0) << blender.out;
  EXPECT_NE(blender.out.find("CANCEL_OK"), std::string::npos) << blender.out;
}

// The packages installed as users install them, into a fresh user config, then
// a bake with the bundled baker and no gazebake on PATH.
TEST_P(BlenderAddon, InstallsFromTheZipsAndBakes) {
  const TempDir dir;
  const auto packaged = RunShell("'" + SourcePath("tools/package-addon.sh") + "' '" + dir.Path("") +
                                 "' '" + GAZEBAKE_CLI + "'");
  ASSERT_EQ(packaged.exit_code, 0) << packaged.out;
  const std::string version = Version();
  const bool extensions = version.find("Blender 3.") == std::string::npos &&
                          version.find("Blender 4.0") == std::string::npos &&
                          version.find("Blender 4.1") == std::string::npos;
  std::vector<std::string> kinds = {"addon"};
  if (extensions) kinds.push_back("extension");
  for (const std::string& kind : kinds) {
    const std::string user = dir.Path("user-" + kind);
    const auto blender =
        Run("blender -b --factory-startup --python '" +
                SourcePath("tests/blender/test_install.py") + "' -- '" +
                dir.Path("gazebake_blender_" + kind + ".zip") + "' " + kind + " '" + user + "'",
            "BLENDER_USER_CONFIG='" + user + "/config' BLENDER_USER_SCRIPTS='" + user +
                "/scripts' BLENDER_USER_EXTENSIONS='" + user + "/extensions'");
    EXPECT_EQ(blender.exit_code, 0) << kind << ": " << blender.out;
    EXPECT_NE(blender.out.find("\nPASS"), std::string::npos) << kind << ": " << blender.out;
  }
}

// Blender's own glTF importer brings a key-reduced bake in as it is (LINEAR
// keys, as many as the file has) and plays it as it plays the same bake with
// every frame keyed: world rotations within 0.05 degrees and the blink within
// 0.005, sampled ten times a frame (tests/blender/check_gltf_reduced.py;
// Blender blends quaternion keys by components, not slerp: the error holds).
TEST_P(BlenderAddon, ImportsAReducedGlbAndPlaysItAsEveryKey) {
  const TempDir dir;
  const std::string demo = SourcePath("examples/character/demo_head.glb");
  for (const char* keys : {"all", "reduced"}) {
    const testing::CliResult baked =
        testing::RunCli({"bake", "--character", demo, "--viewer",
                         SourcePath("examples/walkaround.json"), "--duration", "20", "--fps", "24",
                         "--keys", keys, "--out", dir.Path(std::string(keys) + ".glb")});
    ASSERT_EQ(baked.exit_code, 0) << baked.err;
  }
  const io::GltfCharacter reduced = testing::LoadCharacter(dir.Path("reduced.glb"));
  nlohmann::json expect = {{"nodes", {"LeftEye", "RightEye", "Head", "Neck"}},
                           {"shape_key", "Blink"},
                           {"duration_s", 20},
                           {"max_error_deg", 0.05},
                           {"max_weight_error", 0.005}};
  const auto& animation = reduced.json["animations"].back();
  for (const auto& channel : animation["channels"]) {
    if (channel["target"]["path"] != "rotation") continue;
    const auto& sampler = animation["samplers"][channel["sampler"].get<size_t>()];
    expect["keys"][reduced.nodes[channel["target"]["node"].get<size_t>()].name] =
        reduced.json["accessors"][sampler["input"].get<size_t>()]["count"];
  }
  dir.Write("expect.json", expect.dump());
  const auto blender =
      Run("blender -b --factory-startup --python '" +
          SourcePath("tests/blender/check_gltf_reduced.py") + "' -- '" + dir.Path("all.glb") +
          "' '" + dir.Path("reduced.glb") + "' '" + dir.Path("expect.json") + "'");
  EXPECT_EQ(blender.exit_code, 0) << blender.out;
  EXPECT_NE(blender.out.find("\nPASS"), std::string::npos) << blender.out;
}

INSTANTIATE_TEST_SUITE_P(Blenders, BlenderAddon, ::testing::ValuesIn(Blenders()),
                         [](const ::testing::TestParamInfo<Blender>& param_info) {
                           return param_info.param.name;
                         });

}  // namespace
}  // namespace gazebake
