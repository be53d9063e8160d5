// Hostile input, as a careful user would try it, across every subcommand and
// format: each case must exit with 2, print one line that names the file and
// the field or line (or the option), create no file, leave every file that was
// there byte-identical, and finish within 10 seconds (sanitizer builds too).
#include <sys/stat.h>

#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <functional>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>

#include "gazebake/model.h"
#include "gazebake_io/batch_job.h"
#include "gazebake_io/model_io.h"
#include "test_support.h"

namespace gazebake {
namespace {

using nlohmann::json;
using testing::ReadFile;
using testing::SourcePath;
using testing::TempDir;

constexpr double kCaseTimeLimitS = 10.0;
// Debian's assimp-testmodels' glTF 1.0 files.
constexpr const char* kAssimpGltf1 = "/usr/share/assimp/models/glTF";

struct Hostile {
  Hostile(std::string name_, std::vector<std::string> args_, std::string expected_,
          std::vector<std::pair<std::string, std::string>> files_ = {},
          std::vector<std::string> directories_ = {}, std::vector<std::string> fifos_ = {})
      : name(std::move(name_)),
        args(std::move(args_)),
        expected(std::move(expected_)),
        files(std::move(files_)),
        directories(std::move(directories_)),
        fifos(std::move(fifos_)) {}
  std::string name;
  std::vector<std::string> args;                           // "{dir}" is the case's folder
  std::string expected;                                    // in the message; "{dir}" replaced
  std::vector<std::pair<std::string, std::string>> files;  // written for this case
  std::vector<std::string> directories;                    // created for this case
  std::vector<std::string> fifos;                          // named pipes
  std::vector<std::string> read_only;                      // made write-protected (0444)
  std::vector<std::pair<std::string, std::string>> links;  // symbolic link, its target
};

// `c` with symbolic links (name, target) in its folder.
Hostile WithLinks(Hostile c, std::vector<std::pair<std::string, std::string>> links) {
  c.links = std::move(links);
  return c;
}

// `c` with `names` (files of the case, or common files) write-protected.
Hostile WithReadOnly(Hostile c, std::vector<std::string> names) {
  c.read_only = std::move(names);
  return c;
}

void PrintTo(const Hostile& c, std::ostream* os) { *os << c.name; }

std::string ReplaceDir(std::string text, const std::string& dir) {
  for (size_t at = text.find("{dir}"); at != std::string::npos; at = text.find("{dir}", at)) {
    text.replace(at, 5, dir);
    at += dir.size();
  }
  return text;
}

// ---- Fixtures: the bundled examples and files derived from them. ----

struct Glb {
  json document;
  std::string bin;
};

Glb ReadGlb(const std::string& bytes) {
  testing::GlbSplit split = testing::SplitGlb(bytes);
  return {json::parse(split.json), std::move(split.bin)};
}

std::string WriteGlbText(std::string text, const std::string& bin) {
  while (text.size() % 4 != 0) text.push_back(' ');
  std::string padded = bin;
  while (padded.size() % 4 != 0) padded.push_back('\0');
  std::string out;
  auto u32 = [&](uint32_t v) { out.append(reinterpret_cast<const char*>(&v), 4); };
  u32(0x46546C67);
  u32(2);
  u32(uint32_t(12 + 8 + text.size() + 8 + padded.size()));
  u32(uint32_t(text.size()));
  u32(0x4E4F534A);
  out += text;
  u32(uint32_t(padded.size()));
  u32(0x004E4942);
  out += padded;
  return out;
}

std::string WriteGlb(const json& document, const std::string& bin) {
  return WriteGlbText(document.dump(), bin);
}

const Glb& Demo() {
  static const Glb demo = ReadGlb(ReadFile(SourcePath("examples/character/demo_head.glb")));
  return demo;
}

// The demo character with its JSON changed by `patch`.
std::string DemoWith(const std::function<void(json&)>& patch) {
  json document = Demo().document;
  patch(document);
  return WriteGlb(document, Demo().bin);
}

// The demo character as a VRM 1.0 avatar (humanoid head and eyes) whose blink
// expression binds `bind`.
std::string DemoVrm1WithBlinkBind(const json& bind) {
  return DemoWith([&](json& d) {
    d["extensionsUsed"] = {"VRMC_vrm"};
    d["extensions"]["VRMC_vrm"] = {
        {"specVersion", "1.0"},
        {"humanoid",
         {{"humanBones",
           {{"head", {{"node", 3}}}, {"leftEye", {{"node", 4}}}, {"rightEye", {{"node", 5}}}}}}},
        {"expressions", {{"preset", {{"blink", {{"morphTargetBinds", json::array({bind})}}}}}}}};
  });
}

// The demo character as a VRM 1.0 avatar without eye bones (its eye nodes
// renamed) whose lookAt is of
// type expression (lookLeft bound to the eyelids' morph 0), `patch` applied to
// its lookAt.
std::string DemoVrm1ExpressionLookAt(const std::function<void(json&)>& patch) {
  return DemoWith([&](json& d) {
    d["extensionsUsed"] = {"VRMC_vrm"};
    // No eye bones, by VRM or by name.
    d["nodes"][4]["name"] = "BallL";
    d["nodes"][5]["name"] = "BallR";
    json look_at = {{"type", "expression"}, {"offsetFromHeadBone", {0, 0.08, 0.07}}};
    patch(look_at);
    d["extensions"]["VRMC_vrm"] = {
        {"specVersion", "1.0"},
        {"humanoid", {{"humanBones", {{"head", {{"node", 3}}}}}}},
        {"lookAt", look_at},
        {"expressions",
         {{"preset",
           {{"lookLeft",
             {{"morphTargetBinds",
               json::array({{{"node", 6}, {"index", look_at.value("bind_index", 0)}}})}}}}}}}};
    d["extensions"]["VRMC_vrm"]["lookAt"].erase("bind_index");
  });
}

// The demo character as a VRM 1.0 avatar with eye bones and a lookAt of type
// bone, `patch` applied to its lookAt.
std::string DemoVrm1BoneLookAt(const std::function<void(json&)>& patch) {
  return DemoWith([&](json& d) {
    d["extensionsUsed"] = {"VRMC_vrm"};
    json look_at = {{"type", "bone"}, {"offsetFromHeadBone", {0, 0.08, 0.07}}};
    patch(look_at);
    d["extensions"]["VRMC_vrm"] = {
        {"specVersion", "1.0"},
        {"humanoid",
         {{"humanBones",
           {{"head", {{"node", 3}}}, {"leftEye", {{"node", 4}}}, {"rightEye", {{"node", 5}}}}}}},
        {"lookAt", look_at}};
  });
}

const json& Camera() {
  static const json camera = json::parse(ReadFile(SourcePath("examples/camera_orbit.gltf")));
  return camera;
}

std::string CameraWith(const std::function<void(json&)>& patch) {
  json document = Camera();
  patch(document);
  return document.dump();
}

std::string Nested(size_t depth, const std::string& open, const std::string& close) {
  std::string text;
  for (size_t i = 0; i < depth; ++i) text += open;
  for (size_t i = 0; i < depth; ++i) text += close;
  return text;
}

const std::string& GoodTrack() {
  static const std::string track = [] {
    // In process, not through the CLI: the cases are built in every test process.
    const TempDir dir;
    io::BakeOptions options;
    options.viewer_path = SourcePath("examples/walkaround.json");
    options.duration_s = 2.0;
    options.fps = 10.0;
    options.out_path = dir.Path("t.json");
    if (!io::RunBakeJob(options).ok()) throw std::runtime_error("cannot bake the track fixture");
    return ReadFile(dir.Path("t.json"));
  }();
  return track;
}

std::string TrackWith(const std::function<void(json&)>& patch) {
  json document = json::parse(GoodTrack());
  patch(document);
  return document.dump();
}

const std::string kStill = "t,px,py,pz,qx,qy,qz,qw\n0,0,1.65,1.2,0,0,0,1\n600,0,1.65,1.2,0,0,0,1\n";

// A shard manifest of a batch over {dir}/still.csv (written by the CLI once, then
// pointed at each case's folder).
const json& GoodManifest() {
  static const json manifest = [] {
    const TempDir dir;
    dir.Write("still.csv", kStill);
    io::BatchOptions options;
    options.bake.viewer_path = dir.Path("still.csv");
    options.bake.duration_s = 1.0;
    options.bake.out_path = dir.Path("t_{seed}.json");
    options.seeds = "1-4";
    options.shard = "1/2";
    options.manifest_path = dir.Path("m.json");
    if (!io::RunBatchJob(options, nullptr).ok()) {
      throw std::runtime_error("cannot make the manifest fixture");
    }
    std::string text = ReadFile(dir.Path("m.json"));
    for (size_t at = text.find(dir.Path("")); at != std::string::npos;
         at = text.find(dir.Path(""))) {
      text.replace(at, dir.Path("").size(), "{dir}");
    }
    return json::parse(text);
  }();
  return manifest;
}

std::string ManifestWith(const std::function<void(json&)>& patch) {
  json document = GoodManifest();
  patch(document);
  return document.dump(1);
}

std::string ModelWith(const std::string& from, const std::string& to) {
  static const std::string paper = io::ModelToJson(PresetModel("paper").value());
  std::string text = paper;
  const size_t at = text.find(from);
  if (at == std::string::npos) throw std::runtime_error("model fixture: no '" + from + "'");
  return text.replace(at, from.size(), to);
}

const std::string kRig = R"({"format":"gazebake-rig","version":1,"left_eye":{"node":"LeftEye"},)"
                         R"("right_eye":{"node":"RightEye"},"head":{"node":"Head"}})";

std::string RigWith(const std::string& from, const std::string& to) {
  std::string text = kRig;
  return text.replace(text.find(from), from.size(), to);
}

// Files every case finds in its folder.
void WriteCommonFiles(const TempDir& dir) {
  dir.Write("walk.json", ReadFile(SourcePath("examples/walkaround.json")));
  dir.Write("still.csv", kStill);
  dir.Write("demo.glb", ReadFile(SourcePath("examples/character/demo_head.glb")));
  dir.Write("cam.gltf", Camera().dump());
  dir.Write("rig.json", kRig);
  dir.Write("track.json", GoodTrack());
  dir.Write("keep.json", "an existing output that must survive\n");
  dir.Write("keep.glb", "an existing character output that must survive\n");
  dir.Write("fix.csv", "session,t0,t1,region\na,0,0.3,PLE\na,0.4,0.7,PRE\na,0.8,1,PLE\n");
}

// ---- The cases. ----

std::vector<Hostile> CommandLineCases() {
  const std::vector<std::string> bake = {"bake", "--viewer", "{dir}/still.csv", "--out",
                                         "{dir}/out.json"};
  auto with = [&](std::vector<std::string> extra) {
    std::vector<std::string> args = bake;
    args.insert(args.end(), extra.begin(), extra.end());
    return args;
  };
  const std::vector<std::string> batch = {"batch", "--viewer", "{dir}/still.csv",    "--duration",
                                          "1",     "--out",    "{dir}/t_{seed}.json"};
  auto batch_with = [&](std::vector<std::string> extra) {
    std::vector<std::string> args = batch;
    args.insert(args.end(), extra.begin(), extra.end());
    return args;
  };
  return {
      {"NoArguments", {}, "no command given"},
      {"UnknownSubcommand", {"frobnicate"}, "unknown command 'frobnicate'"},
      {"UnknownOption", with({"--colour", "red"}), "--colour"},
      {"FpsNotANumber", with({"--fps", "abc"}), "--fps: 'abc' is not a finite number"},
      {"FpsNan", with({"--fps", "nan"}), "--fps: 'nan' is not a finite number"},
      {"FpsZero", with({"--fps", "0"}), "--fps: 0 is outside [1, 1000]"},
      // No --duration: "to the end" from the end leaves nothing, and the
      // message is about the --start given, not a --duration that was not.
      {"StartAtTheViewersEnd",
       {"bake", "--viewer", "{dir}/walk.json", "--start", "40", "--out", "{dir}/out.json"},
       "--start: 40 s is at or after the end of {dir}/walk.json (40 s): nothing is left to bake"},
      {"StartPastTheViewersEnd",
       {"batch", "--viewer", "{dir}/walk.json", "--start", "55.5", "--seeds", "1-2", "--out",
        "{dir}/t_{seed}.json"},
       "--start: 55.5 s is at or after the end of {dir}/walk.json (40 s)"},
      {"KeysUnknown", with({"--keys", "some"}), "--keys: some not in {reduced,all}"},
      {"MaxErrorNotANumber", with({"--max-error-deg", "nan"}),
       "--max-error-deg: 'nan' is not a finite number"},
      {"MaxErrorZero", with({"--max-error-deg", "0"}), "--max-error-deg: 0 is not in (0, 10]"},
      {"MaxErrorNegative", with({"--max-error-deg", "-0.1"}),
       "--max-error-deg: -0.1 is not in (0, 10]"},
      {"MaxErrorHuge", with({"--max-error-deg", "45"}), "--max-error-deg: 45 is not in (0, 10]"},
      {"MaxWeightErrorHuge", with({"--max-weight-error", "2"}),
       "--max-weight-error: 2 is not in (0, 0.5]"},
      {"MaxErrorWithEveryKey", with({"--keys", "all", "--max-error-deg", "0.1"}),
       "--max-error-deg has no effect with --keys all"},
      {"MaxWeightErrorWithEveryKey",
       batch_with({"--seeds", "1-2", "--keys", "all", "--max-weight-error", "0.1"}),
       "--max-weight-error has no effect with --keys all"},
      {"FpsHuge", with({"--fps", "1e9"}), "--fps: 1e+09 is outside [1, 1000]"},
      {"SeedFraction", with({"--seed", "1.5"}), "--seed: '1.5' is not a whole number"},
      {"SeedNegative", with({"--seed", "-1"}), "--seed: '-1' is not a whole number"},
      {"SeedTooLarge", with({"--seed", "18446744073709551616"}),
       "--seed: '18446744073709551616' is outside [0, 18446744073709551615]"},
      {"DurationNegative", with({"--duration", "-1"}), "--duration: -1 is outside (0, 86400] s"},
      {"DurationOverflow", with({"--duration", "1e400"}), "--duration: '1e400' is not"},
      {"DurationUnbounded", with({"--fps", "1000", "--duration", "100000"}),
       "--duration: 100000 is outside (0, 86400] s"},
      {"StartNotANumber", with({"--start", "soon"}), "--start: 'soon' is not a finite number"},
      {"StartFarAway", with({"--start", "1e300"}), "--start: 1e+300 is outside"},
      {"TooManyFrames",
       {"bake", "--viewer", "{dir}/day.csv", "--fps", "1000", "--duration", "80000", "--out",
        "{dir}/out.json"},
       "--duration: 80000",
       {{"day.csv", "t,px,py,pz,qx,qy,qz,qw\n0,0,1.65,1.2,0,0,0,1\n86400,0,1.65,1.2,0,0,0,1\n"}}},
      {"ViewerPositionTwoNumbers",
       {"bake", "--viewer", "{dir}/u.txt", "--viewer-position", "1", "2", "--out",
        "{dir}/out.json"},
       "--viewer-position"},
      {"ViewerPositionNotANumber",
       {"bake", "--viewer", "{dir}/u.txt", "--viewer-position", "1", "2", "x", "--out",
        "{dir}/out.json"},
       "--viewer-position: 'x' is not a finite number"},
      {"UnknownConvention", with({"--viewer-convention", "lefty"}), "--viewer-convention"},
      {"MissingOut", {"bake", "--viewer", "{dir}/still.csv"}, "--out is required"},
      {"MissingViewerOption",
       {"bake", "--out", "{dir}/out.json"},
       "give the viewer (--viewer FILE) or a scene (--scene FILE)"},
      {"UnknownModel", with({"--model", "wise"}), "unknown model 'wise'"},
      {"UnknownPreset", {"model", "show", "wise"}, "wise"},
      {"SeedsMissing", batch, "--seeds is required"},
      {"SeedsUnbounded", batch_with({"--seeds", "0-9999999"}), "more than 1000000 seeds"},
      {"SeedsReversed", batch_with({"--seeds", "5-1"}), "--seeds '5-1': the range is reversed"},
      {"SeedsTwice", batch_with({"--seeds", "1,1"}), "seed 1 is listed twice"},
      {"SeedsNotNumbers", batch_with({"--seeds", "a,b"}), "--seeds 'a,b': 'a' is not"},
      {"SeedsOverflow", batch_with({"--seeds", "18446744073709551616"}), "is not a whole number"},
      {"JobsUnbounded", batch_with({"--seeds", "1-2", "--jobs", "40000"}),
       "--jobs: '40000' is outside [1, 256]"},
      {"JobsZero", batch_with({"--seeds", "1-2", "--jobs", "0"}), "--jobs: '0' is outside"},
      {"ShardPastCount", batch_with({"--seeds", "1-2", "--shard", "3/2"}), "--shard '3/2'"},
      {"PatternWithoutSeed",
       {"batch", "--viewer", "{dir}/still.csv", "--duration", "1", "--seeds", "1-2", "--out",
        "{dir}/t.json"},
       "several variants need {seed}"},
      {"SingleFileNotGlb",
       {"batch", "--viewer", "{dir}/still.csv", "--character", "{dir}/demo.glb", "--duration", "1",
        "--seeds", "1-2", "--single-file", "{dir}/all.json"},
       "--single-file writes a .glb or .vrm"},
      {"FitBootstrapNegative",
       {"fit", "{dir}/fix.csv", "-o", "{dir}/m.json", "--bootstrap", "-3"},
       "--bootstrap: '-3' is not a whole number"},
      {"FitBootstrapUnbounded",
       {"fit", "{dir}/fix.csv", "-o", "{dir}/m.json", "--bootstrap", "100000000"},
       "--bootstrap: '100000000' is outside [0, 100000]"},
      {"FitSmoothingNotANumber",
       {"fit", "{dir}/fix.csv", "-o", "{dir}/m.json", "--smoothing", "lots"},
       "--smoothing: 'lots' is not a finite number"},
      {"FitMinFixationUnbounded",
       {"fit", "{dir}/samples.csv", "-o", "{dir}/m.json", "--min-fixation", "100"},
       "--min-fixation: must be within [0.01, 2] s",
       {{"samples.csv", "session,t,x,y\na,0,0,0\na,0.1,0,0\n"}}},
  };
}

std::vector<Hostile> ViewerCases() {
  auto bake = [](const std::string& viewer) {
    return std::vector<std::string>{"bake", "--viewer", viewer, "--out", "{dir}/out.json"};
  };
  const std::string header = "t,px,py,pz,qx,qy,qz,qw\n";
  const std::string row0 = "0,0,1.65,1.2,0,0,0,1\n";
  std::vector<Hostile> cases = {
      {"ViewerMissing", bake("{dir}/none.csv"), "{dir}/none.csv: cannot open"},
      {"ViewerIsADirectory",
       bake("{dir}/folder.csv"),
       "folder.csv: is a directory",
       {},
       {"folder.csv"}},
      {"ViewerIsAFifo",
       bake("{dir}/pipe.csv"),
       "pipe.csv: is not a regular file",
       {},
       {},
       {"pipe.csv"}},
      {"ViewerUnknownExtension",
       bake("{dir}/v.xyz"),
       "v.xyz: unknown viewer format '.xyz'",
       {{"v.xyz", "hello"}}},
      {"CsvEmpty", bake("{dir}/v.csv"), "v.csv: empty file", {{"v.csv", ""}}},
      {"CsvBadHeader",
       bake("{dir}/v.csv"),
       "v.csv:1: expected the header",
       {{"v.csv", "time,x\n0,0\n"}}},
      {"CsvHeaderOnly",
       bake("{dir}/v.csv"),
       "v.csv: no keyframes after the header",
       {{"v.csv", header}}},
      {"CsvShortRow",
       bake("{dir}/v.csv"),
       "v.csv:3: expected 8 comma-separated values, got 3",
       {{"v.csv", header + row0 + "1,2,3\n"}}},
      {"CsvNotANumber",
       bake("{dir}/v.csv"),
       "v.csv:3: column py: 'high' is not a number",
       {{"v.csv", header + row0 + "1,0,high,1.2,0,0,0,1\n"}}},
      {"CsvNanTime",
       bake("{dir}/v.csv"),
       "v.csv:3: time is not finite",
       {{"v.csv", header + row0 + "nan,0,1.65,1.2,0,0,0,1\n"}}},
      {"CsvTimeBackwards",
       bake("{dir}/v.csv"),
       "v.csv:3: time -1",
       {{"v.csv", header + row0 + "-1,0,1.65,1.2,0,0,0,1\n"}}},
      {"CsvZeroRotation",
       bake("{dir}/v.csv"),
       "v.csv:3: rotation is a zero quaternion",
       {{"v.csv", header + row0 + "1,0,1.65,1.2,0,0,0,0\n"}}},
      {"CsvFarPosition",
       bake("{dir}/v.csv"),
       "v.csv:3: position is farther than 10000 m",
       {{"v.csv", header + row0 + "1,1e300,1.65,1.2,0,0,0,1\n"}}},
      {"CsvTimeFarAway",
       bake("{dir}/v.csv"),
       "v.csv:3: time 1",
       {{"v.csv", header + row0 + "1e300,0,1.65,1.2,0,0,0,1\n"}}},
      {"CsvViewerInsideTheHead",
       bake("{dir}/v.csv"),
       "from the character's eyes",
       {{"v.csv", header + "0,0,1.6,0.07,0,0,0,1\n1,0,1.6,0.08,0,0,0,1\n"}}},
      {"CsvBinaryGarbage",
       bake("{dir}/v.csv"),
       "v.csv:1: expected the header",
       {{"v.csv", std::string("\x00\xff\xfe garbage\x01\n", 14)}}},
      {"JsonSyntax", bake("{dir}/v.json"), "v.json:1:", {{"v.json", R"({"keyframes": [)"}}},
      {"JsonNumberOverflow",
       bake("{dir}/v.json"),
       "v.json: a number is out of range",
       {{"v.json", R"({"keyframes":[{"t":1e400,"position":[0,1.65,1.2],"rotation":[0,0,0,1]}]})"}}},
      {"JsonDeeplyNested",
       bake("{dir}/v.json"),
       "v.json:1:101: JSON nested deeper than 100",
       {{"v.json", Nested(100000, "[", "]")}}},
      {"JsonNotAnObject",
       bake("{dir}/v.json"),
       "v.json: the document: expected a JSON object",
       {{"v.json", "[1, 2, 3]"}}},
      {"JsonNoKeyframes", bake("{dir}/v.json"), "v.json: keyframes: missing", {{"v.json", "{}"}}},
      {"JsonEmptyKeyframes",
       bake("{dir}/v.json"),
       "v.json: keyframes: the array is empty",
       {{"v.json", R"({"keyframes":[]})"}}},
      {"JsonTimeAsString",
       bake("{dir}/v.json"),
       "v.json: keyframes[0].t: expected a number",
       {{"v.json", R"({"keyframes":[{"t":"0","position":[0,1.65,1.2],"rotation":[0,0,0,1]}]})"}}},
      {"JsonRotationThreeNumbers",
       bake("{dir}/v.json"),
       "v.json: keyframes[0].rotation",
       {{"v.json", R"({"keyframes":[{"t":0,"position":[0,1.65,1.2],"rotation":[0,0,1]}]})"}}},
      {"JsonRotationString",
       bake("{dir}/v.json"),
       "v.json: keyframes[0].rotation",
       {{"v.json", R"({"keyframes":[{"t":0,"position":[0,1.65,1.2],"rotation":[0,0,"a",1]}]})"}}},
      {"JsonPositionOneNumber",
       bake("{dir}/v.json"),
       "v.json: keyframes[0].position",
       {{"v.json", R"({"keyframes":[{"t":0,"position":[1],"rotation":[0,0,0,1]}]})"}}},
      {"JsonUnknownField",
       bake("{dir}/v.json"),
       "v.json: speed: unknown field",
       {{"v.json", R"({"keyframes":[],"speed":3})"}}},
      {"JsonFarPosition",
       bake("{dir}/v.json"),
       "v.json: keyframes[0].position: a component is beyond ±10000",
       {{"v.json", R"({"keyframes":[{"t":0,"position":[0,1e300,0],"rotation":[0,0,0,1]}]})"}}},
      {"CorbillonBadHeader",
       bake("{dir}/u.txt"),
       "u.txt:1: expected the header 'timestamp viewpoint yaw pitch roll'",
       {{"u.txt", "when where\n0 0\n"}}},
      {"CorbillonNotANumber",
       bake("{dir}/u.txt"),
       "u.txt:2",
       {{"u.txt", "timestamp viewpoint w x y z\n0 0 one 0 0 0\n"}}},
      {"CorbillonZeroRotation",
       bake("{dir}/u.txt"),
       "u.txt:3: rotation",
       {{"u.txt", "timestamp viewpoint w x y z\n0 0 1 0 0 0\n1 0 0 0 0 0\n"}}},
      {"CorbillonBackwards",
       bake("{dir}/u.txt"),
       "u.txt:3: time",
       {{"u.txt", "timestamp viewpoint w x y z\n1 0 1 0 0 0\n0 0 1 0 0 0\n"}}},
      {"CorbillonFarPosition",
       {"bake", "--viewer", "{dir}/u.txt", "--viewer-position", "0", "1e300", "0", "--out",
        "{dir}/out.json"},
       "u.txt:2: position is farther than 10000 m",
       {{"u.txt", "timestamp viewpoint w x y z\n0 0 1 0 0 0\n1 0 1 0 0 0\n"}}},
  };
  return cases;
}

std::vector<Hostile> GltfViewerCases() {
  auto bake = [](const std::string& viewer, const std::string& node = "ViewerCamera") {
    return std::vector<std::string>{"bake", "--viewer", viewer,          "--viewer-node",
                                    node,   "--out",    "{dir}/out.json"};
  };
  return {
      {"GltfViewerNoSuchNode", bake("{dir}/cam.gltf", "Nobody"),
       "cam.gltf: no node named 'Nobody'"},
      {"GltfViewerNoSuchAnimation",
       {"bake", "--viewer", "{dir}/cam.gltf", "--viewer-node", "ViewerCamera", "--viewer-animation",
        "dance", "--out", "{dir}/out.json"},
       "cam.gltf: no animation named 'dance'"},
      {"GltfViewerSyntax",
       bake("{dir}/v.gltf"),
       "v.gltf: not a valid glTF file:",
       {{"v.gltf", R"({"asset":)"}}},
      {"GltfViewerGltf1", bake(std::string(kAssimpGltf1) + "/TwoBoxes/TwoBoxes.gltf", "a"),
       "TwoBoxes.gltf: asset.version is 1.0: gazebake reads glTF 2.0 files"},
      {"GltfViewerGlb1",
       bake(std::string(kAssimpGltf1) + "/BoxTextured-glTF-Binary/BoxTextured.glb", "a"),
       "BoxTextured.glb: GLB version 1 (glTF 1.0)"},
      {"GltfViewerMinVersion",
       bake("{dir}/v.gltf"),
       "v.gltf: asset.minVersion is 2.1",
       {{"v.gltf", CameraWith([](json& d) { d["asset"]["minVersion"] = "2.1"; })}}},
      {"GltfViewerAccessorViewOutOfRange",
       bake("{dir}/v.gltf"),
       "v.gltf: accessors[1].bufferView: 42 is out of range (the file has 3)",
       {{"v.gltf", CameraWith([](json& d) { d["accessors"][1]["bufferView"] = 42; })}}},
      {"GltfViewerAccessorPastItsView",
       bake("{dir}/v.gltf"),
       "v.gltf: accessors[0].count: runs past the end of bufferView 0",
       {{"v.gltf", CameraWith([](json& d) { d["accessors"][0]["count"] = 4000000000u; })}}},
      {"GltfViewerViewBufferOutOfRange",
       bake("{dir}/v.gltf"),
       "v.gltf: bufferViews[2].buffer",
       {{"v.gltf", CameraWith([](json& d) { d["bufferViews"][2]["buffer"] = 7; })}}},
      {"GltfViewerViewPastItsBuffer",
       bake("{dir}/v.gltf"),
       "v.gltf: bufferViews[2].byteLength: runs past the end of buffer 0",
       {{"v.gltf", CameraWith([](json& d) { d["bufferViews"][2]["byteOffset"] = 1000; })}}},
      {"GltfViewerSamplerInputOutOfRange",
       bake("{dir}/v.gltf"),
       "v.gltf: animations[0].samplers[1].input: 9 is out of range",
       {{"v.gltf", CameraWith([](json& d) { d["animations"][0]["samplers"][1]["input"] = 9; })}}},
      {"GltfViewerChannelSamplerOutOfRange",
       bake("{dir}/v.gltf"),
       "v.gltf: animations[0].channels[0].sampler: 5 is out of range",
       {{"v.gltf", CameraWith([](json& d) { d["animations"][0]["channels"][0]["sampler"] = 5; })}}},
      {"GltfViewerUnknownInterpolation",
       bake("{dir}/v.gltf"),
       "unknown interpolation 'BOUNCY'",
       {{"v.gltf", CameraWith([](json& d) {
           d["animations"][0]["samplers"][0]["interpolation"] = "BOUNCY";
         })}}},
      {"GltfViewerZeroRotation",
       bake("{dir}/v.gltf"),
       "v.gltf: nodes[0].rotation: not a unit quaternion",
       {{"v.gltf", CameraWith([](json& d) {
           d["nodes"][0]["rotation"] = {0, 0, 0, 0};
           d["animations"][0]["channels"].erase(1);
         })}}},
      {"GltfViewerTwoParents",
       bake("{dir}/v.gltf"),
       "v.gltf: node 0 has two parents",
       {{"v.gltf", CameraWith([](json& d) {
           d["nodes"].push_back({{"name", "A"}, {"children", {0}}});
           d["nodes"].push_back({{"name", "B"}, {"children", {0}}});
         })}}},
      {"GltfViewerCycle",
       bake("{dir}/v.gltf"),
       "v.gltf: the node hierarchy has a cycle at node 0",
       {{"v.gltf", CameraWith([](json& d) {
           d["nodes"][0]["children"] = {1};
           d["nodes"].push_back({{"name", "A"}, {"children", {0}}});
         })}}},
      {"GltfViewerChildOutOfRange",
       bake("{dir}/v.gltf"),
       "v.gltf: nodes[0].children[0]: 3",
       {{"v.gltf", CameraWith([](json& d) { d["nodes"][0]["children"] = {3}; })}}},
      {"GltfViewerDeeplyNestedExtras",
       bake("{dir}/v.gltf"),
       "v.gltf:1:",
       {{"v.gltf", CameraWith([](json& d) {
                     d["extras"] = json::array();
                   }).insert(1, "\"x\":" + Nested(50000, "[", "]") + ",")}}},
      {"GltfViewerAbsurdlyLong",
       bake("{dir}/v.glb"),
       "longer than a glTF viewer animation may be (14400 s)",
       {{"v.glb",
         [] {
           // One channel, keys at 0 and 1e9 s: sampled at 60 Hz it would never end.
           json d = Camera();
           const float times[2] = {0.0f, 1.0e9f};
           const float moves[6] = {0, 1.7f, 1.3f, 0, 1.7f, 1.4f};
           std::string bin(reinterpret_cast<const char*>(times), 8);
           bin.append(reinterpret_cast<const char*>(moves), 24);
           d["buffers"] = {{{"byteLength", 32}}};
           d["bufferViews"] = {{{"buffer", 0}, {"byteOffset", 0}, {"byteLength", 8}},
                               {{"buffer", 0}, {"byteOffset", 8}, {"byteLength", 24}}};
           d["accessors"] = {
               {{"bufferView", 0},
                {"componentType", 5126},
                {"count", 2},
                {"type", "SCALAR"},
                {"min", {0.0}},
                {"max", {1.0e9}}},
               {{"bufferView", 1}, {"componentType", 5126}, {"count", 2}, {"type", "VEC3"}}};
           d["animations"] = {
               {{"samplers", {{{"input", 0}, {"output", 1}}}},
                {"channels",
                 {{{"sampler", 0}, {"target", {{"node", 0}, {"path", "translation"}}}}}}}};
           return WriteGlb(d, bin);
         }()}}},
  };
}

std::vector<Hostile> CharacterCases() {
  auto bake = [](const std::string& character, const std::string& out = "{dir}/out.glb") {
    return std::vector<std::string>{
        "bake", "--viewer", "{dir}/walk.json", "--character", character, "--out", out};
  };
  const std::string demo = "{dir}/demo.glb";
  return {
      {"CharacterMissing", bake("{dir}/none.glb"), "none.glb: cannot open"},
      {"CharacterUnknownFormat",
       bake("{dir}/c.fbx"),
       "c.fbx: unknown character format '.fbx'",
       {{"c.fbx", "FBX"}}},
      {"CharacterNotAGlb",
       bake("{dir}/c.glb"),
       "c.glb: not a GLB file",
       {{"c.glb", "hello world, not glTF"}}},
      {"CharacterTruncatedGlb",
       bake("{dir}/c.glb"),
       "c.glb: truncated",
       {{"c.glb", ReadFile(SourcePath("examples/character/demo_head.glb")).substr(0, 2000)}}},
      {"CharacterGlbVersion1",
       bake("{dir}/c.glb"),
       "c.glb: GLB version 1 (glTF 1.0): gazebake reads GLB version 2",
       {{"c.glb",
         [] {
           std::string glb = ReadFile(SourcePath("examples/character/demo_head.glb"));
           glb[4] = 1;
           return glb;
         }()}}},
      // glTF 1.0 files from Debian's assimp-testmodels (not ours): their nodes
      // are an object, which must not be what the message is about.
      {"CharacterGltf1", bake(std::string(kAssimpGltf1) + "/TwoBoxes/TwoBoxes.gltf"),
       "TwoBoxes.gltf: asset.version is 1.0: gazebake reads glTF 2.0 files"},
      {"CharacterGltf1NumberVersion",
       bake(std::string(kAssimpGltf1) + "/CesiumMilkTruck/CesiumMilkTruck.gltf"),
       "CesiumMilkTruck.gltf: asset.version is the number 1, not a string like \"2.0\" (a glTF "
       "1.0 file?)"},
      // Compressed data passed through undecoded (EXT_meshopt_compression,
      // KHR_draco_mesh_compression): what cannot be checked by decoding is
      // checked by its indices and ranges.
      {"CharacterMeshoptFallbackLength",
       bake("{dir}/c.glb"),
       "c.glb: buffers[1].byteLength: expected a positive integer (an EXT_meshopt_compression "
       "fallback buffer)",
       {{"c.glb", DemoWith([](json& d) {
           d["buffers"].push_back(
               {{"byteLength", -5},
                {"extensions", {{"EXT_meshopt_compression", {{"fallback", true}}}}}});
         })}}},
      {"CharacterMeshoptSourcePastItsBuffer",
       bake("{dir}/c.glb"),
       "c.glb: bufferViews[" + std::to_string(Demo().document["bufferViews"].size()) +
           "].extensions.EXT_meshopt_compression.byteLength: missing, or runs past the end of "
           "buffer 0",
       {{"c.glb", DemoWith([](json& d) {
           d["buffers"].push_back(
               {{"byteLength", 100},
                {"extensions", {{"EXT_meshopt_compression", {{"fallback", true}}}}}});
           d["bufferViews"].push_back({{"buffer", 1},
                                       {"byteLength", 100},
                                       {"extensions",
                                        {{"EXT_meshopt_compression",
                                          {{"buffer", 0},
                                           {"byteLength", 4000000000LL},
                                           {"mode", "ATTRIBUTES"},
                                           {"byteStride", 4},
                                           {"count", 25}}}}}});
         })}}},
      {"CharacterMeshoptSourceIsTheFallback",
       bake("{dir}/c.glb"),
       ".extensions.EXT_meshopt_compression.buffer: is a fallback buffer, which holds no data",
       {{"c.glb", DemoWith([](json& d) {
           d["buffers"].push_back(
               {{"byteLength", 100},
                {"extensions", {{"EXT_meshopt_compression", {{"fallback", true}}}}}});
           d["bufferViews"].push_back({{"buffer", 1},
                                       {"byteLength", 100},
                                       {"extensions",
                                        {{"EXT_meshopt_compression",
                                          {{"buffer", 1},
                                           {"byteLength", 10},
                                           {"mode", "ATTRIBUTES"},
                                           {"byteStride", 4},
                                           {"count", 25}}}}}});
         })}}},
      {"CharacterViewOnFallbackWithoutSource",
       bake("{dir}/c.glb"),
       ".buffer: is an EXT_meshopt_compression fallback buffer (no data), but the view has no "
       "EXT_meshopt_compression source",
       {{"c.glb", DemoWith([](json& d) {
           d["buffers"].push_back(
               {{"byteLength", 100},
                {"extensions", {{"EXT_meshopt_compression", {{"fallback", true}}}}}});
           d["bufferViews"].push_back({{"buffer", 1}, {"byteLength", 100}});
         })}}},
      {"CharacterDracoBufferViewOutOfRange",
       bake("{dir}/c.glb"),
       "c.glb: meshes[0].primitives[0].extensions.KHR_draco_mesh_compression.bufferView: missing "
       "or out of range",
       {{"c.glb", DemoWith([](json& d) {
           d["meshes"][0]["primitives"][0]["extensions"]["KHR_draco_mesh_compression"] = {
               {"bufferView", 999}, {"attributes", json::object()}};
         })}}},
      {"CharacterDracoIndicesOutOfRange",
       bake("{dir}/c.glb"),
       "c.glb: meshes[0].primitives[0].indices: 99999 is out of range (the file has",
       {{"c.glb", DemoWith([](json& d) {
           json& primitive = d["meshes"][0]["primitives"][0];
           primitive["extensions"]["KHR_draco_mesh_compression"] = {{"bufferView", 0},
                                                                    {"attributes", json::object()}};
           primitive["indices"] = 99999;
         })}}},
      // Blend-shape eyes (a VRM lookAt of type expression, no eye bones).
      {"CharacterLookAtRangeZero",
       bake("{dir}/c.vrm"),
       "c.vrm: extensions.VRMC_vrm.lookAt.rangeMapHorizontalOuter.inputMaxValue: must be a number "
       "of degrees above 0",
       {{"c.vrm", DemoVrm1ExpressionLookAt([](json& l) {
           l["rangeMapHorizontalOuter"] = {{"inputMaxValue", 0}, {"outputScale", 1}};
         })}}},
      {"CharacterLookAtRangeNegative",
       bake("{dir}/c.vrm"),
       "c.vrm: extensions.VRMC_vrm.lookAt.rangeMapVerticalUp.inputMaxValue: must be a number of "
       "degrees above 0",
       {{"c.vrm", DemoVrm1ExpressionLookAt([](json& l) {
           l["rangeMapVerticalUp"] = {{"inputMaxValue", -20}};
         })}}},
      {"CharacterLookAtScaleHuge",
       bake("{dir}/c.vrm"),
       "c.vrm: extensions.VRMC_vrm.lookAt.rangeMapVerticalDown.outputScale: must be within "
       "[-10, 10]",
       {{"c.vrm", DemoVrm1ExpressionLookAt([](json& l) {
           l["rangeMapVerticalDown"] = {{"outputScale", 1e9}};
         })}}},
      {"CharacterLookAtOffsetHuge",
       bake("{dir}/c.vrm"),
       "c.vrm: extensions.VRMC_vrm.lookAt.offsetFromHeadBone: farther than 1 m from the head",
       {{"c.vrm", DemoVrm1ExpressionLookAt([](json& l) {
           l["offsetFromHeadBone"] = {0, 1e30, 0};
         })}}},
      {"CharacterLookAtOffsetNotNumbers",
       bake("{dir}/c.vrm"),
       "c.vrm: extensions.VRMC_vrm.lookAt.offsetFromHeadBone: expected three numbers",
       {{"c.vrm", DemoVrm1ExpressionLookAt([](json& l) {
           l["offsetFromHeadBone"] = {0, "up", 0};
         })}}},
      // A VRM with eye bones: a .vrma aims from its lookAt origin, so the
      // origin is checked (and refused by name) whatever the output.
      {"CharacterBoneLookAtOffsetHuge",
       bake("{dir}/c.vrm", "{dir}/out.vrma"),
       "c.vrm: extensions.VRMC_vrm.lookAt.offsetFromHeadBone: farther than 1 m from the head",
       {{"c.vrm", DemoVrm1BoneLookAt([](json& l) {
           l["offsetFromHeadBone"] = {0, 1e30, 0};
         })}}},
      {"CharacterBoneLookAtOffsetNotNumbers",
       bake("{dir}/c.vrm"),
       "c.vrm: extensions.VRMC_vrm.lookAt.offsetFromHeadBone: expected three numbers",
       {{"c.vrm", DemoVrm1BoneLookAt([](json& l) {
           l["offsetFromHeadBone"] = {0, 0.06};
         })}}},
      {"InspectBoneLookAtOffsetNotFinite",
       {"inspect", "{dir}/c.vrm"},
       "c.vrm: extensions.VRMC_vrm.lookAt.offsetFromHeadBone: farther than 1 m from the head",
       {{"c.vrm", DemoVrm1BoneLookAt([](json& l) {
           l["offsetFromHeadBone"] = {-1e308, 1e308, 0};
         })}}},
      {"CharacterLookExpressionMorphPastTheMesh",
       bake("{dir}/c.vrm"),
       "c.vrm: extensions.VRMC_vrm.expressions.preset.lookLeft.morphTargetBinds: morph target 7 "
       "is out of range",
       {{"c.vrm", DemoVrm1ExpressionLookAt([](json& l) { l["bind_index"] = 7; })}}},
      {"InspectLookAtRangeZero",
       {"inspect", "{dir}/c.vrm"},
       "c.vrm: extensions.VRMC_vrm.lookAt.rangeMapHorizontalOuter.inputMaxValue",
       {{"c.vrm", DemoVrm1ExpressionLookAt([](json& l) {
           l["rangeMapHorizontalOuter"] = {{"inputMaxValue", 0}};
         })}}},
      {"CharacterGltfWithoutAsset",
       bake("{dir}/c.glb"),
       "c.glb: asset: missing (every glTF 2.0 file has one",
       {{"c.glb", DemoWith([](json& d) { d.erase("asset"); })}}},
      {"CharacterGltfAssetNotAnObject",
       bake("{dir}/c.glb"),
       "c.glb: asset: expected a JSON object",
       {{"c.glb", DemoWith([](json& d) { d["asset"] = "2.0"; })}}},
      {"CharacterGlb1",
       bake(std::string(kAssimpGltf1) + "/BoxTextured-glTF-Binary/BoxTextured.glb"),
       "BoxTextured.glb: GLB version 1 (glTF 1.0)"},
      {"CharacterGltfVersion3",
       bake("{dir}/c.glb"),
       "c.glb: asset.version is 3.0: gazebake reads glTF 2.0 files",
       {{"c.glb", DemoWith([](json& d) { d["asset"]["version"] = "3.0"; })}}},
      {"CharacterGltfMinVersion",
       bake("{dir}/c.glb"),
       "c.glb: asset.minVersion is 2.1: the file needs a reader of a later glTF",
       {{"c.glb", DemoWith([](json& d) { d["asset"]["minVersion"] = "2.1"; })}}},
      {"CharacterGltfVersionNotAString",
       bake("{dir}/c.glb"),
       "c.glb: asset.version: expected a string",
       {{"c.glb", DemoWith([](json& d) {
           d["asset"]["version"] = json::array({2, 0});
         })}}},
      {"CharacterGltfVersionNotMajorMinor",
       bake("{dir}/c.glb"),
       "c.glb: asset.version: expected <major>.<minor>",
       {{"c.glb", DemoWith([](json& d) { d["asset"]["version"] = "two"; })}}},
      {"CharacterNodeMeshOutOfRange",
       bake("{dir}/c.glb"),
       "c.glb: nodes[6].mesh: 99 is out of range (the file has 4)",
       {{"c.glb", DemoWith([](json& d) { d["nodes"][6]["mesh"] = 99; })}}},
      {"CharacterChildOutOfRange",
       bake("{dir}/c.glb"),
       "c.glb: nodes[3].children",
       {{"c.glb", DemoWith([](json& d) { d["nodes"][3]["children"][0] = 40; })}}},
      {"CharacterTwoParents",
       bake("{dir}/c.glb"),
       "c.glb: node 4 has two parents",
       {{"c.glb", DemoWith([](json& d) {
           d["nodes"][2]["children"] = {3, 4};
         })}}},
      {"CharacterAccessorViewOutOfRange",
       bake("{dir}/c.glb"),
       "c.glb: accessors[0].bufferView: 42 is out of range",
       {{"c.glb", DemoWith([](json& d) { d["accessors"][0]["bufferView"] = 42; })}}},
      {"CharacterAccessorPastItsView",
       bake("{dir}/c.glb"),
       "c.glb: accessors[0].count: runs past",
       {{"c.glb", DemoWith([](json& d) { d["accessors"][0]["count"] = 100000000; })}}},
      {"CharacterViewBufferOutOfRange",
       bake("{dir}/c.glb"),
       "c.glb: bufferViews[0].buffer: 3",
       {{"c.glb", DemoWith([](json& d) { d["bufferViews"][0]["buffer"] = 3; })}}},
      {"CharacterViewPastItsBuffer",
       bake("{dir}/c.glb"),
       "c.glb: bufferViews[0].byteLength",
       {{"c.glb", DemoWith([](json& d) { d["bufferViews"][0]["byteLength"] = 1 << 30; })}}},
      {"CharacterBufferLengthZero",
       bake("{dir}/c.glb"),
       "c.glb: not a valid glTF file",
       {{"c.glb", DemoWith([](json& d) { d["buffers"][0]["byteLength"] = 0; })}}},
      {"CharacterWeightsAsString",
       bake("{dir}/c.glb"),
       "c.glb: nodes[6].weights: expected an array of numbers",
       {{"c.glb", DemoWith([](json& d) { d["nodes"][6]["weights"] = "closed"; })}}},
      {"CharacterWeightsTooMany",
       bake("{dir}/c.glb"),
       "c.glb: nodes[6].weights: 3 weights for 1",
       {{"c.glb", DemoWith([](json& d) {
           d["nodes"][6]["weights"] = {0, 0, 0};
         })}}},
      {"CharacterZeroRotation",
       bake("{dir}/c.glb"),
       "c.glb: nodes[3].rotation: not a unit quaternion",
       {{"c.glb", DemoWith([](json& d) {
           d["nodes"][3]["rotation"] = {0, 0, 0, 0};
         })}}},
      {"CharacterMatrixNotFinite",
       bake("{dir}/c.glb"),
       "c.glb: a number is out of range (beyond ±1.8e308)",
       {{"c.glb",
         [] {
           json d = Demo().document;
           d["nodes"][2].erase("translation");
           d["nodes"][2]["matrix"] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 12345, 0, 1};
           std::string text = d.dump();
           return WriteGlbText(text.replace(text.find("12345"), 5, "1e400"), Demo().bin);
         }()}}},
      {"CharacterTargetNamesTooMany",
       bake("{dir}/c.glb"),
       "c.glb: meshes[2].extras.targetNames: 3 names for 1 morph targets",
       {{"c.glb", DemoWith([](json& d) {
           d["meshes"][2]["extras"]["targetNames"] = {"Blink", "A", "B"};
         })}}},
      {"CharacterDeeplyNestedExtras",
       bake("{dir}/c.glb"),
       "c.glb:1:",
       {{"c.glb",
         [] {
           std::string text = Demo().document.dump();
           text.insert(1, "\"extras\":" + Nested(100000, "[", "]") + ",");
           return WriteGlbText(text, Demo().bin);
         }()}}},
      {"CharacterVrmBlinkNodeWithoutMesh",
       bake("{dir}/c.vrm", "{dir}/out.vrm"),
       "c.vrm: extensions.VRMC_vrm.expressions.preset.blink.morphTargetBinds: node 2 'Neck' has no "
       "mesh",
       {{"c.vrm", DemoVrm1WithBlinkBind({{"node", 2}, {"index", 0}, {"weight", 1}})}}},
      {"CharacterVrmBlinkIndexPastTargets",
       bake("{dir}/c.vrm", "{dir}/out.vrm"),
       "morph target 7 is out of range (the mesh of node 6 'Eyelids' has 1)",
       {{"c.vrm", DemoVrm1WithBlinkBind({{"node", 6}, {"index", 7}, {"weight", 1}})}}},
      {"CharacterVrm0BindMeshOutOfRange",
       bake("{dir}/c.vrm", "{dir}/out.vrm"),
       "c.vrm: extensions.VRM.blendShapeMaster.blendShapeGroups (blink): mesh 12 is out of range",
       {{"c.vrm", DemoWith([](json& d) {
           d["extensionsUsed"] = {"VRM"};
           d["extensions"]["VRM"] = {
               {"humanoid",
                {{"humanBones",
                  {{{"bone", "head"}, {"node", 3}},
                   {{"bone", "leftEye"}, {"node", 4}},
                   {{"bone", "rightEye"}, {"node", 5}}}}}},
               {"blendShapeMaster",
                {{"blendShapeGroups",
                  {{{"presetName", "blink"},
                    {"binds", {{{"mesh", 12}, {"index", 0}, {"weight", 100}}}}}}}}}};
         })}}},
      {"CharacterNoEyesOrHead",
       bake("{dir}/c.glb"),
       "c.glb: found no left eye, right eye, head",
       {{"c.glb", DemoWith([](json& d) {
           d["nodes"][3]["name"] = "C";
           d["nodes"][4]["name"] = "A";
           d["nodes"][5]["name"] = "B";
         })}}},
      {"CharacterAnimationExists",
       {"bake", "--viewer", "{dir}/walk.json", "--character", "{dir}/baked.glb", "--duration", "1",
        "--out", "{dir}/out.glb"},
       "baked.glb: already has an animation named 'gaze'",
       {{"baked.glb", DemoWith([](json& d) {
           d["animations"] = {
               {{"name", "gaze"}, {"channels", json::array()}, {"samplers", json::array()}}};
         })}}},
      {"CharacterOutputIsTheCharacter", bake(demo, demo), "demo.glb: is an input of this run"},
      {"CharacterOutputIsADirectory",
       bake(demo, "{dir}/outdir.glb"),
       "outdir.glb: is a directory",
       {},
       {"outdir.glb"}},
      {"CharacterOutputDirectoryMissing", bake(demo, "{dir}/no/such/out.glb"), "does not exist"},
      {"VrmFromAPlainGlb", bake(demo, "{dir}/out.vrm"),
       "is not a VRM (no VRMC_vrm or VRM extension); write a .glb"},
      {"CharacterOutWithoutCharacter",
       {"bake", "--viewer", "{dir}/walk.json", "--out", "{dir}/out.glb"},
       "out.glb: baking into a character needs --character"},
      {"CharacterOverExistingOutputFails",
       {"bake", "--viewer", "{dir}/walk.json", "--character", "{dir}/c.glb", "--out",
        "{dir}/keep.glb"},
       "c.glb: nodes[6].mesh",
       {{"c.glb", DemoWith([](json& d) { d["nodes"][6]["mesh"] = -7; })}}},
      {"InspectMissing", {"inspect", "{dir}/none.glb"}, "none.glb: cannot open"},
      {"InspectGarbage",
       {"inspect", "{dir}/c.glb"},
       "c.glb: not a GLB file",
       {{"c.glb", "garbage!"}}},
      {"InspectDeepExtras",
       {"inspect", "{dir}/c.gltf"},
       "c.gltf:1:",
       {{"c.gltf",
         "{\"asset\":{\"version\":\"2.0\"},\"extras\":" + Nested(200000, "[", "]") + "}"}}},
      {"InspectBadVrmBind",
       {"inspect", "{dir}/c.vrm"},
       "morph target 7 is out of range",
       {{"c.vrm", DemoVrm1WithBlinkBind({{"node", 6}, {"index", 7}})}}},
  };
}

std::vector<Hostile> RigCases() {
  auto bake = [](const std::string& rig, const std::string& out = "{dir}/out.glb") {
    return std::vector<std::string>{"bake",        "--viewer",       "{dir}/walk.json",
                                    "--character", "{dir}/demo.glb", "--rig",
                                    rig,           "--out",          out};
  };
  return {
      {"RigEyeNotBelowTheHead",
       bake("{dir}/r.json"),
       "r.json: the left eye (node 1 'Body') is not below the head (node 3 'Head'): turning the "
       "head would leave it behind",
       {{"r.json", RigWith(R"("left_eye":{"node":"LeftEye"})", R"("left_eye":{"node":"Body"})")}}},
      {"RigHeadBelowAnEye",
       bake("{dir}/r.json"),
       "r.json: the left eye (node 4 'LeftEye') is not below the head (node 6 'Eyelids')",
       {{"r.json", RigWith(R"("head":{"node":"Head"})", R"("head":{"node":"Eyelids"})")}}},
      {"RigHeadOnTheRoot",
       bake("{dir}/r.json"),
       "r.json: the head (node 3 'Head') is not below the neck (node 1 'Body')",
       {{"r.json", RigWith(R"("head":{"node":"Head"})",
                           R"("head":{"node":"Head"},"neck":{"node":"Body","share":0.3})")}}},
      {"RigNeckBelowTheHead",
       bake("{dir}/r.json"),
       "r.json: the head (node 3 'Head') is not below the neck (node 6 'Eyelids')",
       {{"r.json", RigWith(R"("head":{"node":"Head"})",
                           R"("head":{"node":"Head"},"neck":{"node":"Eyelids","share":0.3})")}}},
      {"RigTorsoBesideTheNeck",
       bake("{dir}/r.json"),
       "r.json: the neck (node 2 'Neck') is not below the torso (node 1 'Body')",
       {{"r.json", RigWith(R"("head":{"node":"Head"})",
                           R"("head":{"node":"Head"},"neck":{"node":"Neck","share":0.3},)"
                           R"("torso":{"node":"Body"})")}}},
      {"RigTorsoOnAnEyelid",
       bake("{dir}/r.json"),
       "r.json: the neck (node 2 'Neck') is not below the torso (node 6 'Eyelids')",
       {{"r.json", RigWith(R"("head":{"node":"Head"})",
                           R"("head":{"node":"Head"},"neck":{"node":"Neck","share":0.3},)"
                           R"("torso":{"node":"Eyelids"})")}}},
      {"DetectedEyeNotBelowTheHead",
       {"bake", "--viewer", "{dir}/walk.json", "--character", "{dir}/c.glb", "--out",
        "{dir}/out.glb"},
       "c.glb: the left eye (node 4 'LeftEye') is not below the head (node 3 'Head')",
       {{"c.glb", DemoWith([](json& d) {
           d["nodes"][3]["children"] = {5, 6};
           d["nodes"][0]["children"] = {1, 2, 4};
         })}}},
      {"RigMissing", bake("{dir}/none.json"), "none.json: cannot open"},
      {"RigSyntax", bake("{dir}/r.json"), "r.json:1:", {{"r.json", "{\"format\":"}}},
      {"RigWrongFormat",
       bake("{dir}/r.json"),
       "r.json: format: expected \"gazebake-rig\"",
       {{"r.json", RigWith("gazebake-rig", "gazebake-head")}}},
      // Two parts on one node would write two rotations to it (the second winning).
      {"RigOneNodeForTwoParts",
       bake("{dir}/r.json"),
       "r.json: left_eye and head both name node 3 'Head' (each part needs a node of its own)",
       {{"r.json", RigWith(R"("node":"LeftEye")", R"("node":"Head")")}}},
      {"RigVersion2OneNodeForTwoParts",
       bake("{dir}/r.json"),
       "r.json: left_eye and right_eye both name node 4 'LeftEye'",
       {{"r.json", R"({"format":"gazebake-rig","version":2,"left_eye":{"node":"LeftEye"},)"
                   R"("right_eye":{"node":4}})"}}},
      {"RigVersion2TakesADetectedEye",
       bake("{dir}/r.json"),
       "r.json: head names node 4 'LeftEye', which is the detected left_eye: name the "
       "left_eye's node too",
       {{"r.json", R"({"format":"gazebake-rig","version":2,"head":{"node":"LeftEye"}})"}}},
      {"RigGazeOriginWithEyes",
       bake("{dir}/r.json"),
       "r.json: gaze_origin: the rig has eye nodes, which the gaze starts from",
       {{"r.json", R"({"format":"gazebake-rig","version":2,)"
                   R"("gaze_origin":{"node":"Head","offset":[0,0.1,0.1]}})"}}},
      {"RigGazeOriginFar",
       bake("{dir}/r.json"),
       "r.json: gaze_origin.offset: farther than 1 m from the node",
       {{"r.json", R"({"format":"gazebake-rig","version":1,"head":{"node":"Head"},)"
                   R"("gaze_origin":{"node":"Head","offset":[0,5,0]}})"}}},
      {"RigGazeOriginHuge",
       bake("{dir}/r.json"),
       "r.json: gaze_origin.offset: a component is beyond",
       {{"r.json", R"({"format":"gazebake-rig","version":1,"head":{"node":"Head"},)"
                   R"("gaze_origin":{"node":"Head","offset":[0,1e30,0]}})"}}},
      {"RigGazeOriginUnknownNode",
       bake("{dir}/r.json"),
       "r.json: gaze_origin.node: no node named 'Nose'",
       {{"r.json", R"({"format":"gazebake-rig","version":1,"head":{"node":"Head"},)"
                   R"("gaze_origin":{"node":"Nose"}})"}}},
      {"RigOneEye",
       bake("{dir}/r.json"),
       "r.json: right_eye: missing",
       {{"r.json", R"({"format":"gazebake-rig","version":1,"head":{"node":"Head"},)"
                   R"("left_eye":{"node":"LeftEye"}})"}}},
      {"RigVersion3",
       bake("{dir}/r.json"),
       "r.json: version: this gazebake reads rig files of version 1 and 2",
       {{"r.json", RigWith(R"("version":1)", R"("version":3)")}}},
      {"RigNodeIndexOutOfRange",
       bake("{dir}/r.json"),
       "r.json: head.node: node index 70 is out of range",
       {{"r.json", RigWith(R"("node":"Head")", R"("node":70)")}}},
      // Indices are checked as the integers they are: 2^32 + 3 is not node 3.
      {"RigNodeIndexWrapsPast32Bits",
       bake("{dir}/r.json"),
       "r.json: head.node: node index 4294967299 is out of range",
       {{"r.json", RigWith(R"("node":"Head")", R"("node":4294967299)")}}},
      {"RigNodeIndexNegativeWraps",
       bake("{dir}/r.json"),
       "r.json: head.node: node index -4294967293 is out of range",
       {{"r.json", RigWith(R"("node":"Head")", R"("node":-4294967293)")}}},
      {"RigNodeNameUnknown",
       bake("{dir}/r.json"),
       "r.json: head.node: no node named 'Skull'",
       {{"r.json", RigWith(R"("node":"Head")", R"("node":"Skull")")}}},
      {"RigZeroForward",
       bake("{dir}/r.json"),
       "r.json: head.forward: a zero vector has no direction",
       {{"r.json", RigWith(R"("node":"Head")", R"("node":"Head","forward":[0,0,0])")}}},
      {"RigShareOutOfRange",
       bake("{dir}/r.json"),
       "r.json: neck.share: must be within [0, 1]",
       {{"r.json", RigWith(R"("head":)", R"("neck":{"node":"Neck","share":2},"head":)")}}},
      {"RigBlinkTargetPastTheList",
       bake("{dir}/r.json"),
       "r.json: blink[0].target: morph target 5 is out of range",
       {{"r.json", RigWith(R"("head":)", R"("blink":[{"node":"Eyelids","target":5}],"head":)")}}},
      {"RigBlinkOnMeshlessNode",
       bake("{dir}/r.json"),
       "r.json: blink[0].node: node 2 'Neck' has no mesh",
       {{"r.json", RigWith(R"("head":)", R"("blink":[{"node":"Neck","target":0}],"head":)")}}},
      {"RigSameEyes",
       bake("{dir}/r.json"),
       "r.json: left_eye and right_eye both name node 4 'LeftEye' (each part needs a node of its "
       "own)",
       {{"r.json", RigWith(R"("node":"RightEye")", R"("node":"LeftEye")")}}},
      {"RigOutputIsTheRig", bake("{dir}/rig.json", "{dir}/rig.json"),
       "rig.json: is an input of this run"},
      {"RigDeeplyNested", bake("{dir}/r.json"), "r.json:1:", {{"r.json", Nested(5000, "[", "]")}}},
  };
}

std::vector<Hostile> ModelAndLayoutCases() {
  auto bake = [](const std::string& option, const std::string& file) {
    return std::vector<std::string>{"bake", "--viewer", "{dir}/still.csv", option,
                                    file,   "--out",    "{dir}/out.json"};
  };
  const std::string layout =
      R"({"format":"gazebake-face-layout","version":1,"tracked_to_origin":[0,0,0.05],"regions":{)"
      R"("PUP":[0,0.06,0],"PLE":[-0.03,0,0],"PRE":[0.03,0,0],"PFL":[-0.06,-0.04,0],)"
      R"("PFR":[0.06,-0.04,0],"PN":[0,-0.04,-0.02],"PM":[0,-0.07,0],"PDN":[0,-0.11,0]}})";
  auto layout_with = [&](const std::string& from, const std::string& to) {
    std::string text = layout;
    return text.replace(text.find(from), from.size(), to);
  };
  const std::string head =
      R"({"format":"gazebake-head","version":1,"head_pivot":[0,1.52,0],)"
      R"("left_eye":[0.032,1.6,0.07],"right_eye":[-0.032,1.6,0.07],"body_forward":[0,0,1]})";
  auto head_with = [&](const std::string& from, const std::string& to) {
    std::string text = head;
    return text.replace(text.find(from), from.size(), to);
  };
  return {
      {"ModelRowSum",
       bake("--model", "{dir}/m.json"),
       "m.json: sequence.transitions.PUP: row sums to",
       {{"m.json", ModelWith("\"PUP\": 0.1,", "\"PUP\": 0.5,")}}},
      {"ModelTinyFixations",
       bake("--model", "{dir}/m.json"),
       "m.json: sequence.durations.PUP.mean_s",
       {{"m.json",
         [] {
           json d = json::parse(io::ModelToJson(PresetModel("paper").value()));
           d["sequence"]["durations"]["PUP"]["mean_s"] = 1e-6;
           return d.dump();
         }()}}},
      {"ModelSyntax", bake("--model", "{dir}/m.json"), "m.json:1:", {{"m.json", "{\"name\""}}},
      {"ModelNumberOverflow",
       bake("--model", "{dir}/m.json"),
       "m.json: a number is out of range",
       {{"m.json", ModelWith("\"PUP\": 0.1,", "\"PUP\": 1e400,")}}},
      {"ModelNotAnObject",
       bake("--model", "{dir}/m.json"),
       "m.json: the document: expected a JSON object",
       {{"m.json", "\"paper\""}}},
      {"ModelDeeplyNested",
       bake("--model", "{dir}/m.json"),
       "m.json:1:",
       {{"m.json", Nested(100000, "{\"a\":", "}")}}},
      {"ModelRandomZeroInterval",
       bake("--model", "{dir}/m.json"),
       "m.json: sequence.interval_max_s",
       {{"m.json",
         [] {
           std::string text = io::ModelToJson(PresetModel("random").value());
           json d = json::parse(text);
           d["sequence"]["interval_min_s"] = 0;
           d["sequence"]["interval_max_s"] = 0;
           return d.dump();
         }()}}},
      {"ModelIsADirectory", bake("--model", "{dir}/mdir"), "mdir: is a directory", {}, {"mdir"}},
      {"LayoutMissingRegion",
       bake("--face-layout", "{dir}/l.json"),
       "l.json: regions",
       {{"l.json", layout_with(R"(,"PDN":[0,-0.11,0])", "")}}},
      {"LayoutNotFinite",
       bake("--face-layout", "{dir}/l.json"),
       "l.json: a number is out of range",
       {{"l.json", layout_with("[0,0,0.05]", "[0,0,1e999]")}}},
      {"LayoutWrongFormat",
       bake("--face-layout", "{dir}/l.json"),
       "l.json: format",
       {{"l.json", layout_with("gazebake-face-layout", "layout")}}},
      {"LayoutSyntax", bake("--face-layout", "{dir}/l.json"), "l.json:1:", {{"l.json", "{"}}},
      {"HeadSameEyes",
       bake("--head", "{dir}/h.json"),
       "h.json: right_eye: at the same place",
       {{"h.json", head_with("-0.032,1.6", "0.032,1.6")}}},
      {"HeadEyesSwapped",
       bake("--head", "{dir}/h.json"),
       "h.json: left_eye: on the character's right of right_eye (facing body_forward): the eyes "
       "are swapped",
       {{"h.json", head_with(R"("left_eye":[0.032,1.6,0.07],"right_eye":[-0.032,1.6,0.07])",
                             R"("left_eye":[-0.032,1.6,0.07],"right_eye":[0.032,1.6,0.07])")}}},
      {"HeadEyesSwappedForABodyFacingMinusZ",
       bake("--head", "{dir}/h.json"),
       "h.json: left_eye: on the character's right of right_eye",
       {{"h.json", head_with(R"("body_forward":[0,0,1])", R"("body_forward":[0,0,-1])")}}},
      {"HeadEyesStackedVertically",
       bake("--head", "{dir}/h.json"),
       "h.json: right_eye: not beside left_eye across body_forward (the eyes are stacked",
       {{"h.json",
         head_with(R"("right_eye":[-0.032,1.6,0.07])", R"("right_eye":[0.032,1.55,0.07])")}}},
      {"HeadEyesOneInFrontOfTheOther",
       bake("--head", "{dir}/h.json"),
       "h.json: right_eye: not beside left_eye across body_forward",
       {{"h.json",
         head_with(R"("right_eye":[-0.032,1.6,0.07])", R"("right_eye":[0.03,1.6,0.12])")}}},
      {"HeadMissingField",
       bake("--head", "{dir}/h.json"),
       "h.json: head_pivot: missing",
       {{"h.json", head_with(R"("head_pivot":[0,1.52,0],)", "")}}},
      {"HeadFarAway",
       bake("--head", "{dir}/h.json"),
       "h.json: head_pivot: a component is beyond ±10000",
       {{"h.json", head_with("[0,1.52,0]", "[0,1e300,0]")}}},
      {"HeadBoneUnknownPart",
       bake("--head", "{dir}/h.json"),
       "h.json: bones[0].drives: expected",
       {{"h.json",
         head_with("}", R"(,"bones":[{"name":"b","drives":"tail","rest_rotation":[0,0,0,1]}]})")}}},
      {"HeadBoneNotAUnitQuaternion",
       bake("--head", "{dir}/h.json"),
       "h.json: bones[0].rest_rotation: is not a unit quaternion",
       {{"h.json",
         head_with("}", R"(,"bones":[{"name":"b","drives":"head","rest_rotation":[0,0,0,2]}]})")}}},
      {"HeadBonePartTwice",
       bake("--head", "{dir}/h.json"),
       "h.json: bones[1].drives: 'head' is carried by 'a' already",
       {{"h.json",
         head_with("}", R"(,"bones":[{"name":"a","drives":"head","rest_rotation":[0,0,0,1]},)"
                        R"({"name":"b","drives":"head","rest_rotation":[0,0,0,1]}]})")}}},
      {"HeadBoneParentNotListedBefore",
       bake("--head", "{dir}/h.json"),
       "h.json: bones[0].driven_parent: 'eye' is not a bone listed before this one",
       {{"h.json",
         head_with("}", R"(,"bones":[{"name":"a","drives":"head","rest_rotation":[0,0,0,1],)"
                        R"("driven_parent":"eye"}]})")}}},
      {"HeadBoneNeckWithoutNeck",
       bake("--head", "{dir}/h.json"),
       "h.json: bones[0].drives: a neck bone needs neck_pivot",
       {{"h.json",
         head_with("}", R"(,"bones":[{"name":"n","drives":"neck","rest_rotation":[0,0,0,1]}]})")}}},
      {"HeadBoneUnknownField",
       bake("--head", "{dir}/h.json"),
       "h.json: bones[0]",
       {{"h.json",
         head_with(
             "}",
             R"(,"bones":[{"name":"a","drives":"head","rest_rotation":[0,0,0,1],"roll":1}]})")}}},
      {"HeadViewerInside",
       {"bake", "--viewer", "{dir}/v.csv", "--head", "{dir}/h.json", "--out", "{dir}/out.json"},
       "from the character's eyes",
       {{"h.json", head},
        {"v.csv", "t,px,py,pz,qx,qy,qz,qw\n0,0,1.6,0.1,0,0,0,1\n1,0,1.6,0.1,0,0,0,1\n"}}},
  };
}

// A bones list of one head bone holding the track's head rotations, keyed at `keys`.
json BonesWithKeys(const json& track, const std::vector<size_t>& keys) {
  return json::array({{{"name", "Head"},
                       {"drives", "head"},
                       {"keys", keys},
                       {"rotation", track["frames"]["head_rotation"]}}});
}

std::vector<Hostile> TrackCases() {
  auto preview = [](const std::string& track, const std::string& out = "{dir}/p.svg") {
    return std::vector<std::string>{"preview", track, "-o", out};
  };
  auto heatmap = [](const std::string& track, const std::string& out = "{dir}/h.png") {
    return std::vector<std::string>{"heatmap", track, "-o", out};
  };
  return {
      {"PreviewMissing", preview("{dir}/none.json"), "none.json: cannot open"},
      {"PreviewSyntax", preview("{dir}/t.json"), "t.json:1:", {{"t.json", "{\"format\""}}},
      {"PreviewWrongFormat",
       preview("{dir}/t.json"),
       "t.json: format: expected \"gazebake-track\"",
       {{"t.json", TrackWith([](json& d) { d["format"] = "gazebake-model"; })}}},
      {"PreviewVersion3",
       preview("{dir}/t.json"),
       "t.json: version: this gazebake reads tracks of versions 1 and 2",
       {{"t.json", TrackWith([](json& d) { d["version"] = 3; })}}},
      {"PreviewVersion2WithoutTargets",
       preview("{dir}/t.json"),
       "t.json: targets: missing",
       {{"t.json", TrackWith([](json& d) { d["version"] = 2; })}}},
      {"PreviewFpsZero",
       preview("{dir}/t.json"),
       "t.json: fps: 0 is outside [1, 1000]",
       {{"t.json", TrackWith([](json& d) { d["fps"] = 0; })}}},
      {"PreviewSeedNegative",
       preview("{dir}/t.json"),
       "t.json: seed: must not be negative",
       {{"t.json", TrackWith([](json& d) { d["seed"] = -1; })}}},
      {"PreviewFpsAsString",
       preview("{dir}/t.json"),
       "t.json: fps: expected a number",
       {{"t.json", TrackWith([](json& d) { d["fps"] = "30"; })}}},
      {"PreviewHugeTime",
       preview("{dir}/t.json"),
       "t.json: frames.t[3]",
       {{"t.json", TrackWith([](json& d) { d["frames"]["t"][3] = 1e16; })}}},
      {"PreviewHugeDuration",
       preview("{dir}/t.json"),
       "t.json: duration_s: 1e+16 is outside",
       {{"t.json", TrackWith([](json& d) { d["duration_s"] = 1e16; })}}},
      {"PreviewShortArray",
       preview("{dir}/t.json"),
       "t.json: frames.blink: not as long as frames.t",
       {{"t.json", TrackWith([](json& d) { d["frames"]["blink"].erase(0); })}}},
      {"PreviewBlinkOutOfRange",
       preview("{dir}/t.json"),
       "t.json: frames.blink[2]: outside [0, 1]",
       {{"t.json", TrackWith([](json& d) { d["frames"]["blink"][2] = 7; })}}},
      {"PreviewFrameValueNotANumber",
       preview("{dir}/t.json"),
       "t.json: frames.eye_yaw_deg[1]: expected a finite number",
       {{"t.json", TrackWith([](json& d) { d["frames"]["eye_yaw_deg"][1] = "left"; })}}},
      {"PreviewUnknownEvent",
       preview("{dir}/t.json"),
       "t.json: events[0].type: unknown event type 'wink'",
       {{"t.json", TrackWith([](json& d) { d["events"][0]["type"] = "wink"; })}}},
      {"PreviewUnknownRegion",
       preview("{dir}/t.json"),
       "t.json: events[0].region: unknown region code 'EAR'",
       {{"t.json", TrackWith([](json& d) { d["events"][0]["region"] = "EAR"; })}}},
      {"PreviewEventBackwards",
       preview("{dir}/t.json"),
       "t.json: events[0].t1: is before t0",
       {{"t.json", TrackWith([](json& d) { d["events"][0]["t1"] = -5; })}}},
      {"PreviewEventsNotAnArray",
       preview("{dir}/t.json"),
       "t.json: events: expected an array",
       {{"t.json", TrackWith([](json& d) { d["events"] = 3; })}}},
      {"PreviewBoneKeysBackwards",
       preview("{dir}/t.json"),
       "t.json: bones[0].keys: entry 2 is not a frame index after the one before it",
       {{"t.json", TrackWith([](json& d) {
           d["bones"] = BonesWithKeys(d, {0, 3, 2});
         })}}},
      {"PreviewBoneKeysPastTheEnd",
       preview("{dir}/t.json"),
       "t.json: bones[0].keys: entry 1 is not a frame index",
       {{"t.json", TrackWith([](json& d) {
           d["bones"] = BonesWithKeys(d, {0, 100000});
         })}}},
      {"PreviewBoneKeysMissTheLastFrame",
       preview("{dir}/t.json"),
       "t.json: bones[0].keys: must start at the first frame and end at the last",
       {{"t.json", TrackWith([](json& d) {
           d["bones"] = BonesWithKeys(d, {0, 1});
         })}}},
      {"PreviewBoneKeysNotNumbers",
       preview("{dir}/t.json"),
       "t.json: bones[0].keys: entry 0 is not a frame index",
       {{"t.json", TrackWith([](json& d) {
           d["bones"] = BonesWithKeys(d, {});
           d["bones"][0]["keys"] = json::array({"first"});
         })}}},
      {"PreviewOutputIsTheTrack", preview("{dir}/track.json", "{dir}/track.json"),
       "track.json: is an input of this run"},
      {"PreviewUnknownPictureKind", preview("{dir}/track.json", "{dir}/p.bmp"),
       "p.bmp: the picture must be .svg or .png"},
      {"PreviewOutputIsADirectory",
       preview("{dir}/track.json", "{dir}/pdir.svg"),
       "pdir.svg: is a directory",
       {},
       {"pdir.svg"}},
      {"HeatmapBadRegions",
       {"heatmap", "{dir}/track.json", "-o", "{dir}/h.png", "--regions", "{dir}/r.json"},
       "r.json:1:",
       {{"r.json", "[[["}}},
      {"HeatmapOutputIsTheRegions",
       {"heatmap", "{dir}/track.json", "-o", "{dir}/r.json", "--regions", "{dir}/r.json"},
       "r.json: is an input of this run",
       {{"r.json", "{}"}}},
      {"HeatmapDeeplyNested",
       heatmap("{dir}/t.json"),
       "t.json:1:",
       {{"t.json", Nested(100000, "[", "]")}}},
  };
}

std::vector<Hostile> ManifestCases() {
  auto rerun = [](const std::string& manifest) {
    return std::vector<std::string>{"rerun", manifest};
  };
  auto merge = [](std::vector<std::string> args) {
    args.insert(args.begin(), "merge-manifests");
    return args;
  };
  const std::string good = ManifestWith([](json&) {});
  auto shard2 = ManifestWith([](json& d) {
    d["shard"]["index"] = 2;
    d["variants"][0]["seed"] = 2;
    d["variants"][1]["seed"] = 4;
  });
  return {
      {"RerunMissing", rerun("{dir}/none.json"), "none.json: cannot open"},
      {"RerunSyntax", rerun("{dir}/m.json"), "m.json:1:", {{"m.json", "{\"format\":"}}},
      {"RerunWrongFormat",
       rerun("{dir}/m.json"),
       "m.json: format: expected \"gazebake-batch-manifest\"",
       {{"m.json", ManifestWith([](json& d) { d["format"] = "x"; })}}},
      {"RerunUnknownKeys",
       rerun("{dir}/m.json"),
       "m.json: options.keys: expected \"all\" or \"reduced\"",
       {{"m.json", ManifestWith([](json& d) { d["options"]["keys"] = "few"; })}}},
      {"RerunUnknownVrmaAim",
       rerun("{dir}/m.json"),
       "m.json: options.vrma_aim: expected \"lookat\" or \"eyes\"",
       {{"m.json", ManifestWith([](json& d) { d["options"]["vrma_aim"] = "nose"; })}}},
      {"RerunVrmaAimNotAString",
       rerun("{dir}/m.json"),
       "m.json: options.vrma_aim",
       {{"m.json", ManifestWith([](json& d) { d["options"]["vrma_aim"] = 1; })}}},
      {"RerunAllowOutsideUrisNotABoolean",
       rerun("{dir}/m.json"),
       "m.json: options.allow_outside_uris",
       {{"m.json", ManifestWith([](json& d) { d["options"]["allow_outside_uris"] = "yes"; })}}},
      {"RerunMaxErrorOutOfRange",
       rerun("{dir}/m.json"),
       "m.json: options.max_error_deg: must be in (0, 10] degrees",
       {{"m.json", ManifestWith([](json& d) { d["options"]["max_error_deg"] = 90; })}}},
      {"RerunNoOptions",
       rerun("{dir}/m.json"),
       "m.json: options: missing",
       {{"m.json", ManifestWith([](json& d) { d.erase("options"); })}}},
      {"RerunViewerPositionOneNumber",
       rerun("{dir}/m.json"),
       "m.json: options.viewer_position: expected an array of 3 numbers",
       {{"m.json", ManifestWith([](json& d) { d["options"]["viewer_position"] = {1}; })}}},
      {"RerunFpsAsString",
       rerun("{dir}/m.json"),
       "m.json: options.fps: expected a number",
       {{"m.json", ManifestWith([](json& d) { d["options"]["fps"] = "30"; })}}},
      {"RerunBadSeeds",
       rerun("{dir}/m.json"),
       "m.json: options.seeds:",
       {{"m.json", ManifestWith([](json& d) { d["options"]["seeds"] = "9-1"; })}}},
      {"RerunReplaceAsNumber",
       rerun("{dir}/m.json"),
       "m.json: options.replace: expected true or false",
       {{"m.json", ManifestWith([](json& d) { d["options"]["replace"] = 1; })}}},
      {"RerunViewerChanged",
       rerun("{dir}/m.json"),
       "still.csv has changed since the manifest was written",
       {{"m.json",
         ManifestWith([](json& d) { d["options"]["viewer_hash"] = "0000000000000000"; })}}},
      {"RerunOutIsTheManifest",
       {"rerun", "{dir}/m.json", "--out", "{dir}/m.json"},
       "m.json: is an input of this run",
       {{"m.json", ManifestWith([](json& d) { d["options"]["seeds"] = "1"; })}}},
      {"RerunDeeplyNested",
       rerun("{dir}/m.json"),
       "m.json:1:",
       {{"m.json", Nested(100000, "[", "]")}}},
      {"RerunSeedNotInTheManifest",
       {"rerun", "{dir}/m.json", "--seeds", "99"},
       "--seeds: seed 99 is not a variant of {dir}/m.json (its seeds: 1-4)",
       {{"m.json", good}}},
      {"RerunSeedOfAnotherShard",
       {"rerun", "{dir}/m.json", "--seeds", "2"},
       "--seeds: seed 2 is not a variant of {dir}/m.json",
       {{"m.json", good}}},
      {"RerunSeedsPartlyOutside",
       {"rerun", "{dir}/m.json", "--seeds", "1,3,5"},
       "--seeds: seed 5 is not a variant of {dir}/m.json",
       {{"m.json", good}}},
      {"RerunSeedRangeBeyondTheManifest",
       {"rerun", "{dir}/m.json", "--seeds", "1-3"},
       "--seeds: seed 2 is not a variant of {dir}/m.json",
       {{"m.json", good}}},
      {"RerunSeedsMalformed",
       {"rerun", "{dir}/m.json", "--seeds", "1,,3"},
       "--seeds '1,,3': '' is not a whole number",
       {{"m.json", good}}},
      {"RerunOutInTheParentFolder",
       rerun("{dir}/m.json"),
       "m.json: options.out: '{dir}/../escaped_{seed}.json' is outside the manifest's folder; "
       "rerun writes only beside the manifest unless --out says where",
       {{"m.json",
         ManifestWith([](json& d) { d["options"]["out"] = "{dir}/../escaped_{seed}.json"; })}}},
      {"RerunOutAbsoluteElsewhere",
       rerun("{dir}/m.json"),
       "m.json: options.out: '/var/tmp/gazebake-escaped_{seed}.json' is outside the manifest's "
       "folder",
       {{"m.json", ManifestWith([](json& d) {
           d["options"]["out"] = "/var/tmp/gazebake-escaped_{seed}.json";
         })}}},
      {"RerunOutUpThroughASubfolder",
       rerun("{dir}/m.json"),
       "m.json: options.out: '{dir}/sub/../../escaped_{seed}.json' is outside",
       {{"m.json", ManifestWith([](json& d) {
           d["options"]["out"] = "{dir}/sub/../../escaped_{seed}.json";
         })}},
       {"sub"}},
      WithReadOnly(Hostile("RerunOutOverAWriteProtectedTake", rerun("{dir}/m.json"),
                           "t_3.json: is write-protected",
                           {{"m.json", good}, {"t_3.json", "a protected take\n"}}),
                   {"t_3.json"}),
      {"MergeOutIsAnInput",
       merge({"{dir}/a.json", "{dir}/b.json", "--out", "{dir}/a.json"}),
       "a.json: is an input of this run",
       {{"a.json", good}, {"b.json", shard2}}},
      {"MergeNotAShard",
       merge({"{dir}/a.json", "--out", "{dir}/out.json"}),
       "a.json: shard: missing",
       {{"a.json", ManifestWith([](json& d) { d.erase("shard"); })}}},
      {"MergeShardTwice",
       merge({"{dir}/a.json", "{dir}/b.json", "--out", "{dir}/out.json"}),
       "b.json: shard 1 given twice",
       {{"a.json", good}, {"b.json", good}}},
      {"MergeShardMissing",
       merge({"{dir}/a.json", "--out", "{dir}/out.json"}),
       "shards missing: 1 of 2",
       {{"a.json", good}}},
      {"MergeDifferentBatches",
       merge({"{dir}/a.json", "{dir}/b.json", "--out", "{dir}/out.json"}),
       "b.json: from a different batch",
       {{"a.json", good}, {"b.json", ManifestWith([](json& d) {
                             d["shard"]["index"] = 2;
                             d["options"]["fps"] = 24;
                           })}}},
      {"MergeShardIndexAsString",
       merge({"{dir}/a.json", "--out", "{dir}/out.json"}),
       "a.json: shard.index: expected a whole number",
       {{"a.json", ManifestWith([](json& d) { d["shard"]["index"] = "1"; })}}},
      {"MergeVariantsWrong",
       merge({"{dir}/a.json", "{dir}/b.json", "--out", "{dir}/out.json"}),
       "b.json: variants: seed 2 missing or out of order",
       {{"a.json", good}, {"b.json", ManifestWith([](json& d) { d["shard"]["index"] = 2; })}}},
  };
}

std::vector<Hostile> OutputSafetyCases() {
  return {
      {"BakeOutputIsTheViewer",
       {"bake", "--viewer", "{dir}/still.csv", "--out", "{dir}/still.csv"},
       "still.csv: is an input of this run"},
      {"BakeOutputIsTheViewerByAnotherName",
       {"bake", "--viewer", "{dir}/walk.json", "--out", "{dir}/./sub/../walk.json"},
       "is an input of this run",
       {},
       {"sub"}},
      {"BakeOutputIsTheModel",
       {"bake", "--viewer", "{dir}/still.csv", "--model", "{dir}/m.json", "--out", "{dir}/m.json"},
       "m.json: is an input of this run",
       {{"m.json", ModelWith("\"PUP\": 0.1,", "\"PUP\": 0.1,")}}},
      {"BakeOutputIsADirectory",
       {"bake", "--viewer", "{dir}/still.csv", "--out", "{dir}/d.json"},
       "d.json: is a directory",
       {},
       {"d.json"}},
      {"BakeOutputIsAFifo",
       {"bake", "--viewer", "{dir}/still.csv", "--out", "{dir}/p.json"},
       "p.json: exists and is not a regular file",
       {},
       {},
       {"p.json"}},
      {"BakeWrongOutputKind",
       {"bake", "--viewer", "{dir}/still.csv", "--out", "{dir}/out.txt"},
       "the output must be a track (.json)"},
      {"BakeFailsOverAnExistingOutput",
       {"bake", "--viewer", "{dir}/still.csv", "--fps", "0", "--out", "{dir}/keep.json"},
       "--fps: 0"},
      {"GltfOutputIntoADirectory",
       {"bake", "--viewer", "{dir}/walk.json", "--character", "{dir}/c.gltf", "--duration", "1",
        "--out", "{dir}/elsewhere/out.gltf"},
       "c.gltf: buffers[0].uri: '../escape.bin' leaves the file's folder",
       {{"c.gltf",
         R"({"asset":{"version":"2.0"},"buffers":[{"uri":"../escape.bin","byteLength":4}]})"},
        {"escape.bin", "abcd"}},
       {"elsewhere"}},
      {"BatchLateVariantIsADirectory",
       {"batch", "--viewer", "{dir}/still.csv", "--duration", "1", "--seeds", "1-3", "--out",
        "{dir}/take_{seed}.json"},
       "take_3.json: is a directory",
       {{"take_1.json", "an older take that must survive\n"}},
       {"take_3.json"}},
      {"BatchManifestIsADirectory",
       {"batch", "--viewer", "{dir}/still.csv", "--duration", "1", "--seeds", "1-2", "--out",
        "{dir}/take_{seed}.json", "--manifest", "{dir}/mdir"},
       "mdir: is a directory",
       {},
       {"mdir"}},
      {"BatchOutputIsTheViewer",
       {"batch", "--viewer", "{dir}/still.csv", "--duration", "1", "--seeds", "1", "--out",
        "{dir}/still.csv"},
       "still.csv: is an input of this run"},
      {"BatchManifestIsTheViewer",
       {"batch", "--viewer", "{dir}/still.csv", "--duration", "1", "--seeds", "1", "--out",
        "{dir}/t_{seed}.json", "--manifest", "{dir}/still.csv"},
       "still.csv: is an input of this run"},
      // Over the input by its own name a fit stops at the extension; through
      // a link named .json the identity check is what refuses it.
      {"FitOutputIsTheInputNotJson",
       {"fit", "{dir}/fix.csv", "-o", "{dir}/fix.csv"},
       "fix.csv: the model file must end in .json"},
      WithLinks(Hostile("FitOutputIsTheInputThroughALink",
                        {"fit", "{dir}/fix.csv", "-o", "{dir}/link.json"},
                        "link.json: is an input of this run ({dir}/fix.csv)"),
                {{"link.json", "fix.csv"}}),
      WithLinks(Hostile("ViewOutputIsTheTrackThroughALink",
                        {"view", "{dir}/track.json", "-o", "{dir}/page.html"},
                        "page.html: is an input of this run ({dir}/track.json)"),
                {{"page.html", "track.json"}}),
      WithLinks(Hostile("PreviewOutputIsTheTrackThroughALink",
                        {"preview", "{dir}/track.json", "-o", "{dir}/p.svg"},
                        "p.svg: is an input of this run ({dir}/track.json)"),
                {{"p.svg", "track.json"}}),
      WithLinks(Hostile("BakeOutputIsTheViewerThroughALink",
                        {"bake", "--viewer", "{dir}/walk.json", "--out", "{dir}/take.json"},
                        "take.json: is an input of this run ({dir}/walk.json)"),
                {{"take.json", "walk.json"}}),
      WithLinks(Hostile("BakeCharacterOutputIsTheCharacterThroughALink",
                        {"bake", "--viewer", "{dir}/walk.json", "--character", "{dir}/demo.glb",
                         "--out", "{dir}/o.glb"},
                        "o.glb: is an input of this run ({dir}/demo.glb)"),
                {{"o.glb", "demo.glb"}}),
      {"ViewOutputIsTheViewerHtml",
       {"view", "{dir}/track.json", "--viewer", "{dir}/v.html", "-o", "{dir}/v.html"},
       "v.html: is an input of this run"},
      {"FitOutputNotJson",
       {"fit", "{dir}/fix.csv", "-o", "{dir}/m.txt"},
       "m.txt: the model file must end in .json"},
      {"FitOutputIsTheInputJson",
       {"fit", "{dir}/track.json", "-o", "{dir}/track.json"},
       "track.json: is an input of this run"},
      {"FitBadHeader",
       {"fit", "{dir}/f.csv", "-o", "{dir}/m.json"},
       "f.csv:1: expected the header",
       {{"f.csv", "who,when\n"}}},
      {"FitBackwardsFixation",
       {"fit", "{dir}/f.csv", "-o", "{dir}/m.json"},
       "f.csv:2: t1 is before t0",
       {{"f.csv", "session,t0,t1,region\na,1,0.5,PLE\n"}}},
      {"FitUnknownRegion",
       {"fit", "{dir}/f.csv", "-o", "{dir}/m.json"},
       "f.csv:2: column region: unknown region code 'EAR'",
       {{"f.csv", "session,t0,t1,region\na,0,0.5,EAR\n"}}},
      {"FitSamplesBackwards",
       {"fit", "{dir}/s.csv", "-o", "{dir}/m.json"},
       "s.csv:3: time does not increase",
       {{"s.csv", "session,t,x,y\na,1,0,0\na,0.5,0,0\n"}}},
      {"FitSamplesTooDense",
       {"fit", "{dir}/s.csv", "-o", "{dir}/m.json"},
       "more than 1000 samples within --min-fixation",
       {{"s.csv",
         [] {
           std::string text = "session,t,x,y\n";
           for (int i = 0; i < 3000; ++i) text += "a," + std::to_string(i * 1e-5) + ",0,0\n";
           return text;
         }()}}},
      {"FitBootstrapTooMuchWork",
       {"fit", "{dir}/f.csv", "-o", "{dir}/m.json", "--bootstrap", "100000", "--smoothing", "1"},
       "--bootstrap: 100000 resamples of 3000 fixations",
       {{"f.csv",
         [] {
           std::string text = "session,t0,t1,region\n";
           for (int i = 0; i < 3000; ++i)
             text += "a," + std::to_string(i) + "," + std::to_string(i + 0.5) +
                     (i % 2 ? ",PLE\n" : ",PRE\n");
           return text;
         }()}}},
      {"FitDeeplyNestedRegions",
       {"fit", "{dir}/s.csv", "-o", "{dir}/m.json", "--regions", "{dir}/r.json"},
       "r.json:1:",
       {{"s.csv", "session,t,x,y\na,0,0,0\n"}, {"r.json", Nested(100000, "[", "]")}}},
  };
}

// The body's motion (--character-motion, --body-animation) and the browser page.
std::vector<Hostile> MotionAndViewCases() {
  auto bake = [](std::vector<std::string> extra) {
    std::vector<std::string> args = {"bake", "--viewer", "{dir}/walk.json", "--out",
                                     "{dir}/out.json"};
    args.insert(args.end(), extra.begin(), extra.end());
    return args;
  };
  const std::string zero_rotation =
      R"({"keyframes": [{"t": 0, "position": [0, 0, 0], "rotation": [0, 0, 0, 0]}]})";
  return {
      {"MotionMissing", bake({"--character-motion", "{dir}/none.json"}), "none.json: cannot open"},
      {"MotionWrongKind",
       bake({"--character-motion", "{dir}/m.txt"}),
       "m.txt: a character motion is a .json or .csv file",
       {{"m.txt", "0 0 1 0 0 0"}}},
      {"MotionSyntax",
       bake({"--character-motion", "{dir}/m.json"}),
       "m.json:1:",
       {{"m.json", "{"}}},
      {"MotionZeroRotation",
       bake({"--character-motion", "{dir}/m.json"}),
       "m.json: keyframes[0]: rotation is a zero quaternion",
       {{"m.json", zero_rotation}}},
      {"MotionCsvBadNumber",
       bake({"--character-motion", "{dir}/m.csv"}),
       "m.csv:2",
       {{"m.csv", "t,px,py,pz,qx,qy,qz,qw\n0,0,0,zero,0,0,0,1\n"}}},
      {"MotionAndBodyAnimation",
       bake({"--character", "{dir}/demo.glb", "--character-motion", "{dir}/m.json",
             "--body-animation", "walk"}),
       "give one",
       {{"m.json", zero_rotation}}},
      {"BodyAnimationWithoutCharacter", bake({"--body-animation", "walk"}),
       "--body-animation: needs --character"},
      {"BodyAnimationMissing", bake({"--character", "{dir}/demo.glb", "--body-animation", "run"}),
       "demo.glb: no animation named 'run'"},
      {"ViewBadQuaternion",
       {"view", "{dir}/t.json", "-o", "{dir}/p.html"},
       "t.json: frames.head_rotation[0]: expected [x, y, z, w]",
       {{"t.json", TrackWith([](json& d) {
           d["frames"]["head_rotation"][0] = {1, 2};
         })}}},
      {"ViewNotUnitQuaternion",
       {"view", "{dir}/t.json", "-o", "{dir}/p.html"},
       "t.json: frames.left_eye_rotation[0]: not a unit quaternion",
       {{"t.json", TrackWith([](json& d) {
           d["frames"]["left_eye_rotation"][0] = {0, 0, 0, 2};
         })}}},
      {"ViewOutputNotHtml",
       {"view", "{dir}/t.json", "-o", "{dir}/p.svg"},
       "p.svg: the page must be .html",
       {{"t.json", TrackWith([](json&) {})}}},
      {"CharacterHeadMatrixWithShear",
       {"bake", "--viewer", "{dir}/walk.json", "--character", "{dir}/c.gltf", "--out",
        "{dir}/out.glb"},
       "c.gltf: nodes[0] 'Head'.matrix: it has shear",
       {{"c.gltf",
         R"({"asset": {"version": "2.0"}, "nodes": [
              {"name": "Head", "children": [1, 2],
               "matrix": [1, 0, 0, 0, 0.5, 1, 0, 0, 0, 0, 1, 0, 0, 1.5, 0, 1]},
              {"name": "LeftEye", "translation": [0.032, 0.08, 0.07]},
              {"name": "RightEye", "translation": [-0.032, 0.08, 0.07]}]})"}}},
  };
}

// A scene with `targets` and `conversation` (JSON texts), in the case's folder.
std::string SceneWith(const std::string& targets, const std::string& conversation = "[]") {
  return R"({"format": "gazebake-scene", "version": 1, "targets": )" + targets +
         R"(, "conversation": )" + conversation + "}";
}

// A scene track (version 2) of the bundled conversation, patched.
std::string SceneTrackWith(const std::function<void(json&)>& patch) {
  static const std::string track = [] {
    const TempDir dir;
    io::BakeOptions options;
    options.scene_path = SourcePath("examples/conversation/scene.json");
    options.model = "distracted";
    options.duration_s = 3.0;
    options.fps = 10.0;
    options.out_path = dir.Path("t.json");
    if (!io::RunBakeJob(options).ok()) throw std::runtime_error("cannot bake the scene track");
    return ReadFile(dir.Path("t.json"));
  }();
  json document = json::parse(track);
  patch(document);
  return document.dump();
}

// The attentive model with one attention field set.
std::string AttentionWith(const std::string& field, const json& value) {
  json d = json::parse(io::ModelToJson(PresetModel("attentive").value()));
  d["attention"][field] = value;
  return d.dump();
}

std::vector<Hostile> SceneCases() {
  const std::vector<std::string> bake = {"bake", "--scene", "{dir}/s.json",   "--model",
                                         "shy",  "--out",   "{dir}/keep.json"};
  const std::string two = R"([{"id": "ann", "kind": "person", "trajectory": "still.csv"},
                              {"id": "cup", "kind": "object", "position": [0.3, 1, 0.8]}])";
  const std::vector<std::string> bake_model = {
      "bake", "--scene", "{dir}/s.json", "--model", "{dir}/m.json", "--out", "{dir}/keep.json"};
  auto scene = [&](std::string name, std::string expected, std::string text) {
    return Hostile(std::move(name), bake, std::move(expected), {{"s.json", std::move(text)}});
  };
  return {
      scene("SceneNotJson", "s.json:1:", "{targets"),
      scene("SceneWrongFormat", "s.json: format: expected \"gazebake-scene\"",
            R"({"format": "gazebake-track", "version": 1, "targets": []})"),
      scene("SceneVersion2", "s.json: version: this gazebake reads scene files of version 1",
            R"({"format": "gazebake-scene", "version": 2, "targets": []})"),
      scene("SceneNoTargets", "s.json: targets: the scene has no targets", SceneWith("[]")),
      scene("SceneUnknownField", "s.json: targets[0].speed: unknown field",
            SceneWith(R"([{"id": "a", "kind": "person", "position": [0, 1.65, 1], "speed": 2}])")),
      scene("SceneUnknownKind", "s.json: targets[0].kind: expected \"person\" or \"object\"",
            SceneWith(R"([{"id": "a", "kind": "robot", "position": [0, 1.65, 1]}])")),
      scene("SceneDuplicateId", "s.json: targets[1].id: \"a\" is used twice",
            SceneWith(R"([{"id": "a", "kind": "person", "position": [0, 1.65, 1]},
                          {"id": "a", "kind": "object", "position": [0, 1, 1]}])")),
      scene("SceneSelfId", "s.json: targets[0].id: \"self\" names the character itself",
            SceneWith(R"([{"id": "self", "kind": "person", "position": [0, 1.65, 1]}])")),
      scene("SceneFirstIsObject", "s.json: targets[0]: the first target must be a person",
            SceneWith(R"([{"id": "cup", "kind": "object", "position": [0, 1, 1]},
                          {"id": "a", "kind": "person", "trajectory": "still.csv"}])")),
      scene("SceneNoTrajectoryNorPosition",
            "s.json: targets[0].trajectory: give a trajectory file or a fixed position",
            SceneWith(R"([{"id": "a", "kind": "person"}])")),
      scene("SceneBothTrajectoryAndPosition",
            "s.json: targets[0].trajectory: give a trajectory file or a fixed position",
            SceneWith(R"([{"id": "a", "kind": "person", "trajectory": "still.csv",
                           "position": [0, 1.65, 1]}])")),
      scene("SceneMissingTrajectory", "gone.csv: cannot open",
            SceneWith(R"([{"id": "a", "kind": "person", "trajectory": "gone.csv"}])")),
      scene("SceneTrajectoryNotAViewerFormat", "rig.json5: unknown viewer format '.json5'",
            SceneWith(R"([{"id": "a", "kind": "person", "trajectory": "rig.json5"}])")),
      Hostile("SceneBadTrajectoryRow", bake, "bad.csv:3",
              {{"s.json", SceneWith(R"([{"id": "a", "kind": "person", "trajectory": "bad.csv"}])")},
               {"bad.csv", "t,px,py,pz,qx,qy,qz,qw\n0,0,1.65,1.2,0,0,0,1\n1,0,1.65,x,0,0,0,1\n"}}),
      scene(
          "SceneSalienceOnAPerson", "s.json: targets[0].salience: only an object has a salience",
          SceneWith(R"([{"id": "a", "kind": "person", "position": [0, 1.65, 1], "salience": 2}])")),
      scene("SceneSalienceOutOfRange", "s.json: targets[1].salience:",
            SceneWith(R"([{"id": "a", "kind": "person", "trajectory": "still.csv"},
                          {"id": "cup", "kind": "object", "position": [0, 1, 1], "salience": -1}])")),
      scene("SceneFaceLayoutOnAnObject", "s.json: targets[1].face_layout: only a person has a face",
            SceneWith(R"([{"id": "a", "kind": "person", "trajectory": "still.csv"},
                          {"id": "cup", "kind": "object", "position": [0, 1, 1],
                           "face_layout": "f.json"}])")),
      scene("SceneUnknownSpeaker",
            "s.json: conversation[0].speaker: \"bob\" is not a target of the scene",
            SceneWith(two, R"([{"speaker": "bob", "t0": 0, "t1": 2}])")),
      scene("SceneObjectSpeaks", "s.json: conversation[0].speaker: \"cup\" is an object",
            SceneWith(two, R"([{"speaker": "cup", "t0": 0, "t1": 2}])")),
      scene("SceneUtteranceBackwards", "s.json: conversation[0].t1: must be after t0",
            SceneWith(two, R"([{"speaker": "self", "t0": 3, "t1": 2}])")),
      scene("SceneUtterancesOutOfOrder",
            "s.json: conversation[1].t0: before the previous utterance's",
            SceneWith(two, R"([{"speaker": "self", "t0": 3, "t1": 4},
                               {"speaker": "ann", "t0": 1, "t1": 2}])")),
      scene("SceneTargetTooClose", "s.json: target 'cup' at t = 0.000000 s is 0.030000 m",
            SceneWith(R"([{"id": "a", "kind": "person", "trajectory": "still.csv"},
                          {"id": "cup", "kind": "object", "position": [0, 1.6, 0.1]}])")),
      scene("SceneAllStillWithoutDuration",
            "s.json: every target stands still (no trajectory file): give --duration",
            SceneWith(R"([{"id": "a", "kind": "person", "position": [0, 1.65, 1]}])")),
      Hostile("ScenePaperModelWithTwoTargets",
              {"bake", "--scene", "{dir}/s.json", "--model", "paper", "--out", "{dir}/keep.json"},
              "paper: looks at one viewer only; a scene of several targets needs a model with "
              "conversational attention",
              {{"s.json", SceneWith(two)}}),
      // Text from the inputs reaches the terminal escaped; arguments that are
      // not UTF-8 are refused by position (they would go into JSON).
      Hostile("ArgumentNotUtf8",
              {"bake", "--viewer", "{dir}/still\xff.csv", "--out", "{dir}/keep.json"},
              "argument 3 ('{dir}/still\\xff.csv') is not UTF-8"),
      Hostile("OutputNameNotUtf8",
              {"bake", "--viewer", "{dir}/still.csv", "--out", "{dir}/out\xc0\xaf.json"},
              "argument 5 ('{dir}/out\\xc0\\xaf.json') is not UTF-8"),
      Hostile("TerminalControlsInAPathShownEscaped",
              {"bake", "--viewer", "{dir}/a\x1b]0;title\x07.csv", "--out", "{dir}/keep.json"},
              "a\\x1b]0;title\\x07.csv: cannot open"),
      Hostile("TerminalControlsInACsvCellShownEscaped",
              {"bake", "--viewer", "{dir}/esc.csv", "--out", "{dir}/keep.json"},
              "esc.csv:3: column t: '0.5\\x1b[2J' is not a number",
              {{"esc.csv",
                "t,px,py,pz,qx,qy,qz,qw\n0,0,1.65,1.2,0,0,0,1\n0.5\x1b[2J,0,1.6,1.2,0,0,0,1\n"}}),
      Hostile("C1ControlInAModelNameShownEscaped",
              {"bake", "--viewer", "{dir}/still.csv", "--model",
               "\xc2\x9b"
               "31mno-such",
               "--out", "{dir}/keep.json"},
              "unknown model '\\xc2\\x9b31mno-such'"),
      Hostile("SceneAndViewer",
              {"bake", "--scene", "{dir}/s.json", "--viewer", "{dir}/still.csv", "--out",
               "{dir}/keep.json"},
              "--viewer and --scene both give what the character looks at: give one",
              {{"s.json", SceneWith(two)}}),
      Hostile("ModelAttentionShareOne", bake_model,
              "m.json: attention.listening_share: 1.000000 is outside",
              {{"s.json", SceneWith(two)}, {"m.json", AttentionWith("listening_share", 1.0)}}),
      Hostile("ModelAttentionUnknownField", bake_model, "m.json: attention.stare_s: unknown field",
              {{"s.json", SceneWith(two)}, {"m.json", AttentionWith("stare_s", 3)}}),
      Hostile("ModelAttentionNoDirection", bake_model,
              "m.json: attention.social_up/side/down: all zero",
              {{"s.json", SceneWith(two)},
               {"m.json",
                [] {
                  json d = json::parse(AttentionWith("social_up", 0.0));
                  d["attention"]["social_side"] = 0.0;
                  d["attention"]["social_down"] = 0.0;
                  return d.dump();
                }()}}),
      Hostile(
          "ModelConversationWithRandomSequence", bake_model,
          "m.json: attention.law: \"conversation\" moves the eyes over faces by a region sequence",
          {{"s.json", SceneWith(two)},
           {"m.json",
            [] {
              json d = json::parse(io::ModelToJson(PresetModel("random").value()));
              d["attention"] = {{"law", "conversation"}};
              return d.dump();
            }()}}),
      Hostile("TrackV2TorsoRotationWithoutItsYaw", {"stats", "{dir}/t.json"},
              "t.json: frames.torso_rotation: given without frames.torso_yaw_deg",
              {{"t.json", SceneTrackWith([](json& d) {
                  const size_t n = d["frames"]["t"].size();
                  d["frames"].erase("torso_yaw_deg");
                  d["frames"]["torso_rotation"] = json::array();
                  for (size_t i = 0; i < n; ++i)
                    d["frames"]["torso_rotation"].push_back({0, 0, 0, 1});
                })}}),
      Hostile("TrackV2UnknownEventTarget", {"stats", "{dir}/t.json"},
              "t.json: events[0].target: \"zoe\" is not one of the targets",
              {{"t.json", SceneTrackWith([](json& d) { d["events"][0]["target"] = "zoe"; })}}),
      Hostile("TrackV2GazeTargetOutOfRange", {"stats", "{dir}/t.json"},
              "t.json: frames.gaze_target[4]: not an integer in [0, 2]",
              {{"t.json", SceneTrackWith([](json& d) { d["frames"]["gaze_target"][4] = 3; })}}),
      Hostile("TrackV2AvertedNotABit", {"heatmap", "{dir}/t.json", "-o", "{dir}/h.png"},
              "t.json: frames.gaze_averted[0]: not an integer in [0, 1]",
              {{"t.json", SceneTrackWith([](json& d) { d["frames"]["gaze_averted"][0] = 0.5; })}}),
      Hostile("TrackV2UnknownAversion", {"stats", "{dir}/t.json"},
              "expected \"up\", \"side\" or \"down\"", {{"t.json", SceneTrackWith([](json& d) {
                                                           for (auto& e : d["events"]) {
                                                             if (e["type"] == "fixation") {
                                                               e["aversion"] = "sideways";
                                                               break;
                                                             }
                                                           }
                                                         })}}),
      Hostile(
          "TrackV2SpeakerUnknown", {"stats", "{dir}/t.json"},
          "t.json: conversation[0].speaker: not one of the targets",
          {{"t.json", SceneTrackWith([](json& d) { d["conversation"][0]["speaker"] = "zoe"; })}}),
      Hostile("HeatmapTargetUnknown",
              {"heatmap", "{dir}/t.json", "--target", "zoe", "-o", "{dir}/h.png"},
              "--target: 'zoe' is not a person of the track's scene",
              {{"t.json", SceneTrackWith([](json&) {})}}),
      scene("SceneBakeOnAnObject", "s.json: targets[1].bake: only a person has a bake",
            SceneWith(R"([{"id": "a", "kind": "person", "trajectory": "still.csv"},
                          {"id": "cup", "kind": "object", "bake": "track.json", "position": [0, 0, 1]}])")),
      scene("SceneBakeWithoutPosition", "s.json: targets[1].position:",
            SceneWith(R"([{"id": "a", "kind": "person", "trajectory": "still.csv"},
                          {"id": "b", "kind": "person", "bake": "track.json"}])")),
      scene("SceneBakeNotATrack", "still.csv:1:2: invalid JSON",
            SceneWith(R"([{"id": "a", "kind": "person", "trajectory": "still.csv"},
                          {"id": "b", "kind": "person", "bake": "still.csv", "position": [0, 0, 1]}])")),
      Hostile("SceneOutputIsATrajectory",
              {"bake", "--scene", "{dir}/s.json", "--model", "shy", "--out", "{dir}/still.csv"},
              "still.csv: the output must be a track (.json)", {{"s.json", SceneWith(two)}}),
  };
}

// ---- Trust: files named by untrusted files stay in their folder; outputs
// are written all or nothing, never over a write-protected file, an input's
// own buffer, or an unrelated file beside a .gltf output; a manifest writes
// only beside itself. ----

// The camera viewer with its buffer in an external file at `uri`.
std::string CameraWithBufferAt(const std::string& uri) {
  return CameraWith([&](json& d) { d["buffers"][0]["uri"] = uri; });
}

// The camera's buffer bytes (its data: URI decoded).
std::string CameraBufferBytes() {
  return testing::DataUriBytes(Camera()["buffers"][0]["uri"].get<std::string>());
}

// The demo character as a .gltf whose buffer is the file at `uri`.
std::string DemoGltfWithBufferAt(const std::string& uri, const json& images = nullptr) {
  json document = Demo().document;
  document["buffers"][0]["uri"] = uri;
  if (!images.is_null()) document["images"] = images;
  return document.dump();
}

// The demo character baked for 1 s (a GLB with the gaze animation and its
// extras.gazebake provenance), made once.
const Glb& BakedDemo() {
  static const Glb baked = [] {
    const TempDir dir;
    dir.Write("walk.json", ReadFile(SourcePath("examples/walkaround.json")));
    io::BakeOptions options;
    options.viewer_path = dir.Path("walk.json");
    options.character_path = SourcePath("examples/character/demo_head.glb");
    options.duration_s = 1.0;
    options.out_path = dir.Path("baked.glb");
    if (!io::RunBakeJob(options).ok()) throw std::runtime_error("cannot bake the view fixture");
    return ReadGlb(ReadFile(dir.Path("baked.glb")));
  }();
  return baked;
}

// The baked demo with its gaze animation's provenance changed by `patch`.
std::string BakedDemoWithProvenance(const std::function<void(json&)>& patch) {
  json document = BakedDemo().document;
  for (json& animation : document["animations"]) {
    if (animation.contains("extras") && animation["extras"].contains("gazebake")) {
      patch(animation["extras"]["gazebake"]);
    }
  }
  return WriteGlb(document, BakedDemo().bin);
}

// The camera with its rotation keys (41 VEC4 floats, bufferView 2) in a file
// rot.bin of their own, after `patch` changed them.
std::vector<std::pair<std::string, std::string>> CameraWithRotationKeys(
    const std::function<void(std::vector<float>&)>& patch) {
  const std::string bytes = CameraBufferBytes();
  std::vector<float> keys(41 * 4);
  std::memcpy(keys.data(), bytes.data() + 656, keys.size() * sizeof(float));
  patch(keys);
  const std::string camera = CameraWith([](json& d) {
    d["buffers"].push_back({{"uri", "rot.bin"}, {"byteLength", 656}});
    d["bufferViews"][2] = {{"buffer", 1}, {"byteOffset", 0}, {"byteLength", 656}};
  });
  return {{"v.gltf", camera},
          {"rot.bin", std::string(reinterpret_cast<const char*>(keys.data()), 656)}};
}

std::vector<Hostile> TrustCases() {
  auto viewer_bake = [](const std::string& viewer, const std::string& out = "{dir}/out.json") {
    return std::vector<std::string>{"bake",         "--viewer", viewer, "--viewer-node",
                                    "ViewerCamera", "--out",    out};
  };
  auto character_bake = [](const std::string& character, const std::string& out = "{dir}/o.glb") {
    return std::vector<std::string>{"bake",        "--viewer", "{dir}/walk.json",
                                    "--character", character,  "--duration",
                                    "1",           "--out",    out};
  };
  const std::string outside = "; gazebake reads only files in the folder of the glTF file";
  auto viewer_uri = [&](std::string name, const std::string& uri, const std::string& why) {
    return Hostile(std::move(name), viewer_bake("{dir}/v.gltf"),
                   "v.gltf: buffers[0].uri: '" + uri + "' " + why + outside,
                   {{"v.gltf", CameraWithBufferAt(uri)}});
  };
  auto character_uri = [&](std::string name, const std::string& uri, const std::string& why) {
    return Hostile(std::move(name), character_bake("{dir}/c.gltf"),
                   "c.gltf: buffers[0].uri: '" + uri + "' " + why + outside,
                   {{"c.gltf", DemoGltfWithBufferAt(uri)}, {"demo.bin", Demo().bin}});
  };
  auto character_image = [&](std::string name, const std::string& uri, const std::string& why) {
    return Hostile(std::move(name), character_bake("{dir}/c.gltf"),
                   "c.gltf: images[0].uri: '" + uri + "' " + why + outside,
                   {{"c.gltf", DemoGltfWithBufferAt("demo.bin", json::array({{{"uri", uri}}}))},
                    {"demo.bin", Demo().bin}});
  };
  const std::string parent = "leaves the file's folder (..)";
  const std::string absolute = "is an absolute path";
  const std::string scheme = "is not a relative file reference (it has a scheme)";
  const std::string gltf_beside_glb = "{dir}/take.gltf";
  std::vector<Hostile> cases = {
      viewer_uri("GltfViewerBufferInTheParentFolder", "../cam.bin", parent),
      viewer_uri("GltfViewerBufferTwoFoldersUp", "../../etc/passwd", parent),
      viewer_uri("GltfViewerBufferUpThroughASubfolder", "sub/../../cam.bin", parent),
      viewer_uri("GltfViewerBufferPercentEncodedParent", "%2e%2e/cam.bin", parent),
      viewer_uri("GltfViewerBufferPercentEncodedSlash", "..%2fcam.bin", parent),
      viewer_uri("GltfViewerBufferAbsolute", "/etc/passwd", absolute),
      viewer_uri("GltfViewerBufferPercentEncodedAbsolute", "%2fetc/passwd", absolute),
      viewer_uri("GltfViewerBufferFileScheme", "file:///etc/passwd", scheme),
      viewer_uri("GltfViewerBufferHttpScheme", "http://example.com/cam.bin", scheme),
      viewer_uri("GltfViewerBufferNulByte", "cam.bin%00.png", "holds a NUL byte"),
      viewer_uri("GltfViewerBufferDeviceFile", "/dev/zero", absolute),
      viewer_uri("GltfViewerBufferProcFile", "/proc/self/environ", absolute),
      character_uri("CharacterBufferInTheParentFolder", "../demo.bin", parent),
      character_uri("CharacterBufferAbsolute", "/etc/hostname", absolute),
      character_uri("CharacterBufferPercentEncodedParent", "%2E%2E/demo.bin", parent),
      character_uri("CharacterBufferFileScheme", "file:demo.bin", scheme),
      character_image("CharacterImageInTheParentFolder", "../skin.png", parent),
      character_image("CharacterImageAbsolute", "/usr/share/pixmaps/debian-logo.png", absolute),
      character_image("CharacterImageUpThroughASubfolder", "tex/../../skin.png", parent),
      character_image("CharacterImageHttpScheme", "https://example.com/skin.png", scheme),
      // --allow-outside-uris lets a file reference out by "..", never a
      // scheme, an absolute path or a NUL byte.
      Hostile("AllowedOutsideStillRefusesAScheme",
              {"bake", "--viewer", "{dir}/v.gltf", "--viewer-node", "ViewerCamera", "--out",
               "{dir}/out.json", "--allow-outside-uris"},
              "v.gltf: buffers[0].uri: 'file:///etc/passwd' " + scheme + outside,
              {{"v.gltf", CameraWithBufferAt("file:///etc/passwd")}}),
      Hostile("AllowedOutsideStillRefusesAnAbsolutePath",
              {"bake", "--viewer", "{dir}/walk.json", "--character", "{dir}/c.gltf", "--duration",
               "1", "--out", "{dir}/o.glb", "--allow-outside-uris"},
              "c.gltf: buffers[0].uri: '/etc/hostname' " + absolute + outside,
              {{"c.gltf", DemoGltfWithBufferAt("/etc/hostname")}, {"demo.bin", Demo().bin}}),
      Hostile("AllowedOutsideStillRefusesANulByte",
              {"inspect", "{dir}/c.gltf", "--allow-outside-uris"},
              "c.gltf: images[0].uri: '../skin.png%00.bin' holds a NUL byte" + outside,
              {{"c.gltf",
                DemoGltfWithBufferAt("demo.bin", json::array({{{"uri", "../skin.png%00.bin"}}}))},
               {"demo.bin", Demo().bin}}),
      Hostile("AllowedOutsideBakeStillRefusesAMissingFile",
              {"bake", "--viewer", "{dir}/walk.json", "--character", "{dir}/c.gltf", "--duration",
               "1", "--out", "{dir}/o.glb", "--allow-outside-uris"},
              "c.gltf: not a valid glTF file: File not found",
              {{"c.gltf", DemoGltfWithBufferAt("../no_such_demo.bin")}}),
      Hostile("InspectCharacterBufferOutside", {"inspect", "{dir}/c.gltf"},
              "c.gltf: buffers[0].uri: '../demo.bin' " + parent,
              {{"c.gltf", DemoGltfWithBufferAt("../demo.bin")}}),
      Hostile(
          "InspectRigCharacterImageOutside", {"inspect", "--rig", "{dir}/rig.json", "{dir}/c.gltf"},
          "c.gltf: images[0].uri: '/etc/hostname' " + absolute,
          {{"c.gltf", DemoGltfWithBufferAt("demo.bin", json::array({{{"uri", "/etc/hostname"}}}))},
           {"demo.bin", Demo().bin}}),
      Hostile("SceneTrajectoryGltfBufferOutside",
              {"bake", "--scene", "{dir}/s.json", "--model", "shy", "--out", "{dir}/keep.json"},
              "t.gltf: buffers[0].uri: '/etc/passwd' " + absolute,
              {{"s.json", R"({"format": "gazebake-scene", "version": 1, "targets": [
                   {"id": "a", "kind": "person", "trajectory": "t.gltf",
                    "node": "ViewerCamera"}]})"},
               {"t.gltf", CameraWithBufferAt("/etc/passwd")}}),
      // The buffer beside a .gltf output (OUT.bin) is an output too.
      Hostile("GltfOutputBinIsTheViewersBuffer",
              {"bake", "--viewer", "{dir}/v.gltf", "--viewer-node", "ViewerCamera", "--character",
               "{dir}/demo.glb", "--duration", "1", "--out", gltf_beside_glb},
              "take.bin: is an input of this run",
              {{"v.gltf", CameraWithBufferAt("take.bin")}, {"take.bin", CameraBufferBytes()}}),
      Hostile("GltfOutputBinIsAnUnrelatedFile", character_bake("{dir}/demo.glb", gltf_beside_glb),
              "take.bin: exists and is not a buffer of {dir}/take.gltf; gazebake does not "
              "replace it",
              {{"take.bin", "someone's own data\n"}}),
      Hostile("GltfOutputBinBesideAnotherGltf", character_bake("{dir}/demo.glb", gltf_beside_glb),
              "take.bin: exists and is not a buffer of {dir}/take.gltf",
              {{"take.bin", "another file's buffer\n"},
               {"take.gltf", R"({"asset": {"version": "2.0"}, "buffers": [
                  {"uri": "other.bin", "byteLength": 4}]})"}}),
      Hostile("BatchGltfOutputBinIsAnUnrelatedFile",
              {"batch", "--viewer", "{dir}/walk.json", "--character", "{dir}/demo.glb",
               "--duration", "1", "--seeds", "1-2", "--out", "{dir}/take_{seed}.gltf"},
              "take_2.bin: exists and is not a buffer of {dir}/take_2.gltf",
              {{"take_2.bin", "someone's own data\n"}}),
      // Write-protected outputs are refused, not replaced (root included).
      WithReadOnly(Hostile("BakeOutputWriteProtected",
                           {"bake", "--viewer", "{dir}/still.csv", "--out", "{dir}/keep.json"},
                           "keep.json: is write-protected; gazebake does not replace it"),
                   {"keep.json"}),
      WithReadOnly(Hostile("BakeCharacterOutputWriteProtected",
                           character_bake("{dir}/demo.glb", "{dir}/keep.glb"),
                           "keep.glb: is write-protected"),
                   {"keep.glb"}),
      WithReadOnly(
          Hostile("BakeVrmaOutputWriteProtected", character_bake("{dir}/demo.glb", "{dir}/k.vrma"),
                  "k.vrma: is write-protected", {{"k.vrma", "an older animation\n"}}),
          {"k.vrma"}),
      WithReadOnly(Hostile("BatchLateVariantWriteProtected",
                           {"batch", "--viewer", "{dir}/still.csv", "--duration", "1", "--seeds",
                            "1-3", "--out", "{dir}/take_{seed}.json"},
                           "take_3.json: is write-protected",
                           {{"take_1.json", "an older take that must survive\n"},
                            {"take_3.json", "a protected take\n"}}),
                   {"take_3.json"}),
      WithReadOnly(Hostile("BatchManifestWriteProtected",
                           {"batch", "--viewer", "{dir}/still.csv", "--duration", "1", "--seeds",
                            "1-2", "--out", "{dir}/take_{seed}.json", "--manifest", "{dir}/m.json"},
                           "m.json: is write-protected", {{"m.json", "{}\n"}}),
                   {"m.json"}),
      WithReadOnly(Hostile("BatchSingleFileWriteProtected",
                           {"batch", "--viewer", "{dir}/walk.json", "--character", "{dir}/demo.glb",
                            "--duration", "1", "--seeds", "1-2", "--single-file", "{dir}/keep.glb"},
                           "keep.glb: is write-protected"),
                   {"keep.glb"}),
      WithReadOnly(Hostile("PreviewOutputWriteProtected",
                           {"preview", "{dir}/track.json", "-o", "{dir}/p.svg"},
                           "p.svg: is write-protected", {{"p.svg", "<svg/>\n"}}),
                   {"p.svg"}),
      WithReadOnly(Hostile("HeatmapOutputWriteProtected",
                           {"heatmap", "{dir}/track.json", "-o", "{dir}/h.png"},
                           "h.png: is write-protected", {{"h.png", "png\n"}}),
                   {"h.png"}),
      WithReadOnly(
          Hostile("ViewOutputWriteProtected", {"view", "{dir}/track.json", "-o", "{dir}/v.html"},
                  "v.html: is write-protected", {{"v.html", "<p>mine</p>\n"}}),
          {"v.html"}),
      WithReadOnly(
          Hostile("FitOutputWriteProtected", {"fit", "{dir}/fix.csv", "-o", "{dir}/fitted.json"},
                  "fitted.json: is write-protected", {{"fitted.json", "{}\n"}}),
          {"fitted.json"}),
      WithReadOnly(
          Hostile("GltfOutputBinWriteProtected", character_bake("{dir}/demo.glb", gltf_beside_glb),
                  "take.bin: is write-protected",
                  {{"take.gltf", R"({"asset": {"version": "2.0"}, "buffers": [
                               {"uri": "take.bin", "byteLength": 4}]})"},
                   {"take.bin", "abcd"}}),
          {"take.bin"}),
  };
  // A bake's provenance sizes the page: limits checked before anything is allocated.
  auto view_provenance = [](std::string name, const std::string& expected,
                            const std::function<void(json&)>& patch) {
    return Hostile(std::move(name), {"view", "{dir}/b.glb", "-o", "{dir}/v.html"},
                   "b.glb: animation 'gaze': extras.gazebake." + expected,
                   {{"b.glb", BakedDemoWithProvenance(patch)}});
  };
  for (Hostile c : {
           view_provenance("ViewProvenanceDurationTenMillionSeconds",
                           "duration_s: 1e+07 is outside (0, 86400] s",
                           [](json& p) { p["duration_s"] = 1e7; }),
           view_provenance("ViewProvenanceDuration1e300", "duration_s: 1e+300 is outside",
                           [](json& p) { p["duration_s"] = 1e300; }),
           view_provenance("ViewProvenanceFps1e300", "fps: 1e+300 is outside [1, 1000]",
                           [](json& p) { p["fps"] = 1e300; }),
           view_provenance("ViewProvenanceFpsBelowOne", "fps: 0.5 is outside [1, 1000]",
                           [](json& p) { p["fps"] = 0.5; }),
           view_provenance("ViewProvenanceMoreFramesThanABake",
                           "duration_s: 86400 s at 1000 fps is more than 4000000 frames",
                           [](json& p) {
                             p["duration_s"] = 86400;
                             p["fps"] = 1000;
                           }),
           view_provenance("ViewProvenanceStartFarAway", "start_s: 1e+300 is outside [-1e6, 1e6] s",
                           [](json& p) { p["start_s"] = 1e300; }),
           view_provenance("ViewProvenanceStartNegativeFarAway", "start_s: -2e+06 is outside",
                           [](json& p) { p["start_s"] = -2e6; }),
       }) {
    cases.push_back(std::move(c));
  }
  // Viewers without an orientation, or passing through the head between keys.
  const std::vector<std::string> gltf_bake = {"bake",           "--viewer",     "{dir}/v.gltf",
                                              "--viewer-node",  "ViewerCamera", "--out",
                                              "{dir}/keep.json"};
  for (Hostile c : {
           Hostile("GltfViewerZeroRotationKey", gltf_bake,
                   "v.gltf: animations[0].channels[1]: rotation key 5 is not a unit quaternion "
                   "(length 0.000000)",
                   CameraWithRotationKeys([](std::vector<float>& q) {
                     for (int i = 0; i < 4; ++i) q[5 * 4 + i] = 0.0f;
                   })),
           Hostile("GltfViewerHalfLengthRotationKey", gltf_bake,
                   "v.gltf: animations[0].channels[1]: rotation key 0 is not a unit quaternion "
                   "(length 0.500000)",
                   CameraWithRotationKeys([](std::vector<float>& q) {
                     for (int i = 0; i < 4; ++i) q[size_t(i)] *= 0.5f;
                   })),
           Hostile("GltfViewerNaNRotationKey", gltf_bake,
                   "v.gltf: animations[0].channels[1]: rotation key 40 is not a unit quaternion",
                   CameraWithRotationKeys([](std::vector<float>& q) {
                     q[40 * 4 + 3] = std::numeric_limits<float>::quiet_NaN();
                   })),
           Hostile("GltfViewerZeroScale", gltf_bake,
                   "v.gltf: node 'ViewerCamera' at t = 0.000000 s: its transform has no "
                   "orientation (a zero scale)",
                   {{"v.gltf", CameraWith([](json& d) {
                       d["nodes"][0]["scale"] = {0, 0, 0};
                     })}}),
           Hostile(
               "GltfViewerParentWithAZeroScaleAxis", gltf_bake,
               "v.gltf: node 'ViewerCamera' at t = 0.000000 s: its transform has no "
               "orientation (a zero scale)",
               {{"v.gltf", CameraWith([](json& d) {
                   d["nodes"].push_back({{"name", "Rig"}, {"children", {0}}, {"scale", {1, 0, 1}}});
                   d["scenes"][0]["nodes"] = {1};
                 })}}),
           Hostile("ViewerPassesThroughTheHeadBetweenKeys",
                   {"bake", "--viewer", "{dir}/v.csv", "--out", "{dir}/keep.json"},
                   "v.csv: viewer: at t = 4.708333 s the viewer is 0.050000 m from the "
                   "character's eyes (closer than 0.150000 m)",
                   {{"v.csv",
                     "t,px,py,pz,qx,qy,qz,qw\n0,0,1.65,1.2,0,0,0,1\n"
                     "10,0,1.65,-1.2,0,0,0,1\n"}}),
           Hostile("ViewerGrazesTheEyesBetweenKeys",
                   {"bake", "--viewer", "{dir}/v.csv", "--character", "{dir}/demo.glb", "--out",
                    "{dir}/keep.glb"},
                   "v.csv: viewer: at t = ",
                   {{"v.csv",
                     "t,px,py,pz,qx,qy,qz,qw\n0,-1,1.65,0.1,0,0,0,1\n"
                     "10,1,1.65,0.1,0,0,0,1\n"}}),
           Hostile(
               "SceneTargetPassesThroughTheHeadBetweenKeys",
               {"bake", "--scene", "{dir}/s.json", "--model", "shy", "--out", "{dir}/keep.json"},
               "s.json: target 'b' at t = 4.708333 s is 0.050000 m from the character's eyes",
               {{"s.json", R"({"format": "gazebake-scene", "version": 1, "targets": [
                        {"id": "a", "kind": "person", "trajectory": "still.csv"},
                        {"id": "b", "kind": "person", "trajectory": "b.csv"}]})"},
                {"b.csv",
                 "t,px,py,pz,qx,qy,qz,qw\n0,0,1.65,1.2,0,0,0,1\n"
                 "10,0,1.65,-1.2,0,0,0,1\n"}}),
       }) {
    cases.push_back(std::move(c));
  }
  // VRM humanoid bones name nodes by index: checked as the integers they are.
  auto vrm1_bones = [](const json& bones) {
    return DemoWith([&](json& d) {
      d["extensionsUsed"] = {"VRMC_vrm"};
      d["extensions"]["VRMC_vrm"] = {{"specVersion", "1.0"}, {"humanoid", {{"humanBones", bones}}}};
    });
  };
  auto vrm0_bones = [](const json& bones) {
    return DemoWith([&](json& d) {
      d["extensionsUsed"] = {"VRM"};
      d["extensions"]["VRM"] = {{"humanoid", {{"humanBones", bones}}}};
    });
  };
  const json vrm1_good = {
      {"head", {{"node", 3}}}, {"leftEye", {{"node", 4}}}, {"rightEye", {{"node", 5}}}};
  auto vrm1_with = [&](const char* bone, const json& node) {
    json bones = vrm1_good;
    bones[bone] = {{"node", node}};
    return vrm1_bones(bones);
  };
  auto vrm0_with = [&](const char* bone, const json& node) {
    json bones = json::array({{{"bone", "head"}, {"node", 3}},
                              {{"bone", "leftEye"}, {"node", 4}},
                              {{"bone", "rightEye"}, {"node", 5}}});
    for (json& b : bones) {
      if (b["bone"] == bone) b["node"] = node;
    }
    return vrm0_bones(bones);
  };
  const std::string not_a_node = " is not a node index (the file has 7 nodes)";
  for (Hostile c : {
           Hostile(
               "Vrm1HumanoidHeadIndexWrapsPast32Bits", character_bake("{dir}/c.vrm"),
               "c.vrm: extensions.VRMC_vrm.humanoid.humanBones.head.node: 4294967299" + not_a_node,
               {{"c.vrm", vrm1_with("head", 4294967299u)}}),
           Hostile("Vrm1HumanoidEyeIndexNegative", character_bake("{dir}/c.vrm"),
                   "c.vrm: extensions.VRMC_vrm.humanoid.humanBones.leftEye.node: -1" + not_a_node,
                   {{"c.vrm", vrm1_with("leftEye", -1)}}),
           Hostile("Vrm1HumanoidEyeIndexPastTheNodes", character_bake("{dir}/c.vrm"),
                   "c.vrm: extensions.VRMC_vrm.humanoid.humanBones.rightEye.node: 7" + not_a_node,
                   {{"c.vrm", vrm1_with("rightEye", 7)}}),
           Hostile("Vrm1HumanoidNeckIndexAsString", character_bake("{dir}/c.vrm"),
                   "c.vrm: extensions.VRMC_vrm.humanoid.humanBones.neck.node: \"2\"" + not_a_node,
                   {{"c.vrm", vrm1_with("neck", "2")}}),
           Hostile("Vrm1HumanoidHeadIndexFractional", character_bake("{dir}/c.vrm"),
                   "c.vrm: extensions.VRMC_vrm.humanoid.humanBones.head.node: 3.5" + not_a_node,
                   {{"c.vrm", vrm1_with("head", 3.5)}}),
           Hostile(
               "InspectVrm1HumanoidIndexWraps", {"inspect", "{dir}/c.vrm"},
               "c.vrm: extensions.VRMC_vrm.humanoid.humanBones.head.node: 4294967299" + not_a_node,
               {{"c.vrm", vrm1_with("head", 4294967299u)}}),
           Hostile("Vrm0HumanoidHeadIndexWrapsPast32Bits", character_bake("{dir}/c.vrm"),
                   "c.vrm: extensions.VRM.humanoid.humanBones (head).node: 4294967299" + not_a_node,
                   {{"c.vrm", vrm0_with("head", 4294967299u)}}),
           Hostile(
               "Vrm0HumanoidEyeIndexNegativeWraps", character_bake("{dir}/c.vrm"),
               "c.vrm: extensions.VRM.humanoid.humanBones (leftEye).node: -4294967292" + not_a_node,
               {{"c.vrm", vrm0_with("leftEye", -4294967292LL)}}),
           Hostile("Vrm0HumanoidEyeIndexPastTheNodes", character_bake("{dir}/c.vrm"),
                   "c.vrm: extensions.VRM.humanoid.humanBones (rightEye).node: 9" + not_a_node,
                   {{"c.vrm", vrm0_with("rightEye", 9)}}),
       }) {
    cases.push_back(std::move(c));
  }
  // One --single-file holds every variant until it is written: bounded.
  for (Hostile c : {
           Hostile("BatchSingleFileOfAMillionSeeds",
                   {"batch", "--viewer", "{dir}/still.csv", "--character", "{dir}/demo.glb",
                    "--duration", "0.05", "--seeds", "1-1000000", "--single-file", "{dir}/all.glb"},
                   "all.glb: 1000000 variants are more animations than one file holds (at most "
                   "10000); bake them as files of their own with --out PATTERN"),
           Hostile(
               "BatchSingleFileOfTooManyFrames",
               {"batch", "--viewer", "{dir}/still.csv", "--character", "{dir}/demo.glb", "--fps",
                "400", "--duration", "600", "--seeds", "1-10", "--single-file", "{dir}/all.glb"},
               "all.glb: 10 variants are more frames than one file holds (at most 2000000 "
               "in all)"),
       }) {
    cases.push_back(std::move(c));
  }
  // Lines and numbers of the text formats.
  const std::string long_cell(70000, '1');
  for (Hostile c : {
           Hostile("CsvPlusMinusNumber",
                   {"bake", "--viewer", "{dir}/v.csv", "--out", "{dir}/keep.json"},
                   "v.csv:3: column px: '+-1' is not a number",
                   {{"v.csv",
                     "t,px,py,pz,qx,qy,qz,qw\n0,0,1.65,1.2,0,0,0,1\n1,+-1,1.65,1.2,0,0,0,1\n"}}),
           Hostile(
               "CsvPlusPlusNumber", {"bake", "--viewer", "{dir}/v.csv", "--out", "{dir}/keep.json"},
               "v.csv:3: column pz: '++1' is not a number",
               {{"v.csv", "t,px,py,pz,qx,qy,qz,qw\n0,0,1.65,1.2,0,0,0,1\n1,0,1.65,++1,0,0,0,1\n"}}),
           Hostile("CsvLineLongerThan64KiB",
                   {"bake", "--viewer", "{dir}/v.csv", "--out", "{dir}/keep.json"},
                   "v.csv:2: the line is longer than 65536 bytes",
                   {{"v.csv", "t,px,py,pz,qx,qy,qz,qw\n0," + long_cell + ",1.65,1.2,0,0,0,1\n"}}),
           Hostile("CsvHeaderLongerThan64KiB",
                   {"bake", "--viewer", "{dir}/v.csv", "--out", "{dir}/keep.json"},
                   "v.csv:1: the line is longer than 65536 bytes",
                   {{"v.csv", std::string(70000, ',') + "\n"}}),
           Hostile("CorbillonLineLongerThan64KiB",
                   {"bake", "--viewer", "{dir}/u.txt", "--viewer-position", "0", "1.6", "1",
                    "--out", "{dir}/keep.json"},
                   "u.txt:2: the line is longer than 65536 bytes",
                   {{"u.txt", "timestamp viewpoint w x y z\n0 0 " + long_cell + " 0 0 0\n"}}),
           Hostile("FitLineLongerThan64KiB", {"fit", "{dir}/f.csv", "-o", "{dir}/m.json"},
                   "f.csv:2: the line is longer than 65536 bytes",
                   {{"f.csv", "session,t0,t1,region\na,0," + long_cell + ",PLE\n"}}),
           Hostile("FitPlusMinusTime", {"fit", "{dir}/f.csv", "-o", "{dir}/m.json"}, "f.csv:2:",
                   {{"f.csv", "session,t0,t1,region\na,+-0.1,0.3,PLE\na,0.4,0.7,PRE\n"}}),
       }) {
    cases.push_back(std::move(c));
  }
  return cases;
}

// The track reader streams the frames' arrays, the events and the bones'
// rotations (docs/track-format.md, "Reading"): each column, of each kind, with
// an entry of the wrong shape, and given twice, read by the three commands that
// keep different channels (stats, preview and view all check every one).
std::vector<Hostile> StreamedTrackCases() {
  struct Column {
    const char* name;
    enum Kind { kNumber, kQuaternion, kInteger } kind;
  };
  const Column columns[] = {{"t", Column::kNumber},
                            {"eye_yaw_deg", Column::kNumber},
                            {"eye_pitch_deg", Column::kNumber},
                            {"head_yaw_deg", Column::kNumber},
                            {"head_pitch_deg", Column::kNumber},
                            {"blink", Column::kNumber},
                            {"gaze_face_x", Column::kNumber},
                            {"gaze_face_y", Column::kNumber},
                            {"torso_yaw_deg", Column::kNumber},
                            {"lid_pitch_deg", Column::kNumber},
                            {"head_roll_deg", Column::kNumber},
                            {"left_eye_rotation", Column::kQuaternion},
                            {"right_eye_rotation", Column::kQuaternion},
                            {"head_rotation", Column::kQuaternion},
                            {"torso_rotation", Column::kQuaternion},
                            {"gaze_target", Column::kInteger},
                            {"gaze_averted", Column::kInteger}};
  // (In the reader's order, for the commands' rotation; the channels are TrackFrames'.)
  std::set<std::string> channels, listed;
  const TrackFrames none;
  ForEachTrackChannel([&](const char* name, const auto&) { channels.insert(name); }, none);
  for (const Column& column : columns) listed.insert(column.name);
  if (channels != listed) throw std::runtime_error("StreamedTrackCases: not TrackFrames' channels");
  const std::vector<std::vector<std::string>> commands = {
      {"stats", "{dir}/t.json"},
      {"preview", "{dir}/t.json", "-o", "{dir}/p.svg"},
      {"view", "{dir}/t.json", "-o", "{dir}/p.html"}};
  // `text` with `insert` just after its first `after`.
  auto inserted = [](std::string text, const std::string& after, const std::string& insert) {
    text.insert(text.find(after) + after.size(), insert);
    return text;
  };
  std::vector<Hostile> cases;
  size_t command = 0;
  for (const Column& column : columns) {
    const std::string name = column.name;
    // The scene track has every column (a version 2 track, a model turning the
    // torso and lifting the lids).
    const auto& track_with = SceneTrackWith;
    const std::string bad_entry = column.kind == Column::kNumber       ? "expected a finite number"
                                  : column.kind == Column::kQuaternion ? "expected [x, y, z, w]"
                                                                       : "not an integer in [0, ";
    // CamelCase of the column's name, for the cases' names.
    std::string camel;
    bool upper = true;
    for (char c : name) {
      if (c == '_') {
        upper = true;
        continue;
      }
      camel += upper ? static_cast<char>(std::toupper(static_cast<unsigned char>(c))) : c;
      upper = false;
    }
    cases.push_back(
        {"Streamed" + camel + "GivenTwice",
         commands[command++ % 3],
         "t.json: frames." + name + ": given twice",
         {{"t.json", inserted(track_with([](json&) {}), "\"frames\":{", "\"" + name + "\":[],")}}});
    cases.push_back(
        {"Streamed" + camel + "EntryAnObject",
         commands[command++ % 3],
         "t.json: frames." + name + "[1]: " + bad_entry,
         {{"t.json", track_with([&](json& d) { d["frames"][name][1] = json::object(); })}}});
    // Two levels deep: nlohmann still reports what a refused entry holds.
    const json nested = column.kind == Column::kQuaternion ? json::parse("[[[0]], 0, 0, 1]")
                                                           : json::parse(R"([[1, {"a": [2]}]])");
    cases.push_back({"Streamed" + camel + "EntryNested",
                     commands[command++ % 3],
                     "t.json: frames." + name + "[2]: " + bad_entry,
                     {{"t.json", track_with([&](json& d) { d["frames"][name][2] = nested; })}}});
  }
  const std::string& good = GoodTrack();
  const std::string bones = TrackWith([](json& d) {
    d["bones"] = BonesWithKeys(d, {0, d["frames"]["t"].size() - 1});
  });
  cases.insert(cases.end(),
               {{"StreamedEventsGivenTwice",
                 commands[0],
                 "t.json: events: given twice",
                 {{"t.json", inserted(good, "{", "\"events\": [],")}}},
                {"StreamedFramesGivenTwice",
                 commands[1],
                 "t.json: frames: given twice",
                 {{"t.json", inserted(good, "{", "\"frames\": {},")}}},
                {"StreamedEventAnArray",
                 commands[2],
                 "t.json: events[0]: expected a JSON object",
                 {{"t.json", TrackWith([](json& d) { d["events"][0] = json::array({1}); })}}},
                {"StreamedBonesGivenTwice",
                 commands[0],
                 "t.json: bones: given twice",
                 {{"t.json", inserted(bones, "{", "\"bones\": [],")}}},
                {"StreamedBoneRotationGivenTwice",
                 commands[1],
                 "t.json: bones[0].rotation: given twice",
                 {{"t.json", inserted(bones, "\"bones\":[{", "\"rotation\":[],")}}},
                {"StreamedBoneRotationFiveParts",
                 commands[2],
                 "t.json: bones[0].rotation[1]: expected [x, y, z, w]",
                 {{"t.json", TrackWith([](json& d) {
                     d["bones"] = BonesWithKeys(d, {0, d["frames"]["t"].size() - 1});
                     d["bones"][0]["rotation"][1] = {0, 0, 0, 1, 0};
                   })}}},
                {"StreamedBoneRotationNotUnit",
                 commands[0],
                 "t.json: bones[0].rotation[0]: not a unit quaternion",
                 {{"t.json", TrackWith([](json& d) {
                     d["bones"] = BonesWithKeys(d, {0, d["frames"]["t"].size() - 1});
                     d["bones"][0]["rotation"][0] = {0, 0, 0, 3};
                   })}}}});
  return cases;
}

std::vector<Hostile> AllCases() {
  std::vector<Hostile> all;
  for (auto group :
       {CommandLineCases(), ViewerCases(), GltfViewerCases(), CharacterCases(), RigCases(),
        ModelAndLayoutCases(), TrackCases(), ManifestCases(), OutputSafetyCases(),
        MotionAndViewCases(), SceneCases(), TrustCases(), StreamedTrackCases()}) {
    all.insert(all.end(), group.begin(), group.end());
  }
  return all;
}

// Every regular file under `root`, relative path to bytes; and every directory.
std::map<std::string, std::string> Snapshot(const std::string& root) {
  std::map<std::string, std::string> entries;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(root)) {
    const std::string relative = std::filesystem::relative(entry.path(), root).string();
    if (entry.is_regular_file()) {
      entries[relative] = ReadFile(entry.path().string());
    } else {
      entries[relative] = entry.is_directory() ? "<directory>" : "<special>";
    }
  }
  return entries;
}

class HostileInput : public ::testing::TestWithParam<Hostile> {};

TEST_P(HostileInput, ExitsWithTwoOneLineNamingTheProblemAndChangesNoFile) {
  const Hostile& c = GetParam();
  const TempDir dir;
  const std::string root = dir.Path("");
  WriteCommonFiles(dir);
  for (const std::string& folder : c.directories)
    std::filesystem::create_directories(dir.Path(folder));
  for (const std::string& fifo : c.fifos) ASSERT_EQ(mkfifo(dir.Path(fifo).c_str(), 0644), 0);
  for (const auto& [name, content] : c.files) dir.Write(name, ReplaceDir(content, root));
  for (const std::string& name : c.read_only) ASSERT_EQ(::chmod(dir.Path(name).c_str(), 0444), 0);
  for (const auto& [link, target] : c.links) {
    std::filesystem::create_symlink(target, dir.Path(link));
  }
  const auto before = Snapshot(root);

  std::vector<std::string> args;
  for (const std::string& arg : c.args) args.push_back(ReplaceDir(arg, root));
  const auto result = testing::RunCliWithTimeout(args, 60.0);

  EXPECT_FALSE(result.timed_out) << "no answer within 60 s";
  EXPECT_LT(result.elapsed_s, kCaseTimeLimitS);
  EXPECT_EQ(result.exit_code, 2) << result.err;
  const std::string expected = ReplaceDir(c.expected, root);
  EXPECT_NE(result.err.find(expected), std::string::npos)
      << "stderr: " << result.err << "\nwanted: " << expected;
  EXPECT_EQ(result.err.rfind("gazebake: error: ", 0), 0u) << result.err;
  EXPECT_EQ(std::count(result.err.begin(), result.err.end(), '\n'), 1) << result.err;
  EXPECT_TRUE(result.out.empty()) << result.out;
  EXPECT_TRUE(Snapshot(root) == before) << "a file was created, removed or changed";
}

INSTANTIATE_TEST_SUITE_P(Cli, HostileInput, ::testing::ValuesIn(AllCases()),
                         [](const ::testing::TestParamInfo<Hostile>& param_info) {
                           return param_info.param.name;
                         });

TEST(HostileInput, CoversAtLeast470Cases) { EXPECT_GE(AllCases().size(), 470u); }

}  // namespace
}  // namespace gazebake
