// gazebake: the command line. Exit status 0 on success, 2 on bad input or usage.
#include <sys/stat.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <iostream>
#include <new>
#include <thread>

#include "gazebake/model.h"
#include "gazebake_io/bake_job.h"
#include "gazebake_io/batch_job.h"
#include "gazebake_io/file_io.h"
#include "gazebake_io/fit.h"
#include "gazebake_io/gltf_animation_writer.h"
#include "gazebake_io/model_io.h"
#include "gazebake_io/pictures.h"
#include "gazebake_io/progress_line.h"
#include "gazebake_io/text_escape.h"
#include "gazebake_io/text_fields.h"
#include "gazebake_io/track_io.h"
#include "gazebake_io/track_stats.h"
#include "gazebake_io/view_page.h"

namespace {

constexpr int kExitBadInput = 2;

// One line: newlines in a message (e.g. from a library) become "; ".
std::string OneLine(std::string message) {
  while (!message.empty() && (message.back() == '\n' || message.back() == ' ')) message.pop_back();
  for (size_t at = message.find('\n'); at != std::string::npos; at = message.find('\n', at)) {
    message.replace(at, 1, "; ");
  }
  return message;
}

int Fail(const std::string& message) {
  // Text from the inputs may hold terminal controls (ESC, BEL): shown as escapes.
  std::cerr << "gazebake: error: " << gazebake::io::TerminalSafe(OneLine(message)) << "\n";
  return kExitBadInput;
}

// Strict number checks, run by CLI11 on the text before it converts it, so
// "--fps abc", "--seed 1.5", "--seed -1" and out-of-range values are one-line
// errors that name the option ("--fps: 'abc' is not a number").
const CLI::Validator kDecimal(
    [](std::string& text) -> std::string {
      double value = 0.0;
      if (!gazebake::io::ParseDecimal(text, value) || !std::isfinite(value)) {
        return "'" + text + "' is not a finite number";
      }
      return "";
    },
    "NUMBER");

CLI::Validator WholeNumber(uint64_t low, uint64_t high) {
  return CLI::Validator(
      [low, high](std::string& text) -> std::string {
        uint64_t value = 0;
        const auto result = std::from_chars(text.data(), text.data() + text.size(), value);
        const bool digits = !text.empty() && result.ptr == text.data() + text.size();
        if (!digits || result.ec == std::errc::invalid_argument) {
          return "'" + text + "' is not a whole number from " + std::to_string(low) + " to " +
                 std::to_string(high);
        }
        if (result.ec == std::errc::result_out_of_range || value < low || value > high) {
          return "'" + text + "' is outside [" + std::to_string(low) + ", " + std::to_string(high) +
                 "]";
        }
        return "";
      },
      "INTEGER");
}
const CLI::Validator kSeed = WholeNumber(0, UINT64_MAX);

// The options `bake` and `batch` share, as the command line gives them.
struct BakeFlags {
  gazebake::io::BakeOptions bake;
  double start_s = 0.0;
  double duration_s = 0.0;
  std::string viewer_convention = "gazebake";
  std::vector<double> viewer_position;
  std::string motion_convention = "gazebake";
  std::string keys = "reduced";
  CLI::Option* start_option = nullptr;
  CLI::Option* duration_option = nullptr;
  CLI::Option* model_option = nullptr;
  CLI::Option* max_error_option = nullptr;
  CLI::Option* max_weight_option = nullptr;

  void Register(CLI::App* command, const std::string& out_help, bool out_required) {
    command->add_option("--viewer", bake.viewer_path,
                        "Viewer: trajectory (.csv, .json), headset recording (.txt) or glTF scene");
    command->add_option("--scene", bake.scene_path,
                        "Or a scene (.json): people and objects to look at, and who speaks when");
    command
        ->add_option("--viewer-convention", viewer_convention,
                     "Frame of a .csv/.json viewer: gazebake (right-handed) or unity (left-handed)")
        ->check(CLI::IsMember({"gazebake", "unity"}))
        ->capture_default_str();
    command
        ->add_option("--viewer-position", viewer_position,
                     "X Y Z (m) of an orientation-only recording (.txt); default 0 1.65 1.2")
        ->expected(3)
        ->check(kDecimal);
    command->add_option("--viewer-node", bake.viewer.node,
                        "For a .glb/.gltf viewer: the node (e.g. a camera) to follow");
    command->add_option("--viewer-animation", bake.viewer.animation,
                        "For a .glb/.gltf viewer: the animation (default: the first moving it)");
    model_option = command->add_option(
        "--model", bake.model,
        "Model preset (paper, natural, simple, face-tracking, random; for scenes attentive, "
        "shy, confident, distracted, tired) or model file; default natural, for a scene "
        "attentive");
    command->add_option("--fps", bake.fps, "Output frames per second (1 to 1000)")
        ->capture_default_str()
        ->check(kDecimal);
    start_option = command->add_option("--start", start_s, "Start time in the trajectory (s)")
                       ->check(kDecimal);
    duration_option =
        command->add_option("--duration", duration_s, "Duration (s); default: to the end")
            ->check(kDecimal);
    command->add_option("--face-layout", bake.face_layout_path,
                        "Face-layout file (viewer calibration)");
    command->add_option("--character", bake.character_path,
                        "Character to bake into (.glb, .vrm, .gltf)");
    command->add_option("--rig", bake.rig_path, "Rig mapping file (default: detect)");
    command->add_option("--head", bake.head_path,
                        "The character's head as a gazebake-head file (instead of --character)");
    command->add_option("--character-motion", bake.character_motion_path,
                        "The body's motion: the neck base's world pose over time (.json, .csv)");
    command
        ->add_option("--character-motion-convention", motion_convention,
                     "Frame of the --character-motion file: gazebake or unity")
        ->check(CLI::IsMember({"gazebake", "unity"}))
        ->capture_default_str();
    command->add_option("--body-animation", bake.body_animation,
                        "The body's motion from the character's own animation of this name");
    command->add_option("--animation-name", bake.animation_name, "Name of the new animation")
        ->capture_default_str();
    command->add_flag("--replace", bake.replace, "Replace an animation of the same name");
    CLI::Option* out = command->add_option("--out", bake.out_path, out_help);
    if (out_required) out->required();
    command
        ->add_option("--keys", keys,
                     "Animation keys: 'reduced' (only those needed within the errors below) "
                     "or 'all' (one per frame)")
        ->check(CLI::IsMember({"reduced", "all"}))
        ->capture_default_str();
    max_error_option = command->add_option(
        "--max-error-deg", bake.keys.max_rotation_error_deg,
        "Reduced keys: largest rotation error of any joint at any instant (degrees)");
    max_error_option->capture_default_str()->check(kDecimal);
    max_weight_option =
        command->add_option("--max-weight-error", bake.keys.max_weight_error,
                            "Reduced keys: largest error of a blink or lid weight at any instant");
    max_weight_option->capture_default_str()->check(kDecimal);
  }

  // After parsing: the values only the command line knew how to read. An
  // error when flags contradict each other.
  std::string Apply() {
    bake.keys.reduce = keys == "reduced";
    if (!bake.keys.reduce && (*max_error_option || *max_weight_option)) {
      return std::string(*max_error_option ? "--max-error-deg" : "--max-weight-error") +
             " has no effect with --keys all (every frame is keyed)";
    }
    // A new user's first bake is the most natural one: `natural`, and for a
    // scene (several people, a conversation) its conversational `attentive`.
    if (!*model_option) bake.model = bake.scene_path.empty() ? "natural" : "attentive";
    if (*start_option) bake.start_s = start_s;
    if (*duration_option) bake.duration_s = duration_s;
    if (viewer_convention == "unity")
      bake.viewer.convention = gazebake::io::ViewerConvention::kUnity;
    if (motion_convention == "unity")
      bake.character_motion_convention = gazebake::io::ViewerConvention::kUnity;
    if (viewer_position.size() == 3) {
      bake.viewer.position =
          gazebake::Vec3(viewer_position[0], viewer_position[1], viewer_position[2]);
    }
    return "";
  }
};

gazebake::Status RunFit(const std::string& input, const std::string& out,
                        const std::string& regions_path, const gazebake::io::FitOptions& options,
                        const gazebake::io::FixationDetection& detection) {
  namespace io = gazebake::io;
  if (io::OutputExtension(out) != ".json") {
    return gazebake::Status::Error(out + ": the model file must end in .json");
  }
  if (auto s = io::CheckOutputIsNotAnInput(out, {input, regions_path}); !s.ok()) return s;
  if (auto s = io::CheckOutputPath(out); !s.ok()) return s;
  std::vector<io::Session> sessions;
  if (io::OutputExtension(input) == ".json") {
    // The fixations are all a fit reads: no frame channel is kept.
    const auto track = io::LoadTrack(input, io::TrackKeep::TimesOnly());
    if (!track.ok()) return track.status();
    io::Session session{input, {}};
    for (const gazebake::GazeEvent& e : track.value().track.events) {
      if (e.type == gazebake::EventType::kFixation && e.region && !e.truncated) {
        session.fixations.push_back({e.t0, e.t1, *e.region});
      }
    }
    sessions.push_back(session);
  } else {
    const auto text = io::ReadTextFile(input);
    if (!text.ok()) return text.status();
    const std::string first_line = text.value().substr(0, text.value().find('\n'));
    if (first_line.rfind("session,t,", 0) == 0) {
      io::FaceRegions regions = io::DefaultFaceRegions();
      if (!regions_path.empty()) {
        const auto loaded = io::LoadFaceRegions(regions_path);
        if (!loaded.ok()) return loaded.status();
        regions = loaded.value();
      }
      const auto raw = io::ParseGazeSampleCsv(text.value(), input);
      if (!raw.ok()) return raw.status();
      const auto detected = io::DetectFixations(raw.value(), regions, detection);
      if (!detected.ok())
        return gazebake::Status::Error(input + ": " + detected.status().message());
      sessions = detected.value().sessions;
      std::printf("detected fixations in %zu sessions; %zu fell outside every region\n",
                  sessions.size(), detected.value().dropped_outside_regions);
    } else {
      const auto parsed = io::ParseFixationCsv(text.value(), input);
      if (!parsed.ok()) return parsed.status();
      sessions = parsed.value();
    }
  }
  const auto result = io::FitModel(sessions, options);
  if (!result.ok()) return gazebake::Status::Error(input + ": " + result.status().message());
  if (auto s = io::WriteFileAtomically(out, io::ModelToJson(result.value().model)); !s.ok())
    return s;
  std::cout << io::TerminalSafe(io::FitReport(result.value(), options) + "wrote " + out + "\n");
  return gazebake::Status::Ok();
}

}  // namespace

int Run(int argc, char** argv) {
  // Names and paths go into JSON (tracks, manifests, provenance), which holds
  // UTF-8 only: an argument that is not is refused by position, shown escaped.
  for (int i = 1; i < argc; ++i) {
    if (!gazebake::io::IsUtf8(argv[i])) {
      return Fail("argument " + std::to_string(i) + " ('" + std::string(argv[i]) +
                  "') is not UTF-8: gazebake records names and paths in JSON, which holds "
                  "UTF-8 only (rename the file, or give another path)");
    }
  }
  CLI::App app{"gazebake: bakes natural, reproducible gaze (eyes, head, blinks) from a seed"};
  app.set_version_flag("--version", "gazebake " GAZEBAKE_VERSION);
  app.require_subcommand(1);

  BakeFlags bake_flags;
  CLI::App* bake_command = app.add_subcommand("bake", "Bake gaze for a viewer trajectory");
  bake_flags.Register(bake_command,
                      "Output: a track (.json), a VRM Animation (.vrma) or, with --character, a "
                      "character (.glb, .vrm, .gltf)",
                      true);
  bake_command->add_option("--seed", bake_flags.bake.seed, "Random seed (0 to 2^64-1)")
      ->capture_default_str()
      ->check(kSeed);

  BakeFlags batch_flags;
  gazebake::io::BatchOptions batch;
  batch.jobs = std::max(1u, std::thread::hardware_concurrency());
  std::string rerun_manifest;
  CLI::App* batch_command =
      app.add_subcommand("batch", "Bake many seeded variants (docs/batch.md)");
  batch_flags.Register(batch_command,
                       "Output pattern containing {seed} (.json tracks or characters)", false);
  batch_command->add_option("--seeds", batch.seeds, "Seeds: A-B (inclusive) or a,b,c");
  batch_command->add_option("--manifest", batch.manifest_path, "Manifest to write (JSON)");
  batch_command->add_option("--single-file", batch.single_file,
                            "All variants as named animations of one .glb");
  batch_command
      ->add_option("--jobs", batch.jobs, "Threads (default: the machine's cores, at most 256)")
      ->check(WholeNumber(1, gazebake::io::kMaxBatchJobs));
  batch_command->add_option("--shard", batch.shard, "K/N: bake every N-th variant from the K-th")
      ->capture_default_str();
  batch_command->add_flag("--vary", batch.vary,
                          "Vary durations, blink rate and eye/mouth preference per variant");
  bool batch_quiet = false;
  batch_command->add_flag("--quiet", batch_quiet, "No progress line on a terminal");
  std::vector<std::string> merge_inputs;
  std::string merge_out;
  CLI::App* rerun_command = app.add_subcommand(
      "rerun", "Bake variants of a batch again from its manifest (all, or --seeds)");
  rerun_command->add_option("manifest", rerun_manifest, "Batch manifest")->required();
  std::string rerun_seeds;
  std::string rerun_out;
  rerun_command->add_option("--seeds", rerun_seeds, "Only these seeds: A-B or a,b,c");
  rerun_command->add_option("--out", rerun_out, "Another output pattern (default: the manifest's)");
  rerun_command->add_flag("--quiet", batch_quiet, "No progress line on a terminal");
  CLI::App* merge_command =
      app.add_subcommand("merge-manifests", "Combine the manifests of a batch's shards");
  merge_command->add_option("manifests", merge_inputs, "Shard manifests")->required();
  merge_command->add_option("--out", merge_out, "Manifest of the whole batch")->required();

  std::string picture_track, picture_out, regions_path;
  CLI::App* preview_command =
      app.add_subcommand("preview", "Draw a track's eyes, head and blinks over time (.svg, .png)");
  preview_command->add_option("track", picture_track, "Track (.json)")->required();
  preview_command->add_option("-o,--out", picture_out, "Picture (.svg or .png)")->required();
  CLI::App* heatmap_command = app.add_subcommand(
      "heatmap", "Draw where a track's gaze lands on the viewer's face (.png, .svg)");
  heatmap_command->add_option("track", picture_track, "Track (.json)")->required();
  heatmap_command->add_option("-o,--out", picture_out, "Picture (.png or .svg)")->required();
  heatmap_command->add_option("--regions", regions_path, "Face-region rectangles (JSON)");
  std::string heatmap_target;
  heatmap_command->add_option("--target", heatmap_target,
                              "A scene's track: only this person's face (default: every person's)");

  std::string fit_input, fit_out, fit_regions;
  gazebake::io::FitOptions fit;
  gazebake::io::FixationDetection detection;
  CLI::App* fit_command = app.add_subcommand(
      "fit", "Fit a model from fixation sequences, raw gaze samples or a track (docs/fitting.md)");
  fit_command
      ->add_option("input", fit_input,
                   "session,t0,t1,region CSV; session,t,x,y CSV (with --regions); or a track .json")
      ->required();
  fit_command->add_option("-o,--out", fit_out, "Model file to write (.json)")->required();
  fit_command->add_option("--regions", fit_regions,
                          "Face-region rectangles for raw samples (default: gazebake's)");
  fit_command->add_option("--smoothing", fit.smoothing, "Additive smoothing per transition")
      ->capture_default_str()
      ->check(kDecimal);
  fit_command->add_option("--bootstrap", fit.bootstrap, "Bootstrap resamples for 95% intervals")
      ->capture_default_str()
      ->check(WholeNumber(0, 100000));
  fit_command->add_option("--seed", fit.seed, "Seed of the bootstrap")
      ->capture_default_str()
      ->check(kSeed);
  fit_command->add_option("--name", fit.name, "Name of the fitted model")->capture_default_str();
  fit_command
      ->add_option("--dispersion", detection.max_dispersion,
                   "Raw samples: largest dispersion of a fixation (m)")
      ->capture_default_str()
      ->check(kDecimal);
  fit_command
      ->add_option("--min-fixation", detection.min_duration_s, "Raw samples: shortest fixation (s)")
      ->capture_default_str()
      ->check(kDecimal);
  fit_command->add_flag("--allow-sparse", fit.allow_sparse,
                        "Regions seen fewer than twice take Table 1's durations");

  std::string inspect_path;
  CLI::App* inspect_command =
      app.add_subcommand("inspect", "Show what gazebake finds in a character file");
  inspect_command->add_option("file", inspect_path, "Character (.glb, .vrm, .gltf)")->required();
  std::string inspect_rig;
  inspect_command->add_option("--rig", inspect_rig,
                              "Rig mapping file to check against the character (default: detect)");

  gazebake::io::ViewOptions view;
  std::string view_convention = "gazebake";
  std::vector<double> view_viewer_position;
  CLI::App* view_command = app.add_subcommand(
      "view",
      "Write a self-contained HTML page that plays a bake in the browser (docs/pictures.md)");
  view_command
      ->add_option("input", view.input_path, "A track (.json) or a baked character (.glb, .vrm)")
      ->required();
  view_command->add_option("-o,--out", view.out_path, "Page (.html)")->required();
  view_command->add_option("--track", view.track_path,
                           "For a character: the same bake's track (events, heat map)");
  view_command->add_option("--animation", view.animation, "For a character: the gaze animation")
      ->capture_default_str();
  view_command->add_option("--rig", view.rig_path,
                           "For a character: its rig file (default: detect)");
  view_command->add_option("--viewer", view.viewer_path, "The bake's viewer, shown on its path");
  view_command->add_option("--scene", view.scene_path,
                           "Or the bake's scene (.json): every target shown on its path");
  view_command
      ->add_option("--viewer-convention", view_convention,
                   "Frame of a .csv/.json viewer: gazebake (right-handed) or unity (left-handed)")
      ->check(CLI::IsMember({"gazebake", "unity"}))
      ->capture_default_str();
  view_command
      ->add_option("--viewer-position", view_viewer_position,
                   "X Y Z (m) of an orientation-only recording (.txt); default 0 1.65 1.2")
      ->expected(3)
      ->check(kDecimal);
  view_command->add_option("--viewer-node", view.viewer.node,
                           "For a .glb/.gltf viewer: the node (e.g. a camera) to follow");
  view_command->add_option("--viewer-animation", view.viewer.animation,
                           "For a .glb/.gltf viewer: the animation (default: the first moving it)");
  view_command->add_option("--face-layout", view.face_layout_path,
                           "Face-layout file (viewer calibration)");

  std::string stats_track;
  bool stats_json = false;
  CLI::App* stats_command = app.add_subcommand(
      "stats", "Measure a track as an eye-movement scientist would, beside human references");
  stats_command->add_option("track", stats_track, "Track (.json)")->required();
  stats_command->add_flag("--json", stats_json, "Print JSON (for scripts)");

  std::string model_name;
  CLI::App* model_command = app.add_subcommand("model", "Show the model presets");
  model_command->require_subcommand(1);
  CLI::App* model_show = model_command->add_subcommand("show", "Print a preset as a model file");
  model_show->add_option("name", model_name, "Preset name")->required();
  model_command->add_subcommand("list", "List the presets");

  if (argc <= 1) return Fail("no command given (bake, batch, rerun, ...); see gazebake --help");
  if (argv[1][0] != '-') {
    bool known = false;
    for (const CLI::App* command : app.get_subcommands({})) known |= command->get_name() == argv[1];
    if (!known) {
      return Fail(std::string("unknown command '") + argv[1] +
                  "' (bake, batch, rerun, merge-manifests, preview, heatmap, view, fit, "
                  "stats, inspect, model); see gazebake --help");
    }
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::Success& success) {
    return app.exit(success);
  } catch (const CLI::ParseError& error) {
    return Fail(std::string(error.what()) + " (see gazebake --help)");
  }

  if (bake_command->parsed()) {
    if (const std::string error = bake_flags.Apply(); !error.empty()) return Fail(error);
    const auto summary = gazebake::io::RunBakeJob(bake_flags.bake);
    if (!summary.ok()) return Fail(summary.status().message());
    const auto& s = summary.value();
    for (const std::string& warning : s.warnings) {
      std::cerr << "gazebake: warning: " << gazebake::io::TerminalSafe(warning) << "\n";
    }
    std::printf("wrote %s: %zu frames, %.3f s, %zu fixations, %zu blinks, %zu head shifts\n",
                bake_flags.bake.out_path.c_str(), s.frames, s.duration_s, s.fixations, s.blinks,
                s.head_shifts);
    return 0;
  }
  if (batch_command->parsed() || rerun_command->parsed()) {
    if (batch_command->parsed()) {
      if (const std::string error = batch_flags.Apply(); !error.empty()) return Fail(error);
      batch.bake = batch_flags.bake;
      if (batch.seeds.empty()) return Fail("--seeds is required");
    } else {
      const unsigned jobs = batch.jobs;
      auto rerun = gazebake::io::RerunOptions(rerun_manifest, rerun_seeds, rerun_out);
      if (!rerun.ok()) return Fail(rerun.status().message());
      batch = std::move(rerun).value();
      batch.jobs = jobs;
    }
    // A progress line on a terminal only (a log or a farm's capture stays
    // clean), redrawn at most ten times a second and at the end.
    const bool terminal = ::isatty(2) != 0 && !batch_quiet;
    const auto started = std::chrono::steady_clock::now();
    auto last_drawn = started - std::chrono::seconds(1);
    auto progress = [&](size_t done, size_t total) {
      if (!terminal) return;
      const auto now = std::chrono::steady_clock::now();
      if (done < total && now - last_drawn < std::chrono::milliseconds(100)) return;
      last_drawn = now;
      const double elapsed = std::chrono::duration<double>(now - started).count();
      std::fprintf(stderr, "\r%s\033[K", gazebake::io::ProgressLine(done, total, elapsed).c_str());
      if (done == total) std::fprintf(stderr, "\n");
    };
    const auto summary = gazebake::io::RunBatchJob(batch, progress);
    if (!summary.ok()) return Fail(summary.status().message());
    std::printf("wrote %zu variants", summary.value().variants);
    if (!batch.single_file.empty()) std::printf(" into %s", batch.single_file.c_str());
    if (!batch.manifest_path.empty()) std::printf("; manifest %s", batch.manifest_path.c_str());
    std::printf("\n");
    return 0;
  }
  if (merge_command->parsed()) {
    if (auto s = gazebake::io::MergeManifests(merge_inputs, merge_out); !s.ok()) {
      return Fail(s.message());
    }
    std::printf("wrote %s\n", merge_out.c_str());
    return 0;
  }
  if (preview_command->parsed() || heatmap_command->parsed()) {
    if (auto s = gazebake::io::CheckOutputIsNotAnInput(picture_out, {picture_track, regions_path});
        !s.ok()) {
      return Fail(s.message());
    }
    const auto track = gazebake::io::LoadTrack(picture_track, gazebake::io::PictureTrackKeep());
    if (!track.ok()) return Fail(track.status().message());
    gazebake::io::FaceRegions regions = gazebake::io::DefaultFaceRegions();
    if (!regions_path.empty()) {
      auto loaded = gazebake::io::LoadFaceRegions(regions_path);
      if (!loaded.ok()) return Fail(loaded.status().message());
      regions = loaded.value();
    }
    const auto status =
        preview_command->parsed()
            ? gazebake::io::WritePreview(track.value(), picture_out)
            : gazebake::io::WriteHeatmap(track.value(), regions, picture_out, heatmap_target);
    if (!status.ok()) return Fail(status.message());
    std::printf("wrote %s\n", picture_out.c_str());
    return 0;
  }
  if (fit_command->parsed()) {
    const auto status = RunFit(fit_input, fit_out, fit_regions, fit, detection);
    return status.ok() ? 0 : Fail(status.message());
  }
  if (view_command->parsed()) {
    if (view_convention == "unity") view.viewer.convention = gazebake::io::ViewerConvention::kUnity;
    if (view_viewer_position.size() == 3) {
      view.viewer.position = {view_viewer_position[0], view_viewer_position[1],
                              view_viewer_position[2]};
    }
    const auto status = gazebake::io::RunViewJob(view);
    if (!status.ok()) return Fail(status.message());
    std::printf("wrote %s\n", view.out_path.c_str());
    return 0;
  }
  if (stats_command->parsed()) {
    const auto track = gazebake::io::LoadTrack(stats_track, gazebake::io::StatsTrackKeep());
    if (!track.ok()) return Fail(track.status().message());
    const gazebake::io::TrackStats stats = gazebake::io::MeasureTrack(track.value());
    // The table names the scene's targets as the file spells them: terminal-safe.
    std::cout << (stats_json ? gazebake::io::StatsJson(stats, stats_track)
                             : gazebake::io::TerminalSafe(
                                   gazebake::io::StatsText(stats, track.value(), stats_track)));
    return 0;
  }
  if (inspect_command->parsed()) {
    const auto character = gazebake::io::LoadGltfCharacter(inspect_path);
    if (!character.ok()) return Fail(character.status().message());
    gazebake::io::RigDetection rig;
    if (inspect_rig.empty()) {
      rig = gazebake::io::DetectRig(character.value());
      if (!rig.problems.empty()) return Fail(rig.problems.front());
    } else {
      auto loaded = gazebake::io::LoadRig(inspect_rig, character.value());
      if (!loaded.ok()) return Fail(loaded.status().message());
      rig = loaded.value();
    }
    std::cout << gazebake::io::TerminalSafe(gazebake::io::InspectReport(character.value(), rig));
    return 0;
  }
  if (model_show->parsed()) {
    const auto model = gazebake::PresetModel(model_name);
    if (!model.ok()) return Fail(model.status().message());
    std::cout << gazebake::io::ModelToJson(model.value());
    return 0;
  }
  for (const std::string& name : gazebake::PresetNames()) {
    const auto model = gazebake::PresetModel(name);
    std::cout << name << "\t" << model.value().description << "\n";
  }
  return 0;
}

// Memory held back from the start and given up when an allocation first
// fails: unwinding from that failure frees as it goes but may itself allocate
// (nlohmann's destruction of a large document moves an array's elements into
// a vector), and an allocation failing in a destructor would end the process
// (std::terminate) instead of printing the error. Virtual only: never touched.
// 64 MiB holds the destruction of a 4-million-element array; under a smaller
// address-space limit, what can be had.
constexpr size_t kMemoryReserveBytes[] = {size_t(64) << 20, size_t(16) << 20, size_t(4) << 20};
char* memory_reserve = nullptr;  // the CLI's own; the library holds no state

// The failing allocation is not retried into the reserve: the reserve is for
// the unwinding that follows.
void GiveUpMemoryReserve() {
  delete[] memory_reserve;
  memory_reserve = nullptr;
  std::set_new_handler(nullptr);
  throw std::bad_alloc();
}

// The arguments that name existing files (the run's inputs, and outputs
// being replaced), for a message that has no better place to point.
std::string FilesNamed(int argc, char** argv) {
  std::string files;
  for (int i = 2; i < argc; ++i) {
    struct stat info {};
    if (::stat(argv[i], &info) != 0 || !S_ISREG(info.st_mode)) continue;
    files += (files.empty() ? "" : ", ") + std::string(argv[i]);
  }
  return files.empty() ? "the command line's settings" : files;
}

int main(int argc, char** argv) {
  // Every bad input is reported through Status; an exception reaching here is a
  // defect, reported on one line all the same (and never as an abort).
  for (size_t bytes : kMemoryReserveBytes) {
    memory_reserve = new (std::nothrow) char[bytes];
    if (memory_reserve != nullptr) break;
  }
  std::set_new_handler(GiveUpMemoryReserve);
  try {
    return Run(argc, argv);
  } catch (const std::bad_alloc&) {
    // Limits bound what an input may ask for; an input within them may still
    // need more memory than the machine lets this process have.
    return Fail("out of memory working on " + FilesNamed(argc, argv) +
                " (see docs/development.md, \"Limits\")");
  } catch (const std::exception& error) {
    return Fail(std::string("internal error: ") + error.what());
  }
}
