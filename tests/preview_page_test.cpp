// `gazebake view`'s page in a real browser: Debian's Chromium, headless,
// driven by playwright-core (tests/browser/preview.mjs) from file://. The
// page's own state (window.gazebakePreview) is scrubbed to fixation times and
// its eye directions compared with the track's.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "gazebake_io/track_io.h"
#include "test_support.h"

namespace gazebake {
namespace {

using testing::CliResult;
using testing::RunCli;
using testing::RunShell;
using testing::SourcePath;
using testing::TempDir;

const std::string kWalk = SourcePath("examples/walkaround.json");
const std::string kDemo = SourcePath("examples/character/demo_head.glb");

struct Scrubbed {
  size_t frame;  // the track frame the page is scrubbed to
  double t;
};

// Three fixations (early, middle, late): the frame nearest each one's middle.
std::vector<Scrubbed> FixationFrames(const GazeTrack& track) {
  std::vector<const GazeEvent*> fixations;
  for (const GazeEvent& event : track.events) {
    if (event.type == EventType::kFixation && !event.truncated && event.t1 - event.t0 > 0.2) {
      fixations.push_back(&event);
    }
  }
  std::vector<Scrubbed> picked;
  if (fixations.size() < 3) return picked;
  for (size_t i : {size_t{0}, fixations.size() / 2, fixations.size() - 1}) {
    const double middle = 0.5 * (fixations[i]->t0 + fixations[i]->t1);
    size_t best = 0;
    for (size_t k = 0; k < track.frames.size(); ++k) {
      if (std::fabs(track.frames.t[k] - middle) < std::fabs(track.frames.t[best] - middle))
        best = k;
    }
    picked.push_back({best, track.frames.t[best]});
  }
  return picked;
}

Vec3 ToVec3(const nlohmann::json& value) {
  return Vec3(value[0].get<double>(), value[1].get<double>(), value[2].get<double>()).normalized();
}

// Opens `page` with tests/browser/preview.mjs, scrubbed to `times` (comma-
// separated seconds), and returns its report; null (and a failure) if the
// script failed. The screenshot goes into the build tree for a look
// (wherever the test runs from), as `shot_name`.
nlohmann::json OpenInChromium(const std::string& page, const std::string& times,
                              const std::string& shot_name) {
  const std::string shot =
      (std::filesystem::path(GAZEBAKE_CLI).parent_path().parent_path() / shot_name).string();
  const CliResult browser =
      RunShell("node '" + SourcePath("tests/browser/preview.mjs") + "' --page '" + page +
               "' --times " + times + " --screenshot '" + shot + "'");
  EXPECT_EQ(browser.exit_code, 0) << browser.out;
  if (browser.exit_code != 0) return nullptr;
  return nlohmann::json::parse(browser.out.substr(
      browser.out.rfind("\n{") == std::string::npos ? 0 : browser.out.rfind("\n{") + 1));
}

// Bakes (track, and the character when given), writes the page, opens it.
// With `scene`, the bake and the page are of that scene (and the model).
void ExpectPagePlaysTheBake(const std::string& character, const std::string& shot_name,
                            const std::string& scene = "", const std::string& model = "paper") {
  const TempDir dir;
  const std::string track_path = dir.Path("bake.json");
  const std::string looked_at = scene.empty() ? "--viewer" : "--scene";
  const std::string source = scene.empty() ? kWalk : scene;
  std::vector<std::string> bake = {"bake",   looked_at, source,       "--model", model,
                                   "--seed", "7",       "--duration", "20",      "--out"};
  std::vector<std::string> track_args = bake;
  track_args.push_back(track_path);
  if (!character.empty()) track_args.insert(track_args.end(), {"--character", character});
  CliResult run = RunCli(track_args);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  std::string input = track_path;
  std::vector<std::string> view = {"view"};
  if (!character.empty()) {
    input = dir.Path("bake.glb");
    std::vector<std::string> glb_args = bake;
    glb_args.insert(glb_args.end(), {input, "--character", character});
    run = RunCli(glb_args);
    ASSERT_EQ(run.exit_code, 0) << run.err;
  }
  const std::string page = dir.Path("preview.html");
  view.insert(view.end(), {input, "-o", page, looked_at, source});
  if (!character.empty()) view.insert(view.end(), {"--track", track_path});
  run = RunCli(view);
  ASSERT_EQ(run.exit_code, 0) << run.err;

  auto loaded = io::LoadTrack(track_path);
  ASSERT_TRUE(loaded.ok()) << loaded.status().message();
  const TrackFrames& frames = loaded.value().track.frames;
  const std::vector<Scrubbed> scrubbed = FixationFrames(loaded.value().track);
  ASSERT_EQ(scrubbed.size(), 3u);
  std::string times;
  for (const Scrubbed& s : scrubbed) {
    times += (times.empty() ? "" : ",") + nlohmann::json(s.t).dump();
  }
  // The screenshot is kept in the build tree; the test checks it is not blank.
  const nlohmann::json report = OpenInChromium(page, times, shot_name);
  ASSERT_FALSE(report.is_null());
  EXPECT_TRUE(report["console_errors"].empty()) << report["console_errors"].dump();
  EXPECT_TRUE(report["page_errors"].empty()) << report["page_errors"].dump();
  EXPECT_TRUE(report["errors"].empty()) << report["errors"].dump();
  EXPECT_TRUE(report["requests"].empty()) << "the page fetched: " << report["requests"].dump();
  EXPECT_GT(report["played"].get<double>(), 0.1) << "play did not move the clock";
  EXPECT_GT(report["distinct_colours"].get<int>(), 50) << "the screenshot looks blank";
  ASSERT_EQ(report["samples"].size(), 3u);
  for (size_t i = 0; i < 3; ++i) {
    const nlohmann::json& sample = report["samples"][i];
    EXPECT_NEAR(sample["t"].get<double>(), scrubbed[i].t, 1e-9);
    const size_t k = scrubbed[i].frame;
    // The demo head and the stand-in both face +Z: the body rotation is the identity.
    const Vec3 left = frames.head_rotation[k] * frames.left_eye_rotation[k] * Vec3::UnitZ();
    const Vec3 right = frames.head_rotation[k] * frames.right_eye_rotation[k] * Vec3::UnitZ();
    EXPECT_LT(RadToDeg(AngleBetween(ToVec3(sample["left"]), left)), 1.0) << "t=" << scrubbed[i].t;
    EXPECT_LT(RadToDeg(AngleBetween(ToVec3(sample["right"]), right)), 1.0) << "t=" << scrubbed[i].t;
  }
}

class PreviewPage : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(std::filesystem::exists(SourcePath("tests/browser/node_modules/playwright-core")))
        << "run tools/install-deps.sh --test (npm ci in tests/browser)";
    ASSERT_TRUE(std::filesystem::exists("/usr/bin/chromium")) << "install Debian's chromium";
  }
};

TEST_F(PreviewPage, TrackPlaysOnAStandInHead) { ExpectPagePlaysTheBake("", "preview_track.png"); }

// A scene: the other people and the ball on their paths, the rays to the one looked at.
TEST_F(PreviewPage, SceneTrackPlaysWithEveryTarget) {
  ExpectPagePlaysTheBake("", "preview_scene.png", SourcePath("examples/conversation/scene.json"),
                         "attentive");
}

TEST_F(PreviewPage, BakedCharacterPlaysItsOwnAnimation) {
  ExpectPagePlaysTheBake(kDemo, "preview_character.png");
}

// Names from the inputs reach the page as text, never as markup: a track file
// named like an <img> element with a handler, in a scene whose person is
// "</script><!--<script>..." and whose object is another <img>. The page
// runs (no error, it plays), shows the file name as the title's text, and
// has no element with a handler, no image but its own, and no global the
// names tried to set.
TEST_F(PreviewPage, HostileNamesShowAsText) {
  const TempDir dir;
  const std::string person = "</script><!--<script>window.injected=1//";
  const std::string object = "<img src=x onerror=window.injected=2>";
  const nlohmann::json scene = {
      {"format", "gazebake-scene"},
      {"version", 1},
      {"targets",
       {{{"id", person}, {"kind", "person"}, {"position", {0, 1.65, 1.2}}},
        {{"id", object}, {"kind", "object"}, {"position", {0.3, 1.0, 0.8}}}}},
      {"conversation", {{{"speaker", person}, {"t0", 1.0}, {"t1", 5.0}}}}};
  dir.Write("scene.json", scene.dump());
  const std::string name = "take<img src=x onerror=window.injected=3>.json";
  const std::string track = dir.Path(name);
  CliResult run = RunCli({"bake", "--scene", dir.Path("scene.json"), "--model", "attentive",
                          "--duration", "20", "--out", track});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const std::string page = dir.Path("page.html");
  run = RunCli({"view", track, "--scene", dir.Path("scene.json"), "-o", page});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const nlohmann::json report = OpenInChromium(page, "2,6,12", "preview_hostile.png");
  ASSERT_FALSE(report.is_null());
  EXPECT_TRUE(report["page_errors"].empty()) << report["page_errors"].dump();
  EXPECT_TRUE(report["errors"].empty()) << report["errors"].dump();
  EXPECT_GT(report["played"].get<double>(), 0.1) << "the page does not play";
  EXPECT_EQ(report["title_text"], "gazebake: " + name);
  EXPECT_EQ(report["document_title"], "gazebake: " + name);
  EXPECT_EQ(report["handlers"], 0);      // no element with an event handler
  EXPECT_EQ(report["stray_images"], 0);  // the heat map is the page's one image, a data: URI
  EXPECT_EQ(report["injected"], false);
}

// The committed bundle (compiled into gazebake) is what build.sh makes from
// viewer.js and the pinned three.js: nobody edits it by hand.
TEST(PreviewBundle, IsBuiltFromThePinnedSources) {
  const TempDir dir;
  const CliResult built =
      RunShell("'" + SourcePath("baker/preview/build.sh") + "' '" + dir.Path("bundle.js") + "'");
  ASSERT_EQ(built.exit_code, 0) << built.out;
  EXPECT_TRUE(testing::ReadFile(dir.Path("bundle.js")) ==
              testing::ReadFile(SourcePath("baker/preview/preview_bundle.js")))
      << "baker/preview/preview_bundle.js is stale: run baker/preview/build.sh";
}

struct BadView {
  std::string name;
  std::vector<std::string> args;  // {dir}: the test folder
  std::string expected;
};
void PrintTo(const BadView& view, std::ostream* os) { *os << view.name; }

class PreviewBadInput : public ::testing::TestWithParam<BadView> {};

TEST_P(PreviewBadInput, ExitsWithTwoSaysWhyAndWritesNothing) {
  const TempDir dir;
  ASSERT_EQ(
      RunCli({"bake", "--viewer", kWalk, "--duration", "2", "--out", dir.Path("t.json")}).exit_code,
      0);
  ASSERT_EQ(RunCli({"bake", "--viewer", kWalk, "--duration", "2", "--character", kDemo,
                    "--animation-name", "other", "--out", dir.Path("other.glb")})
                .exit_code,
            0);
  ASSERT_EQ(RunCli({"bake", "--viewer", kWalk, "--duration", "2", "--character", kDemo, "--out",
                    dir.Path("d.gltf")})
                .exit_code,
            0);
  std::filesystem::create_symlink("t.json", dir.Path("t_link.html"));
  const size_t before = testing::CountFiles(dir.Path(""));
  const CliResult run = RunCli(testing::InDir(GetParam().args, dir));
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.err.find(GetParam().expected), std::string::npos) << run.err;
  EXPECT_EQ(std::count(run.err.begin(), run.err.end(), '\n'), 1) << run.err;
  EXPECT_EQ(testing::CountFiles(dir.Path("")), before) << "a failed view left a file";
}

INSTANTIATE_TEST_SUITE_P(
    Preview, PreviewBadInput,
    ::testing::Values(
        BadView{"NotHtml",
                {"view", "{dir}/t.json", "-o", "{dir}/page.png"},
                "page.png: the page must be .html"},
        BadView{"NotATrack",
                {"view", kWalk, "-o", "{dir}/page.html"},
                "walkaround.json: format: missing"},
        BadView{"UnknownKind",
                {"view", SourcePath("examples/still_viewer.csv"), "-o", "{dir}/page.html"},
                "still_viewer.csv: view a track (.json) or a baked character"},
        BadView{"NoGazeAnimation",
                {"view", "{dir}/other.glb", "-o", "{dir}/page.html"},
                "other.glb: no animation named 'gaze'"},
        BadView{"GltfCharacter",
                {"view", "{dir}/d.gltf", "-o", "{dir}/page.html"},
                "d.gltf: view a .glb or .vrm"},
        BadView{"TrackTwice",
                {"view", "{dir}/t.json", "--track", "{dir}/t.json", "-o", "{dir}/page.html"},
                "--track: the input is a track already"},
        // Over the track by its own name the extension check refuses it; an
        // .html name that is the track (a link) reaches the identity check.
        BadView{"OutputIsInputNotHtml",
                {"view", "{dir}/t.json", "-o", "{dir}/t.json"},
                "t.json: the page must be .html"},
        BadView{"OutputIsInputThroughALink",
                {"view", "{dir}/t.json", "-o", "{dir}/t_link.html"},
                "t_link.html: is an input of this run"}),
    [](const ::testing::TestParamInfo<BadView>& param_info) { return param_info.param.name; });

}  // namespace
}  // namespace gazebake
