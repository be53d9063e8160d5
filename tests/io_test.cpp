#include <sys/stat.h>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>

#include "gazebake/random.h"
#include "gazebake/simulation.h"

#include "gazebake_io/face_layout_io.h"
#include "gazebake_io/file_io.h"
#include "gazebake_io/model_io.h"
#include "gazebake_io/track_io.h"
#include "gazebake_io/viewer_io.h"
#include "test_support.h"

namespace gazebake::io {
namespace {

std::string ErrorOf(const Status& status) { return status.ok() ? "(ok)" : status.message(); }

TEST(ViewerCsv, ReadsKeyframes) {
  const auto raw = ParseViewerCsv(
      "t,px,py,pz,qx,qy,qz,qw\n0,0,1.6,1,0,0,0,1\r\n0.5, 0.1,1.6,1,0,0.1,0,0.99\n\n", "v.csv");
  ASSERT_TRUE(raw.ok()) << ErrorOf(raw.status());
  ASSERT_EQ(raw.value().keyframes.size(), 2u);
  EXPECT_DOUBLE_EQ(raw.value().keyframes[1].t, 0.5);
  EXPECT_DOUBLE_EQ(raw.value().keyframes[1].position.x(), 0.1);
  EXPECT_DOUBLE_EQ(raw.value().keyframes[1].rotation.y(), 0.1);
  EXPECT_DOUBLE_EQ(raw.value().keyframes[1].rotation.w(), 0.99);
}

struct BadInput {
  std::string text;
  std::string expected;  // in the message
};

TEST(ViewerCsv, RejectsBadInputNamingTheLine) {
  const std::vector<BadInput> cases = {
      {"", "v.csv: empty file"},
      {"time,x,y,z\n", "v.csv:1: expected the header t,px,py,pz,qx,qy,qz,qw"},
      {"t,px,py,pz,qx,qy,qz,qw\n", "v.csv: no keyframes"},
      {"t,px,py,pz,qx,qy,qz,qw\n0,0,0,0,0,0,0\n", "v.csv:2: expected 8 comma-separated values"},
      {"t,px,py,pz,qx,qy,qz,qw\n0,0,0,zero,0,0,0,1\n",
       "v.csv:2: column pz: 'zero' is not a number"},
      {"t,px,py,pz,qx,qy,qz,qw\n0,0,0,0,0,0,0,1\n0,0,0,0,0,0,0,1\n", "v.csv:3: time 0"},
      {"t,px,py,pz,qx,qy,qz,qw\n1,0,0,0,0,0,0,1\n0.5,0,0,0,0,0,0,1\n", "does not increase"},
      {"t,px,py,pz,qx,qy,qz,qw\nnan,0,0,0,0,0,0,1\n", "v.csv:2: time is not finite"},
      {"t,px,py,pz,qx,qy,qz,qw\n0,0,0,0,0,0,0,0\n", "v.csv:2: rotation is a zero quaternion"},
      {"t,px,py,pz,qx,qy,qz,qw\n0,0,0,0,nan,0,0,1\n", "v.csv:2: rotation is not finite"},
      {"t,px,py,pz,qx,qy,qz,qw\n0,inf,0,0,0,0,0,1\n", "v.csv:2: position is not finite"},
  };
  for (const BadInput& c : cases) {
    const auto raw = ParseViewerCsv(c.text, "v.csv");
    ASSERT_FALSE(raw.ok()) << c.text;
    EXPECT_NE(raw.status().message().find(c.expected), std::string::npos)
        << "got: " << raw.status().message() << "\nwanted: " << c.expected;
  }
}

TEST(ViewerJson, ReadsKeyframes) {
  const auto raw =
      ParseViewerJson(R"({"keyframes":[{"t":0,"position":[0,1.6,1],"rotation":[0,0,0,1]},)"
                      R"({"t":2,"position":[1,1.6,1],"rotation":[0,0.2,0,0.98]}]})",
                      "v.json");
  ASSERT_TRUE(raw.ok()) << ErrorOf(raw.status());
  EXPECT_DOUBLE_EQ(raw.value().keyframes[1].rotation.y(), 0.2);
  EXPECT_DOUBLE_EQ(raw.value().keyframes[1].position.x(), 1.0);
}

TEST(ViewerJson, RejectsBadInputNamingTheField) {
  const std::vector<BadInput> cases = {
      {"{", "v.json:1:2: invalid JSON"},
      {"[]", "v.json: the document: expected a JSON object"},
      {"{}", "v.json: keyframes: missing"},
      {R"({"keyframes":[]})", "v.json: keyframes: the array is empty"},
      {R"({"keyframes":[{"t":0,"position":[0,0],"rotation":[0,0,0,1]}]})",
       "v.json: keyframes[0].position: expected an array of 3 numbers"},
      {R"({"keyframes":[{"t":0,"position":[0,0,0],"rotation":[0,0,1]}]})",
       "keyframes[0].rotation: expected [x, y, z, w]"},
      {R"({"keyframes":[{"t":"0","position":[0,0,0],"rotation":[0,0,0,1]}]})",
       "keyframes[0].t: expected a number"},
      {R"({"keyframes":[{"t":0,"position":[0,0,0],"rotation":[0,0,0,0]}]})",
       "v.json: keyframes[0]: rotation is a zero quaternion"},
      {R"({"keyframes":[{"t":0,"position":[0,0,0],"rotation":[0,0,0,1]},)"
       R"({"t":0,"position":[0,0,0],"rotation":[0,0,0,1]}]})",
       "v.json: keyframes[1]: time 0"},
      {R"({"keyframes":[{"t":0,"pos":[0,0,0],"rotation":[0,0,0,1]}]})",
       "keyframes[0].pos: unknown field"},
  };
  for (const BadInput& c : cases) {
    const auto raw = ParseViewerJson(c.text, "v.json");
    ASSERT_FALSE(raw.ok()) << c.text;
    EXPECT_NE(raw.status().message().find(c.expected), std::string::npos)
        << "got: " << raw.status().message() << "\nwanted: " << c.expected;
  }
}

TEST(ViewerFile, UnknownExtensionAndMissingFile) {
  EXPECT_NE(ErrorOf(ReadViewerFile("walk.dat").status()).find("unknown viewer format"),
            std::string::npos);
  EXPECT_NE(ErrorOf(ReadViewerFile("/nonexistent/walk.csv").status()).find("/nonexistent/walk.csv"),
            std::string::npos);
}

TEST(ModelFile, EveryPresetRoundTrips) {
  for (const std::string& name : PresetNames()) {
    const GazeModel model = PresetModel(name).value();
    const std::string text = ModelToJson(model);
    const auto parsed = ParseModelJson(text, name + ".json");
    ASSERT_TRUE(parsed.ok()) << ErrorOf(parsed.status());
    EXPECT_EQ(ModelToJson(parsed.value()), text) << name;
    EXPECT_EQ(ModelHash(parsed.value()), ModelHash(model));
  }
}

TEST(ModelFile, OptionalSectionsDefaultToThePaperValues) {
  const auto parsed =
      ParseModelJson(R"({"format":"gazebake-model","version":1,"name":"mine",)"
                     R"("sequence":{"type":"cycle","steps":[{"region":"PLE","duration_s":0.3}]}})",
                     "mine.json");
  ASSERT_TRUE(parsed.ok()) << ErrorOf(parsed.status());
  EXPECT_EQ(std::get<CycleSequence>(parsed.value().sequence).steps.size(), 1u);
  EXPECT_DOUBLE_EQ(parsed.value().head.yaw_limit_deg, 76.4);
  EXPECT_DOUBLE_EQ(parsed.value().eye_range_deg, 20.0);
}

// The paper preset's text with one substitution applied.
std::string PaperWith(const std::string& from, const std::string& to) {
  std::string text = ModelToJson(PaperModel());
  const size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return text.replace(at, from.size(), to);
}

TEST(ModelFile, RejectsInvalidModelsNamingTheField) {
  const std::vector<BadInput> cases = {
      {"not json", "m.json:1:2: invalid JSON"},
      {PaperWith("\"gazebake-model\"", "\"other\""), "m.json: format: expected \"gazebake-model\""},
      {PaperWith("\"version\": 1", "\"version\": 2"), "m.json: version"},
      {PaperWith("\"PUP\": 0.1,", "\"PUP\": 0.2,"),
       "m.json: sequence.transitions.PUP: row sums to 1.1"},
      {PaperWith("\"PUP\": 0.1,", "\"PUP\": -0.1,"), "sequence.transitions.PUP.PUP"},
      {PaperWith("\"PUP\": 0.1,", "\"PXX\": 0.1,"),
       "sequence.transitions.PUP.PXX: unknown region code"},
      {PaperWith("\"PUP\": 0.1,", "\"PUP\": \"0.1\","),
       "sequence.transitions.PUP.PUP: expected a number"},
      {PaperWith("\"initial_region\": \"PFR\"", "\"initial_region\": \"EYE\""),
       "sequence.initial_region: unknown region code 'EYE'"},
      {PaperWith("\"sd_s\": 0.15", "\"sd_s\": -0.15"),
       "sequence.durations.PUP.sd_s: a standard deviation cannot be negative"},
      {PaperWith("\"distribution\": \"lognormal\"", "\"distribution\": \"gamma\""),
       "sequence.durations.PUP.distribution"},
      {PaperWith("\"type\": \"markov\"", "\"type\": \"hmm\""), "sequence.type: 'hmm'"},
      {PaperWith("\"yaw_limit_deg\": 76.4", "\"yaw_limit_deg\": 200"), "head.yaw_limit_deg"},
      {PaperWith("\"interval_mean_s\": 3.5", "\"interval_mean_s\": 3.5, \"typo\": 1"),
       "blinks.typo: unknown field"},
      {PaperWith("\"mode\": \"when_target_leaves_eye_range\"", "\"mode\": \"sometimes\""),
       "head.mode: 'sometimes'"},
      // The head's mode and its coordination law must agree.
      {PaperWith("\"mode\": \"when_target_leaves_eye_range\"", "\"mode\": \"always_track_face\"")
           .replace(0, 1, "{\"head_coordination\": {\"law\": \"graded\"},"),
       "head.mode: always_track_face cannot be combined with head_coordination.law \"graded\""},
      {PaperWith("{", "{\"head_coordination\": {\"law\": \"tracking\"},"),
       "head.mode: when_target_leaves_eye_range contradicts head_coordination.law \"tracking\""},
  };
  for (const BadInput& c : cases) {
    const auto parsed = ParseModelJson(c.text, "m.json");
    ASSERT_FALSE(parsed.ok()) << c.expected;
    EXPECT_NE(parsed.status().message().find(c.expected), std::string::npos)
        << "got: " << parsed.status().message() << "\nwanted: " << c.expected;
  }
  // NaN cannot be written in JSON; a row with a missing region is caught instead.
  std::string text = ModelToJson(PaperModel());
  const size_t row = text.find("\"PDN\": {\n        \"PUP\"");
  ASSERT_NE(row, std::string::npos);
  text.replace(row, 5, "\"XXX\"");
  EXPECT_NE(ErrorOf(ParseModelJson(text, "m.json").status()).find("sequence.transitions.XXX"),
            std::string::npos);
}

// The attentive preset's text with one substitution applied.
std::string AttentiveWith(const std::string& from, const std::string& to) {
  std::string text = ModelToJson(AttentiveModel());
  const size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return text.replace(at, from.size(), to);
}

TEST(ModelFile, RejectsBadGazeShiftPursuitAndTurnTakingFieldsNamingThem) {
  const std::vector<BadInput> cases = {
      {AttentiveWith("\"oculomotor_range_deg\": 45.0", "\"oculomotor_range_deg\": 10.0"),
       "head_coordination.oculomotor_range_deg: smaller than eyes.range_deg"},
      {AttentiveWith("\"oculomotor_range_deg\": 45.0", "\"oculomotor_range_deg\": 90.0"),
       "head_coordination.oculomotor_range_deg"},
      {AttentiveWith("\"follow_deg\": 15.0", "\"follow_deg\": -1.0"),
       "head_coordination.follow_deg"},
      {AttentiveWith("\"latency_cv\": 0.5", "\"latency_cv\": \"wide\""),
       "head_coordination.latency_cv"},
      {AttentiveWith("\"head_free_per_deg_s\": 0.0025", "\"head_free_per_deg_s\": 1.0"),
       "saccade.head_free_per_deg_s"},
      {AttentiveWith("\"duration_cv\": 0.1", "\"duration_cv\": -0.1"), "saccade.duration_cv"},
      {AttentiveWith("\"saturation_deg_s\": 150.0", "\"saturation_deg_s\": 5000.0"),
       "pursuit.saturation_deg_s"},
      {AttentiveWith("\"speaking_rate_factor\": 1.5", "\"speaking_rate_factor\": -2"),
       "blinks.speaking_rate_factor"},
      {AttentiveWith("\"anticipation_share\": 0.4", "\"anticipation_share\": 1.5"),
       "anticipation_share"},
      {AttentiveWith("\"end_look_s\": 1.0", "\"end_look_s\": -1.0"), "end_look_s"},
      {AttentiveWith("\"speaker_latency_cv\": 0.4", "\"speaker_latency_cv\": 50"),
       "speaker_latency_cv"},
  };
  for (const BadInput& c : cases) {
    const auto parsed = ParseModelJson(c.text, "m.json");
    ASSERT_FALSE(parsed.ok()) << c.expected;
    EXPECT_NE(parsed.status().message().find(c.expected), std::string::npos)
        << "got: " << parsed.status().message() << "\nwanted: " << c.expected;
  }
  // Every new field round-trips, and paper's file has none of them.
  const auto attentive = ParseModelJson(ModelToJson(AttentiveModel()), "m.json");
  ASSERT_TRUE(attentive.ok()) << attentive.status().message();
  EXPECT_EQ(ModelToJson(attentive.value()), ModelToJson(AttentiveModel()));
  for (const char* field : {"oculomotor_range_deg", "follow_deg", "head_free_from_deg",
                            "saturation_deg_s", "speaking_rate_factor", "anticipation_share"}) {
    EXPECT_EQ(ModelToJson(PaperModel()).find(field), std::string::npos) << field;
  }
}

TEST(ModelFile, LoadModelFindsPresetsAndFiles) {
  EXPECT_EQ(LoadModel("simple").value().name, "simple");
  EXPECT_NE(ErrorOf(LoadModel("no-such-model").status()).find("unknown model 'no-such-model'"),
            std::string::npos);
  const testing::TempDir dir;
  dir.Write("m.json", ModelToJson(RandomModel()));
  EXPECT_EQ(LoadModel(dir.Path("m.json")).value().name, "random");
}

TEST(FaceLayoutFile, ReadsAFullCalibrationAndRejectsPartialOnes) {
  const std::string good =
      R"({"format":"gazebake-face-layout","version":1,"tracked_to_origin":[0,0,0.05],"regions":{)"
      R"("PUP":[0,0.06,0],"PLE":[-0.03,0,0],"PRE":[0.03,0,0],"PFL":[-0.06,-0.04,0],)"
      R"("PFR":[0.06,-0.04,0],"PN":[0,-0.04,-0.02],"PM":[0,-0.07,0],"PDN":[0,-0.11,0]}})";
  const auto layout = ParseFaceLayoutJson(good, "f.json");
  ASSERT_TRUE(layout.ok()) << ErrorOf(layout.status());
  EXPECT_DOUBLE_EQ(layout.value().tracked_to_origin.z(), 0.05);
  EXPECT_DOUBLE_EQ(layout.value().Offset(Region::kPLE).x(), -0.03);

  std::string missing = good;
  missing.replace(missing.find("\"PDN\":[0,-0.11,0]"), 17, "\"PXX\":[0,-0.11,0]");
  EXPECT_NE(ErrorOf(ParseFaceLayoutJson(missing, "f.json").status()).find("f.json: regions.PXX"),
            std::string::npos);
  std::string far = good;
  far.replace(far.find("[0,0.06,0]"), 10, "[0,6,0]");
  EXPECT_NE(ErrorOf(ParseFaceLayoutJson(far, "f.json").status()).find("regions.PUP"),
            std::string::npos);
}

TEST(TrackJson, FormatsNumbersDeterministically) {
  EXPECT_EQ(FormatFixed(0.0, 6), "0");
  EXPECT_EQ(FormatFixed(-0.0000001, 6), "0");
  EXPECT_EQ(FormatFixed(1.5, 6), "1.5");
  EXPECT_EQ(FormatFixed(-2.25, 4), "-2.25");
  EXPECT_EQ(FormatFixed(76.4, 4), "76.4");
  EXPECT_EQ(FormatFixed(30, 6), "30");
}

// As printf's "%.*f" trimmed, which the track was written with before: every
// magnitude, ties and near-ties at each decimal count, negative zero.
TEST(TrackJson, FormatsNumbersAsPrintfDid) {
  auto printf_fixed = [](double value, int decimals) {
    char buffer[400];
    std::snprintf(buffer, sizeof buffer, "%.*f", decimals, value);
    std::string text(buffer);
    if (text.find('.') != std::string::npos) {
      while (text.back() == '0') text.pop_back();
      if (text.back() == '.') text.pop_back();
    }
    return text == "-0" ? std::string("0") : text;
  };
  Rng rng(5, RandomStream::kRegion);
  int compared = 0;
  for (int k = 0; k < 100000; ++k) {
    const int decimals = k % 10;
    double value = rng.Uniform(-1.0, 1.0) * std::pow(10.0, rng.Uniform(-12.0, 12.0));
    // Halves at the last decimal (a tie in decimal, rounded by the binary value).
    if (k % 7 == 0)
      value = (std::round(value * std::pow(10.0, decimals)) + 0.5) / std::pow(10.0, decimals);
    ASSERT_EQ(FormatFixed(value, decimals), printf_fixed(value, decimals))
        << std::hexfloat << value << " " << decimals;
    ++compared;
  }
  // Exact binary ties at the last decimal (0.125 at 2 decimals: to even),
  // and values of a track's magnitudes at its decimal counts.
  for (int k = 0; k < 200000; ++k) {
    const int decimals = k % 8;
    const double value = k % 2 == 0 ? std::ldexp(std::round(rng.Uniform(-1e6, 1e6)), -(k % 12))
                                    : rng.Uniform(-400.0, 400.0);
    ASSERT_EQ(FormatFixed(value, decimals), printf_fixed(value, decimals))
        << std::hexfloat << value << " " << decimals;
    ++compared;
  }
  // Around 2^52 after scaling, where the digits stop coming from a 52-bit
  // integer; the limits of double.
  for (int decimals : {0, 3, 6, 9}) {
    const double edge = std::ldexp(1.0, 52) / std::pow(10.0, decimals);
    for (double value : {edge, std::nextafter(edge, 0.0), std::nextafter(edge, 1e300), -edge}) {
      ASSERT_EQ(FormatFixed(value, decimals), printf_fixed(value, decimals))
          << std::hexfloat << value << " " << decimals;
    }
  }
  for (double value : {0.0, -0.0, 1e300, -1e300, 5e-324, -5e-324, 0.5, 1.5, 2.5, -0.5, -2.5, 0.125,
                       -0.375, 1e15 + 0.5, 4503599627370495.5, 0.9999999999}) {
    for (int decimals : {0, 1, 2, 6, 9, 20}) {
      ASSERT_EQ(FormatFixed(value, decimals), printf_fixed(value, decimals)) << value;
    }
  }
  EXPECT_EQ(compared, 300000);
}

// A track streamed chunk by chunk is TrackToJson's bytes, for models with and
// without their own channels (natural: head roll, torso, lids), and leaves
// only itself in the folder (its scratch files are unnamed).
TEST(TrackStream, WritesTrackToJsonsBytesChunkByChunk) {
  const testing::TempDir dir;
  const ViewerTrajectory viewer(testing::Walkaround());
  for (const char* preset : {"paper", "natural"}) {
    BakeSpec spec;
    spec.model = PresetModel(preset).value();
    spec.settings.seed = 3;
    spec.settings.fps = 60.0;
    spec.settings.duration_s = 12.0;
    ASSERT_TRUE(ValidateBake(spec, viewer).ok());
    TrackHeader header;
    header.seed = 3;
    header.model_name = preset;
    header.fps = 60.0;
    header.duration_s = 12.0;
    header.simulation_rate_hz = spec.settings.simulation_rate_hz;
    const std::string expected = TrackToJson(RunBake(spec, viewer), header, {});
    for (const size_t chunk : {size_t{1}, size_t{100}, size_t{100000}}) {
      const std::string path = dir.Path(std::string(preset) + ".json");
      BakeRun run(spec, viewer);
      TrackStreamWriter writer(path);
      TrackFrames frames;
      std::vector<GazeEvent> events;
      for (bool more = true; more;) {
        more = run.NextFrames(chunk, frames);
        ASSERT_TRUE(writer.Append(frames).ok());
        // The events too as they come (all at the end with the largest chunk).
        if (chunk < 100000) {
          run.TakeEvents(events);
          ASSERT_TRUE(writer.AppendEvents(events, nullptr).ok());
          events.clear();
        }
      }
      StagedOutputs staged;
      ASSERT_TRUE(writer.AppendEvents(run.Finish().events, nullptr).ok());
      ASSERT_TRUE(writer.Stage(header, staged).ok());
      ASSERT_TRUE(staged.Commit().ok());
      EXPECT_EQ(ReadTextFile(path).value(), expected) << preset << ", chunks of " << chunk;
      EXPECT_EQ(testing::CountFiles(dir.Path("")), 1u);
      std::filesystem::remove(path);
    }
  }
}

// Staging fails in a folder that is gone: an error naming the output, and
// nothing written.
TEST(TrackStream, AFolderThatCannotBeWrittenIsAnError) {
  const testing::TempDir dir;
  const std::string path = dir.Path("gone/take.json");
  TrackStreamWriter writer(path);
  TrackFrames frames;
  frames.t = {0.0};
  const Status appended = writer.Append(frames);
  ASSERT_FALSE(appended.ok());
  EXPECT_NE(appended.message().find(path), std::string::npos) << appended.message();
  EXPECT_EQ(testing::CountFiles(dir.Path("")), 0u);
}

TEST(AtomicWrite, ReplacesWholeFilesAndLeavesNothingOnFailure) {
  const testing::TempDir dir;
  const std::string path = dir.Path("out.json");
  ASSERT_TRUE(WriteFileAtomically(path, "first").ok());
  ASSERT_TRUE(WriteFileAtomically(path, "second").ok());
  EXPECT_EQ(testing::ReadFile(path), "second");
  EXPECT_FALSE(WriteFileAtomically(dir.Path("missing/out.json"), "x").ok());
  EXPECT_FALSE(WriteFileAtomically(dir.Path(""), "x").ok());
  size_t files = 0;
  for ([[maybe_unused]] const auto& entry : std::filesystem::directory_iterator(dir.Path(""))) {
    ++files;
  }
  EXPECT_EQ(files, 1u);  // no temporary left behind
}

}  // namespace
}  // namespace gazebake::io

namespace gazebake::io {
namespace {

const std::string kCorbillon = testing::SourcePath("../shared/data/hmd-corbillon-mmsys18");

TEST(CorbillonTrace, EulerAndQuaternionFilesGiveTheSameViewer) {
  ViewerSource euler;
  euler.path = kCorbillon + "/user1_euler.txt";
  ViewerSource quaternion;
  quaternion.path = kCorbillon + "/user1_quaternion.txt";
  const auto a = ReadViewer(euler);
  const auto b = ReadViewer(quaternion);
  ASSERT_TRUE(a.ok()) << a.status().message();
  ASSERT_TRUE(b.ok()) << b.status().message();
  ASSERT_EQ(a.value().keyframes.size(), 16053u);
  ASSERT_EQ(a.value().keyframes.size(), b.value().keyframes.size());
  double worst = 0.0;
  for (size_t i = 0; i < a.value().keyframes.size(); ++i) {
    worst = std::max(
        worst, a.value().keyframes[i].rotation.angularDistance(b.value().keyframes[i].rotation));
    ASSERT_EQ(a.value().keyframes[i].position, Vec3(0, 1.65, 1.2));
  }
  EXPECT_LT(worst, 1e-9);
}

TEST(CorbillonTrace, MapsItsFrameOntoTheViewers) {
  // Identity looks along the trace's +X, which is the viewer's -Z; a turn to the
  // left about the trace's +Z (up) is a turn about +Y.
  const double s = std::sqrt(0.5);
  const auto raw = ParseCorbillonTrace("timestamp viewpoint w x y z\n0 0 1 0 0 0\n1 0 " +
                                           std::to_string(s) + " 0 0 " + std::to_string(s) + "\n",
                                       "t.txt", Vec3(1, 2, 3));
  ASSERT_TRUE(raw.ok()) << raw.status().message();
  EXPECT_NEAR(raw.value().keyframes[0].rotation.angularDistance(Quat::Identity()), 0.0, 1e-12);
  const Vec3 forward = raw.value().keyframes[1].rotation * -Vec3::UnitZ();
  EXPECT_NEAR((forward - Vec3(-1, 0, 0)).norm(), 0.0, 1e-6);  // the viewer's left
  EXPECT_EQ(raw.value().keyframes[1].position, Vec3(1, 2, 3));
}

TEST(CorbillonTrace, RejectsBadInputNamingTheLine) {
  EXPECT_NE(ErrorOf(ParseCorbillonTrace("t w x y z\n", "t.txt", Vec3::Zero()).status())
                .find("t.txt:1: expected the header"),
            std::string::npos);
  EXPECT_NE(
      ErrorOf(ParseCorbillonTrace("timestamp viewpoint w x y z\n0 0 1 0 0\n", "t.txt", Vec3::Zero())
                  .status())
          .find("t.txt:2: expected 6 values"),
      std::string::npos);
  EXPECT_NE(ErrorOf(ParseCorbillonTrace("timestamp viewpoint w x y z\n0 0 1 0 q 0\n", "t.txt",
                                        Vec3::Zero())
                        .status())
                .find("t.txt:2: column y: 'q' is not a number"),
            std::string::npos);
  EXPECT_NE(ErrorOf(ParseCorbillonTrace("timestamp viewpoint w x y z\n0 0 0 0 0 0\n", "t.txt",
                                        Vec3::Zero())
                        .status())
                .find("t.txt:2: rotation is a zero quaternion"),
            std::string::npos);
  EXPECT_NE(ErrorOf(ParseCorbillonTrace("timestamp viewpoint w x y z\n1 0 1 0 0 0\n0.5 0 1 0 0 0\n",
                                        "t.txt", Vec3::Zero())
                        .status())
                .find("t.txt:3: time 0.5"),
            std::string::npos);
}

TEST(UnityConvention, MirrorsPositionsAndRotationsInZ) {
  const testing::TempDir dir;
  const double s = std::sin(DegToRad(15)), c = std::cos(DegToRad(15));
  dir.Write("u.csv", "t,px,py,pz,qx,qy,qz,qw\n0,1,2,3,0," + std::to_string(s) + ",0," +
                         std::to_string(c) + "\n");
  ViewerSource source;
  source.path = dir.Path("u.csv");
  source.convention = ViewerConvention::kUnity;
  const auto raw = ReadViewer(source);
  ASSERT_TRUE(raw.ok()) << raw.status().message();
  EXPECT_EQ(raw.value().keyframes[0].position, Vec3(1, 2, -3));
  // Unity's camera looks along +Z; turned 30 degrees about +Y it looks toward +X, which
  // mirrored is still +X; gazebake's viewer looks along -Z, so it turned -30 degrees.
  const Vec3 forward = raw.value().keyframes[0].rotation * -Vec3::UnitZ();
  EXPECT_NEAR((forward - Vec3(std::sin(DegToRad(30)), 0, -std::cos(DegToRad(30)))).norm(), 0.0,
              1e-6);
}

TEST(GltfViewer, FollowsAnAnimatedCameraNode) {
  ViewerSource source;
  source.path = testing::SourcePath("examples/camera_orbit.gltf");
  source.node = "ViewerCamera";
  const auto raw = ReadViewer(source);
  ASSERT_TRUE(raw.ok()) << raw.status().message();
  const auto& keys = raw.value().keyframes;
  ASSERT_EQ(keys.size(), 20u * 60 + 1);
  EXPECT_NEAR((keys.front().position - Vec3(0, 1.7, 1.3)).norm(), 0.0, 1e-6);
  // At t = 9 s the camera is 60 degrees to the character's left, looking at it.
  const ViewerPose at9 = ViewerTrajectory(raw.value()).Sample(9.0);
  EXPECT_NEAR(RadToDeg(std::atan2(at9.position.x(), at9.position.z())), 60.0, 1e-3);
  const Vec3 forward = at9.rotation * -Vec3::UnitZ();
  const Vec3 to_character = (Vec3(0, 1.6, 0) - at9.position).normalized();
  EXPECT_LT(RadToDeg(AngleBetween(forward, to_character)), 0.01);
}

TEST(GltfViewer, RejectsMissingNodesAndAnimations) {
  ViewerSource source;
  source.path = testing::SourcePath("examples/camera_orbit.gltf");
  EXPECT_NE(ErrorOf(ReadViewer(source).status()).find("needs --viewer-node"), std::string::npos);
  source.node = "Nope";
  EXPECT_NE(ErrorOf(ReadViewer(source).status()).find("no node named 'Nope'"), std::string::npos);
  source.node = "ViewerCamera";
  source.animation = "spin";
  EXPECT_NE(ErrorOf(ReadViewer(source).status()).find("no animation named 'spin'"),
            std::string::npos);
  ViewerSource csv;
  csv.path = testing::SourcePath("examples/still_viewer.csv");
  csv.node = "ViewerCamera";
  EXPECT_NE(ErrorOf(ReadViewer(csv).status()).find("--viewer-node applies to .glb/.gltf"),
            std::string::npos);
  ViewerSource unity;
  unity.path = kCorbillon + "/user1_euler.txt";
  unity.convention = ViewerConvention::kUnity;
  EXPECT_NE(ErrorOf(ReadViewer(unity).status()).find("Unity convention applies to .csv and .json"),
            std::string::npos);
}

}  // namespace
}  // namespace gazebake::io

namespace gazebake::io {
namespace {

// The hidden temporary files StagedOutputs keeps beside `name` until Commit.
std::vector<std::string> TemporariesOf(const std::string& folder, const std::string& name) {
  std::vector<std::string> found;
  for (const auto& entry : std::filesystem::directory_iterator(folder)) {
    if (entry.path().filename().string().rfind("." + name + ".tmp-", 0) == 0) {
      found.push_back(entry.path().string());
    }
  }
  return found;
}

// A rename failing part-way (here: the last output's finished file deleted
// under the run) puts back every output already renamed: replaced files hold
// their old bytes, new ones are gone, and nothing hidden is left.
TEST(StagedOutputs, ARenameFailingPartWayPutsBackWhatWasThere) {
  const testing::TempDir dir;
  dir.Write("a.json", "old a");
  dir.Write("c.json", "old c");
  StagedOutputs staged;
  for (const char* name : {"a.json", "b.json", "c.json"}) {
    ASSERT_TRUE(staged.Add(dir.Path(name), std::string("new ") + name).ok());
  }
  const std::vector<std::string> last = TemporariesOf(dir.Path(""), "c.json");
  ASSERT_EQ(last.size(), 1u);
  std::filesystem::remove(last.front());
  const Status committed = staged.Commit();
  ASSERT_FALSE(committed.ok());
  EXPECT_NE(committed.message().find("c.json: cannot rename the finished file into place"),
            std::string::npos)
      << committed.message();
  EXPECT_NE(committed.message().find("the 2 outputs already in place were put back"),
            std::string::npos)
      << committed.message();
  EXPECT_EQ(testing::ReadFile(dir.Path("a.json")), "old a");
  EXPECT_FALSE(std::filesystem::exists(dir.Path("b.json")));
  EXPECT_EQ(testing::ReadFile(dir.Path("c.json")), "old c");
  EXPECT_EQ(testing::CountFiles(dir.Path("")), 2u);
}

// The same run without the failure replaces all three (the control).
TEST(StagedOutputs, ACommitReplacesEveryOutputAndKeepsNoSecondName) {
  const testing::TempDir dir;
  dir.Write("a.json", "old a");
  StagedOutputs staged;
  for (const char* name : {"a.json", "b.json"}) {
    ASSERT_TRUE(staged.Add(dir.Path(name), std::string("new ") + name).ok());
  }
  ASSERT_TRUE(staged.Commit().ok());
  EXPECT_EQ(testing::ReadFile(dir.Path("a.json")), "new a.json");
  EXPECT_EQ(testing::ReadFile(dir.Path("b.json")), "new b.json");
  EXPECT_EQ(testing::CountFiles(dir.Path("")), 2u);
  struct stat info {};
  ASSERT_EQ(::stat(dir.Path("a.json").c_str(), &info), 0);
  EXPECT_EQ(info.st_nlink, 1u);
}

// A target made write-protected after it was staged stops the whole commit
// before any output is touched.
TEST(StagedOutputs, AWriteProtectedTargetStopsTheCommitBeforeAnyRename) {
  const testing::TempDir dir;
  dir.Write("a.json", "old a");
  dir.Write("b.json", "old b");
  StagedOutputs staged;
  ASSERT_TRUE(staged.Add(dir.Path("a.json"), "new a").ok());
  ASSERT_TRUE(staged.Add(dir.Path("b.json"), "new b").ok());
  ASSERT_EQ(::chmod(dir.Path("b.json").c_str(), 0444), 0);
  const Status committed = staged.Commit();
  ASSERT_FALSE(committed.ok());
  EXPECT_NE(committed.message().find("b.json: is write-protected"), std::string::npos)
      << committed.message();
  EXPECT_EQ(testing::ReadFile(dir.Path("a.json")), "old a");
  EXPECT_EQ(testing::ReadFile(dir.Path("b.json")), "old b");
  EXPECT_EQ(testing::CountFiles(dir.Path("")), 2u);
}

TEST(CheckOutputPath, RefusesAWriteProtectedFileEvenForRoot) {
  const testing::TempDir dir;
  dir.Write("kept.json", "x");
  EXPECT_TRUE(CheckOutputPath(dir.Path("kept.json")).ok());
  ASSERT_EQ(::chmod(dir.Path("kept.json").c_str(), 0444), 0);
  const Status checked = CheckOutputPath(dir.Path("kept.json"));
  ASSERT_FALSE(checked.ok());
  EXPECT_EQ(checked.message(), dir.Path("kept.json") +
                                   ": is write-protected; gazebake does not "
                                   "replace it");
}

}  // namespace
}  // namespace gazebake::io
