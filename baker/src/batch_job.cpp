#include "gazebake_io/batch_job.h"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <charconv>
#include <cstdio>
#include <filesystem>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <set>
#include <thread>

#include "gazebake/variation.h"
#include "gazebake_io/file_io.h"
#include "gazebake_io/json_fields.h"
#include "gazebake_io/model_io.h"

namespace gazebake::io {
namespace {

using nlohmann::ordered_json;

constexpr int kManifestVersion = 1;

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
  TrackFrames frames;  // single-file batches only
  GazeModel model;     // single-file batches only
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
  json["model"] = bake.model;
  json["model_hash"] = prepared.header.model_hash;
  json["face_layout"] = bake.face_layout_path;
  json["character"] = bake.character_path;
  json["character_hash"] = prepared.character_hash;
  json["rig"] = bake.rig_path;
  json["animation_name"] = bake.animation_name;
  json["replace"] = bake.replace;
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

Status CheckWritableDirectory(const std::string& path) {
  const std::filesystem::path target(path);
  const std::filesystem::path directory =
      target.has_parent_path() ? target.parent_path() : std::filesystem::path(".");
  std::error_code error;
  if (!std::filesystem::is_directory(directory, error)) {
    return Status::Error(path + ": the directory " + directory.string() + " does not exist");
  }
  if (::access(directory.c_str(), W_OK) != 0) {
    return Status::Error(path + ": the directory " + directory.string() + " is not writable");
  }
  return Status::Ok();
}

}  // namespace

Result<std::vector<uint64_t>> ParseSeeds(const std::string& text) {
  std::vector<uint64_t> seeds;
  const auto bad = [&](const std::string& why) {
    return Status::Error("--seeds '" + text + "': " + why);
  };
  if (text.empty()) return bad("empty (use A-B or a,b,c)");
  const size_t dash = text.find('-');
  if (dash != std::string::npos) {
    uint64_t first = 0, last = 0;
    if (!ParseU64(std::string_view(text).substr(0, dash), first) ||
        !ParseU64(std::string_view(text).substr(dash + 1), last)) {
      return bad("expected A-B with whole numbers");
    }
    if (last < first) return bad("the range is reversed");
    if (last - first >= 10'000'000) return bad("more than 10,000,000 seeds");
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
    if (!ParseU64(part, seed)) return bad("'" + std::string(part) + "' is not a whole number");
    if (!seen.insert(seed).second) return bad("seed " + std::to_string(seed) + " is listed twice");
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

Result<BatchSummary> RunBatchJob(const BatchOptions& options, const BatchProgress& progress) {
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
  if (options.jobs == 0) return Status::Error("--jobs must be at least 1");

  // This shard's variants: every N-th of the list, starting at the K-th.
  std::vector<uint64_t> seeds;
  for (size_t i = 0; i < all_seeds.value().size(); ++i) {
    if (int(i % size_t(shard.value().count)) == shard.value().index - 1) {
      seeds.push_back(all_seeds.value()[i]);
    }
  }

  BakeOptions bake = options.bake;
  bake.out_path =
      single ? options.single_file : OutputPathForSeed(pattern, seeds.empty() ? 0 : seeds[0]);
  Result<PreparedBake> prepared_result = PrepareBake(bake);
  if (!prepared_result.ok()) return prepared_result.status();
  const PreparedBake& prepared = prepared_result.value();

  std::vector<std::string> outputs;
  std::set<std::string> distinct;
  for (uint64_t seed : seeds) {
    const std::string path = single ? options.single_file : OutputPathForSeed(pattern, seed);
    if (!single) {
      if (!distinct.insert(path).second)
        return Status::Error(path + ": two variants would write it");
      if (SameFile(path, bake.viewer_path) ||
          (!bake.character_path.empty() && SameFile(path, bake.character_path))) {
        return Status::Error(path + ": would overwrite an input");
      }
    }
    if (Status s = CheckWritableDirectory(path); !s.ok()) return s;
    outputs.push_back(path);
  }
  if (!options.manifest_path.empty()) {
    if (Status s = CheckWritableDirectory(options.manifest_path); !s.ok()) return s;
  }

  // Workers take variants in order; results land at their index, so the
  // outputs and the manifest do not depend on the number of threads.
  std::vector<VariantResult> results(seeds.size());
  std::atomic<size_t> next{0};
  std::atomic<bool> failed{false};
  std::mutex mutex;  // guards: first_error, written, done
  Status first_error = Status::Ok();
  std::vector<std::string> written;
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
      const GazeTrack track = RunBake(spec, *prepared.viewer);
      for (const GazeEvent& event : track.events) {
        if (event.type == EventType::kFixation && event.region)
          ++result.fixations[size_t(RegionIndex(*event.region))];
        result.blinks += event.type == EventType::kBlink;
        result.head_shifts += event.type == EventType::kHeadShift;
      }
      if (single) {
        result.frames = track.frames;
        result.model = spec.model;
      } else {
        Result<std::string> bytes = RenderBake(prepared, spec, track, bake, outputs[i]);
        Status status =
            bytes.ok() ? WriteFileAtomically(outputs[i], bytes.value()) : bytes.status();
        std::lock_guard<std::mutex> lock(mutex);
        if (!status.ok()) {
          if (first_error.ok()) first_error = status;
          failed = true;
          return;
        }
        written.push_back(outputs[i]);
        result.output = outputs[i];
        result.output_hash = Fnv1aHex(bytes.value());
      }
      std::lock_guard<std::mutex> lock(mutex);
      ++done;
      if (progress) progress(done, seeds.size());
    }
  };
  std::vector<std::thread> threads;
  const unsigned thread_count =
      std::max(1u, std::min<unsigned>(options.jobs, unsigned(seeds.size())));
  for (unsigned t = 0; t < thread_count; ++t) threads.emplace_back(work);
  for (std::thread& thread : threads) thread.join();

  auto clean_up = [&](const Status& error) -> Status {
    for (const std::string& path : written) std::remove(path.c_str());
    return error;
  };
  if (!first_error.ok()) return clean_up(first_error);

  if (single) {
    GazeAnimationWriter writer(*prepared.character);
    for (VariantResult& result : results) {
      GazeAnimationOptions animation;
      animation.name = options.bake.animation_name + "_" + std::to_string(result.seed);
      animation.replace = options.bake.replace;
      animation.start_s = prepared.spec.settings.start_s;
      animation.provenance = {{"generator", "gazebake " GAZEBAKE_VERSION},
                              {"seed", result.seed},
                              {"model", result.model.name},
                              {"model_hash", ModelHash(result.model)},
                              {"viewer_hash", prepared.header.viewer_hash},
                              {"start_s", prepared.header.start_s},
                              {"duration_s", prepared.header.duration_s},
                              {"fps", prepared.header.fps}};
      if (Status s = writer.Add(*prepared.rig, result.frames, animation); !s.ok()) return s;
      result.frames = TrackFrames{};
    }
    const std::string bytes = writer.Serialise();
    if (Status s = WriteFileAtomically(options.single_file, bytes); !s.ok()) return s;
    written.push_back(options.single_file);
    for (VariantResult& result : results) {
      result.output = options.single_file;
      result.output_hash = Fnv1aHex(bytes);
    }
  }

  if (!options.manifest_path.empty()) {
    ordered_json manifest;
    manifest["format"] = "gazebake-batch-manifest";
    manifest["version"] = kManifestVersion;
    manifest["generator"] = "gazebake " GAZEBAKE_VERSION;
    manifest["options"] = OptionsJson(options, prepared);
    if (shard.value().count > 1) {
      manifest["shard"] = {{"index", shard.value().index}, {"count", shard.value().count}};
    }
    manifest["variants"] = ordered_json::array();
    for (const VariantResult& result : results)
      manifest["variants"].push_back(VariantJson(result, options.vary));
    if (Status s = WriteFileAtomically(options.manifest_path, manifest.dump(2) + "\n"); !s.ok()) {
      return clean_up(s);
    }
  }
  BatchSummary summary;
  summary.variants = seeds.size();
  summary.outputs = single ? std::vector<std::string>{options.single_file} : outputs;
  return summary;
}

Result<BatchOptions> BatchOptionsFromManifest(const std::string& manifest_path) {
  Result<std::string> text = ReadTextFile(manifest_path);
  if (!text.ok()) return text.status();
  Result<nlohmann::json> parsed = ParseJsonText(text.value(), manifest_path);
  if (!parsed.ok()) return parsed.status();
  const nlohmann::json& manifest = parsed.value();
  if (!manifest.is_object() || manifest.value("format", "") != "gazebake-batch-manifest") {
    return Status::Error(manifest_path + ": format: expected \"gazebake-batch-manifest\"");
  }
  if (manifest.value("version", 0) != kManifestVersion) {
    return Status::Error(manifest_path + ": version: this gazebake reads manifests of version 1");
  }
  if (!manifest.contains("options") || !manifest["options"].is_object()) {
    return Status::Error(manifest_path + ": options: missing");
  }
  const nlohmann::json& o = manifest["options"];
  BatchOptions options;
  try {
    BakeOptions& bake = options.bake;
    bake.viewer_path = o.at("viewer").get<std::string>();
    bake.viewer.convention = o.at("viewer_convention") == "unity" ? ViewerConvention::kUnity
                                                                  : ViewerConvention::kGazebake;
    bake.viewer.position =
        Vec3(o.at("viewer_position")[0].get<double>(), o.at("viewer_position")[1].get<double>(),
             o.at("viewer_position")[2].get<double>());
    bake.viewer.node = o.at("viewer_node").get<std::string>();
    bake.viewer.animation = o.at("viewer_animation").get<std::string>();
    bake.model = o.at("model").get<std::string>();
    bake.face_layout_path = o.at("face_layout").get<std::string>();
    bake.character_path = o.at("character").get<std::string>();
    bake.rig_path = o.at("rig").get<std::string>();
    bake.animation_name = o.at("animation_name").get<std::string>();
    bake.replace = o.at("replace").get<bool>();
    bake.fps = o.at("fps").get<double>();
    bake.start_s = o.at("start_s").get<double>();
    bake.duration_s = o.at("duration_s").get<double>();
    bake.out_path = o.at("out").get<std::string>();
    options.seeds = o.at("seeds").get<std::string>();
    options.single_file = o.at("single_file").get<std::string>();
    options.vary = o.at("vary").get<bool>();
  } catch (const nlohmann::json::exception& error) {
    return Status::Error(manifest_path + ": options: " + error.what());
  }
  // The inputs must still be the ones the manifest was made from.
  Result<PreparedBake> prepared = PrepareBake([&] {
    BakeOptions check = options.bake;
    if (check.out_path.empty()) check.out_path = options.single_file;
    check.out_path = OutputPathForSeed(check.out_path, 0);
    return check;
  }());
  if (!prepared.ok()) return prepared.status();
  if (prepared.value().header.viewer_hash != o.value("viewer_hash", "")) {
    return Status::Error(manifest_path + ": the viewer " + options.bake.viewer_path +
                         " has changed since the manifest was written");
  }
  if (prepared.value().header.model_hash != o.value("model_hash", "")) {
    return Status::Error(manifest_path + ": the model " + options.bake.model + " has changed");
  }
  if (prepared.value().character_hash != o.value("character_hash", "")) {
    return Status::Error(manifest_path + ": the character " + options.bake.character_path +
                         " has changed");
  }
  return options;
}

Status MergeManifests(const std::vector<std::string>& shard_manifests,
                      const std::string& out_path) {
  std::vector<ordered_json> parts;
  for (const std::string& path : shard_manifests) {
    Result<std::string> text = ReadTextFile(path);
    if (!text.ok()) return text.status();
    try {
      parts.push_back(ordered_json::parse(text.value()));
    } catch (const nlohmann::json::exception&) {
      return Status::Error(path + ": invalid JSON");
    }
    if (parts.back().value("format", "") != "gazebake-batch-manifest" ||
        !parts.back().contains("shard")) {
      return Status::Error(path + ": not the manifest of a shard");
    }
  }
  if (parts.empty()) return Status::Error("no manifests to merge");
  const int count = parts[0]["shard"]["count"].get<int>();
  std::map<int, const ordered_json*> by_index;
  for (size_t i = 0; i < parts.size(); ++i) {
    if (parts[i]["options"] != parts[0]["options"] || parts[i]["shard"]["count"] != count) {
      return Status::Error(shard_manifests[i] + ": from a different batch than " +
                           shard_manifests[0]);
    }
    if (!by_index.emplace(parts[i]["shard"]["index"].get<int>(), &parts[i]).second) {
      return Status::Error(shard_manifests[i] + ": shard given twice");
    }
  }
  if (int(by_index.size()) != count) {
    return Status::Error("shards missing: " + std::to_string(by_index.size()) + " of " +
                         std::to_string(count) + " given");
  }
  // Variant i of the whole batch is variant i / N of shard (i mod N) + 1.
  Result<std::vector<uint64_t>> seeds = ParseSeeds(parts[0]["options"]["seeds"].get<std::string>());
  if (!seeds.ok()) return seeds.status();
  ordered_json merged = parts[0];
  merged.erase("shard");
  merged["variants"] = ordered_json::array();
  for (size_t i = 0; i < seeds.value().size(); ++i) {
    const ordered_json& shard = *by_index.at(int(i % size_t(count)) + 1);
    const size_t position = i / size_t(count);
    if (position >= shard["variants"].size())
      return Status::Error("a shard's manifest lacks variants");
    merged["variants"].push_back(shard["variants"][position]);
  }
  return WriteFileAtomically(out_path, merged.dump(2) + "\n");
}

}  // namespace gazebake::io
