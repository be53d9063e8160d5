// gazebake: the command line. Exit status 0 on success, 2 on bad input or usage.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <iostream>

#include "gazebake/model.h"
#include "gazebake_io/bake_job.h"
#include "gazebake_io/gltf_character.h"
#include "gazebake_io/model_io.h"

namespace {

constexpr int kExitBadInput = 2;

int Fail(const std::string& message) {
  std::cerr << "gazebake: error: " << message << "\n";
  return kExitBadInput;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"gazebake: bakes natural, reproducible gaze (eyes, head, blinks) from a seed"};
  app.set_version_flag("--version", "gazebake " GAZEBAKE_VERSION);
  app.require_subcommand(1);

  gazebake::io::BakeOptions bake;
  double start_s = 0.0;
  double duration_s = 0.0;
  CLI::App* bake_command = app.add_subcommand("bake", "Bake a gaze track for a viewer trajectory");
  bake_command
      ->add_option("--viewer", bake.viewer_path,
                   "Viewer: trajectory (.csv, .json), headset recording (.txt) or glTF scene")
      ->required();
  std::string viewer_convention = "gazebake";
  std::vector<double> viewer_position;
  bake_command
      ->add_option("--viewer-convention", viewer_convention,
                   "Frame of a .csv/.json viewer: gazebake (right-handed) or unity (left-handed)")
      ->check(CLI::IsMember({"gazebake", "unity"}))
      ->capture_default_str();
  bake_command
      ->add_option("--viewer-position", viewer_position,
                   "X Y Z (m) of an orientation-only recording (.txt); default 0 1.65 1.2")
      ->expected(3);
  bake_command->add_option("--viewer-node", bake.viewer.node,
                           "For a .glb/.gltf viewer: the node (e.g. a camera) to follow");
  bake_command->add_option("--viewer-animation", bake.viewer.animation,
                           "For a .glb/.gltf viewer: the animation (default: the first moving it)");
  bake_command
      ->add_option("--model", bake.model,
                   "Model preset (paper, simple, face-tracking, random) or model file")
      ->capture_default_str();
  bake_command->add_option("--seed", bake.seed, "Random seed")->capture_default_str();
  bake_command->add_option("--fps", bake.fps, "Output frames per second")->capture_default_str();
  CLI::Option* start_option =
      bake_command->add_option("--start", start_s, "Start time in the trajectory (s)");
  CLI::Option* duration_option =
      bake_command->add_option("--duration", duration_s, "Duration (s); default: to the end");
  bake_command->add_option("--face-layout", bake.face_layout_path,
                           "Face-layout file (viewer calibration)");
  bake_command->add_option("--character", bake.character_path,
                           "Character to bake into (.glb, .vrm, .gltf)");
  bake_command->add_option("--rig", bake.rig_path, "Rig mapping file (default: detect)");
  bake_command->add_option("--animation-name", bake.animation_name, "Name of the new animation")
      ->capture_default_str();
  bake_command->add_flag("--replace", bake.replace, "Replace an animation of the same name");
  bake_command
      ->add_option("--out", bake.out_path,
                   "Output: a track (.json) or, with --character, a character (.glb, .vrm, .gltf)")
      ->required();

  std::string inspect_path;
  CLI::App* inspect_command =
      app.add_subcommand("inspect", "Show what gazebake finds in a character file");
  inspect_command->add_option("file", inspect_path, "Character (.glb, .vrm, .gltf)")->required();

  std::string model_name;
  CLI::App* model_command = app.add_subcommand("model", "Show the model presets");
  model_command->require_subcommand(1);
  CLI::App* model_show = model_command->add_subcommand("show", "Print a preset as a model file");
  model_show->add_option("name", model_name, "Preset name")->required();
  model_command->add_subcommand("list", "List the presets");

  try {
    app.parse(argc, argv);
  } catch (const CLI::Success& success) {
    return app.exit(success);
  } catch (const CLI::ParseError& error) {
    app.exit(error);
    return kExitBadInput;
  }

  if (bake_command->parsed()) {
    if (*start_option) bake.start_s = start_s;
    if (viewer_convention == "unity")
      bake.viewer.convention = gazebake::io::ViewerConvention::kUnity;
    if (viewer_position.size() == 3) {
      bake.viewer.position =
          gazebake::Vec3(viewer_position[0], viewer_position[1], viewer_position[2]);
    }
    if (*duration_option) bake.duration_s = duration_s;
    const auto summary = gazebake::io::RunBakeJob(bake);
    if (!summary.ok()) return Fail(summary.status().message());
    const auto& s = summary.value();
    for (const std::string& warning : s.warnings)
      std::cerr << "gazebake: warning: " << warning << "\n";
    std::printf("wrote %s: %zu frames, %.3f s, %zu fixations, %zu blinks, %zu head shifts\n",
                bake.out_path.c_str(), s.frames, s.duration_s, s.fixations, s.blinks,
                s.head_shifts);
    return 0;
  }
  if (inspect_command->parsed()) {
    const auto character = gazebake::io::LoadGltfCharacter(inspect_path);
    if (!character.ok()) return Fail(character.status().message());
    const auto detection = gazebake::io::DetectRig(character.value());
    std::cout << gazebake::io::InspectReport(character.value(), detection);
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
