// The line-based viewer formats are read line by line from the file (never
// its whole text): what ReadHashedViewer reads from a file is what the text
// read whole gives, the hash is that of the bytes, and messages name the same
// lines, past the first piece and across a piece's edge.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <string>

#include "gazebake_io/file_io.h"
#include "gazebake_io/model_io.h"
#include "gazebake_io/text_fields.h"
#include "gazebake_io/viewer_io.h"
#include "test_support.h"

namespace gazebake {
namespace {

using testing::ReadFile;
using testing::TempDir;

constexpr size_t kPieceBytes = io::kReadPieceBytes;

// A slow walk, one keyframe per line, padded with spaces so that lines are
// of different lengths and some straddle each piece's edge; CRLF line ends.
std::string LongCsv(size_t lines) {
  std::string text = "t,px,py,pz,qx,qy,qz,qw\r\n";
  for (size_t i = 0; i < lines; ++i) {
    text += std::to_string(0.01 * double(i)) + "," + std::string(i % 7, ' ') +
            std::to_string(0.0001 * double(i)) + ",1.65,1.2,0,0,0,1\r\n";
  }
  return text;
}

void ExpectSameKeyframes(const RawTrajectory& a, const RawTrajectory& b) {
  ASSERT_EQ(a.keyframes.size(), b.keyframes.size());
  for (size_t i = 0; i < a.keyframes.size(); ++i) {
    ASSERT_EQ(a.keyframes[i].t, b.keyframes[i].t) << i;
    ASSERT_EQ(a.keyframes[i].position, b.keyframes[i].position) << i;
    ASSERT_EQ(a.keyframes[i].rotation.coeffs(), b.keyframes[i].rotation.coeffs()) << i;
  }
  EXPECT_EQ(a.source, b.source);
  EXPECT_EQ(a.source_line, b.source_line);
}

TEST(ViewerRead, ACsvStreamedReadsAsItsTextReadWhole) {
  const TempDir dir;
  for (const bool final_newline : {true, false}) {
    std::string text = LongCsv(120000);
    if (!final_newline) text.resize(text.size() - 2);
    ASSERT_GT(text.size(), 3 * kPieceBytes);
    dir.Write("walk.csv", text);
    io::ViewerSource source;
    source.path = dir.Path("walk.csv");
    const auto streamed = io::ReadHashedViewer(source);
    const auto whole = io::ParseViewerCsv(text, source.path);
    ASSERT_TRUE(streamed.ok()) << streamed.status().message();
    ASSERT_TRUE(whole.ok()) << whole.status().message();
    EXPECT_EQ(streamed.value().raw.keyframes.size(), 120000u);
    ExpectSameKeyframes(streamed.value().raw, whole.value());
    EXPECT_EQ(streamed.value().hash, io::Fnv1aHex(text));
  }
}

TEST(ViewerRead, AHeadsetTraceStreamedReadsAsItsTextReadWhole) {
  const TempDir dir;
  std::string text = "timestamp viewpoint yaw pitch roll\n";
  for (size_t i = 0; i < 60000; ++i) {
    text += std::to_string(0.02 * double(i)) + " 1 " + std::to_string(double(i % 90)) +
            std::string(i % 5, ' ') + " 2.5 0\n";
  }
  ASSERT_GT(text.size(), kPieceBytes);
  dir.Write("trace.txt", text);
  io::ViewerSource source;
  source.path = dir.Path("trace.txt");
  const auto streamed = io::ReadHashedViewer(source);
  const auto whole = io::ParseCorbillonTrace(text, source.path, source.position);
  ASSERT_TRUE(streamed.ok()) << streamed.status().message();
  ASSERT_TRUE(whole.ok()) << whole.status().message();
  ExpectSameKeyframes(streamed.value().raw, whole.value());
  EXPECT_EQ(streamed.value().hash, io::Fnv1aHex(text));
}

TEST(ViewerRead, MessagesPastTheFirstPieceNameTheSameLine) {
  const TempDir dir;
  io::ViewerSource source;
  source.path = dir.Path("bad.csv");
  auto same_message = [&](const std::string& text, const std::string& wanted) {
    dir.Write("bad.csv", text);
    const auto streamed = io::ReadHashedViewer(source);
    const auto whole = io::ParseViewerCsv(text, source.path);
    ASSERT_FALSE(streamed.ok());
    ASSERT_FALSE(whole.ok());
    EXPECT_EQ(streamed.status().message(), whole.status().message());
    EXPECT_NE(streamed.status().message().find(wanted), std::string::npos)
        << streamed.status().message();
  };
  // A cell that is no number on line 90,002 (past three pieces).
  std::string text = LongCsv(100000);
  const std::string line = "\r\n" + std::to_string(0.01 * 90000.0) + ",";
  const size_t at = text.find(line);
  ASSERT_NE(at, std::string::npos);
  ASSERT_GT(at, 3 * kPieceBytes);
  text.insert(at + line.size(), "x");
  same_message(text, "bad.csv:90002: column px:");
  // A line of 200,000 bytes spanning the first piece's edge: refused by its
  // length at its own line number, never held whole.
  std::string long_line = LongCsv(20000);
  const size_t cut = long_line.find('\n', kPieceBytes - 50000) + 1;
  const size_t line_number = 1 + std::count(long_line.begin(), long_line.begin() + cut, '\n');
  long_line.insert(cut, std::string(200000, '7') + "\n");
  same_message(long_line,
               "bad.csv:" + std::to_string(line_number) + ": the line is longer than 65536 bytes");
}

// The memory test of the line reader: a bake from a viewer CSV of 2,000,000
// keyframes (69 MB) holds the keyframes, 64 bytes each, twice (as read, and as
// the trajectory sampled: 256 MB), and neither the text nor a label per line.
// The bound leaves 64 MB for the rest of the process; a reader that held the
// text and a "PATH:LINE" string per keyframe peaked at about 470 MB here.
TEST(ViewerMemory, ABakeHoldsAViewerCsvAsItsKeyframesOnly) {
  if (testing::BuiltWithAddressSanitizer()) GTEST_SKIP() << "resident memory under ASan";
  const TempDir dir;
  std::string text = "t,px,py,pz,qx,qy,qz,qw\n";
  text.reserve(70u << 20);
  char line[96];
  for (int i = 0; i < 2000000; ++i) {
    std::snprintf(line, sizeof line, "%.2f,%.6f,1.65,1.2,0,0,0,1\n", i * 0.01, i * 1e-6);
    text += line;
  }
  dir.Write("walk.csv", text);
  const auto bake = testing::RunCli({"bake", "--viewer", dir.Path("walk.csv"), "--model", "paper",
                                     "--duration", "10", "--out", dir.Path("t.json")});
  ASSERT_EQ(bake.exit_code, 0) << bake.err;
  EXPECT_LT(bake.peak_rss_kb, 2 * 2000000L * 64 / 1000 + 64000) << "kB";
  std::printf("peak resident memory of the bake: %ld kB\n", bake.peak_rss_kb);
}

}  // namespace
}  // namespace gazebake
