#pragma once
// `gazebake fit`: a model from real recordings, as the paper made its own
// (MODEL.md §7; docs/fitting.md).
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "gazebake/model.h"
#include "gazebake/status.h"
#include "gazebake_io/face_regions.h"

namespace gazebake::io {

struct Fixation {
  double t0 = 0.0;
  double t1 = 0.0;
  Region region = Region::kPN;
};

struct Session {
  std::string name;
  std::vector<Fixation> fixations;  // in time order
};

// Fixation sequences: CSV `session,t0,t1,region`.
Result<std::vector<Session>> ParseFixationCsv(const std::string& text, const std::string& source);

// Raw gaze samples: CSV `session,t,x,y` in face-plane coordinates (metres).
struct GazeSample {
  double t = 0.0, x = 0.0, y = 0.0;
};
struct RawSession {
  std::string name;
  std::vector<GazeSample> samples;
};
Result<std::vector<RawSession>> ParseGazeSampleCsv(const std::string& text,
                                                   const std::string& source);

// Dispersion-threshold fixation detection (I-DT, Salvucci & Goldberg 2000): a
// fixation is a run of samples lasting at least min_duration_s whose dispersion
// (x range + y range) stays within max_dispersion; it is labelled by the
// rectangle its centroid falls in. Fixations outside every region are dropped.
struct FixationDetection {
  double max_dispersion = 0.02;  // metres
  double min_duration_s = 0.06;
};
struct DetectionResult {
  std::vector<Session> sessions;
  size_t dropped_outside_regions = 0;
};
Result<DetectionResult> DetectFixations(const std::vector<RawSession>& sessions,
                                        const FaceRegions& regions,
                                        const FixationDetection& detection);

struct FitOptions {
  std::string name = "fitted";
  double smoothing = 0.0;     // additive (Laplace) pseudo-count per transition
  int bootstrap = 0;          // resamples for confidence intervals; 0: none
  uint64_t seed = 0;          // for the bootstrap
  bool allow_sparse = false;  // regions never seen take Table 1's durations
  int few_observations = 30;  // flag regions with fewer fixations than this
};

struct Interval {
  double low = 0.0, high = 0.0;
};

struct FitResult {
  GazeModel model;
  std::array<std::array<int, kRegionCount>, kRegionCount> transition_counts{};
  std::array<int, kRegionCount> fixation_counts{};
  std::array<int, kRegionCount> initial_counts{};
  std::vector<std::string> flags;  // e.g. regions with too few observations
  // With bootstrap > 0: 95% percentile intervals.
  std::array<std::array<Interval, kRegionCount>, kRegionCount> transition_intervals{};
  std::array<Interval, kRegionCount> mean_intervals{};
  std::array<Interval, kRegionCount> sd_intervals{};
};

// Maximum likelihood: transition counts within sessions over row sums (with the
// smoothing added to every cell), the most frequent first region, per-region
// duration mean and sample SD (log-normal in the model).
Result<FitResult> FitModel(const std::vector<Session>& sessions, const FitOptions& options);

std::string FitReport(const FitResult& result, const FitOptions& options);

}  // namespace gazebake::io
