// The track reader streams (docs/track-format.md, "Reading"): a file read a
// piece at a time gives what its text read whole gives, keeps only what is
// asked for, and names the same places in its messages; and the commands that
// read the largest track stay within their stated memory.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "gazebake/limits.h"
#include "gazebake_io/file_io.h"
#include "gazebake_io/pictures.h"
#include "gazebake_io/track_io.h"
#include "gazebake_io/track_stats.h"
#include "test_support.h"

namespace gazebake {
namespace {

using testing::ReadFile;
using testing::TempDir;

constexpr size_t kPieceBytes = io::kReadPieceBytes;

// A natural bake of 30 s at 1000 fps (30,001 frames, about 6.3 MB: six pieces).
std::string BakeLongTrack(const TempDir& dir) {
  dir.Write("still.csv", "t,px,py,pz,qx,qy,qz,qw\n0,0,1.65,1.2,0,0,0,1\n60,0.3,1.65,1.2,0,0,0,1\n");
  const std::string track = dir.Path("long.json");
  const auto bake =
      testing::RunCli({"bake", "--viewer", dir.Path("still.csv"), "--model", "natural", "--fps",
                       "1000", "--duration", "30", "--out", track});
  EXPECT_EQ(bake.exit_code, 0) << bake.err;
  return track;
}

void ExpectSameTracks(const io::LoadedTrack& a, const io::LoadedTrack& b) {
  EXPECT_EQ(a.header.seed, b.header.seed);
  EXPECT_EQ(a.header.model_name, b.header.model_name);
  EXPECT_EQ(a.header.fps, b.header.fps);
  EXPECT_EQ(a.header.start_s, b.header.start_s);
  EXPECT_EQ(a.header.duration_s, b.header.duration_s);
  EXPECT_EQ(a.header.scene.has_value(), b.header.scene.has_value());
  EXPECT_TRUE(testing::SameEvents(a.track.events, b.track.events));
  testing::ExpectSameFrames(a.track.frames, b.track.frames);
}

TEST(TrackRead, AFileStreamedReadsAsItsTextReadWhole) {
  const TempDir dir;
  const std::string path = BakeLongTrack(dir);
  const std::string text = ReadFile(path);
  ASSERT_GT(text.size(), 5 * kPieceBytes);
  const auto streamed = io::LoadTrack(path);
  const auto whole = io::ParseTrackJson(text, path);
  ASSERT_TRUE(streamed.ok()) << streamed.status().message();
  ASSERT_TRUE(whole.ok()) << whole.status().message();
  EXPECT_EQ(streamed.value().track.frames.size(), 30001u);
  EXPECT_FALSE(streamed.value().track.frames.torso_rotation.empty());
  EXPECT_GT(streamed.value().track.events.size(), 100u);
  ExpectSameTracks(streamed.value(), whole.value());
}

TEST(TrackRead, KeepsOnlyTheChannelsAskedFor) {
  const TempDir dir;
  const std::string path = BakeLongTrack(dir);
  const auto all = io::LoadTrack(path);
  ASSERT_TRUE(all.ok());
  const TrackFrames& full = all.value().track.frames;

  const auto stats = io::LoadTrack(path, io::StatsTrackKeep());
  ASSERT_TRUE(stats.ok());
  const TrackFrames& s = stats.value().track.frames;
  EXPECT_TRUE(s.left_eye_rotation.empty() && s.right_eye_rotation.empty() &&
              s.head_rotation.empty() && s.torso_rotation.empty());
  EXPECT_EQ(s.eye_yaw_deg, full.eye_yaw_deg);
  EXPECT_EQ(s.lid_pitch_deg, full.lid_pitch_deg);
  EXPECT_EQ(s.gaze_face_y, full.gaze_face_y);
  EXPECT_TRUE(testing::SameEvents(stats.value().track.events, all.value().track.events));

  const auto picture = io::LoadTrack(path, io::PictureTrackKeep());
  ASSERT_TRUE(picture.ok());
  const TrackFrames& p = picture.value().track.frames;
  EXPECT_TRUE(p.torso_yaw_deg.empty() && p.lid_pitch_deg.empty() && p.head_rotation.empty());
  EXPECT_EQ(p.head_pitch_deg, full.head_pitch_deg);
  EXPECT_EQ(p.blink, full.blink);

  const auto times = io::LoadTrack(path, io::TrackKeep::TimesOnly());
  ASSERT_TRUE(times.ok());
  EXPECT_EQ(times.value().track.frames.t, full.t);
  EXPECT_TRUE(times.value().track.frames.eye_yaw_deg.empty());
  EXPECT_TRUE(times.value().track.frames.blink.empty());
}

// A file is accepted or refused whatever is kept: a bad entry in a channel not
// kept is refused with the message a reader keeping it gives.
TEST(TrackRead, ABadChannelIsRefusedWhateverIsKept) {
  const TempDir dir;
  const std::string path = BakeLongTrack(dir);
  std::string text = ReadFile(path);
  const std::string marker = "\"head_rotation\": [";
  const size_t at = text.find(marker) + marker.size();
  ASSERT_EQ(text.compare(at, 1, "["), 0);
  text.replace(at, text.find(']', at) + 1 - at, "[0,0,0,2]");
  dir.Write("bad.json", text);
  const std::string wanted =
      dir.Path("bad.json") + ": frames.head_rotation[0]: not a unit quaternion";
  for (const io::TrackKeep& keep :
       {io::TrackKeep{}, io::StatsTrackKeep(), io::PictureTrackKeep()}) {
    const auto loaded = io::LoadTrack(dir.Path("bad.json"), keep);
    ASSERT_FALSE(loaded.ok());
    EXPECT_EQ(loaded.status().message(), wanted);
  }
}

// Keys in another order (here sorted, as nlohmann and Python's sort_keys write
// them: the events before the version and the targets they name, the frames
// before the bake's time span) read the same.
TEST(TrackRead, KeysInAnyOrderReadTheSame) {
  const TempDir dir;
  const std::string path = dir.Path("scene.json");
  const auto bake =
      testing::RunCli({"bake", "--scene", testing::SourcePath("examples/conversation/scene.json"),
                       "--duration", "20", "--out", path});
  ASSERT_EQ(bake.exit_code, 0) << bake.err;
  const std::string sorted = nlohmann::json::parse(ReadFile(path)).dump();
  ASSERT_LT(sorted.find("\"events\""), sorted.find("\"targets\""));
  ASSERT_LT(sorted.find("\"frames\""), sorted.find("\"start_s\""));
  dir.Write("sorted.json", sorted);
  const auto original = io::LoadTrack(path);
  const auto reordered = io::LoadTrack(dir.Path("sorted.json"));
  ASSERT_TRUE(original.ok()) << original.status().message();
  ASSERT_TRUE(reordered.ok()) << reordered.status().message();
  ASSERT_TRUE(original.value().header.scene.has_value());
  EXPECT_FALSE(original.value().track.frames.gaze_target.empty());
  ExpectSameTracks(original.value(), reordered.value());
}

// Every message from a streamed file names what the whole text names: a syntax
// error and nesting too deep, past the first piece and across a piece's edge.
TEST(TrackRead, MessagesPastTheFirstPieceNameTheSamePlace) {
  const TempDir dir;
  const std::string text = ReadFile(BakeLongTrack(dir));
  auto same_message = [&](const std::string& name, const std::string& bytes) {
    dir.Write(name, bytes);
    const auto streamed = io::LoadTrack(dir.Path(name));
    const auto whole = io::ParseTrackJson(bytes, dir.Path(name));
    ASSERT_FALSE(streamed.ok()) << name;
    ASSERT_FALSE(whole.ok()) << name;
    EXPECT_EQ(streamed.status().message(), whole.status().message()) << name;
  };
  // A comma turned into a semicolon 3.5 pieces in.
  std::string syntax = text;
  const size_t comma = syntax.find(',', 3 * kPieceBytes + kPieceBytes / 2);
  syntax[comma] = ';';
  same_message("syntax.json", syntax);
  const auto refused = io::LoadTrack(dir.Path("syntax.json"));
  EXPECT_NE(refused.status().message().find("invalid JSON"), std::string::npos);
  EXPECT_EQ(refused.status().message().find("syntax.json:1:"), std::string::npos);

  // A string whose escaped quote straddles the first piece's edge, holding
  // brackets: a scan that lost the escape would call them nesting.
  const std::string open = "{\"note\": \"";
  std::string straddle = open + std::string(kPieceBytes - 1 - open.size(), 'a');
  straddle += "\\\"" + std::string(150, '[') + "\"}";
  ASSERT_EQ(straddle[kPieceBytes - 1], '\\');
  same_message("straddle.json", straddle);
  const auto format = io::LoadTrack(dir.Path("straddle.json"));
  EXPECT_NE(format.status().message().find("format: missing"), std::string::npos)
      << format.status().message();

  // Real nesting that passes the limit in the second piece, on line 3.
  std::string deep = "{\"note\": \"" + std::string(kPieceBytes, 'b') + "\",\n\n\"x\": ";
  deep += std::string(150, '[') + std::string(150, ']') + "}";
  same_message("deep.json", deep);
  const auto nested = io::LoadTrack(dir.Path("deep.json"));
  EXPECT_NE(nested.status().message().find("deep.json:3:"), std::string::npos)
      << nested.status().message();
  EXPECT_NE(nested.status().message().find("nested deeper than 100"), std::string::npos);
}

// The memory test of the streaming readers: `stats` and `preview` of a track
// at the 4,000,000-frame limit (natural, 1000 fps: every channel, 850 MB of
// text; a reader holding the file's document took 4.5 GB) peak under 500 MB
// of resident memory, the figure the kernel keeps for the process (ru_maxrss).
TEST(TrackMemory, StatsAndPreviewOfTheLargestTrackPeakUnder500MB) {
  if (testing::BuiltWithAddressSanitizer()) GTEST_SKIP() << "resident memory under ASan";
  const TempDir dir;
  dir.Write("still.csv",
            "t,px,py,pz,qx,qy,qz,qw\n0,0,1.65,1.2,0,0,0,1\n4000,0.3,1.65,1.2,0,0,0,1\n");
  const std::string track = dir.Path("largest.json");
  const auto bake =
      testing::RunCli({"bake", "--viewer", dir.Path("still.csv"), "--model", "natural", "--fps",
                       "1000", "--duration", "3999.999", "--out", track});
  ASSERT_EQ(bake.exit_code, 0) << bake.err;
  ASSERT_NE(bake.out.find(std::to_string(kMaxBakeFrames) + " frames"), std::string::npos)
      << bake.out;
  const long limit_kb = 500 * 1000;
  const auto stats = testing::RunCli({"stats", track});
  EXPECT_EQ(stats.exit_code, 0) << stats.err;
  EXPECT_NE(stats.out.find("fixation"), std::string::npos);
  EXPECT_LT(stats.peak_rss_kb, limit_kb) << "stats";
  const auto preview = testing::RunCli({"preview", track, "-o", dir.Path("p.svg")});
  EXPECT_EQ(preview.exit_code, 0) << preview.err;
  EXPECT_TRUE(std::filesystem::exists(dir.Path("p.svg")));
  EXPECT_LT(preview.peak_rss_kb, limit_kb) << "preview";
  std::printf("peak resident memory: stats %ld kB, preview %ld kB\n", stats.peak_rss_kb,
              preview.peak_rss_kb);
}

}  // namespace
}  // namespace gazebake
