// gazebake: the command line. Exit status 0 on success, 2 on bad input or usage.
#include <sys/stat.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <iostream>
#include <memory>
#include <new>
#include <string>
#include <thread>
#include <vector>

#include "gazebake/model.h"
#include "gazebake_io/bake_job.h"
#include "gazebake_io/batch_job.h"
#include "gazebake_io/file_io.h"
#include "gazebake_io/fit.h"
#include "gazebake_io/gltf_animation_writer.h"
#include "gazebake_io/model_io.h"
#include "gazebake_io/pictures.h"
#include "gazebake_io/progress_line.h"
#include "gazebake_io/scene_io.h"
#include "gazebake_io/speech.h"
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

constexpr const char* kOutsideUrisHelp =
    "Let a .gltf's buffers and images lie outside its folder (by '..' or a symbolic link); a "
    "URI with a scheme, or an absolute path, is refused still";

// The options `bake` and `batch` share, as the command line gives them.
struct BakeFlags {
  gazebake::io::BakeOptions bake;
  double start_s = 0.0;
  double duration_s = 0.0;
  std::string viewer_convention = "gazebake";
  std::vector<double> viewer_position;
  std::vector<std::string> speech;
  std::string motion_convention = "gazebake";
  std::string keys = "reduced";
  std::string vrma_aim = "lookat";
  bool outside_uris = false;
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
    command->add_option("--speech", speech,
                        "NAME=FILE: a speaker's recording (a target's id, viewer with --viewer, or "
                        "self); who speaks when is detected from them (docs/speech.md)");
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
    command
        ->add_option("--vrma-aim", vrma_aim,
                     "A .vrma from a VRM with eye bones aims from 'lookat' (the VRM's lookAt "
                     "origin, as its runtimes aim) or 'eyes' (the eye bones)")
        ->check(CLI::IsMember({"lookat", "eyes"}))
        ->capture_default_str();
    command->add_flag("--allow-outside-uris", outside_uris, kOutsideUrisHelp);
  }

  // After parsing: the values only the command line knew how to read. An
  // error when flags contradict each other.
  std::string Apply() {
    bake.keys.reduce = keys == "reduced";
    bake.vrma_aim = vrma_aim == "eyes" ? gazebake::io::VrmaAim::kEyeBones
                                       : gazebake::io::VrmaAim::kLookAtOrigin;
    if (outside_uris) bake.outside_uris = gazebake::io::OutsideUris::kAllowed;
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
    for (const std::string& argument : speech) {
      const auto source = gazebake::io::ParseSpeechArgument(argument);
      if (!source.ok()) return source.status().message();
      bake.speech.push_back(source.value());
    }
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

namespace io = gazebake::io;

// One subcommand: Register adds it and its options to the app; Run does its
// job once the command line has parsed (the exit status).
class Command {
 public:
  virtual ~Command() = default;
  virtual void Register(CLI::App& app) = 0;
  virtual int Run() = 0;
  bool parsed() const { return command_ != nullptr && command_->parsed(); }

 protected:
  CLI::App* command_ = nullptr;
};

class BakeCommand : public Command {
 public:
  void Register(CLI::App& app) override {
    command_ = app.add_subcommand("bake", "Bake gaze for a viewer trajectory");
    flags_.Register(command_,
                    "Output: a track (.json), a VRM Animation (.vrma) or, with --character, a "
                    "character (.glb, .vrm, .gltf)",
                    true);
    command_->add_option("--seed", flags_.bake.seed, "Random seed (0 to 2^64-1)")
        ->capture_default_str()
        ->check(kSeed);
  }
  int Run() override {
    if (const std::string error = flags_.Apply(); !error.empty()) return Fail(error);
    const auto summary = io::RunBakeJob(flags_.bake);
    if (!summary.ok()) return Fail(summary.status().message());
    const auto& s = summary.value();
    for (const std::string& warning : s.warnings) {
      std::cerr << "gazebake: warning: " << io::TerminalSafe(warning) << "\n";
    }
    std::printf("wrote %s: %zu frames, %.3f s, %zu fixations, %zu blinks, %zu head shifts\n",
                flags_.bake.out_path.c_str(), s.frames, s.duration_s, s.fixations, s.blinks,
                s.head_shifts);
    return 0;
  }

 private:
  BakeFlags flags_;
};

// A batch (`batch`, `rerun`) run with a progress line on a terminal only (a
// log or a farm's capture stays clean), redrawn at most ten times a second
// and at the end.
int RunBatch(const io::BatchOptions& batch, bool quiet) {
  const bool terminal = ::isatty(2) != 0 && !quiet;
  const auto started = std::chrono::steady_clock::now();
  auto last_drawn = started - std::chrono::seconds(1);
  auto progress = [&](size_t done, size_t total) {
    if (!terminal) return;
    const auto now = std::chrono::steady_clock::now();
    if (done < total && now - last_drawn < std::chrono::milliseconds(100)) return;
    last_drawn = now;
    const double elapsed = std::chrono::duration<double>(now - started).count();
    std::fprintf(stderr, "\r%s\033[K", io::ProgressLine(done, total, elapsed).c_str());
    if (done == total) std::fprintf(stderr, "\n");
  };
  const auto summary = io::RunBatchJob(batch, progress);
  if (!summary.ok()) return Fail(summary.status().message());
  std::printf("wrote %zu variants", summary.value().variants);
  if (!batch.single_file.empty()) std::printf(" into %s", batch.single_file.c_str());
  if (!batch.manifest_path.empty()) std::printf("; manifest %s", batch.manifest_path.c_str());
  std::printf("\n");
  return 0;
}

unsigned DefaultJobs() { return std::max(1u, std::thread::hardware_concurrency()); }

class BatchCommand : public Command {
 public:
  void Register(CLI::App& app) override {
    batch_.jobs = DefaultJobs();
    command_ = app.add_subcommand("batch", "Bake many seeded variants (docs/batch.md)");
    flags_.Register(command_, "Output pattern containing {seed} (.json tracks or characters)",
                    false);
    command_->add_option("--seeds", batch_.seeds, "Seeds: A-B (inclusive) or a,b,c");
    command_->add_option("--manifest", batch_.manifest_path, "Manifest to write (JSON)");
    command_->add_option("--single-file", batch_.single_file,
                         "All variants as named animations of one .glb");
    command_
        ->add_option("--jobs", batch_.jobs, "Threads (default: the machine's cores, at most 256)")
        ->check(WholeNumber(1, io::kMaxBatchJobs));
    command_->add_option("--shard", batch_.shard, "K/N: bake every N-th variant from the K-th")
        ->capture_default_str();
    command_->add_flag("--vary", batch_.vary,
                       "Vary durations, blink rate and eye/mouth preference per variant");
    command_->add_flag("--quiet", quiet_, "No progress line on a terminal");
  }
  int Run() override {
    if (const std::string error = flags_.Apply(); !error.empty()) return Fail(error);
    batch_.bake = flags_.bake;
    if (batch_.seeds.empty()) return Fail("--seeds is required");
    return RunBatch(batch_, quiet_);
  }

 private:
  BakeFlags flags_;
  io::BatchOptions batch_;
  bool quiet_ = false;
};

class RerunCommand : public Command {
 public:
  void Register(CLI::App& app) override {
    command_ = app.add_subcommand(
        "rerun", "Bake variants of a batch again from its manifest (all, or --seeds)");
    command_->add_option("manifest", manifest_, "Batch manifest")->required();
    command_->add_option("--seeds", seeds_, "Only these seeds: A-B or a,b,c");
    command_->add_option("--out", out_, "Another output pattern (default: the manifest's)");
    command_->add_flag("--quiet", quiet_, "No progress line on a terminal");
  }
  int Run() override {
    auto rerun = io::RerunOptions(manifest_, seeds_, out_);
    if (!rerun.ok()) return Fail(rerun.status().message());
    io::BatchOptions batch = std::move(rerun).value();
    batch.jobs = DefaultJobs();
    return RunBatch(batch, quiet_);
  }

 private:
  std::string manifest_, seeds_, out_;
  bool quiet_ = false;
};

class MergeCommand : public Command {
 public:
  void Register(CLI::App& app) override {
    command_ = app.add_subcommand("merge-manifests", "Combine the manifests of a batch's shards");
    command_->add_option("manifests", inputs_, "Shard manifests")->required();
    command_->add_option("--out", out_, "Manifest of the whole batch")->required();
  }
  int Run() override {
    if (auto s = io::MergeManifests(inputs_, out_); !s.ok()) return Fail(s.message());
    std::printf("wrote %s\n", out_.c_str());
    return 0;
  }

 private:
  std::vector<std::string> inputs_;
  std::string out_;
};

// `preview` and `heatmap`: a picture of a track.
class PictureCommand : public Command {
 public:
  explicit PictureCommand(bool heatmap) : heatmap_(heatmap) {}
  void Register(CLI::App& app) override {
    if (!heatmap_) {
      command_ = app.add_subcommand("preview",
                                    "Draw a track's eyes, head and blinks over time (.svg, .png)");
      command_->add_option("track", track_, "Track (.json)")->required();
      command_->add_option("-o,--out", out_, "Picture (.svg or .png)")->required();
      return;
    }
    command_ = app.add_subcommand(
        "heatmap", "Draw where a track's gaze lands on the viewer's face (.png, .svg)");
    command_->add_option("track", track_, "Track (.json)")->required();
    command_->add_option("-o,--out", out_, "Picture (.png or .svg)")->required();
    command_->add_option("--regions", regions_path_, "Face-region rectangles (JSON)");
    command_->add_option("--target", target_,
                         "A scene's track: only this person's face (default: every person's)");
  }
  int Run() override {
    if (auto s = io::CheckOutputIsNotAnInput(out_, {track_, regions_path_}); !s.ok()) {
      return Fail(s.message());
    }
    const auto track = io::LoadTrack(track_, io::PictureTrackKeep());
    if (!track.ok()) return Fail(track.status().message());
    io::FaceRegions regions = io::DefaultFaceRegions();
    if (!regions_path_.empty()) {
      auto loaded = io::LoadFaceRegions(regions_path_);
      if (!loaded.ok()) return Fail(loaded.status().message());
      regions = loaded.value();
    }
    const auto status = heatmap_ ? io::WriteHeatmap(track.value(), regions, out_, target_)
                                 : io::WritePreview(track.value(), out_);
    if (!status.ok()) return Fail(status.message());
    std::printf("wrote %s\n", out_.c_str());
    return 0;
  }

 private:
  bool heatmap_;
  std::string track_, out_, regions_path_, target_;
};

class FitCommand : public Command {
 public:
  void Register(CLI::App& app) override {
    command_ = app.add_subcommand(
        "fit",
        "Fit a model from fixation sequences, raw gaze samples or a track (docs/fitting.md)");
    command_
        ->add_option(
            "input", input_,
            "session,t0,t1,region CSV; session,t,x,y CSV (with --regions); or a track .json")
        ->required();
    command_->add_option("-o,--out", out_, "Model file to write (.json)")->required();
    command_->add_option("--regions", regions_,
                         "Face-region rectangles for raw samples (default: gazebake's)");
    command_->add_option("--smoothing", fit_.smoothing, "Additive smoothing per transition")
        ->capture_default_str()
        ->check(kDecimal);
    command_->add_option("--bootstrap", fit_.bootstrap, "Bootstrap resamples for 95% intervals")
        ->capture_default_str()
        ->check(WholeNumber(0, 100000));
    command_->add_option("--seed", fit_.seed, "Seed of the bootstrap")
        ->capture_default_str()
        ->check(kSeed);
    command_->add_option("--name", fit_.name, "Name of the fitted model")->capture_default_str();
    command_
        ->add_option("--dispersion", detection_.max_dispersion,
                     "Raw samples: largest dispersion of a fixation (m)")
        ->capture_default_str()
        ->check(kDecimal);
    command_
        ->add_option("--min-fixation", detection_.min_duration_s,
                     "Raw samples: shortest fixation (s)")
        ->capture_default_str()
        ->check(kDecimal);
    command_->add_flag("--allow-sparse", fit_.allow_sparse,
                       "Regions seen fewer than twice take Table 1's durations");
  }
  int Run() override {
    const auto status = RunFit(input_, out_, regions_, fit_, detection_);
    return status.ok() ? 0 : Fail(status.message());
  }

 private:
  std::string input_, out_, regions_;
  io::FitOptions fit_;
  io::FixationDetection detection_;
};

class InspectCommand : public Command {
 public:
  void Register(CLI::App& app) override {
    command_ = app.add_subcommand("inspect", "Show what gazebake finds in a character file");
    command_->add_option("file", path_, "Character (.glb, .vrm, .gltf)")->required();
    command_->add_option("--rig", rig_path_,
                         "Rig mapping file to check against the character (default: detect)");
    command_->add_flag("--allow-outside-uris", outside_uris_, kOutsideUrisHelp);
  }
  int Run() override {
    const auto character = io::LoadGltfCharacter(
        path_, outside_uris_ ? io::OutsideUris::kAllowed : io::OutsideUris::kRefused);
    if (!character.ok()) return Fail(character.status().message());
    io::RigDetection rig;
    if (rig_path_.empty()) {
      rig = io::DetectRig(character.value());
      if (!rig.problems.empty()) return Fail(rig.problems.front());
    } else {
      auto loaded = io::LoadRig(rig_path_, character.value());
      if (!loaded.ok()) return Fail(loaded.status().message());
      rig = loaded.value();
    }
    std::cout << io::TerminalSafe(io::InspectReport(character.value(), rig));
    return 0;
  }

 private:
  std::string path_, rig_path_;
  bool outside_uris_ = false;
};

class ViewCommand : public Command {
 public:
  void Register(CLI::App& app) override {
    command_ = app.add_subcommand(
        "view",
        "Write a self-contained HTML page that plays a bake in the browser (docs/pictures.md)");
    command_
        ->add_option("input", view_.input_path, "A track (.json) or a baked character (.glb, .vrm)")
        ->required();
    command_->add_option("-o,--out", view_.out_path, "Page (.html)")->required();
    command_->add_option("--track", view_.track_path,
                         "For a character: the same bake's track (events, heat map)");
    command_->add_option("--animation", view_.animation, "For a character: the gaze animation")
        ->capture_default_str();
    command_->add_option("--rig", view_.rig_path,
                         "For a character: its rig file (default: detect)");
    command_->add_option("--viewer", view_.viewer_path, "The bake's viewer, shown on its path");
    command_->add_option("--scene", view_.scene_path,
                         "Or the bake's scene (.json): every target shown on its path");
    command_
        ->add_option("--viewer-convention", convention_,
                     "Frame of a .csv/.json viewer: gazebake (right-handed) or unity (left-handed)")
        ->check(CLI::IsMember({"gazebake", "unity"}))
        ->capture_default_str();
    command_
        ->add_option("--viewer-position", viewer_position_,
                     "X Y Z (m) of an orientation-only recording (.txt); default 0 1.65 1.2")
        ->expected(3)
        ->check(kDecimal);
    command_->add_option("--viewer-node", view_.viewer.node,
                         "For a .glb/.gltf viewer: the node (e.g. a camera) to follow");
    command_->add_option("--viewer-animation", view_.viewer.animation,
                         "For a .glb/.gltf viewer: the animation (default: the first moving it)");
    command_->add_option("--face-layout", view_.face_layout_path,
                         "Face-layout file (viewer calibration)");
    command_->add_flag("--allow-outside-uris", outside_uris_, kOutsideUrisHelp);
  }
  int Run() override {
    if (convention_ == "unity") view_.viewer.convention = io::ViewerConvention::kUnity;
    if (outside_uris_) view_.outside_uris = io::OutsideUris::kAllowed;
    if (viewer_position_.size() == 3) {
      view_.viewer.position = {viewer_position_[0], viewer_position_[1], viewer_position_[2]};
    }
    const auto status = io::RunViewJob(view_);
    if (!status.ok()) return Fail(status.message());
    std::printf("wrote %s\n", view_.out_path.c_str());
    return 0;
  }

 private:
  io::ViewOptions view_;
  std::string convention_ = "gazebake";
  std::vector<double> viewer_position_;
  bool outside_uris_ = false;
};

class StatsCommand : public Command {
 public:
  void Register(CLI::App& app) override {
    command_ = app.add_subcommand(
        "stats", "Measure a track as an eye-movement scientist would, beside human references");
    command_->add_option("track", track_, "Track (.json)")->required();
    command_->add_flag("--json", json_, "Print JSON (for scripts)");
  }
  int Run() override {
    const auto track = io::LoadTrack(track_, io::StatsTrackKeep());
    if (!track.ok()) return Fail(track.status().message());
    const io::TrackStats stats = io::MeasureTrack(track.value());
    // The table names the scene's targets as the file spells them: terminal-safe.
    std::cout << (json_ ? io::StatsJson(stats, track_)
                        : io::TerminalSafe(io::StatsText(stats, track.value(), track_)));
    return 0;
  }

 private:
  std::string track_;
  bool json_ = false;
};

// `gazebake speech NAME=FILE ...`: who speaks when, detected from each
// speaker's recording, printed as a scene file's conversation (docs/speech.md).
class SpeechCommand : public Command {
 public:
  void Register(CLI::App& app) override {
    command_ = app.add_subcommand(
        "speech",
        "Print who speaks when, from each speaker's recording, as a scene's conversation");
    command_
        ->add_option("recordings", recordings_,
                     "NAME=FILE for each speaker (a target's id, or self: the character)")
        ->required();
    command_->add_option("--scene", scene_path_,
                         "The scene the names must be persons of (default: any names)");
  }
  int Run() override {
    std::vector<io::SpeechSource> sources;
    for (const std::string& argument : recordings_) {
      auto source = io::ParseSpeechArgument(argument);
      if (!source.ok()) return Fail(source.status().message());
      sources.push_back(source.value());
    }
    std::vector<gazebake::SceneTarget> targets;
    if (!scene_path_.empty()) {
      const auto scene = io::LoadScene(scene_path_, gazebake::DefaultFaceLayout());
      if (!scene.ok()) return Fail(scene.status().message());
      targets = scene.value().scene.targets;
    } else {
      for (const io::SpeechSource& source : sources) {
        if (source.speaker == "self") continue;
        gazebake::SceneTarget target;
        target.id = source.speaker;
        targets.push_back(target);
      }
    }
    const auto spoken = io::ConversationFromSpeech(sources, targets, io::SpeechSettings{});
    if (!spoken.ok()) return Fail(spoken.status().message());
    std::cout << io::ConversationJson(spoken.value().conversation, targets);
    for (size_t i = 0; i < sources.size(); ++i) {
      const int speaker = sources[i].speaker == "self"
                              ? gazebake::kCharacterSpeaks
                              : int(std::find_if(targets.begin(), targets.end(),
                                                 [&](const gazebake::SceneTarget& t) {
                                                   return t.id == sources[i].speaker;
                                                 }) -
                                    targets.begin());
      const auto count =
          std::count_if(spoken.value().conversation.begin(), spoken.value().conversation.end(),
                        [&](const gazebake::Utterance& u) { return u.speaker == speaker; });
      std::cerr << "gazebake: " << io::TerminalSafe(sources[i].path) << " ("
                << io::TerminalSafe(sources[i].speaker) << "): "
                << (count == 0 ? std::string("no speech found: an empty timeline")
                               : std::to_string(count) + " utterances")
                << "\n";
    }
    return 0;
  }

 private:
  std::vector<std::string> recordings_;
  std::string scene_path_;
};

class ModelCommand : public Command {
 public:
  void Register(CLI::App& app) override {
    command_ = app.add_subcommand("model", "Show the model presets");
    command_->require_subcommand(1);
    show_ = command_->add_subcommand("show", "Print a preset as a model file");
    show_->add_option("name", name_, "Preset name")->required();
    command_->add_subcommand("list", "List the presets");
  }
  int Run() override {
    if (show_->parsed()) {
      const auto model = gazebake::PresetModel(name_);
      if (!model.ok()) return Fail(model.status().message());
      std::cout << io::ModelToJson(model.value());
      return 0;
    }
    for (const std::string& name : gazebake::PresetNames()) {
      const auto model = gazebake::PresetModel(name);
      std::cout << name << "\t" << model.value().description << "\n";
    }
    return 0;
  }

 private:
  CLI::App* show_ = nullptr;
  std::string name_;
};

}  // namespace

int Run(int argc, char** argv) {
  // Names and paths go into JSON (tracks, manifests, provenance), which holds
  // UTF-8 only: an argument that is not is refused by position, shown escaped.
  for (int i = 1; i < argc; ++i) {
    if (!io::IsUtf8(argv[i])) {
      return Fail("argument " + std::to_string(i) + " ('" + std::string(argv[i]) +
                  "') is not UTF-8: gazebake records names and paths in JSON, which holds "
                  "UTF-8 only (rename the file, or give another path)");
    }
  }
  CLI::App app{"gazebake: bakes natural, reproducible gaze (eyes, head, blinks) from a seed"};
  app.set_version_flag("--version", "gazebake " GAZEBAKE_VERSION);
  app.require_subcommand(1);
  std::vector<std::unique_ptr<Command>> commands;
  commands.push_back(std::make_unique<BakeCommand>());
  commands.push_back(std::make_unique<BatchCommand>());
  commands.push_back(std::make_unique<RerunCommand>());
  commands.push_back(std::make_unique<MergeCommand>());
  commands.push_back(std::make_unique<PictureCommand>(false));
  commands.push_back(std::make_unique<PictureCommand>(true));
  commands.push_back(std::make_unique<FitCommand>());
  commands.push_back(std::make_unique<InspectCommand>());
  commands.push_back(std::make_unique<ViewCommand>());
  commands.push_back(std::make_unique<StatsCommand>());
  commands.push_back(std::make_unique<SpeechCommand>());
  commands.push_back(std::make_unique<ModelCommand>());
  for (const auto& command : commands) command->Register(app);

  if (argc <= 1) return Fail("no command given (bake, batch, rerun, ...); see gazebake --help");
  if (argv[1][0] != '-') {
    bool known = false;
    for (const CLI::App* command : app.get_subcommands({})) known |= command->get_name() == argv[1];
    if (!known) {
      return Fail(std::string("unknown command '") + argv[1] +
                  "' (bake, batch, rerun, merge-manifests, preview, heatmap, view, fit, "
                  "stats, speech, inspect, model); see gazebake --help");
    }
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::Success& success) {
    return app.exit(success);
  } catch (const CLI::ParseError& error) {
    return Fail(std::string(error.what()) + " (see gazebake --help)");
  }
  for (const auto& command : commands) {
    if (command->parsed()) return command->Run();
  }
  return Fail("no command given (bake, batch, rerun, ...); see gazebake --help");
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
