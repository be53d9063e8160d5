#include "gazebake_io/bake_job.h"

#include <cmath>
#include <filesystem>
#include <functional>
#include <limits>
#include <optional>

#include "gazebake/limits.h"
#include "gazebake/simulation.h"
#include "gazebake_io/character_head_io.h"
#include "gazebake_io/face_layout_io.h"
#include "gazebake_io/file_io.h"
#include "gazebake_io/gltf_animation_writer.h"
#include "gazebake_io/model_io.h"
#include "gazebake_io/scene_io.h"
#include "gazebake_io/text_fields.h"
#include "gazebake_io/track_io.h"
#include "gazebake_io/viewer_io.h"
#include "gazebake_io/vrma_writer.h"
#include "gltf/blink_keys.h"
#include "gltf/character_support.h"

namespace gazebake::io {
namespace {

// What a bake's summary counts of its events, counted as they come.
struct EventCounts {
  size_t fixations = 0, blinks = 0, head_shifts = 0;
  void Add(const GazeEvent& event) {
    fixations += event.type == EventType::kFixation;
    blinks += event.type == EventType::kBlink;
    head_shifts += event.type == EventType::kHeadShift;
  }
  void Into(BakeSummary& summary) const {
    summary.fixations = fixations;
    summary.blinks = blinks;
    summary.head_shifts = head_shifts;
  }
};

bool IsCharacterExtension(const std::string& extension) {
  return extension == ".glb" || extension == ".vrm" || extension == ".gltf";
}

// Whether `ancestor` is `node` or above it in the character's hierarchy.
bool IsAncestorOrSelf(const GltfCharacter& character, int ancestor, int node) {
  for (int n = node; n >= 0; n = character.nodes[size_t(n)].parent) {
    if (n == ancestor) return true;
  }
  return false;
}

// The parts as a body holds them: each eye below the head, the head below the
// neck, and those below the torso; otherwise turning one part would leave the
// next behind (an eye that stays put while the head turns away from it).
Status CheckRigHierarchy(const Rig& rig, const GltfCharacter& character,
                         const std::string& source) {
  auto label = [&](const char* part, int node) {
    return std::string(part) + " (node " + std::to_string(node) + " '" +
           character.nodes[size_t(node)].name + "')";
  };
  auto below = [&](const char* part, int node, const char* above, int above_node) -> Status {
    if (IsAncestorOrSelf(character, above_node, node)) return Status::Ok();
    return Status::Error(source + ": the " + label(part, node) + " is not below the " +
                         label(above, above_node) + ": turning the " + above +
                         " would leave it behind");
  };
  const int head = rig.head.node;
  for (const auto& [part, eye] :
       {std::pair{"left eye", rig.left_eye.node}, std::pair{"right eye", rig.right_eye.node}}) {
    if (eye < 0) continue;
    if (Status s = below(part, eye, "head", head); !s.ok()) return s;
  }
  if (rig.neck) {
    if (Status s = below("head", head, "neck", rig.neck->node); !s.ok()) return s;
  }
  if (rig.torso) {
    const bool neck = rig.neck.has_value();
    if (Status s =
            below(neck ? "neck" : "head", neck ? rig.neck->node : head, "torso", rig.torso->node);
        !s.ok()) {
      return s;
    }
  }
  return Status::Ok();
}

// The rig of a character: from the rig file, or detected; complete or an error.
Result<Rig> CharacterRig(const GltfCharacter& character, const std::string& rig_path) {
  if (!rig_path.empty()) {
    Result<RigDetection> from_file = LoadRig(rig_path, character);
    if (!from_file.ok()) return from_file.status();
    if (Status s = CheckRigHierarchy(from_file.value().rig, character, rig_path); !s.ok()) return s;
    return from_file.value().rig;
  }
  const RigDetection detection = DetectRig(character);
  if (!detection.problems.empty()) return Status::Error(detection.problems.front());
  if (!detection.missing.empty()) {
    std::string missing;
    for (const std::string& part : detection.missing)
      missing += (missing.empty() ? "" : ", ") + part;
    return Status::Error(character.path + ": found no " + missing + " (looked for " +
                         detection.rig.source +
                         "); map them in a rig file with --rig (docs/characters.md), and see "
                         "what was found with: gazebake inspect " +
                         character.path);
  }
  if (Status s = CheckRigHierarchy(detection.rig, character, character.path); !s.ok()) return s;
  return detection.rig;
}

// A .gltf written elsewhere needs the input's external files beside it.
Status CopyExternalResources(const GltfCharacter& character, const std::string& out_path,
                             std::vector<std::string>& warnings, StagedOutputs& staged) {
  namespace fs = std::filesystem;
  const fs::path from_dir = fs::absolute(character.path).parent_path();
  const fs::path to_dir = fs::absolute(out_path).parent_path();
  std::error_code error;
  if (fs::equivalent(from_dir, to_dir, error)) return Status::Ok();
  for (const std::string& uri : ExternalResourceUris(character)) {
    if (uri.find("..") != std::string::npos || (!uri.empty() && uri[0] == '/') ||
        uri.find('%') != std::string::npos) {
      return Status::Error(character.path + ": cannot copy the resource '" + uri +
                           "' beside the output; write the output next to the input");
    }
    const fs::path source = from_dir / uri;
    if (!fs::exists(source)) {
      // Only images can be missing here (tinygltf loaded every buffer); the output
      // refers to the file just as the input does.
      warnings.push_back(source.string() +
                         " is missing; the output refers to it as the input does");
      continue;
    }
    Result<std::string> bytes = ReadTextFile(source.string());
    if (!bytes.ok()) return bytes.status();
    const fs::path target = to_dir / uri;
    if (fs::exists(target)) {
      Result<std::string> existing = ReadTextFile(target.string());
      if (existing.ok() && existing.value() == bytes.value()) continue;
      return Status::Error(target.string() + ": exists and differs from " +
                           (from_dir / uri).string() + "; not overwritten");
    }
    if (fs::path(uri).has_parent_path() && !fs::is_directory(target.parent_path(), error)) {
      return Status::Error(target.string() + ": the folder " + target.parent_path().string() +
                           " does not exist; create it, or write the output next to the input");
    }
    if (Status s = staged.Add(target.string(), bytes.value()); !s.ok()) return s;
  }
  return Status::Ok();
}

// The files written beside a .gltf output, staged after the checks of CheckBesideFile.
Status StageBesideFiles(const std::vector<std::pair<std::string, std::string>>& beside,
                        const PreparedBake& bake, const BakeOptions& options,
                        StagedOutputs& staged) {
  for (const auto& [path, bytes] : beside) {
    if (Status s = CheckBesideFile(path, options.out_path, bake.inputs); !s.ok()) return s;
    if (Status s = staged.Add(path, bytes); !s.ok()) return s;
  }
  return Status::Ok();
}

bool IsVrm(const GltfCharacter& character) {
  const auto extensions = character.json.find("extensions");
  return extensions != character.json.end() && extensions->is_object() &&
         (extensions->contains("VRMC_vrm") || extensions->contains("VRM"));
}

}  // namespace

std::string OutputExtension(const std::string& path) {
  return LowerAscii(std::filesystem::path(path).extension().string());
}

// How the output container is written: a GLB from a .gltf embeds the images
// it can read (a missing one stays a reference, with a warning); a .gltf from
// a GLB gets its binary data beside it as OUT.bin.
Result<GltfOutputOptions> OutputContainerFor(const GltfCharacter& character,
                                             const std::string& out_path,
                                             std::vector<std::string>& warnings) {
  namespace fs = std::filesystem;
  GltfOutputOptions output;
  output.glb = OutputExtension(out_path) != ".gltf";
  if (!output.glb && character.is_glb) {
    output.bin_uri = fs::path(out_path).stem().string() + ".bin";
  }
  if (output.glb && !character.is_glb) {
    const fs::path from_dir = fs::absolute(character.path).parent_path();
    const auto images = character.json.find("images");
    if (images != character.json.end() && images->is_array()) {
      for (const nlohmann::ordered_json& image : *images) {
        if (!image.contains("uri") || !image["uri"].is_string()) continue;
        const std::string uri = image["uri"].get<std::string>();
        if (uri.rfind("data:", 0) == 0 || output.images.contains(uri)) continue;
        const fs::path source = from_dir / uri;
        if (!fs::exists(source)) {
          warnings.push_back(source.string() +
                             " is missing; the GLB refers to it as the input does");
          continue;
        }
        Result<std::string> bytes = ReadTextFile(source.string());
        if (!bytes.ok()) return bytes.status();
        output.images[uri] = std::move(bytes).value();
      }
    }
  }
  return output;
}

Status CheckBesideFile(const std::string& beside, const std::string& out_path,
                       const std::vector<std::string>& inputs) {
  if (Status s = CheckOutputIsNotAnInput(beside, inputs); !s.ok()) return s;
  std::error_code error;
  if (!std::filesystem::exists(beside, error)) return Status::Ok();
  for (const std::string& file : ExternalFilesOf(out_path)) {
    if (std::filesystem::equivalent(file, beside, error) && !error) return Status::Ok();
  }
  return Status::Error(beside + ": exists and is not a buffer of " + out_path +
                       "; gazebake does not replace it (move it, or name the output otherwise)");
}

std::vector<std::string> BakeInputs(const BakeOptions& options) {
  std::vector<std::string> inputs = {
      options.viewer_path, options.scene_path, options.face_layout_path,     options.character_path,
      options.rig_path,    options.head_path,  options.character_motion_path};
  if (IsModelFile(options.model)) inputs.push_back(options.model);
  // A glTF viewer's or character's own buffers and images are inputs too.
  for (const std::string& gltf :
       {options.viewer_path, options.character_path, options.character_motion_path}) {
    if (gltf.empty()) continue;
    for (std::string& file : ExternalFilesOf(gltf)) inputs.push_back(std::move(file));
  }
  return inputs;
}

namespace {

// ValidateBake's messages start with the setting they are about; say where it came from.
Status LocateBakeError(const Status& error, const BakeOptions& options) {
  const std::string& message = error.message();
  auto starts = [&](const char* prefix) { return message.rfind(prefix, 0) == 0; };
  if (starts("fps:")) return Status::Error("--" + message);
  if (starts("duration: ") && message.find("trajectory") == std::string::npos) {
    return Status::Error("--" + message);
  }
  if (starts("model: ")) return Status::Error(options.model + ": " + message.substr(7));
  if (starts("scene: ")) return Status::Error(options.scene_path + ": " + message.substr(7));
  if (!options.scene_path.empty()) return Status::Error(options.scene_path + ": " + message);
  if (starts("character motion: ")) {
    const std::string& file = !options.character_motion_path.empty() ? options.character_motion_path
                                                                     : options.character_path;
    return Status::Error(file + ": " + message);
  }
  if (starts("face layout: ") && !options.face_layout_path.empty()) {
    return Status::Error(options.face_layout_path + ": " + message.substr(13));
  }
  if (starts("character: ") || starts("neck share:")) {
    const std::string& file = !options.rig_path.empty()         ? options.rig_path
                              : !options.character_path.empty() ? options.character_path
                                                                : options.head_path;
    if (!file.empty()) return Status::Error(file + ": " + message);
  }
  return Status::Error(options.viewer_path + ": " + message);
}

// The node the head hangs from: the neck's parent, or the head's.
Result<int> NeckBase(const GltfCharacter& character, const Rig& rig) {
  const int top = rig.neck ? rig.neck->node : rig.head.node;
  const int base = character.nodes[size_t(top)].parent;
  if (base < 0) {
    return Status::Error(character.path + ": " + NodeLabel(character, top) +
                         " has no parent whose motion could carry the head");
  }
  return base;
}

// The body's motion, from --character-motion or --body-animation.
Status PrepareBodyMotion(const BakeOptions& options, PreparedBake& prepared) {
  const bool from_file = !options.character_motion_path.empty();
  const bool from_animation = !options.body_animation.empty();
  if (!from_file && !from_animation) return Status::Ok();
  if (from_file && from_animation) {
    return Status::Error(
        "--character-motion and --body-animation both give the body's motion: give one");
  }
  BodyMotion motion;
  motion.rest = {Vec3::Zero(), Quat::Identity()};
  int base = -1;
  if (prepared.character) {
    Result<int> found = NeckBase(*prepared.character, *prepared.rig);
    if (!found.ok()) return found.status();
    base = found.value();
    const GltfNodeInfo& info = prepared.character->nodes[size_t(base)];
    motion.rest = {info.rest_position, info.rest_rotation};
  }
  if (from_file) {
    ViewerSource source;
    source.path = options.character_motion_path;
    source.convention = options.character_motion_convention;
    const std::string extension = OutputExtension(source.path);
    if (extension != ".json" && extension != ".csv") {
      return Status::Error(source.path +
                           ": a character motion is a .json or .csv file (the viewer formats)");
    }
    Result<RawTrajectory> poses = ReadViewer(source);
    if (!poses.ok()) return poses.status();
    motion.poses = std::move(poses).value();
  } else {
    if (!prepared.character) return Status::Error("--body-animation: needs --character");
    ViewerSource source;
    source.path = options.character_path;
    source.node_index = base;
    source.animation = options.body_animation;
    source.sample_rate_hz = 120.0;
    source.outside_uris = options.outside_uris;
    Result<std::string> bytes = ReadTextFile(options.character_path);
    if (!bytes.ok()) return bytes.status();
    Result<RawTrajectory> poses = ParseGltfViewer(bytes.value(), source);
    if (!poses.ok()) return poses.status();
    motion.poses = std::move(poses).value();
  }
  prepared.spec.body_motion = std::move(motion);
  return Status::Ok();
}

Status CheckBakeSettings(const BakeOptions& options) {
  if (!std::isfinite(options.fps) || options.fps < 1.0 || options.fps > 1000.0) {
    return Status::Error("--fps: " + FormatSetting(options.fps) + " is outside [1, 1000]");
  }
  if (options.start_s &&
      (!std::isfinite(*options.start_s) || std::fabs(*options.start_s) > kMaxAbsoluteTimeS)) {
    return Status::Error("--start: " + FormatSetting(*options.start_s) +
                         " is outside [-1e6, 1e6] s");
  }
  if (options.duration_s && (!std::isfinite(*options.duration_s) || *options.duration_s <= 0.0 ||
                             *options.duration_s > kMaxBakeDurationS)) {
    return Status::Error("--duration: " + FormatSetting(*options.duration_s) +
                         " is outside (0, 86400] s");
  }
  return ValidateKeyOptions(options.keys);
}

}  // namespace

namespace {

// The conversation detected from the recordings `speech` (docs/speech.md)
// into `scene`, whose own must be empty; their hashes into the header.
Status ConversationFromRecordings(const std::vector<SpeechSource>& speech,
                                  const std::string& scene_source, const BakeOptions& options,
                                  Scene& scene, PreparedBake& prepared) {
  if (speech.empty()) return Status::Ok();
  if (!scene.conversation.empty()) {
    return Status::Error(scene_source +
                         ": has a conversation already; --speech would detect another: give one");
  }
  for (const SpeechSource& source : speech) {
    if (Status s = CheckOutputIsNotAnInput(options.out_path, {source.path}); !s.ok()) return s;
  }
  Result<SpokenConversation> spoken =
      ConversationFromSpeech(speech, scene.targets, SpeechSettings{});
  if (!spoken.ok()) return spoken.status();
  scene.conversation = spoken.value().conversation;
  for (size_t i = 0; i < spoken.value().speakers.size(); ++i) {
    prepared.header.speech.push_back({spoken.value().speakers[i], spoken.value().hashes[i]});
  }
  prepared.speech = speech;
  return Status::Ok();
}

}  // namespace

Result<PreparedBake> PrepareBake(const BakeOptions& options) {
  if (Status s = CheckBakeSettings(options); !s.ok()) return s;
  const std::string extension = OutputExtension(options.out_path);
  std::vector<std::string> inputs = BakeInputs(options);
  if (Status s = CheckOutputIsNotAnInput(options.out_path, inputs); !s.ok()) return s;
  if (options.character_path.empty() && IsCharacterExtension(extension)) {
    return Status::Error(options.out_path + ": baking into a character needs --character");
  }
  if (extension != ".json" && extension != ".vrma" && !IsCharacterExtension(extension)) {
    return Status::Error(options.out_path +
                         ": the output must be a track (.json), a VRM Animation (.vrma) or a "
                         "character (.glb, .vrm, .gltf)");
  }
  if (!options.out_path.empty() && options.out_path.find("{seed}") == std::string::npos) {
    if (Status s = CheckOutputPath(options.out_path); !s.ok()) return s;
  }
  const bool from_scene = !options.scene_path.empty();
  if (from_scene == !options.viewer_path.empty()) {
    return Status::Error(
        from_scene ? "--viewer and --scene both give what the character looks at: give one"
                   : "give the viewer (--viewer FILE) or a scene (--scene FILE)");
  }
  PreparedBake prepared;
  prepared.inputs = std::move(inputs);
  BakeSpec& spec = prepared.spec;
  if (!options.face_layout_path.empty()) {
    Result<FaceLayout> layout = LoadFaceLayout(options.face_layout_path);
    if (!layout.ok()) return layout.status();
    spec.layout = layout.value();
  }
  // The viewer, or the scene's targets: the raw keyframes, and the time span
  // of those that move by a file (the bake's default window).
  std::vector<RawTrajectory> raws;
  std::vector<std::string> target_hashes;
  std::optional<std::pair<double, double>> moving_span;
  if (from_scene) {
    Result<LoadedScene> scene = LoadScene(options.scene_path, spec.layout, options.outside_uris);
    if (!scene.ok()) return scene.status();
    LoadedScene loaded = std::move(scene).value();
    for (const std::string& path : loaded.trajectory_paths) {
      if (path.empty()) continue;
      if (Status s = CheckOutputIsNotAnInput(options.out_path, {path}); !s.ok()) return s;
    }
    for (size_t i = 0; i < loaded.trajectories.size(); ++i) {
      if (loaded.trajectory_paths[i].empty()) continue;  // a fixed target does not move
      const auto& keys = loaded.trajectories[i].keyframes;
      const double first = keys.front().t, last = keys.back().t;
      moving_span = moving_span ? std::pair{std::min(moving_span->first, first),
                                            std::max(moving_span->second, last)}
                                : std::pair{first, last};
    }
    if (!loaded.speech.empty() && !options.speech.empty()) {
      return Status::Error(options.scene_path +
                           ": gives its recordings (speech), and so does --speech: give one");
    }
    if (Status s =
            ConversationFromRecordings(loaded.speech.empty() ? options.speech : loaded.speech,
                                       options.scene_path, options, loaded.scene, prepared);
        !s.ok()) {
      return s;
    }
    std::string hashes = loaded.file_hash;
    for (const std::string& hash : loaded.trajectory_hashes) hashes += hash;
    for (const TrackHeader::SpeechRecording& recording : prepared.header.speech) {
      hashes += recording.hash;
    }
    prepared.scene_hash = Fnv1aHex(hashes);
    raws = std::move(loaded.trajectories);
    target_hashes = std::move(loaded.trajectory_hashes);
    spec.scene = std::move(loaded.scene);
  } else {
    ViewerSource viewer_source = options.viewer;
    viewer_source.path = options.viewer_path;
    viewer_source.outside_uris = options.outside_uris;
    Result<HashedViewer> viewer = ReadHashedViewer(viewer_source);
    if (!viewer.ok()) return viewer.status();
    const RawTrajectory& raw = viewer.value().raw;
    moving_span = std::pair{raw.keyframes.front().t, raw.keyframes.back().t};
    target_hashes.push_back(viewer.value().hash);
    raws.push_back(std::move(viewer).value().raw);
    if (!options.speech.empty()) {
      // One viewer is a scene of one person (docs/scene-format.md), who may speak.
      Scene scene = SceneOf(spec);
      if (Status s = ConversationFromRecordings(options.speech, options.viewer_path, options, scene,
                                                prepared);
          !s.ok()) {
        return s;
      }
      spec.scene = std::move(scene);
    }
  }
  Result<GazeModel> model = LoadModel(options.model);
  if (!model.ok()) return model.status();
  spec.model = model.value();
  if (!options.head_path.empty()) {
    if (!options.character_path.empty()) {
      return Status::Error("--head and --character both describe the character: give one");
    }
    Result<HeadFile> head = LoadHeadFile(options.head_path);
    if (!head.ok()) return head.status();
    spec.character = head.value().head;
    prepared.head_bones = std::move(head).value().bones;
  }
  if (!options.character_path.empty()) {
    Result<GltfCharacter> loaded = LoadGltfCharacter(options.character_path, options.outside_uris);
    if (!loaded.ok()) return loaded.status();
    prepared.character = std::move(loaded).value();
    Result<Rig> found = CharacterRig(*prepared.character, options.rig_path);
    if (!found.ok()) return found.status();
    prepared.rig = found.value();
    if (IsCharacterExtension(extension)) {
      if (Status s = CheckAnimatedNodes(*prepared.character, *prepared.rig); !s.ok()) return s;
      if (extension == ".vrm" && !IsVrm(*prepared.character)) {
        return Status::Error(options.out_path + ": " + options.character_path +
                             " is not a VRM (no VRMC_vrm or VRM extension); write a .glb");
      }
    }
    spec.character = CharacterHeadFromRig(*prepared.character, *prepared.rig);
    // A .vrma plays through the runtime's lookAt, which aims from its own origin.
    if (extension == ".vrma" && options.vrma_aim == VrmaAim::kLookAtOrigin &&
        prepared.rig->look_at_origin) {
      spec.character = WithEyesAbout(spec.character, *prepared.rig->look_at_origin);
      prepared.aimed_from_look_at_origin = true;
    }
    if (IsCharacterExtension(extension) && !options.replace) {
      for (const std::string& name : prepared.character->animation_names) {
        if (name == options.animation_name) {
          return Status::Error(options.character_path + ": already has an animation named '" +
                               name + "' (use --replace to replace it, or --animation-name)");
        }
      }
    }
    prepared.character_hash = prepared.character->file_hash;
  }
  if (Status s = PrepareBodyMotion(options, prepared); !s.ok()) return s;
  prepared.viewer = std::make_unique<ViewerTrajectory>(raws.front());
  for (size_t i = 1; i < raws.size(); ++i) {
    prepared.other_targets.push_back(std::make_unique<ViewerTrajectory>(raws[i]));
  }
  BakeSettings& settings = spec.settings;
  settings.seed = options.seed;
  settings.fps = options.fps;
  if (!moving_span && !options.duration_s) {
    return Status::Error(options.scene_path +
                         ": every target stands still (no trajectory file): give --duration");
  }
  settings.start_s = options.start_s.value_or(moving_span ? moving_span->first : 0.0);
  settings.duration_s = options.duration_s.value_or(moving_span->second - settings.start_s);
  // "To the end" from a start at or past the end: the start is what is wrong.
  if (!options.duration_s && !(settings.duration_s > 0.0)) {
    const std::string& source =
        options.scene_path.empty() ? options.viewer_path : options.scene_path;
    return Status::Error("--start: " + FormatSetting(settings.start_s) +
                         " s is at or after the end of " + source + " (" +
                         FormatSetting(moving_span->second) +
                         " s): nothing is left to bake (give an earlier --start)");
  }
  if (Status s = ValidateBake(spec, prepared.targets()); !s.ok()) {
    return LocateBakeError(s, options);
  }
  TrackHeader& header = prepared.header;
  header.seed = settings.seed;
  header.model_name = spec.model.name;
  header.model_hash = ModelHash(spec.model);
  header.viewer_hash = target_hashes.front();
  header.target_hashes = target_hashes;
  header.fps = settings.fps;
  header.start_s = settings.start_s;
  header.duration_s = settings.duration_s;
  header.simulation_rate_hz = settings.simulation_rate_hz;
  return prepared;
}

namespace {

TrackHeader HeaderFor(const PreparedBake& prepared, const BakeSpec& spec) {
  TrackHeader header = prepared.header;
  header.seed = spec.settings.seed;
  header.model_name = spec.model.name;
  header.model_hash = ModelHash(spec.model);
  header.head_carries_gaze = prepared.rig && prepared.rig->head_carries_gaze;
  // Version 2 says what the gaze is on: the scene's targets, or the one viewer.
  if (HasSceneChannels(spec)) header.scene = SceneOf(spec);
  return header;
}

VrmaSkeleton VrmaSkeletonOf(const PreparedBake& prepared, const BakeSpec& spec) {
  if (!prepared.character) return VrmaSkeletonFromHead(spec.character);
  VrmaSkeleton skeleton =
      VrmaSkeletonFromCharacter(*prepared.character, *prepared.rig, spec.character);
  skeleton.head_carries_gaze = prepared.rig->head_carries_gaze;
  return skeleton;
}

VrmaOptions VrmaOptionsOf(const PreparedBake& prepared, const BakeSpec& spec,
                          const BakeOptions& options) {
  VrmaOptions vrma;
  vrma.name = options.animation_name;
  vrma.start_s = spec.settings.start_s;
  vrma.provenance = BakeProvenance(HeaderFor(prepared, spec), options.keys);
  // (Said only when it applies, so other .vrma files keep their bytes.)
  if (prepared.aimed_from_look_at_origin) vrma.provenance["aimed_from"] = "VRM lookAt origin";
  vrma.keys = options.keys;
  return vrma;
}

// The animation a character output gets (without its closed-blink keys).
GazeAnimationOptions AnimationOptions(const PreparedBake& prepared, const BakeSpec& spec,
                                      const BakeOptions& options) {
  GazeAnimationOptions animation;
  animation.name = options.animation_name;
  animation.replace = options.replace;
  animation.start_s = spec.settings.start_s;
  animation.provenance = BakeProvenance(HeaderFor(prepared, spec), options.keys);
  animation.keys = options.keys;
  return animation;
}

}  // namespace

Result<RenderedOutput> RenderBake(const PreparedBake& prepared, const BakeSpec& spec,
                                  const GazeTrack& track, const BakeOptions& options,
                                  const std::string& out_path) {
  RenderedOutput rendered;
  const TrackHeader header = HeaderFor(prepared, spec);
  if (OutputExtension(out_path) == ".json") {
    rendered.bytes = TrackToJson(
        track, header, BoneTracks(prepared.head_bones, spec.character, track.frames, options.keys));
    return rendered;
  }
  if (OutputExtension(out_path) == ".vrma") {
    Result<std::string> bytes = WriteVrma(VrmaSkeletonOf(prepared, spec), track, spec.model.blinks,
                                          VrmaOptionsOf(prepared, spec, options), out_path);
    if (!bytes.ok()) return bytes.status();
    rendered.bytes = std::move(bytes).value();
    return rendered;
  }
  GazeAnimationOptions animation = AnimationOptions(prepared, spec, options);
  animation.blink_closed_times = BlinkClosedTimes(track, spec.model.blinks);
  Result<GltfOutputOptions> output =
      OutputContainerFor(*prepared.character, out_path, rendered.warnings);
  if (!output.ok()) return output.status();
  GazeAnimationWriter writer(*prepared.character, output.value());
  if (Status s = writer.Add(*prepared.rig, track.frames, animation); !s.ok()) return s;
  Result<GltfFiles> files = writer.Serialise();
  if (!files.ok()) return files.status();
  GltfFiles written = std::move(files).value();
  rendered.bytes = std::move(written.main);
  const std::filesystem::path folder = std::filesystem::path(out_path).parent_path();
  for (auto& [uri, bytes] : written.beside) {
    rendered.beside.emplace_back((folder / uri).string(), std::move(bytes));
  }
  return rendered;
}

nlohmann::ordered_json BakeProvenance(const TrackHeader& header, const KeyOptions& keys) {
  return {{"generator", "gazebake " GAZEBAKE_VERSION},
          {"seed", header.seed},
          {"model", header.model_name},
          {"model_hash", header.model_hash},
          {"viewer_hash", header.viewer_hash},
          {"start_s", header.start_s},
          {"duration_s", header.duration_s},
          {"fps", header.fps},
          {"keys", KeysProvenance(keys)}};
}

BakeSummary SummariseTrack(const GazeTrack& track, double duration_s) {
  BakeSummary summary;
  summary.frames = track.frames.size();
  summary.duration_s = duration_s;
  EventCounts counts;
  for (const GazeEvent& event : track.events) counts.Add(event);
  counts.Into(summary);
  return summary;
}

namespace {

// Runs a bake a chunk of frames at a time for an output written as it runs:
// `frames_to` gets each chunk with every blink started so far, `events_to`
// the events as they become final (none is held) and, last, the rest; the
// summary counts them.
using FramesTo = std::function<Status(const TrackFrames&, const std::vector<BlinkStart>&)>;
using EventsTo = std::function<Status(const std::vector<GazeEvent>&)>;
Status RunInChunks(const PreparedBake& bake, const FramesTo& frames_to, const EventsTo& events_to,
                   BakeSummary& summary) {
  constexpr size_t kChunkFrames = 4096;
  BakeRun run(bake.spec, bake.targets());
  TrackFrames chunk;
  std::vector<GazeEvent> events;
  EventCounts counts;
  size_t frames = 0;
  auto take = [&](const std::vector<GazeEvent>& taken) {
    for (const GazeEvent& event : taken) counts.Add(event);
    return events_to ? events_to(taken) : Status::Ok();
  };
  for (bool more = true; more;) {
    more = run.NextFrames(kChunkFrames, chunk);
    frames += chunk.size();
    if (Status s = frames_to(chunk, run.BlinksSoFar()); !s.ok()) return s;
    run.TakeEvents(events);
    if (Status s = take(events); !s.ok()) return s;
    events.clear();
  }
  if (Status s = take(run.Finish().events); !s.ok()) return s;
  counts.Into(summary);
  summary.frames = frames;
  summary.duration_s = bake.spec.settings.duration_s;
  return Status::Ok();
}

// A track is written as the bake runs, so a long bake holds one chunk of
// frames, not all (the bytes are those of RenderBake); the add-on's bones
// too, their keys chosen a window at a time.
Result<BakeSummary> StreamTrackBake(const PreparedBake& bake, const BakeOptions& options) {
  TrackStreamWriter writer(options.out_path);
  const TrackHeader header = HeaderFor(bake, bake.spec);
  const Scene* scene = header.scene ? &*header.scene : nullptr;
  BoneTrackStream bones(bake.head_bones, bake.spec.character, options.keys);
  BakeSummary summary;
  if (Status s = RunInChunks(
          bake,
          [&](const TrackFrames& chunk, const std::vector<BlinkStart>&) -> Status {
            if (Status appended = writer.Append(chunk); !appended.ok()) return appended;
            return bake.head_bones.empty() ? Status::Ok() : writer.AppendBones(bones.Append(chunk));
          },
          [&](const std::vector<GazeEvent>& events) { return writer.AppendEvents(events, scene); },
          summary);
      !s.ok()) {
    return s;
  }
  if (!bake.head_bones.empty()) {
    if (Status s = writer.AppendBones(bones.Finish()); !s.ok()) return s;
  }
  StagedOutputs staged;
  if (Status s = writer.Stage(header, staged); !s.ok()) return s;
  if (Status s = staged.Commit(); !s.ok()) return s;
  return summary;
}

// Bakes into an animation writer (GazeAnimationWriter, VrmaWriter) a chunk
// at a time: each chunk with the closed-blink keys of the blinks started
// since the last, all known through its last frame; then End.
template <typename Writer>
Status AnimateInChunks(const PreparedBake& bake, Writer& writer, BakeSummary& summary) {
  std::vector<ClosedBlinkKey> closed;
  size_t blinks_keyed = 0;
  auto frames_to = [&](const TrackFrames& chunk, const std::vector<BlinkStart>& blinks) {
    closed.clear();
    for (; blinks_keyed < blinks.size(); ++blinks_keyed) {
      AppendBlinkClosedTimes(blinks[blinks_keyed], bake.spec.model.blinks, closed);
    }
    const double known_through =
        chunk.size() > 0 ? chunk.t.back() : -std::numeric_limits<double>::infinity();
    return writer.Append(chunk, closed, known_through);
  };
  if (Status s = RunInChunks(bake, frames_to, nullptr, summary); !s.ok()) return s;
  return writer.End();
}

// A .vrma is written as the bake runs, its keys in scratch files beside it.
Result<BakeSummary> StreamVrmaBake(const PreparedBake& bake, const BakeOptions& options) {
  VrmaWriter writer(VrmaSkeletonOf(bake, bake.spec), VrmaOptionsOf(bake, bake.spec, options),
                    options.out_path, options.out_path);
  BakeSummary summary;
  if (Status s = AnimateInChunks(bake, writer, summary); !s.ok()) return s;
  StagedOutputs staged;
  if (Status s = staged.AddWritten(options.out_path,
                                   [&](OutputFile& file) { return writer.WriteTo(file); });
      !s.ok()) {
    return s;
  }
  if (Status s = staged.Commit(); !s.ok()) return s;
  return summary;
}

// A character is baked a chunk of frames at a time, its keys chosen a window
// at a time (kKeyWindowFrames). Into a GLB (.glb, .vrm) the animation's data
// waits in scratch files beside the output and the file is written piece by
// piece, so a long bake holds a window of frames, not all; a .gltf (its data
// a base64 URI in the JSON) is put together in memory. The bytes are those of
// RenderBake.
Result<BakeSummary> StreamCharacterBake(const PreparedBake& bake, const BakeOptions& options) {
  BakeSummary summary;
  Result<GltfOutputOptions> output =
      OutputContainerFor(*bake.character, options.out_path, summary.warnings);
  if (!output.ok()) return output.status();
  GazeAnimationWriter writer(*bake.character, output.value());
  const std::string spill_beside = writer.StreamsGlb() ? options.out_path : std::string();
  if (Status s = writer.Begin(*bake.rig, AnimationOptions(bake, bake.spec, options), spill_beside);
      !s.ok()) {
    return s;
  }
  if (Status s = AnimateInChunks(bake, writer, summary); !s.ok()) return s;
  // The output and the files a .gltf needs beside it appear together or not at all.
  StagedOutputs staged;
  if (OutputExtension(options.out_path) == ".gltf" && !bake.character->is_glb) {
    if (Status s =
            CopyExternalResources(*bake.character, options.out_path, summary.warnings, staged);
        !s.ok()) {
      return s;
    }
  }
  if (writer.StreamsGlb()) {
    if (Status s = staged.AddWritten(options.out_path,
                                     [&](OutputFile& file) { return writer.WriteGlbTo(file); });
        !s.ok()) {
      return s;
    }
  } else {
    Result<GltfFiles> files = writer.Serialise();
    if (!files.ok()) return files.status();
    const std::filesystem::path folder = std::filesystem::path(options.out_path).parent_path();
    std::vector<std::pair<std::string, std::string>> beside;
    for (const auto& [uri, bytes] : files.value().beside) {
      beside.emplace_back((folder / uri).string(), bytes);
    }
    if (Status s = StageBesideFiles(beside, bake, options, staged); !s.ok()) return s;
    if (Status s = staged.Add(options.out_path, files.value().main); !s.ok()) return s;
  }
  if (Status s = staged.Commit(); !s.ok()) return s;
  return summary;
}

// The bake of a prepared job into its output.
Result<BakeSummary> RunPreparedBake(const PreparedBake& bake, const BakeOptions& options) {
  if (OutputExtension(options.out_path) == ".json") return StreamTrackBake(bake, options);
  if (IsCharacterExtension(OutputExtension(options.out_path))) {
    return StreamCharacterBake(bake, options);
  }
  if (OutputExtension(options.out_path) == ".vrma") return StreamVrmaBake(bake, options);
  const GazeTrack track = RunBake(bake.spec, bake.targets());
  Result<RenderedOutput> output = RenderBake(bake, bake.spec, track, options, options.out_path);
  if (!output.ok()) return output.status();
  BakeSummary summary = SummariseTrack(track, bake.spec.settings.duration_s);
  summary.warnings = output.value().warnings;
  StagedOutputs staged;
  if (Status s = StageBesideFiles(output.value().beside, bake, options, staged); !s.ok()) return s;
  if (Status s = staged.Add(options.out_path, output.value().bytes); !s.ok()) return s;
  if (Status s = staged.Commit(); !s.ok()) return s;
  return summary;
}

}  // namespace

Result<BakeSummary> RunBakeJob(const BakeOptions& options) {
  Result<PreparedBake> prepared = PrepareBake(options);
  if (!prepared.ok()) return prepared.status();
  Result<BakeSummary> summary = RunPreparedBake(prepared.value(), options);
  if (!summary.ok() || !prepared.value().rig) return summary;
  BakeSummary result = std::move(summary).value();
  const Rig& rig = *prepared.value().rig;
  result.warnings.insert(result.warnings.begin(), rig.notices.begin(), rig.notices.end());
  if (prepared.value().aimed_from_look_at_origin && !rig.look_at_origin_notice.empty()) {
    result.warnings.insert(result.warnings.begin(), rig.look_at_origin_notice);
  }
  return result;
}

}  // namespace gazebake::io
