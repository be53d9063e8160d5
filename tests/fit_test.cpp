// `gazebake fit`, `preview` and `heatmap`.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "gazebake_io/fit.h"
#include "gazebake_io/model_io.h"
#include "gazebake_io/pictures.h"
#include "test_support.h"

namespace gazebake {
namespace {

using testing::ReadFile;
using testing::RunCli;
using testing::SourcePath;
using testing::TempDir;

// Every region twice in a cycle in session a (with hand-picked durations), and
// PLE -> PN -> PLE in session b. Counted within sessions only.
const char* kHandMade =
    "session,t0,t1,region\n"
    "a,0.0,0.1,PUP\na,0.2,0.3,PLE\na,0.4,0.6,PRE\na,0.7,0.8,PFL\na,0.9,1.0,PFR\na,1.1,1.2,PN\n"
    "a,1.3,1.4,PM\na,1.5,1.6,PDN\na,1.7,1.9,PUP\na,2.0,2.2,PLE\na,2.3,2.4,PRE\na,2.5,2.6,PFL\n"
    "a,2.7,2.8,PFR\na,2.9,3.0,PN\na,3.1,3.2,PM\na,3.3,3.4,PDN\na,3.5,3.6,PUP\n"
    "b,0.0,0.3,PLE\nb,0.5,0.6,PN\nb,0.8,1.1,PLE\n";

TEST(Fit, HandMadeInputGivesTheHandComputedFractions) {
  const auto sessions = io::ParseFixationCsv(kHandMade, "hand.csv");
  ASSERT_TRUE(sessions.ok()) << sessions.status().message();
  const auto fit = io::FitModel(sessions.value(), io::FitOptions{});
  ASSERT_TRUE(fit.ok()) << fit.status().message();
  const auto& p = std::get<MarkovSequence>(fit.value().model.sequence).transitions;
  auto P = [&](Region from, Region to) {
    return p[size_t(RegionIndex(from))][size_t(RegionIndex(to))];
  };
  // PLE: to PRE twice (session a), to PN once (session b).
  EXPECT_EQ(P(Region::kPLE, Region::kPRE), 2.0 / 3.0);
  EXPECT_EQ(P(Region::kPLE, Region::kPN), 1.0 / 3.0);
  // PN: to PM twice, to PLE once.
  EXPECT_EQ(P(Region::kPN, Region::kPM), 2.0 / 3.0);
  EXPECT_EQ(P(Region::kPN, Region::kPLE), 1.0 / 3.0);
  // PUP -> PLE twice; the session change (a's last PUP, b's first PLE) is no transition.
  EXPECT_EQ(P(Region::kPUP, Region::kPLE), 1.0);
  EXPECT_EQ(fit.value().transition_counts[size_t(RegionIndex(Region::kPUP))]
                                         [size_t(RegionIndex(Region::kPLE))],
            2);
  EXPECT_EQ(P(Region::kPDN, Region::kPUP), 1.0);
  EXPECT_EQ(P(Region::kPRE, Region::kPRE), 0.0);
  // PLE durations 0.1, 0.2, 0.3, 0.3: mean 0.225, sample SD sqrt(0.0275 / 3).
  const DurationModel& ple = std::get<MarkovSequence>(fit.value().model.sequence)
                                 .durations[size_t(RegionIndex(Region::kPLE))];
  const double d[] = {0.3 - 0.2, 2.2 - 2.0, 0.3 - 0.0, 1.1 - 0.8};
  const double mean = (d[0] + d[1] + d[2] + d[3]) / 4;
  double squares = 0;
  for (double x : d) squares += (x - mean) * (x - mean);
  EXPECT_DOUBLE_EQ(ple.mean_s, mean);
  EXPECT_DOUBLE_EQ(ple.sd_s, std::sqrt(squares / 3));
  EXPECT_NEAR(ple.mean_s, 0.225, 1e-12);
  // Ties for the first region go to the paper's order: PUP (a) before PLE (b).
  EXPECT_EQ(std::get<MarkovSequence>(fit.value().model.sequence).initial_region, Region::kPUP);

  io::FitOptions smoothed;
  smoothed.smoothing = 0.5;
  const auto with_smoothing = io::FitModel(sessions.value(), smoothed);
  ASSERT_TRUE(with_smoothing.ok());
  EXPECT_EQ(std::get<MarkovSequence>(with_smoothing.value().model.sequence)
                .transitions[size_t(RegionIndex(Region::kPLE))][size_t(RegionIndex(Region::kPRE))],
            2.5 / 7.0);
}

TEST(Fit, TheFittedModelIsAModelFileBakeAccepts) {
  const TempDir dir;
  dir.Write("hand.csv", kHandMade);
  const auto fit =
      RunCli({"fit", dir.Path("hand.csv"), "-o", dir.Path("model.json"), "--bootstrap", "50"});
  ASSERT_EQ(fit.exit_code, 0) << fit.err;
  EXPECT_NE(fit.out.find("bootstrap 95% intervals"), std::string::npos);
  EXPECT_NE(fit.out.find("PUP: only 3 fixations (fewer than 30)"), std::string::npos) << fit.out;
  const auto bake = RunCli({"bake", "--viewer", SourcePath("examples/still_viewer.csv"), "--model",
                            dir.Path("model.json"), "--out", dir.Path("t.json")});
  ASSERT_EQ(bake.exit_code, 0) << bake.err;
  EXPECT_EQ(nlohmann::json::parse(ReadFile(dir.Path("t.json")))["model"], "fitted");
}

// Bake a long track with a known model, fit its fixations: the model comes back.
TEST(Fit, ABakedTracksFixationsGiveBackTheModel) {
  const TempDir dir;
  dir.Write("still.csv", "t,px,py,pz,qx,qy,qz,qw\n0,0,1.65,1.2,0,0,0,1\n1800,0,1.65,1.2,0,0,0,1\n");
  ASSERT_EQ(RunCli({"bake", "--model", "paper", "--viewer", dir.Path("still.csv"), "--seed", "31",
                    "--fps", "10", "--out", dir.Path("track.json")})
                .exit_code,
            0);
  const auto fit = RunCli({"fit", dir.Path("track.json"), "-o", dir.Path("fitted.json")});
  ASSERT_EQ(fit.exit_code, 0) << fit.err;
  const auto fitted = io::ParseModelJson(ReadFile(dir.Path("fitted.json")), "fitted.json");
  ASSERT_TRUE(fitted.ok()) << fitted.status().message();
  const GazeModel paper = PaperModel();
  const auto track = nlohmann::json::parse(ReadFile(dir.Path("track.json")));
  std::array<int, kRegionCount> from_counts{};
  std::array<int, kRegionCount> fixation_counts{};
  std::string previous;
  for (const auto& e : track["events"]) {
    if (e["type"] != "fixation" || e.contains("truncated")) continue;
    if (!previous.empty()) ++from_counts[size_t(RegionIndex(*RegionFromCode(previous)))];
    previous = e["region"].get<std::string>();
    ++fixation_counts[size_t(RegionIndex(*RegionFromCode(previous)))];
  }
  for (int from = 0; from < kRegionCount; ++from) {
    const double n = from_counts[size_t(from)];
    ASSERT_GT(n, 300);
    for (int to = 0; to < kRegionCount; ++to) {
      const double p =
          std::get<MarkovSequence>(paper.sequence).transitions[size_t(from)][size_t(to)];
      EXPECT_NEAR(
          std::get<MarkovSequence>(fitted.value().sequence).transitions[size_t(from)][size_t(to)],
          p, 4 * std::sqrt(p * (1 - p) / n))
          << from << "->" << to;
    }
    const DurationModel& truth = std::get<MarkovSequence>(paper.sequence).durations[size_t(from)];
    const DurationModel& got =
        std::get<MarkovSequence>(fitted.value().sequence).durations[size_t(from)];
    const int count = fixation_counts[size_t(from)];
    EXPECT_NEAR(got.mean_s, truth.mean_s, 4 * truth.sd_s / std::sqrt(double(count))) << from;
  }
}

TEST(Fit, RawSamplesGoThroughFixationDetection) {
  // Two sessions of 100 Hz samples dwelling on the left eye, the nose, the right eye.
  std::string csv = "session,t,x,y\n";
  const double centres[][2] = {{-0.032, 0.0}, {0.0, -0.04}, {0.032, 0.0}};
  for (const char* session : {"s1", "s2"}) {
    double t = 0.0;
    for (int visit = 0; visit < 9; ++visit) {
      const auto& c = centres[visit % 3];
      for (int k = 0; k < 20; ++k, t += 0.01) {
        const double jitter = 0.001 * ((k * 7) % 5 - 2);
        csv += std::string(session) + "," + std::to_string(t) + "," +
               std::to_string(c[0] + jitter) + "," + std::to_string(c[1] - jitter) + "\n";
      }
      t += 0.03;  // a saccade: no samples
    }
  }
  const auto raw = io::ParseGazeSampleCsv(csv, "raw.csv");
  ASSERT_TRUE(raw.ok()) << raw.status().message();
  const auto detected =
      io::DetectFixations(raw.value(), io::DefaultFaceRegions(), io::FixationDetection{});
  ASSERT_TRUE(detected.ok()) << detected.status().message();
  ASSERT_EQ(detected.value().sessions.size(), 2u);
  const auto& fixations = detected.value().sessions[0].fixations;
  ASSERT_EQ(fixations.size(), 9u);
  EXPECT_EQ(fixations[0].region, Region::kPLE);
  EXPECT_EQ(fixations[1].region, Region::kPN);
  EXPECT_EQ(fixations[2].region, Region::kPRE);
  EXPECT_NEAR(fixations[0].t1 - fixations[0].t0, 0.19, 1e-9);
}

double Share(const std::array<double, kRegionCount>& shares, Region region) {
  return shares[size_t(RegionIndex(region))];
}

TEST(Heatmap, PaperGazeLandsMostlyOnTheEyesAndNoseAndFaceTrackingOnTheNose) {
  const ViewerTrajectory viewer(testing::StillViewer(300));
  BakeSpec spec;
  spec.settings.duration_s = 300;
  spec.model = PaperModel();
  io::LoadedTrack paper{{}, RunBake(spec, viewer), {}};
  paper.header.fps = 30;
  const auto shares = io::RegionShares(paper, io::DefaultFaceRegions());
  const double eyes_and_nose =
      Share(shares, Region::kPLE) + Share(shares, Region::kPRE) + Share(shares, Region::kPN);
  EXPECT_GT(eyes_and_nose, 0.5);
  for (Region other : {Region::kPUP, Region::kPFL, Region::kPFR, Region::kPM, Region::kPDN}) {
    EXPECT_LT(Share(shares, other), Share(shares, Region::kPLE)) << RegionCode(other);
  }
  spec.model = FaceTrackingModel();
  io::LoadedTrack tracking{{}, RunBake(spec, viewer), {}};
  tracking.header.fps = 30;
  const auto tracking_shares = io::RegionShares(tracking, io::DefaultFaceRegions());
  EXPECT_GT(Share(tracking_shares, Region::kPN), 0.99);
  // The grid behind the picture holds the same time.
  const io::HeatmapGrid grid = io::AccumulateHeatmap(tracking);
  double in_grid = 0.0;
  for (double s : grid.seconds) in_grid += s;
  EXPECT_NEAR(in_grid, grid.total_seconds, 1e-6);
}

bool IsPng(const std::string& bytes, int width, int height) {
  if (bytes.size() < 33 || bytes.compare(0, 8, "\x89PNG\r\n\x1a\n") != 0) return false;
  auto u32 = [&](size_t at) {
    return (uint32_t(uint8_t(bytes[at])) << 24) | (uint32_t(uint8_t(bytes[at + 1])) << 16) |
           (uint32_t(uint8_t(bytes[at + 2])) << 8) | uint32_t(uint8_t(bytes[at + 3]));
  };
  if (bytes.compare(12, 4, "IHDR") != 0 || int(u32(16)) != width || int(u32(20)) != height)
    return false;
  // Walk the chunks to IEND.
  size_t at = 8;
  bool idat = false;
  while (at + 12 <= bytes.size()) {
    const uint32_t length = u32(at);
    const std::string type = bytes.substr(at + 4, 4);
    idat |= type == "IDAT";
    if (type == "IEND") return idat && at + 12 == bytes.size();
    at += 12 + length;
  }
  return false;
}

TEST(Pictures, PreviewAndHeatmapOpenAsSvgAndPng) {
  const TempDir dir;
  for (const char* duration : {"5", "600"}) {
    const std::string track = dir.Path(std::string("t") + duration + ".json");
    dir.Write("still.csv",
              "t,px,py,pz,qx,qy,qz,qw\n0,0,1.65,1.2,0,0,0,1\n600,0,1.65,1.2,0,0,0,1\n");
    ASSERT_EQ(RunCli({"bake", "--model", "paper", "--viewer", dir.Path("still.csv"), "--duration",
                      duration, "--out", track})
                  .exit_code,
              0);
    for (const char* kind : {"preview", "heatmap"}) {
      const std::string png = dir.Path(std::string(kind) + duration + ".png");
      const std::string svg = dir.Path(std::string(kind) + duration + ".svg");
      ASSERT_EQ(RunCli({kind, track, "-o", png}).exit_code, 0);
      ASSERT_EQ(RunCli({kind, track, "-o", svg}).exit_code, 0);
      const bool preview = std::string(kind) == "preview";
      EXPECT_TRUE(IsPng(ReadFile(png), preview ? 1600 : 760, preview ? 940 : 920)) << png;
      const std::string text = ReadFile(svg);
      EXPECT_EQ(text.rfind("<?xml", 0), 0u) << svg;
      EXPECT_NE(text.find("<svg"), std::string::npos);
      EXPECT_NE(text.find("</svg>"), std::string::npos);
      // Long tracks stay small: lines are reduced to the pixels they cover.
      EXPECT_LT(text.size(), 3'000'000u) << svg;
    }
  }
  const auto wrong = RunCli({"preview", dir.Path("t5.json"), "-o", dir.Path("p.jpg")});
  EXPECT_EQ(wrong.exit_code, 2);
  EXPECT_NE(wrong.err.find("must be .svg or .png"), std::string::npos);
}

struct BadFit {
  std::string name;
  std::string file;     // written as input.csv
  std::string regions;  // written as regions.json when not empty
  std::string expected;
};
void PrintTo(const BadFit& run, std::ostream* os) { *os << run.name; }
class FitBadInput : public ::testing::TestWithParam<BadFit> {};

TEST_P(FitBadInput, ExitsWithTwoNamesTheLineAndWritesNothing) {
  const TempDir dir;
  dir.Write("input.csv", GetParam().file);
  std::vector<std::string> args = {
      "fit", dir.Path("input.csv"), "-o", dir.Path("model.json"), "--smoothing",
      "1",   "--allow-sparse"};
  if (!GetParam().regions.empty()) {
    dir.Write("regions.json", GetParam().regions);
    args.insert(args.end(), {"--regions", dir.Path("regions.json")});
  }
  const auto result = RunCli(args);
  EXPECT_EQ(result.exit_code, 2) << result.out;
  EXPECT_NE(result.err.find(GetParam().expected), std::string::npos)
      << "stderr: " << result.err << "\nwanted: " << GetParam().expected;
  EXPECT_FALSE(std::filesystem::exists(dir.Path("model.json")));
}

const std::string kRegionsHead =
    R"({"format":"gazebake-face-regions","version":1,"face":[-0.1,-0.16,0.1,0.12],"regions":{)";
const std::string kRegionsTail =
    R"("PLE":[-0.055,-0.02,-0.012,0.025],"PRE":[0.012,-0.02,0.055,0.025],"PN":[-0.02,-0.055,0.02,-0.02],"PFL":[-0.08,-0.075,-0.02,-0.02],"PFR":[0.02,-0.075,0.08,-0.02],"PM":[-0.02,-0.095,0.02,-0.055],"PDN":[-0.03,-0.135,0.03,-0.095]}})";

INSTANTIATE_TEST_SUITE_P(
    Fit, FitBadInput,
    ::testing::Values(
        BadFit{"UnknownRegion", "session,t0,t1,region\na,0,0.1,PLE\na,0.2,0.3,EYE\n", "",
               "input.csv:3: column region: unknown region code 'EYE'"},
        BadFit{"EndBeforeStart", "session,t0,t1,region\na,0,0.1,PLE\na,0.5,0.3,PRE\n", "",
               "input.csv:3: t1 is before t0"},
        BadFit{"EmptySession", "session,t0,t1,region\na,0,0.1,PLE\n,0.2,0.3,PRE\n", "",
               "input.csv:3: column session: empty session name"},
        BadFit{"OverlappingFixations", "session,t0,t1,region\na,0,0.5,PLE\na,0.2,0.3,PRE\n", "",
               "input.csv:3: starts before the previous fixation"},
        BadFit{"BadHeader", "who,when,where\n", "",
               "input.csv:1: expected the header session,t0,t1,region"},
        BadFit{"NotANumber", "session,t0,t1,region\na,zero,0.1,PLE\n", "",
               "input.csv:2: column t0: 'zero' is not a number"},
        BadFit{"RawTimeBackwards", "session,t,x,y\na,0,0,0\na,0,0,0\n", "",
               "input.csv:3: time does not increase"},
        BadFit{"RawNoFixation", "session,t,x,y\na,0,0.5,0.5\na,0.01,0.5,0.5\na,0.1,0.5,0.5\n", "",
               "session 'a': no fixation detected"},
        BadFit{"RectanglesOverlap", "session,t,x,y\na,0,0,0\n",
               kRegionsHead + R"("PUP":[-0.06,0.0,0.06,0.09],)" + kRegionsTail,
               "regions.PUP and regions.PLE overlap"},
        BadFit{"RectangleLeavesTheFace", "session,t,x,y\na,0,0,0\n",
               kRegionsHead + R"("PUP":[-0.06,0.025,0.06,0.2],)" + kRegionsTail,
               "regions.PUP: leaves the face"},
        BadFit{
            "RectangleUnknownRegion", "session,t,x,y\na,0,0,0\n",
            kRegionsHead + R"("FOO":[0,0,0.01,0.01],"PUP":[-0.06,0.025,0.06,0.09],)" + kRegionsTail,
            "regions.FOO: unknown region code"}),
    [](const ::testing::TestParamInfo<BadFit>& param_info) { return param_info.param.name; });

}  // namespace
}  // namespace gazebake
