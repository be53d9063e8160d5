#include "gazebake_io/batch_job.h"

#include "gltf/blink_keys.h"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <charconv>
#include <cstdio>
#include <filesystem>
#include <map>
#include <mutex>
#include <new>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <thread>

#include "gazebake/variation.h"
#include "gazebake_io/file_io.h"
#include "gazebake_io/model_io.h"
#include "support/json_fields.h"

namespace gazebake::io {
namespace {

using nlohmann::ordered_json;

constexpr int kManifestVersion = 1;
// A batch's shared steps take at most this much memory (about 15 minutes of
// bake at 1 kHz); longer bakes compute their steps each (the same bytes).
constexpr size_t kSharedStepsBudgetBytes = size_t(64) << 20;

bool ParseU64(std::string_view text, uint64_t& out) {
  if (text.empty()) return false;
  const auto result = std::from_chars(text.data(), text.data() + text.size(), out);
  return result.ec == std::errc() && result.ptr == text.data() + text.size();
}

// A variant's result, filled by a worker.
struct VariantResult {
  uint64_t seed = 0;
  std::string output;
  std::string output_hash;
  ModelVariation variation;
  std::array<int, kRegionCount> fixations{};
  int blinks = 0;
  int head_shifts = 0;
  TrackFrames frames;                              // single-file batches only
  std::vector<ClosedBlinkKey> blink_closed_times;  // single-file batches only
  GazeModel model;                                 // single-file batches only
};

ordered_json OptionsJson(const BatchOptions& options, const PreparedBake& prepared) {
  const BakeOptions& bake = options.bake;
  ordered_json json;
  json["viewer"] = bake.viewer_path;
  json["viewer_convention"] =
      bake.viewer.convention == ViewerConvention::kUnity ? "unity" : "gazebake";
  json["viewer_position"] = {bake.viewer.position.x(), bake.viewer.position.y(),
                             bake.viewer.position.z()};
  json["viewer_node"] = bake.viewer.node;
  json["viewer_animation"] = bake.viewer.animation;
  json["viewer_hash"] = prepared.header.viewer_hash;
  // Written only for scenes: manifests of one viewer stay as they were.
  if (!bake.scene_path.empty()) {
    json["scene"] = bake.scene_path;
    json["scene_hash"] = prepared.scene_hash;
  }
  // Written only with --speech: each speaker's recording and its hash.
  if (!bake.speech.empty()) {
    json["speech"] = ordered_json::array();
    for (size_t i = 0; i < bake.speech.size(); ++i) {
      json["speech"].push_back({{"speaker", bake.speech[i].speaker},
                                {"file", bake.speech[i].path},
                                {"hash", prepared.header.speech[i].hash}});
    }
  }
  json["model"] = bake.model;
  json["model_hash"] = prepared.header.model_hash;
  json["face_layout"] = bake.face_layout_path;
  json["character"] = bake.character_path;
  json["character_hash"] = prepared.character_hash;
  json["rig"] = bake.rig_path;
  json["head"] = bake.head_path;
  json["character_motion"] = bake.character_motion_path;
  json["character_motion_convention"] =
      bake.character_motion_convention == ViewerConvention::kUnity ? "unity" : "gazebake";
  json["body_animation"] = bake.body_animation;
  json["animation_name"] = bake.animation_name;
  json["replace"] = bake.replace;
  json["keys"] = bake.keys.reduce ? "reduced" : "all";
  json["max_error_deg"] = bake.keys.max_rotation_error_deg;
  json["max_weight_error"] = bake.keys.max_weight_error;
  json["vrma_aim"] = bake.vrma_aim == VrmaAim::kEyeBones ? "eyes" : "lookat";
  json["allow_outside_uris"] = bake.outside_uris == OutsideUris::kAllowed;
  json["fps"] = bake.fps;
  json["start_s"] = prepared.spec.settings.start_s;
  json["duration_s"] = prepared.spec.settings.duration_s;
  json["seeds"] = options.seeds;
  json["out"] = bake.out_path;
  json["single_file"] = options.single_file;
  json["vary"] = options.vary;
  return json;
}

ordered_json VariantJson(const VariantResult& result, bool vary) {
  ordered_json json;
  json["seed"] = result.seed;
  if (!result.output.empty()) {
    json["output"] = result.output;
    json["output_hash"] = result.output_hash;
  }
  if (vary) {
    json["variation"] = {{"duration_scale", result.variation.duration_scale},
                         {"blink_interval_scale", result.variation.blink_interval_scale},
                         {"eye_preference", result.variation.eye_preference},
                         {"mouth_preference", result.variation.mouth_preference}};
  }
  ordered_json fixations;
  for (Region region : kAllRegions) {
    fixations[std::string(RegionCode(region))] = result.fixations[size_t(RegionIndex(region))];
  }
  json["summary"] = {
      {"fixations", fixations}, {"blinks", result.blinks}, {"head_shifts", result.head_shifts}};
  return json;
}

}  // namespace

Result<std::vector<uint64_t>> ParseSeeds(const std::string& text) {
  std::vector<uint64_t> seeds;
  const auto bad = [&](const std::string& why) {
    std::string message = "--seeds '";
    message.append(text).append("': ").append(why);
    return Status::Error(message);
  };
  if (text.empty()) return bad("empty (use A-B or a,b,c)");
  const size_t dash = text.find('-');
  if (dash != std::string::npos) {
    uint64_t first = 0, last = 0;
    if (!ParseU64(std::string_view(text).substr(0, dash), first) ||
        !ParseU64(std::string_view(text).substr(dash + 1), last)) {
      return bad("expected A-B with whole numbers from 0 to 18446744073709551615");
    }
    if (last < first) return bad("the range is reversed");
    if (last - first >= kMaxBatchVariants) {
      return bad("more than " + std::to_string(kMaxBatchVariants) + " seeds");
    }
    for (uint64_t seed = first;; ++seed) {
      seeds.push_back(seed);
      if (seed == last) break;
    }
    return seeds;
  }
  std::set<uint64_t> seen;
  size_t start = 0;
  for (;;) {
    const size_t comma = text.find(',', start);
    const std::string_view part = std::string_view(text).substr(
        start, comma == std::string::npos ? std::string::npos : comma - start);
    uint64_t seed = 0;
    if (!ParseU64(part, seed)) {
      std::string what = "'";
      what.append(part);
      what.append("' is not a whole number from 0 to 18446744073709551615");
      return bad(what);
    }
    if (!seen.insert(seed).second) return bad("seed " + std::to_string(seed) + " is listed twice");
    if (seeds.size() >= kMaxBatchVariants) {
      return bad("more than " + std::to_string(kMaxBatchVariants) + " seeds");
    }
    seeds.push_back(seed);
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return seeds;
}

Result<Shard> ParseShard(const std::string& text) {
  const size_t slash = text.find('/');
  uint64_t index = 0, count = 0;
  if (slash == std::string::npos || !ParseU64(std::string_view(text).substr(0, slash), index) ||
      !ParseU64(std::string_view(text).substr(slash + 1), count) || count == 0 || index == 0 ||
      index > count || count > 100000) {
    return Status::Error("--shard '" + text + "': expected K/N with 1 <= K <= N");
  }
  return Shard{static_cast<int>(index), static_cast<int>(count)};
}

std::string OutputPathForSeed(const std::string& pattern, uint64_t seed) {
  std::string path = pattern;
  const std::string value = std::to_string(seed);
  for (size_t at = path.find("{seed}"); at != std::string::npos; at = path.find("{seed}", at)) {
    path.replace(at, 6, value);
    at += value.size();
  }
  return path;
}

namespace {

// What a batch will bake, from its options alone: checked before any file is read.
struct BatchPlan {
  Shard shard;
  std::vector<uint64_t> seeds;  // this shard's variants
  bool single = false;          // all variants as animations of one file
};

Result<BatchPlan> ValidateBatch(const BatchOptions& options) {
  Result<std::vector<uint64_t>> all_seeds = ParseSeeds(options.seeds);
  if (!all_seeds.ok()) return all_seeds.status();
  Result<Shard> shard = ParseShard(options.shard);
  if (!shard.ok()) return shard.status();
  const bool single = !options.single_file.empty();
  const std::string& pattern = options.bake.out_path;
  if (single && !pattern.empty()) {
    return Status::Error("--single-file writes one file: give it instead of --out");
  }
  if (!single && pattern.empty())
    return Status::Error("--out PATTERN (or --single-file) is required");
  if (!single && all_seeds.value().size() > 1 && pattern.find("{seed}") == std::string::npos) {
    return Status::Error("--out '" + pattern + "': several variants need {seed} in the pattern");
  }
  if (single && OutputExtension(options.single_file) != ".glb" &&
      OutputExtension(options.single_file) != ".vrm") {
    return Status::Error(options.single_file + ": --single-file writes a .glb or .vrm");
  }
  if (options.jobs == 0 || options.jobs > kMaxBatchJobs) {
    return Status::Error("--jobs: " + std::to_string(options.jobs) + " is outside [1, " +
                         std::to_string(kMaxBatchJobs) + "]");
  }
  BatchPlan plan;
  plan.shard = shard.value();
  plan.single = single;
  // This shard's variants: every N-th of the list, starting at the K-th.
  for (size_t i = 0; i < all_seeds.value().size(); ++i) {
    if (int(i % size_t(plan.shard.count)) == plan.shard.index - 1) {
      plan.seeds.push_back(all_seeds.value()[i]);
    }
  }
  return plan;
}

// Each variant's output path, checked: distinct, not an input, writable; the
// manifest too; a single file within its limits.
Result<std::vector<std::string>> CheckedOutputs(const BatchOptions& options, const BatchPlan& plan,
                                                const PreparedBake& prepared,
                                                const std::vector<std::string>& inputs) {
  const std::vector<uint64_t>& seeds = plan.seeds;
  std::vector<std::string> outputs;
  std::set<std::string> distinct;
  for (uint64_t seed : seeds) {
    const std::string path =
        plan.single ? options.single_file : OutputPathForSeed(options.bake.out_path, seed);
    if (!plan.single || outputs.empty()) {
      if (!distinct.insert(path).second)
        return Status::Error(path + ": two variants would write it");
      if (Status s = CheckOutputIsNotAnInput(path, inputs); !s.ok()) return s;
      if (Status s = CheckOutputPath(path); !s.ok()) return s;
    }
    outputs.push_back(path);
  }
  if (!options.manifest_path.empty()) {
    if (distinct.contains(options.manifest_path)) {
      return Status::Error(options.manifest_path + ": the manifest would overwrite a variant");
    }
    if (Status s = CheckOutputIsNotAnInput(options.manifest_path, inputs); !s.ok()) return s;
    if (Status s = CheckOutputPath(options.manifest_path); !s.ok()) return s;
  }
  if (plan.single && seeds.size() > kMaxSingleFileVariants) {
    return Status::Error(options.single_file + ": " + std::to_string(seeds.size()) +
                         " variants are more animations than one file holds (at most " +
                         std::to_string(kMaxSingleFileVariants) +
                         "); bake them as files of their own with --out PATTERN");
  }
  if (plan.single &&
      double(seeds.size()) * prepared.spec.settings.duration_s * prepared.spec.settings.fps >
          double(kMaxSingleFileFrames)) {
    return Status::Error(options.single_file + ": " + std::to_string(seeds.size()) +
                         " variants are more frames than one file holds (at most " +
                         std::to_string(kMaxSingleFileFrames) + " in all)");
  }
  return outputs;
}

// Bakes every variant on `options.jobs` threads into `results` (at their
// index, so nothing depends on the number of threads), staging each file
// (unless single) in `staged`. The first error, if any.
Status BakeVariants(const BatchOptions& options, const BatchPlan& plan,
                    const PreparedBake& prepared, const BakeOptions& bake,
                    const std::vector<std::string>& outputs, const std::vector<std::string>& inputs,
                    const BatchProgress& progress, std::vector<VariantResult>& results,
                    StagedOutputs& staged) {
  const std::vector<uint64_t>& seeds = plan.seeds;
  // What every variant's steps compute first (the viewer's pose, the face's
  // direction) is the same for all: computed once where it fits the budget.
  std::optional<SharedSteps> shared;
  if (seeds.size() > 1 &&
      SharedSteps::BytesFor(prepared.spec, prepared.targets()) <= kSharedStepsBudgetBytes) {
    shared.emplace(prepared.spec, prepared.targets());
  }
  results.assign(seeds.size(), VariantResult{});
  std::atomic<size_t> next{0};
  std::atomic<bool> failed{false};
  std::mutex mutex;  // guards: first_error, staged, done
  Status first_error = Status::Ok();
  size_t done = 0;
  auto work = [&] {
    for (;;) {
      const size_t i = next.fetch_add(1);
      if (i >= seeds.size() || failed.load()) return;
      VariantResult& result = results[i];
      result.seed = seeds[i];
      BakeSpec spec = prepared.spec;
      spec.settings.seed = seeds[i];
      if (options.vary) {
        result.variation = DrawVariation(seeds[i], VariationSpread{});
        spec.model = ApplyVariation(spec.model, result.variation);
      }
      const GazeTrack track =
          shared ? RunBake(spec, prepared.targets(), *shared) : RunBake(spec, prepared.targets());
      for (const GazeEvent& event : track.events) {
        if (event.type == EventType::kFixation && event.region)
          ++result.fixations[size_t(RegionIndex(*event.region))];
        result.blinks += event.type == EventType::kBlink;
        result.head_shifts += event.type == EventType::kHeadShift;
      }
      if (plan.single) {
        result.frames = track.frames;
        result.model = spec.model;
        result.blink_closed_times = BlinkClosedTimes(track, spec.model.blinks);
      } else {
        Result<RenderedOutput> rendered = RenderBake(prepared, spec, track, bake, outputs[i]);
        if (rendered.ok()) result.output_hash = Fnv1aHex(rendered.value().bytes);
        std::lock_guard<std::mutex> lock(mutex);
        Status status =
            rendered.ok() ? staged.Add(outputs[i], rendered.value().bytes) : rendered.status();
        if (status.ok()) {
          for (const auto& [path, bytes] : rendered.value().beside) {
            if (status.ok()) status = CheckBesideFile(path, outputs[i], inputs);
            if (status.ok()) status = staged.Add(path, bytes);
          }
        }
        if (!status.ok()) {
          if (first_error.ok()) first_error = status;
          failed = true;
          return;
        }
        result.output = outputs[i];
      }
      std::lock_guard<std::mutex> lock(mutex);
      ++done;
      if (progress) progress(done, seeds.size());
    }
  };
  std::vector<std::thread> threads;
  const unsigned thread_count =
      std::max(1u, std::min<unsigned>(options.jobs, unsigned(seeds.size())));
  // An exception leaving a thread would end the process (std::terminate): out
  // of memory in a variant is the batch's one error, naming the variant.
  auto guarded_work = [&] {
    try {
      work();
    } catch (const std::bad_alloc&) {
      std::lock_guard<std::mutex> lock(mutex);
      if (first_error.ok()) {
        first_error = Status::Error("out of memory baking " + std::to_string(seeds.size()) +
                                    " variants (docs/development.md, \"Limits\")");
      }
      failed = true;
    }
  };
  for (unsigned t = 0; t < thread_count; ++t) threads.emplace_back(guarded_work);
  for (std::thread& thread : threads) thread.join();
  return first_error;
}

// The variants as animations of one file (--single-file), staged.
Status StageSingleFile(const BatchOptions& options, const PreparedBake& prepared,
                       std::vector<VariantResult>& results, StagedOutputs& staged) {
  std::vector<std::string> warnings;  // a missing image stays a reference, as in the input
  Result<GltfOutputOptions> container =
      OutputContainerFor(*prepared.character, options.single_file, warnings);
  if (!container.ok()) return container.status();
  GazeAnimationWriter writer(*prepared.character, container.value());
  for (VariantResult& result : results) {
    GazeAnimationOptions animation;
    animation.name = options.bake.animation_name + "_" + std::to_string(result.seed);
    animation.replace = options.bake.replace;
    animation.start_s = prepared.spec.settings.start_s;
    TrackHeader header = prepared.header;  // the variant's seed and model
    header.seed = result.seed;
    header.model_name = result.model.name;
    header.model_hash = ModelHash(result.model);
    animation.provenance = BakeProvenance(header, options.bake.keys);
    animation.blink_closed_times = result.blink_closed_times;
    animation.keys = options.bake.keys;
    if (Status s = writer.Add(*prepared.rig, result.frames, animation); !s.ok()) return s;
    result.frames = TrackFrames{};
  }
  Result<GltfFiles> files = writer.Serialise();
  if (!files.ok()) return files.status();
  const std::string& bytes = files.value().main;
  if (Status s = staged.Add(options.single_file, bytes); !s.ok()) return s;
  // One hash of the file for every variant: hashing it per variant made
  // single-file batches quadratic in the number of variants.
  const std::string hash = Fnv1aHex(bytes);
  for (VariantResult& result : results) {
    result.output = options.single_file;
    result.output_hash = hash;
  }
  return Status::Ok();
}

std::string ManifestText(const BatchOptions& options, const BatchPlan& plan,
                         const PreparedBake& prepared, const std::vector<VariantResult>& results) {
  ordered_json manifest;
  manifest["format"] = "gazebake-batch-manifest";
  manifest["version"] = kManifestVersion;
  manifest["generator"] = "gazebake " GAZEBAKE_VERSION;
  manifest["options"] = OptionsJson(options, prepared);
  if (plan.shard.count > 1) {
    manifest["shard"] = {{"index", plan.shard.index}, {"count", plan.shard.count}};
  }
  manifest["variants"] = ordered_json::array();
  for (const VariantResult& result : results)
    manifest["variants"].push_back(VariantJson(result, options.vary));
  return manifest.dump(2) + "\n";
}

}  // namespace

// Validate (options, then the inputs read once, then every output), bake the
// variants, write the single file and the manifest, commit all or nothing.
Result<BatchSummary> RunBatchJob(const BatchOptions& options, const BatchProgress& progress) {
  Result<BatchPlan> planned = ValidateBatch(options);
  if (!planned.ok()) return planned.status();
  const BatchPlan& plan = planned.value();
  BakeOptions bake = options.bake;
  bake.out_path = plan.single ? options.single_file
                              : OutputPathForSeed(options.bake.out_path,
                                                  plan.seeds.empty() ? 0 : plan.seeds[0]);
  Result<PreparedBake> prepared_result = PrepareBake(bake);
  if (!prepared_result.ok()) return prepared_result.status();
  const PreparedBake& prepared = prepared_result.value();
  std::vector<std::string> inputs = prepared.inputs;
  inputs.insert(inputs.end(), options.input_paths.begin(), options.input_paths.end());
  Result<std::vector<std::string>> outputs = CheckedOutputs(options, plan, prepared, inputs);
  if (!outputs.ok()) return outputs.status();

  StagedOutputs staged;  // removes what it staged unless committed
  std::vector<VariantResult> results;
  if (Status s = BakeVariants(options, plan, prepared, bake, outputs.value(), inputs, progress,
                              results, staged);
      !s.ok()) {
    return s;
  }
  if (plan.single) {
    if (Status s = StageSingleFile(options, prepared, results, staged); !s.ok()) return s;
  }
  if (!options.manifest_path.empty()) {
    if (Status s =
            staged.Add(options.manifest_path, ManifestText(options, plan, prepared, results));
        !s.ok()) {
      return s;
    }
  }
  if (Status s = staged.Commit(); !s.ok()) return s;
  BatchSummary summary;
  summary.variants = plan.seeds.size();
  summary.outputs =
      plan.single ? std::vector<std::string>{options.single_file} : std::move(outputs).value();
  return summary;
}

namespace {

// The manifest's options, read field by field; hashes are checked by the caller.
struct ManifestOptions {
  BatchOptions options;
  std::string viewer_hash;
  std::string scene_hash;
  std::vector<std::string> speech_hashes;  // per options.bake.speech
  std::string model_hash;
  std::string character_hash;
};

Result<ManifestOptions> ParseManifestOptions(const nlohmann::json& manifest,
                                             const std::string& source) {
  if (Status s = ExpectObject(manifest, source, ""); !s.ok()) return s;
  const JsonObject root(manifest, source, "");
  std::string format;
  if (Status s = root.String("format", format, true); !s.ok()) return s;
  if (format != "gazebake-batch-manifest") {
    return root.Error("format", "expected \"gazebake-batch-manifest\"");
  }
  int64_t version = 0;
  if (Status s = root.Integer("version", version, kManifestVersion, kManifestVersion, true);
      !s.ok()) {
    return root.Error("version", "this gazebake reads manifests of version 1");
  }
  const nlohmann::json* options_json = nullptr;
  if (Status s = root.Object("options", options_json, true); !s.ok()) return s;
  const JsonObject o(*options_json, source, "options");
  ManifestOptions result;
  BatchOptions& options = result.options;
  BakeOptions& bake = options.bake;
  std::string convention;
  double start_s = 0.0, duration_s = 0.0;
  for (const auto& [key, out] : {std::pair<const char*, std::string*>{"viewer", &bake.viewer_path},
                                 {"viewer_convention", &convention},
                                 {"viewer_node", &bake.viewer.node},
                                 {"viewer_animation", &bake.viewer.animation},
                                 {"viewer_hash", &result.viewer_hash},
                                 {"model", &bake.model},
                                 {"model_hash", &result.model_hash},
                                 {"face_layout", &bake.face_layout_path},
                                 {"character", &bake.character_path},
                                 {"character_hash", &result.character_hash},
                                 {"rig", &bake.rig_path},
                                 {"animation_name", &bake.animation_name},
                                 {"out", &bake.out_path},
                                 {"seeds", &options.seeds},
                                 {"single_file", &options.single_file}}) {
    if (Status s = o.String(key, *out, true); !s.ok()) return s;
  }
  if (convention != "gazebake" && convention != "unity") {
    return o.Error("viewer_convention", "expected \"gazebake\" or \"unity\"");
  }
  // Optional: manifests from before these options had none of them.
  std::string motion_convention = "gazebake";
  for (const auto& [key, out] : {std::pair<const char*, std::string*>{"head", &bake.head_path},
                                 {"character_motion", &bake.character_motion_path},
                                 {"character_motion_convention", &motion_convention},
                                 {"body_animation", &bake.body_animation},
                                 {"scene", &bake.scene_path},
                                 {"scene_hash", &result.scene_hash}}) {
    if (Status s = o.String(key, *out, false); !s.ok()) return s;
  }
  if (motion_convention != "gazebake" && motion_convention != "unity") {
    return o.Error("character_motion_convention", "expected \"gazebake\" or \"unity\"");
  }
  const nlohmann::json* speech = nullptr;
  if (Status s = o.Array("speech", speech, false); !s.ok()) return s;
  for (size_t i = 0; speech != nullptr && i < speech->size(); ++i) {
    const std::string path = "options.speech[" + std::to_string(i) + "]";
    if (Status s = ExpectObject((*speech)[i], source, path); !s.ok()) return s;
    const JsonObject entry((*speech)[i], source, path);
    if (Status s = entry.OnlyFields({"speaker", "file", "hash"}); !s.ok()) return s;
    SpeechSource recording;
    std::string hash;
    if (Status s = entry.String("speaker", recording.speaker, true); !s.ok()) return s;
    if (Status s = entry.String("file", recording.path, true); !s.ok()) return s;
    if (Status s = entry.String("hash", hash, true); !s.ok()) return s;
    bake.speech.push_back(std::move(recording));
    result.speech_hashes.push_back(std::move(hash));
  }
  bake.character_motion_convention =
      motion_convention == "unity" ? ViewerConvention::kUnity : ViewerConvention::kGazebake;
  bake.viewer.convention =
      convention == "unity" ? ViewerConvention::kUnity : ViewerConvention::kGazebake;
  if (Status s = o.Vector3("viewer_position", bake.viewer.position, true); !s.ok()) return s;
  if (Status s = o.Boolean("replace", bake.replace, true); !s.ok()) return s;
  if (Status s = o.Boolean("vary", options.vary, true); !s.ok()) return s;
  // Manifests from before key reduction keyed every frame.
  std::string keys = "all";
  if (Status s = o.String("keys", keys, false); !s.ok()) return s;
  if (keys != "all" && keys != "reduced") return o.Error("keys", "expected \"all\" or \"reduced\"");
  bake.keys.reduce = keys == "reduced";
  if (Status s = o.Number("max_error_deg", bake.keys.max_rotation_error_deg, false); !s.ok()) {
    return s;
  }
  if (!RotationErrorInRange(bake.keys.max_rotation_error_deg)) {
    return o.Error("max_error_deg", "must be in (0, 10] degrees");
  }
  if (Status s = o.Number("max_weight_error", bake.keys.max_weight_error, false); !s.ok()) return s;
  // Manifests from before the choice aimed a .vrma from the eye bones.
  std::string vrma_aim = "eyes";
  if (Status s = o.String("vrma_aim", vrma_aim, false); !s.ok()) return s;
  if (vrma_aim != "eyes" && vrma_aim != "lookat") {
    return o.Error("vrma_aim", "expected \"lookat\" or \"eyes\"");
  }
  bake.vrma_aim = vrma_aim == "eyes" ? VrmaAim::kEyeBones : VrmaAim::kLookAtOrigin;
  // (Manifests from before the flag read only inside each file's folder.)
  bool outside = false;
  if (Status s = o.Boolean("allow_outside_uris", outside, false); !s.ok()) return s;
  bake.outside_uris = outside ? OutsideUris::kAllowed : OutsideUris::kRefused;
  if (!WeightErrorInRange(bake.keys.max_weight_error)) {
    return o.Error("max_weight_error", "must be in (0, 0.5]");
  }
  if (Status s = o.Number("fps", bake.fps, true); !s.ok()) return s;
  if (Status s = o.Number("start_s", start_s, true); !s.ok()) return s;
  if (Status s = o.Number("duration_s", duration_s, true); !s.ok()) return s;
  bake.start_s = start_s;
  bake.duration_s = duration_s;
  if (Result<std::vector<uint64_t>> seeds = ParseSeeds(options.seeds); !seeds.ok()) {
    return o.Error("seeds", seeds.status().message());
  }
  return result;
}

// The manifest read from its parsed document: options, shard and variants.
Result<ParsedManifest> ParseManifestDocument(const nlohmann::json& document,
                                             const std::string& source) {
  Result<ManifestOptions> read = ParseManifestOptions(document, source);
  if (!read.ok()) return read.status();
  ParsedManifest manifest;
  manifest.options = read.value().options;
  const JsonObject root(document, source, "");
  const nlohmann::json* shard = nullptr;
  if (Status s = root.Object("shard", shard, false); !s.ok()) return s;
  if (shard != nullptr) {
    const JsonObject shard_object(*shard, source, "shard");
    int64_t index = 0, count = 0;
    if (Status s = shard_object.Integer("count", count, 1, 100000, true); !s.ok()) return s;
    if (Status s = shard_object.Integer("index", index, 1, count, true); !s.ok()) return s;
    manifest.shard = Shard{int(index), int(count)};
  }
  const nlohmann::json* variants = nullptr;
  if (Status s = root.Array("variants", variants, true); !s.ok()) return s;
  for (size_t i = 0; i < variants->size(); ++i) {
    const std::string path = "variants[" + std::to_string(i) + "]";
    if (Status s = ExpectObject((*variants)[i], source, path); !s.ok()) return s;
    uint64_t seed = 0;
    if (Status s = JsonObject((*variants)[i], source, path).Unsigned("seed", seed, true); !s.ok())
      return s;
    manifest.variant_seeds.push_back(seed);
  }
  return manifest;
}

// A manifest's options, its inputs checked against the hashes it records, and
// the document they were read from (for what else a caller reads of it).
struct CheckedManifest {
  BatchOptions options;
  nlohmann::json document;
};

Result<CheckedManifest> ReadCheckedManifest(const std::string& manifest_path) {
  Result<std::string> text = ReadTextFile(manifest_path);
  if (!text.ok()) return text.status();
  Result<nlohmann::json> parsed = ParseJsonText(text.value(), manifest_path);
  if (!parsed.ok()) return parsed.status();
  Result<ManifestOptions> read = ParseManifestOptions(parsed.value(), manifest_path);
  if (!read.ok()) return read.status();
  const ManifestOptions& manifest = read.value();
  const BatchOptions& options = manifest.options;
  // The inputs must still be the ones the manifest was made from.
  Result<PreparedBake> prepared = PrepareBake([&] {
    BakeOptions check = options.bake;
    if (check.out_path.empty()) check.out_path = options.single_file;
    check.out_path = OutputPathForSeed(check.out_path, 0);
    return check;
  }());
  if (!prepared.ok()) return Status::Error(manifest_path + ": " + prepared.status().message());
  if (prepared.value().scene_hash != manifest.scene_hash) {
    return Status::Error(manifest_path + ": the scene " + options.bake.scene_path +
                         " or a trajectory it names has changed since the manifest was written");
  }
  for (size_t i = 0; i < manifest.speech_hashes.size(); ++i) {
    if (prepared.value().header.speech[i].hash != manifest.speech_hashes[i]) {
      return Status::Error(manifest_path + ": the recording " + options.bake.speech[i].path + " (" +
                           options.bake.speech[i].speaker +
                           ") has changed since the manifest was written");
    }
  }
  if (prepared.value().header.viewer_hash != manifest.viewer_hash) {
    return Status::Error(manifest_path + ": the viewer " + options.bake.viewer_path +
                         " has changed since the manifest was written");
  }
  if (prepared.value().header.model_hash != manifest.model_hash) {
    return Status::Error(manifest_path + ": the model " + options.bake.model + " has changed");
  }
  if (prepared.value().character_hash != manifest.character_hash) {
    return Status::Error(manifest_path + ": the character " + options.bake.character_path +
                         " has changed");
  }
  return CheckedManifest{options, std::move(parsed).value()};
}

}  // namespace

Result<BatchOptions> BatchOptionsFromManifest(const std::string& manifest_path) {
  Result<CheckedManifest> read = ReadCheckedManifest(manifest_path);
  if (!read.ok()) return read.status();
  return std::move(read).value().options;
}

Result<BatchOptions> RerunOptions(const std::string& manifest_path, const std::string& seeds,
                                  const std::string& out) {
  Result<CheckedManifest> read = ReadCheckedManifest(manifest_path);
  if (!read.ok()) return read.status();
  BatchOptions batch = read.value().options;
  batch.input_paths.push_back(manifest_path);
  if (!seeds.empty()) {
    Result<std::vector<uint64_t>> wanted = ParseSeeds(seeds);
    if (!wanted.ok()) return wanted.status();
    Result<ParsedManifest> parsed = ParseManifestDocument(read.value().document, manifest_path);
    if (!parsed.ok()) return parsed.status();
    const std::set<uint64_t> had(parsed.value().variant_seeds.begin(),
                                 parsed.value().variant_seeds.end());
    for (uint64_t seed : wanted.value()) {
      if (!had.contains(seed)) {
        return Status::Error("--seeds: seed " + std::to_string(seed) + " is not a variant of " +
                             manifest_path + " (its seeds: " + batch.seeds + ")");
      }
    }
    batch.seeds = seeds;
  }
  std::string& target = batch.single_file.empty() ? batch.bake.out_path : batch.single_file;
  if (!out.empty()) {
    target = out;
    return batch;
  }
  // A manifest is data: without --out, its outputs go beside it or below.
  const std::string folder = std::filesystem::path(manifest_path).parent_path().string();
  if (!IsInsideFolder(OutputPathForSeed(target, 0), folder)) {
    return Status::Error(manifest_path + ": options." +
                         (batch.single_file.empty() ? "out" : "single_file") + ": '" + target +
                         "' is outside the manifest's folder; rerun writes only beside the "
                         "manifest unless --out says where");
  }
  return batch;
}

Result<ParsedManifest> ParseManifestJson(const std::string& text, const std::string& source) {
  Result<nlohmann::json> parsed = ParseJsonText(text, source);
  if (!parsed.ok()) return parsed.status();
  return ParseManifestDocument(parsed.value(), source);
}

Status MergeManifests(const std::vector<std::string>& shard_manifests,
                      const std::string& out_path) {
  if (shard_manifests.empty()) return Status::Error("no manifests to merge");
  if (Status s = CheckOutputIsNotAnInput(out_path, shard_manifests); !s.ok()) return s;
  if (Status s = CheckOutputPath(out_path); !s.ok()) return s;
  std::vector<ordered_json> parts;
  std::vector<ParsedManifest> parsed;
  for (const std::string& path : shard_manifests) {
    Result<std::string> text = ReadTextFile(path);
    if (!text.ok()) return text.status();
    Result<ParsedManifest> manifest = ParseManifestJson(text.value(), path);
    if (!manifest.ok()) return manifest.status();
    if (!manifest.value().shard)
      return Status::Error(path + ": shard: missing (not a shard's manifest)");
    Result<ordered_json> ordered = ParseOrderedJsonText(text.value(), path);
    if (!ordered.ok()) return ordered.status();
    parts.push_back(std::move(ordered).value());
    parsed.push_back(std::move(manifest).value());
  }
  const int count = parsed[0].shard->count;
  std::map<int, size_t> by_index;
  for (size_t i = 0; i < parts.size(); ++i) {
    if (parts[i]["options"] != parts[0]["options"] || parsed[i].shard->count != count) {
      return Status::Error(shard_manifests[i] + ": from a different batch than " +
                           shard_manifests[0]);
    }
    if (!by_index.emplace(parsed[i].shard->index, i).second) {
      return Status::Error(shard_manifests[i] + ": shard " +
                           std::to_string(parsed[i].shard->index) + " given twice");
    }
  }
  if (int(by_index.size()) != count) {
    return Status::Error("shards missing: " + std::to_string(by_index.size()) + " of " +
                         std::to_string(count) + " given");
  }
  // Variant i of the whole batch is variant i / N of shard (i mod N) + 1.
  Result<std::vector<uint64_t>> seeds = ParseSeeds(parsed[0].options.seeds);
  if (!seeds.ok())
    return Status::Error(shard_manifests[0] + ": options.seeds: " + seeds.status().message());
  ordered_json merged = parts[0];
  merged.erase("shard");
  merged["variants"] = ordered_json::array();
  for (size_t i = 0; i < seeds.value().size(); ++i) {
    const size_t part = by_index.at(int(i % size_t(count)) + 1);
    const size_t position = i / size_t(count);
    if (position >= parsed[part].variant_seeds.size() ||
        parsed[part].variant_seeds[position] != seeds.value()[i]) {
      return Status::Error(shard_manifests[part] + ": variants: seed " +
                           std::to_string(seeds.value()[i]) + " missing or out of order");
    }
    merged["variants"].push_back(parts[part]["variants"][position]);
  }
  return WriteFileAtomically(out_path, merged.dump(2) + "\n");
}

}  // namespace gazebake::io
