#pragma once
// `gazebake batch`: many seeded variants of one bake, on threads, optionally
// sharded over machines, with a manifest that records how to make each again
// (docs/batch.md).
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "gazebake/status.h"
#include "gazebake_io/bake_job.h"

namespace gazebake::io {

struct Shard {
  int index = 1;  // 1-based
  int count = 1;
};

// The most variants one batch (or shard) bakes, and the most threads it starts.
constexpr size_t kMaxBatchVariants = 1'000'000;
constexpr unsigned kMaxBatchJobs = 256;
// The most frames, over all variants, and the most variants that
// --single-file gathers in one GLB: it holds them all until the file is put
// together (about 600 bytes a frame and 30 KB a variant), so these bound its
// memory to about 1.2 GB and 300 MB.
constexpr size_t kMaxSingleFileFrames = 2'000'000;
constexpr size_t kMaxSingleFileVariants = 10'000;

// "A-B" (inclusive, A <= B) or "a,b,c" (distinct); at most kMaxBatchVariants
// seeds. Errors name the text.
Result<std::vector<uint64_t>> ParseSeeds(const std::string& text);
// "K/N" with 1 <= K <= N.
Result<Shard> ParseShard(const std::string& text);
// The path for one seed: every "{seed}" replaced.
std::string OutputPathForSeed(const std::string& pattern, uint64_t seed);

struct BatchOptions {
  BakeOptions bake;   // bake.out_path is the pattern; bake.seed is unused
  std::string seeds;  // as given on the command line
  std::string manifest_path;
  std::string single_file;  // all variants as animations of one GLB (then no pattern)
  std::string shard = "1/1";
  bool vary = false;  // per-variant model variation (variation.h)
  unsigned jobs = 1;
  // Further files this run reads (e.g. the manifest of a rerun): never outputs.
  std::vector<std::string> input_paths;
};

struct BatchSummary {
  size_t variants = 0;
  std::vector<std::string> outputs;
};

// Called with (variants done, variants in this run) from worker threads, serialised.
using BatchProgress = std::function<void(size_t, size_t)>;

// Every output is staged beside its path and renamed into place only when the
// whole batch (and its manifest) succeeded: on error nothing is left behind and
// no file that existed before the run is changed.
Result<BatchSummary> RunBatchJob(const BatchOptions& options, const BatchProgress& progress);

// The options recorded in a manifest, to bake its variants again.
Result<BatchOptions> BatchOptionsFromManifest(const std::string& manifest_path);
// The options of `gazebake rerun`: the manifest's, with only `seeds` (each a
// variant of the manifest) and outputs at `out` (a pattern, or the single
// file) when given. Without `out`, the manifest's outputs must lie in its
// folder or below it: a manifest from elsewhere cannot write anywhere.
Result<BatchOptions> RerunOptions(const std::string& manifest_path, const std::string& seeds,
                                  const std::string& out);
// A manifest read without touching the files it names (for merging and fuzzing).
struct ParsedManifest {
  BatchOptions options;
  std::optional<Shard> shard;
  std::vector<uint64_t> variant_seeds;
};
Result<ParsedManifest> ParseManifestJson(const std::string& text, const std::string& source);
// Manifests of the shards of one batch, combined into the manifest of the whole.
Status MergeManifests(const std::vector<std::string>& shard_manifests, const std::string& out_path);

}  // namespace gazebake::io
