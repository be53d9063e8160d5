// Benchmarks: the core simulation and a whole bake (read, simulate, write).
// Run: ./build/bench/gazebake_bench  (figures in docs/performance.md)
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "gazebake/simulation.h"
#include "gazebake_io/bake_job.h"
#include "gazebake_io/batch_job.h"
#include "gazebake_io/speech.h"

namespace {

using namespace gazebake;

constexpr double kTenMinutes = 600.0;

// A viewer circling the character at 60 Hz for `duration_s`, like a headset recording.
RawTrajectory CirclingViewer(double duration_s) {
  RawTrajectory raw;
  const int samples = static_cast<int>(duration_s * 60) + 1;
  for (int i = 0; i < samples; ++i) {
    const double t = i / 60.0;
    const double angle = 1.4 * std::sin(t * 0.2);  // +-80 degrees around the character
    const Vec3 position(1.2 * std::sin(angle), 1.65, 1.2 * std::cos(angle));
    raw.keyframes.push_back({t, position, Quat(Eigen::AngleAxisd(angle, Vec3::UnitY()))});
  }
  return raw;
}

// A viewer standing still for `duration_s`.
RawTrajectory StillViewer(double duration_s) {
  RawTrajectory raw;
  raw.keyframes.push_back({0.0, Vec3(0, 1.65, 1.2), Quat::Identity()});
  raw.keyframes.push_back({duration_s, Vec3(0, 1.65, 1.2), Quat::Identity()});
  return raw;
}

// The core benchmarks' bake: 10 minutes at 30 fps.
BakeSpec TenMinuteSpec(const GazeModel& model) {
  BakeSpec spec;
  spec.model = model;
  spec.settings.duration_s = kTenMinutes;
  spec.settings.fps = 30;
  return spec;
}

// Arg 0 (where given): 1 skips the steps in which nothing can change (the
// default), 0 takes every step, as before that existed.
void RunCore(benchmark::State& state, const RawTrajectory& raw, const GazeModel& model) {
  const ViewerTrajectory viewer(raw);
  BakeSpec spec = TenMinuteSpec(model);
  spec.settings.skip_still_steps = state.range(0) != 0;
  size_t frames = 0;
  size_t events = 0;
  long long simulated = 0;
  for (auto _ : state) {
    const GazeTrack track = RunBake(spec, viewer);
    frames = track.frames.size();
    events = track.events.size();
    simulated = track.simulated_steps;
    benchmark::DoNotOptimize(track.events.data());
  }
  // Steps of the nominal rate covered per second, and those actually taken
  // (fewer where still steps are skipped).
  const double nominal = kTenMinutes * spec.settings.simulation_rate_hz;
  state.counters["nominal_steps_per_s"] =
      benchmark::Counter(nominal * state.iterations(), benchmark::Counter::kIsRate);
  state.counters["sim_steps_per_s"] = benchmark::Counter(
      static_cast<double>(simulated) * state.iterations(), benchmark::Counter::kIsRate);
  state.counters["simulated_share"] = static_cast<double>(simulated) / nominal;
  state.counters["frames_per_s"] = benchmark::Counter(
      static_cast<double>(frames) * state.iterations(), benchmark::Counter::kIsRate);
  state.counters["events"] = static_cast<double>(events);
}

void BM_CoreStillViewer10Min(benchmark::State& state) {
  RunCore(state, StillViewer(kTenMinutes), PaperModel());
}
BENCHMARK(BM_CoreStillViewer10Min)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

void BM_CoreCirclingViewer10Min(benchmark::State& state) {
  RunCore(state, CirclingViewer(kTenMinutes), PaperModel());
}
BENCHMARK(BM_CoreCirclingViewer10Min)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

// The core as `gazebake bake` runs it: a BakeRun handing out chunks of 4,096
// frames and the events as they become final, into buffers used again
// (RunBake above builds the whole track: its time includes the first touch
// of every page of it). Arg: 0 the still viewer, 1 the circling one.
void BM_CoreStreamed10Min(benchmark::State& state) {
  const ViewerTrajectory viewer(state.range(0) == 0 ? StillViewer(kTenMinutes)
                                                    : CirclingViewer(kTenMinutes));
  const BakeSpec spec = TenMinuteSpec(PaperModel());
  TrackFrames chunk;
  std::vector<GazeEvent> events;
  size_t frames = 0;
  for (auto _ : state) {
    BakeRun run(spec, viewer);
    frames = 0;
    for (bool more = true; more;) {
      more = run.NextFrames(4096, chunk);
      frames += chunk.size();
      run.TakeEvents(events);
      benchmark::DoNotOptimize(events.data());
      events.clear();
    }
    benchmark::DoNotOptimize(run.Finish().events.data());
  }
  state.counters["frames_per_s"] = benchmark::Counter(
      static_cast<double>(frames) * state.iterations(), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_CoreStreamed10Min)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

// A viewer who stands for 20 s, then walks for 10 s, in turn (a cutscene's
// camera holding between moves), natural and paper.
RawTrajectory StandAndWalk(double duration_s) {
  RawTrajectory raw;
  double angle = 0.0;
  auto key = [&](double t) {
    raw.keyframes.push_back({t, Vec3(1.2 * std::sin(angle), 1.65, 1.2 * std::cos(angle)),
                             Quat(Eigen::AngleAxisd(angle, Vec3::UnitY()))});
  };
  for (double t = 0.0; t < duration_s; t += 30.0) {
    key(t);
    key(t + 20.0);
    angle = angle > 0.0 ? -0.6 : 0.6;
    key(t + 30.0);
  }
  return raw;
}
void BM_CoreStandAndWalk10Min(benchmark::State& state) {
  RunCore(state, StandAndWalk(kTenMinutes), PaperModel());
}
BENCHMARK(BM_CoreStandAndWalk10Min)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

// A 10-minute, 60 Hz CSV viewer circling the character, written once.
const std::string& TenMinuteCsv() {
  static const std::string path = [] {
    const std::filesystem::path dir = std::filesystem::temp_directory_path() / "gazebake-bench";
    std::filesystem::create_directories(dir);
    const std::string viewer_path = (dir / "viewer.csv").string();
    std::ofstream out(viewer_path);
    out << "t,px,py,pz,qx,qy,qz,qw\n";
    char line[256];
    for (const ViewerKeyframe& k : CirclingViewer(kTenMinutes).keyframes) {
      std::snprintf(line, sizeof(line), "%.6f,%.6f,%.6f,%.6f,%.7f,%.7f,%.7f,%.7f\n", k.t,
                    k.position.x(), k.position.y(), k.position.z(), k.rotation.x(), k.rotation.y(),
                    k.rotation.z(), k.rotation.w());
      out << line;
    }
    return viewer_path;
  }();
  return path;
}

void RunJob(benchmark::State& state, const io::BakeOptions& options) {
  for (auto _ : state) {
    const auto summary = io::RunBakeJob(options);
    if (!summary.ok()) state.SkipWithError(summary.status().message().c_str());
  }
}

// The whole `gazebake bake` job: parse the CSV, simulate, write the track JSON.
void BM_WholeBake10MinCsv(benchmark::State& state) {
  io::BakeOptions options;
  options.viewer_path = TenMinuteCsv();
  options.out_path =
      (std::filesystem::temp_directory_path() / "gazebake-bench/track.json").string();
  RunJob(state, options);
}
BENCHMARK(BM_WholeBake10MinCsv)->Unit(benchmark::kMillisecond);

// The same into the demo character: load the GLB, detect the rig, simulate, write the GLB.
void BM_WholeBake10MinIntoGlb(benchmark::State& state) {
  io::BakeOptions options;
  options.viewer_path = TenMinuteCsv();
  options.character_path = GAZEBAKE_SOURCE_DIR "/examples/character/demo_head.glb";
  options.out_path = (std::filesystem::temp_directory_path() / "gazebake-bench/demo.glb").string();
  RunJob(state, options);
}
BENCHMARK(BM_WholeBake10MinIntoGlb)->Unit(benchmark::kMillisecond);

// A batch of 1,000 variants of a 60-second bake at 60 fps, to tracks or GLBs
// (reduced keys, or every frame keyed), on 1 or 2 threads.
// Args: {threads, 0 tracks / 1 GLBs / 2 GLBs with --keys all}.
void BM_Batch1000Variants60s(benchmark::State& state) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "gazebake-bench/batch";
  std::filesystem::create_directories(dir);
  io::BatchOptions options;
  options.bake.viewer_path = TenMinuteCsv();
  options.bake.fps = 60;
  options.bake.duration_s = 60;
  const bool glb = state.range(1) >= 1;
  options.bake.keys.reduce = state.range(1) != 2;
  if (glb) options.bake.character_path = GAZEBAKE_SOURCE_DIR "/examples/character/demo_head.glb";
  options.bake.out_path = (dir / (glb ? "v_{seed}.glb" : "v_{seed}.json")).string();
  options.seeds = "0-999";
  options.jobs = static_cast<unsigned>(state.range(0));
  for (auto _ : state) {
    const auto summary = io::RunBatchJob(options, nullptr);
    if (!summary.ok()) state.SkipWithError(summary.status().message().c_str());
  }
  state.counters["variants_per_s"] =
      benchmark::Counter(1000.0 * double(state.iterations()), benchmark::Counter::kIsRate);
  std::filesystem::remove_all(dir);
}
BENCHMARK(BM_Batch1000Variants60s)
    ->Args({1, 0})
    ->Args({2, 0})
    ->Args({1, 1})
    ->Args({2, 1})
    ->Args({2, 2})
    ->Iterations(1)
    ->Unit(benchmark::kSecond)
    ->UseRealTime();

// The same variants into the demo character, as separate GLBs or as named
// animations of one GLB (--single-file), on 2 threads, for 100, 1,000 and 3,000
// variants: the single file must cost no more than the separate files, and both
// must grow linearly. Args: {variants, 0 separate / 1 single file}.
void BM_BatchSingleFileVsSeparate(benchmark::State& state) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / "gazebake-bench/single";
  std::filesystem::create_directories(dir);
  const int64_t variants = state.range(0);
  io::BatchOptions options;
  options.bake.viewer_path = TenMinuteCsv();
  options.bake.fps = 60;
  options.bake.duration_s = 60;
  options.bake.character_path = GAZEBAKE_SOURCE_DIR "/examples/character/demo_head.glb";
  if (state.range(1) == 1) {
    options.single_file = (dir / "all.glb").string();
  } else {
    options.bake.out_path = (dir / "v_{seed}.glb").string();
  }
  options.seeds = "0-" + std::to_string(variants - 1);
  options.jobs = 2;
  for (auto _ : state) {
    const auto summary = io::RunBatchJob(options, nullptr);
    if (!summary.ok()) state.SkipWithError(summary.status().message().c_str());
  }
  state.counters["variants_per_s"] = benchmark::Counter(
      double(variants) * double(state.iterations()), benchmark::Counter::kIsRate);
  std::filesystem::remove_all(dir);
}
BENCHMARK(BM_BatchSingleFileVsSeparate)
    ->ArgsProduct({{100, 1000, 3000}, {0, 1}})
    ->Iterations(1)
    ->Unit(benchmark::kSecond)
    ->UseRealTime();

// A 16-bit mono WAV in memory: 10 minutes at 48 kHz of a voice-like signal
// (bursts of a buzzing tone, 1 to 3 s on and off) in quiet noise.
std::string TenMinuteRecording48k() {
  constexpr int kRate = 48000;
  const auto samples = size_t(kTenMinutes * kRate);
  std::string wav = "RIFF";
  auto u32 = [&](uint32_t v) {
    for (int i = 0; i < 4; ++i) wav += char((v >> (8 * i)) & 0xff);
  };
  auto u16 = [&](uint16_t v) { wav += char(v & 0xff), wav += char(v >> 8); };
  u32(uint32_t(36 + 2 * samples));
  wav += "WAVEfmt ";
  u32(16), u16(1), u16(1), u32(kRate), u32(2 * kRate), u16(2), u16(16);
  wav += "data";
  u32(uint32_t(2 * samples));
  uint64_t noise = 12345;
  for (size_t i = 0; i < samples; ++i) {
    const double t = double(i) / kRate;
    noise = noise * 6364136223846793005ULL + 1442695040888963407ULL;
    const double hiss = (double(noise >> 40) / double(1 << 24) - 0.5) * 0.002;
    const bool voiced = std::fmod(t, 4.0 + std::fmod(t / 7.0, 1.0)) < 2.0;
    const double voice =
        voiced ? 0.3 * std::sin(2 * M_PI * 140 * t) * std::sin(2 * M_PI * 3 * t) : 0.0;
    const auto v = int16_t(std::lround((voice + hiss) * 32767.0));
    wav += char(v & 0xff), wav += char((v >> 8) & 0xff);
  }
  return wav;
}

// Reading a 10-minute 48 kHz recording and detecting its speech, as
// `gazebake speech` and --speech do for each file (one core).
void BM_Speech10Min48k(benchmark::State& state) {
  const std::string wav = TenMinuteRecording48k();
  const io::SpeechSettings settings;
  size_t utterances = 0;
  for (auto _ : state) {
    auto levels = io::ParseAudioLevels(wav, "ten_minutes.wav", settings);
    if (!levels.ok()) state.SkipWithError(levels.status().message().c_str());
    utterances = io::DetectSpeech({levels.value()}, settings)[0].size();
  }
  state.counters["utterances"] = double(utterances);
}
BENCHMARK(BM_Speech10Min48k)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
