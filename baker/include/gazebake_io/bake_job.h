#pragma once
// The `gazebake bake` job: read inputs, validate once, run the model, write the
// output atomically. Shared by the CLI, the batch job and the tests.
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "gazebake/simulation.h"
#include "gazebake/status.h"
#include "gazebake_io/character_head_io.h"
#include "gazebake_io/gltf_animation_writer.h"
#include "gazebake_io/speech.h"
#include "gazebake_io/track_io.h"
#include "gazebake_io/viewer_io.h"

namespace gazebake::io {

// Where a .vrma baked from a VRM with eye bones aims its lookAt from.
enum class VrmaAim {
  kEyeBones,      // the eye bones' midpoint (gazebake before 2026-12-25; older manifests)
  kLookAtOrigin,  // the VRM's own lookAt origin, as its runtimes aim (Rig::look_at_origin)
};

struct BakeOptions {
  std::string viewer_path;
  ViewerSource viewer;  // how to read it (its path is viewer_path)
  // Or a scene (docs/scene-format.md): several people and things to look at,
  // and who speaks when. One of viewer_path and scene_path is given.
  std::string scene_path;
  // Each speaker's recording (--speech NAME=FILE), from which the scene's
  // conversation is detected (docs/speech.md); with a viewer, its one person
  // is "viewer".
  std::vector<SpeechSource> speech;
  // Preset name or model file. (The command line's default is natural, or
  // attentive for a scene; this library's stays the paper's.)
  std::string model = "paper";
  std::string face_layout_path;  // empty: the default layout
  uint64_t seed = 0;
  double fps = 30.0;
  std::optional<double> start_s;     // default: the trajectory's start
  std::optional<double> duration_s;  // default: to the trajectory's end
  // A character (.glb, .gltf, .vrm): its rest pose places the head and eyes, and
  // an --out of the same kind gets the gaze animation.
  std::string character_path;
  std::string rig_path;   // empty: detect the rig
  std::string head_path;  // a "gazebake-head" file instead of a character file
  // The body's motion (docs/characters.md, "Animated bodies"): a file of the
  // neck base's world pose over time (read as a viewer file is: .json, .csv,
  // with `character_motion_convention`), or a glTF character's own animation.
  std::string character_motion_path;
  ViewerConvention character_motion_convention = ViewerConvention::kGazebake;
  std::string body_animation;
  std::string animation_name = "gaze";
  bool replace = false;
  std::string out_path;  // .json: a track; .glb/.vrm/.gltf: the character with the animation
  KeyOptions keys;       // animations (.glb/.vrm/.gltf/.vrma); a track keeps every frame
  // A .vrma from a VRM with eye bones (other outputs key the eye bones from the
  // eyes). The command line's default is kLookAtOrigin; this library's stays
  // the earlier behaviour.
  VrmaAim vrma_aim = VrmaAim::kEyeBones;
  // Every glTF input (character, viewer, a scene's glTF trajectories): may a
  // .gltf's buffers and images lie outside its folder (--allow-outside-uris)?
  OutsideUris outside_uris = OutsideUris::kRefused;
};

struct BakeSummary {
  size_t frames = 0;
  size_t fixations = 0;
  size_t blinks = 0;
  size_t head_shifts = 0;
  double duration_s = 0.0;
  std::vector<std::string> warnings;  // for the user; the bake succeeded
};

// Everything a bake reads, read and checked once; a batch bakes many seeds from one.
struct PreparedBake {
  BakeSpec spec;                             // settings.seed is the options' seed
  std::unique_ptr<ViewerTrajectory> viewer;  // the viewer, or the scene's first target
  std::vector<std::unique_ptr<ViewerTrajectory>> other_targets;  // the scene's others, in order
  // Every target's trajectory, in the scene's order, for RunBake.
  TargetTrajectories targets() const {
    TargetTrajectories all = {viewer.get()};
    for (const auto& target : other_targets) all.push_back(target.get());
    return all;
  }
  std::optional<GltfCharacter> character;
  std::optional<Rig> rig;
  TrackHeader header;          // seed and model fields describe spec
  std::string character_hash;  // of the character file's bytes, when there is one
  // With a scene: FNV-1a 64 of its file's hash and every target's trajectory hash.
  std::string scene_hash;
  // The recordings the conversation was detected from (their hashes are in header.speech).
  std::vector<SpeechSource> speech;
  std::vector<HeadBone> head_bones;  // the head file's bones: tracks give their rotations
  // A .vrma aimed from the VRM's lookAt origin (VrmaAim::kLookAtOrigin): the
  // spec's eyes stand about that point.
  bool aimed_from_look_at_origin = false;
  // Every file the bake reads (BakeInputs, read once): no output may be one.
  std::vector<std::string> inputs;
};

// The output kind an --out path names: ".json" or a character extension, lower case.
std::string OutputExtension(const std::string& path);

// How a character is written to `out_path`: its container from the extension;
// a GLB made from a .gltf embeds the external images it can read (a missing
// one stays a reference, with a warning in `warnings`); a .gltf made from a
// GLB gets its binary data beside it as OUT.bin.
Result<GltfOutputOptions> OutputContainerFor(const GltfCharacter& character,
                                             const std::string& out_path,
                                             std::vector<std::string>& warnings);

// The files a bake reads (a preset name for the model is not one of them).
std::vector<std::string> BakeInputs(const BakeOptions& options);
// A file written beside the .gltf output `out_path` (its OUT.bin): not one of
// `inputs`, and if it exists, a buffer that output already names, so an
// unrelated file of that name is never replaced.
Status CheckBesideFile(const std::string& beside, const std::string& out_path,
                       const std::vector<std::string>& inputs);

// Reads and validates every input. `out_path` is checked for kind and clashes only.
Result<PreparedBake> PrepareBake(const BakeOptions& options);

// What one bake writes: the output file, and files beside it (a .gltf made
// from a GLB gets its binary data as a .bin).
struct RenderedOutput {
  std::string bytes;
  std::vector<std::pair<std::string, std::string>> beside;  // full path, bytes
  std::vector<std::string> warnings;
};

// The output for one bake of `spec` (which may differ from the prepared one
// in seed and model), as `out_path`'s kind says.
Result<RenderedOutput> RenderBake(const PreparedBake& prepared, const BakeSpec& spec,
                                  const GazeTrack& track, const BakeOptions& options,
                                  const std::string& out_path);

// What a glTF or VRMA animation records of its bake in its extras.gazebake:
// the generator, the header's seed, model, hashes and span, and the keys.
nlohmann::ordered_json BakeProvenance(const TrackHeader& header, const KeyOptions& keys);

BakeSummary SummariseTrack(const GazeTrack& track, double duration_s);

// On error nothing is written and an existing output is unchanged.
Result<BakeSummary> RunBakeJob(const BakeOptions& options);

}  // namespace gazebake::io
