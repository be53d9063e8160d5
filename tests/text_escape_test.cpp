// The one escaping path for text outputs (gazebake_io/text_escape.h).
#include "gazebake_io/text_escape.h"

#include <gtest/gtest.h>

#include "gazebake/model.h"
#include "gazebake_io/model_io.h"
#include "gazebake_io/track_io.h"
#include "test_support.h"

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace gazebake::io {
namespace {

std::vector<std::string> HostileNames() {
  std::vector<std::string> names = {"a\"b",
                                    "a\\b",
                                    "x\", \"injected\": 1, \"y",
                                    "<!--<script>alert(1)</script>",
                                    "tab\there",
                                    "line\nbreak",
                                    "\x1b[31mred\x07",
                                    "sep\xe2\x80\xa8"
                                    "ara\xe2\x80\xa9tor",
                                    "del\x7f",
                                    "caf\xc3\xa9 \xe6\x97\xa5\xf0\x9f\x98\x80"};
  std::string every_control;
  for (int c = 1; c < 0x20; ++c) every_control.push_back(static_cast<char>(c));
  names.push_back(every_control);
  names.push_back(std::string("nul\0inside", 10));
  return names;
}

TEST(TextEscape, JsonQuotedReadsBackTheExactText) {
  for (const std::string& name : HostileNames()) {
    const std::string quoted = JsonQuoted(name);
    EXPECT_EQ(nlohmann::json::parse(quoted).get<std::string>(), name) << quoted;
    // Nothing but printable text between the quotes.
    for (size_t i = 1; i + 1 < quoted.size(); ++i) {
      const auto c = static_cast<unsigned char>(quoted[i]);
      EXPECT_FALSE(c < 0x20 || c == 0x7F) << quoted;
    }
    EXPECT_EQ(quoted.find("\xe2\x80\xa8"), std::string::npos);
  }
  // Plain ids are written as they always were (old tracks keep their bytes).
  EXPECT_EQ(JsonQuoted("ann"), "\"ann\"");
  EXPECT_EQ(JsonQuoted("PLE"), "\"PLE\"");
}

TEST(TextEscape, ScriptSafeJsonCannotChangeTheHtmlParsersState) {
  nlohmann::json data = nlohmann::json::array();
  for (const std::string& name : HostileNames()) data.push_back(name);
  const std::string safe = ScriptSafeJson(data.dump());
  EXPECT_EQ(safe.find_first_of("<>&"), std::string::npos) << safe;
  EXPECT_EQ(safe.find("\xe2\x80\xa8"), std::string::npos);
  EXPECT_EQ(nlohmann::json::parse(safe), data);
}

TEST(TextEscape, HtmlEscapedLeavesNoMarkup) {
  EXPECT_EQ(HtmlEscaped("<b a=\"1\" c='2'>&</b>"),
            "&lt;b a=&quot;1&quot; c=&#39;2&#39;&gt;&amp;&lt;/b&gt;");
}

TEST(TextEscape, TerminalSafeShowsControlsAndBadBytesAsEscapes) {
  EXPECT_EQ(TerminalSafe("a\x1b[31mb\x07"), "a\\x1b[31mb\\x07");
  EXPECT_EQ(TerminalSafe("cr\rdel\x7f"), "cr\\x0ddel\\x7f");
  EXPECT_EQ(TerminalSafe("bad \xff\xfe end"), "bad \\xff\\xfe end");
  EXPECT_EQ(TerminalSafe("c1 \xc2\x9b"
                         "31m"),
            "c1 \\xc2\\x9b31m");  // CSI as one C1 character
  EXPECT_EQ(TerminalSafe("kept\ttab\nand caf\xc3\xa9"), "kept\ttab\nand caf\xc3\xa9");
}

TEST(TextEscape, IsUtf8RejectsMalformedSequences) {
  EXPECT_TRUE(IsUtf8("plain, caf\xc3\xa9, \xf0\x9f\x98\x80"));
  EXPECT_FALSE(IsUtf8("\xff"));
  EXPECT_FALSE(IsUtf8("\xc0\xaf"));          // overlong '/'
  EXPECT_FALSE(IsUtf8("\xe0\x80\xaf"));      // overlong, three bytes
  EXPECT_FALSE(IsUtf8("\xed\xa0\x80"));      // a surrogate
  EXPECT_FALSE(IsUtf8("\xf4\x90\x80\x80"));  // past U+10FFFF
  EXPECT_FALSE(IsUtf8("cut \xe6\x97"));      // truncated
}

TEST(TextEscape, HostileNamesInASceneAndAModelReadBackFromTheTrackExactly) {
  const testing::TempDir dir;
  const std::string ann = "a\"b\\c <!--<script>\x1b[31m";
  const std::string ben = "x\", \"injected\": 1, \"y";
  nlohmann::json scene = {{"format", "gazebake-scene"},
                          {"version", 1},
                          {"targets",
                           {{{"id", ann}, {"kind", "person"}, {"position", {0, 1.65, 1.2}}},
                            {{"id", ben}, {"kind", "person"}, {"position", {0.5, 1.65, 1.2}}}}},
                          {"conversation", {{{"speaker", ben}, {"t0", 1}, {"t1", 3}}}}};
  dir.Write("scene.json", scene.dump());
  GazeModel model = AttentiveModel();
  model.name = "mine\"\\\n\x07\xe2\x80\xa8";
  dir.Write("model.json", ModelToJson(model));
  const auto bake =
      testing::RunCli({"bake", "--scene", dir.Path("scene.json"), "--model", dir.Path("model.json"),
                       "--duration", "5", "--out", dir.Path("t.json")});
  ASSERT_EQ(bake.exit_code, 0) << bake.err;
  const auto loaded = LoadTrack(dir.Path("t.json"));
  ASSERT_TRUE(loaded.ok()) << loaded.status().message();
  const TrackHeader& header = loaded.value().header;
  EXPECT_EQ(header.model_name, model.name);
  ASSERT_TRUE(header.scene.has_value());
  ASSERT_EQ(header.scene->targets.size(), 2u);
  EXPECT_EQ(header.scene->targets[0].id, ann);
  EXPECT_EQ(header.scene->targets[1].id, ben);
  ASSERT_EQ(header.scene->conversation.size(), 1u);
  EXPECT_EQ(header.scene->conversation[0].speaker, 1);
  // No field of the attacker's choosing.
  EXPECT_FALSE(nlohmann::json::parse(testing::ReadFile(dir.Path("t.json"))).contains("injected"));
  // The stats table shows the names with their controls escaped.
  const auto stats = testing::RunCli({"stats", dir.Path("t.json")});
  ASSERT_EQ(stats.exit_code, 0) << stats.err;
  EXPECT_EQ(stats.out.find('\x1b'), std::string::npos);
  EXPECT_NE(stats.out.find("<!--<script>\\x1b[31m"), std::string::npos) << stats.out;
  // The view page embeds them without changing the HTML parser's state.
  const auto view = testing::RunCli({"view", dir.Path("t.json"), "-o", dir.Path("page.html")});
  ASSERT_EQ(view.exit_code, 0) << view.err;
  const std::string page = testing::ReadFile(dir.Path("page.html"));
  EXPECT_EQ(page.find("<!--"), std::string::npos);
  EXPECT_EQ(page.find("injected\": 1"), std::string::npos);
}

}  // namespace
}  // namespace gazebake::io
