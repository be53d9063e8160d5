#include "gazebake_io/speech.h"

#include <sndfile.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>

#include "gazebake_io/file_io.h"
#include "gazebake_io/model_io.h"

namespace gazebake::io {
namespace {

constexpr int kMinSampleRate = 8000;
constexpr int kMaxSampleRate = 384000;
constexpr int kMaxChannels = 64;
// A voice peaks now and then; a tenth of the samples at full scale is a
// square wave or a recording clipped past use.
constexpr double kFullScale = 0.999;
constexpr double kMaxClippedShare = 0.1;
// Digital silence has no level: this stands for it (dBFS).
constexpr double kSilentPower = 1e-12;

// libsndfile reads from the bytes in memory (a file already read whole).
struct MemoryFile {
  const std::string* bytes = nullptr;
  sf_count_t at = 0;
};

sf_count_t MemoryLength(void* user) {
  return static_cast<sf_count_t>(static_cast<MemoryFile*>(user)->bytes->size());
}

sf_count_t MemorySeek(sf_count_t offset, int whence, void* user) {
  MemoryFile& file = *static_cast<MemoryFile*>(user);
  const auto size = static_cast<sf_count_t>(file.bytes->size());
  sf_count_t to = offset;
  if (whence == SEEK_CUR) to = file.at + offset;
  if (whence == SEEK_END) to = size + offset;
  if (to < 0 || to > size) return -1;
  file.at = to;
  return file.at;
}

sf_count_t MemoryRead(void* data, sf_count_t count, void* user) {
  MemoryFile& file = *static_cast<MemoryFile*>(user);
  const auto size = static_cast<sf_count_t>(file.bytes->size());
  const sf_count_t n = std::max<sf_count_t>(0, std::min(count, size - file.at));
  std::memcpy(data, file.bytes->data() + file.at, static_cast<size_t>(n));
  file.at += n;
  return n;
}

sf_count_t MemoryWrite(const void*, sf_count_t, void*) { return 0; }

sf_count_t MemoryTell(void* user) { return static_cast<MemoryFile*>(user)->at; }

// A second-order Butterworth filter (the audio cookbook's biquad), in double.
class Biquad {
 public:
  static Biquad HighPass(double cutoff_hz, int rate) {
    const auto [cosine, alpha] = Angles(cutoff_hz, rate);
    return Biquad((1.0 + cosine) / 2.0, -(1.0 + cosine), (1.0 + cosine) / 2.0, cosine, alpha);
  }
  static Biquad LowPass(double cutoff_hz, int rate) {
    const auto [cosine, alpha] = Angles(cutoff_hz, rate);
    return Biquad((1.0 - cosine) / 2.0, 1.0 - cosine, (1.0 - cosine) / 2.0, cosine, alpha);
  }
  double operator()(double x) {
    const double y = b0_ * x + b1_ * x1_ + b2_ * x2_ - a1_ * y1_ - a2_ * y2_;
    x2_ = x1_, x1_ = x, y2_ = y1_, y1_ = y;
    return y;
  }

 private:
  static std::pair<double, double> Angles(double cutoff_hz, int rate) {
    constexpr double kPi = 3.14159265358979323846;
    const double w0 = 2.0 * kPi * cutoff_hz / rate;
    return {std::cos(w0), std::sin(w0) / std::sqrt(2.0)};
  }
  Biquad(double b0, double b1, double b2, double cosine, double alpha) {
    const double a0 = 1.0 + alpha;
    b0_ = b0 / a0, b1_ = b1 / a0, b2_ = b2 / a0;
    a1_ = -2.0 * cosine / a0, a2_ = (1.0 - alpha) / a0;
  }
  double b0_ = 0, b1_ = 0, b2_ = 0, a1_ = 0, a2_ = 0;
  double x1_ = 0, x2_ = 0, y1_ = 0, y2_ = 0;
};

struct CloseSndfile {
  void operator()(SNDFILE* file) const { sf_close(file); }
};

// The first sample of frame `k` (frames of 10 ms, at any rate).
int64_t FrameStart(int64_t k, int rate) { return k * rate / SpeechSettings::kFramesPerSecond; }

// Whether libsndfile's log of opening the file says the header claims more
// data than the file holds (it then reads what there is).
bool HeaderClaimsMore(SNDFILE* file) {
  char log[8192] = {};
  sf_command(file, SFC_GET_LOG_INFO, log, sizeof(log));
  // (libsndfile logs a chunk longer than the file as "data : N (should be M)".)
  return std::strstr(log, "(should be") != nullptr ||
         std::strstr(log, "larger than file") != nullptr ||
         std::strstr(log, "truncated") != nullptr;
}

std::string Seconds(double s) {
  char text[32];
  std::snprintf(text, sizeof(text), "%.3f s", s);
  return text;
}

}  // namespace

Result<AudioLevels> ParseAudioLevels(const std::string& bytes, const std::string& source,
                                     const SpeechSettings& settings) {
  if (bytes.empty()) return Status::Error(source + ": the file is empty, not audio");
  MemoryFile memory{&bytes, 0};
  SF_VIRTUAL_IO io{MemoryLength, MemorySeek, MemoryRead, MemoryWrite, MemoryTell};
  SF_INFO info{};
  std::unique_ptr<SNDFILE, CloseSndfile> file(sf_open_virtual(&io, SFM_READ, &info, &memory));
  if (file == nullptr) {
    return Status::Error(source + ": not audio that libsndfile reads (WAV, FLAC, OGG, ...): " +
                         sf_strerror(nullptr));
  }
  if (info.samplerate < kMinSampleRate || info.samplerate > kMaxSampleRate) {
    return Status::Error(source + ": a sample rate of " + std::to_string(info.samplerate) +
                         " Hz; speech needs " + std::to_string(kMinSampleRate) + " to " +
                         std::to_string(kMaxSampleRate) + " Hz");
  }
  if (info.channels < 1 || info.channels > kMaxChannels) {
    return Status::Error(source + ": " + std::to_string(info.channels) +
                         " channels; gazebake reads 1 to " + std::to_string(kMaxChannels));
  }
  const double claimed_s = double(info.frames) / info.samplerate;
  if (info.frames != SF_COUNT_MAX && claimed_s > kMaxAudioSeconds) {
    return Status::Error(source + ": its header claims " + Seconds(claimed_s) +
                         " of audio, more than the " + Seconds(kMaxAudioSeconds) +
                         " gazebake reads");
  }
  if (HeaderClaimsMore(file.get())) {
    return Status::Error(source + ": truncated: its header claims more audio than the file holds");
  }
  AudioLevels levels;
  levels.source = source;
  levels.hash = Fnv1aHex(bytes);
  levels.sample_rate = info.samplerate;
  levels.channels = info.channels;
  Biquad high_pass = Biquad::HighPass(settings.high_pass_hz, info.samplerate);
  Biquad low_pass =
      Biquad::LowPass(std::min(settings.low_pass_hz, 0.45 * info.samplerate), info.samplerate);
  constexpr sf_count_t kBlockFrames = 4096;
  std::vector<float> block(size_t(kBlockFrames) * size_t(info.channels));
  const auto max_samples = int64_t(kMaxAudioSeconds * info.samplerate);
  int64_t n = 0, clipped = 0, frame = 0, frame_end = FrameStart(1, info.samplerate);
  double power = 0.0;
  auto emit = [&](int64_t count) {
    levels.level_db.push_back(float(10.0 * std::log10(power / double(count) + kSilentPower)));
    power = 0.0;
  };
  for (;;) {
    const sf_count_t got = sf_readf_float(file.get(), block.data(), kBlockFrames);
    if (got <= 0) break;
    for (sf_count_t i = 0; i < got; ++i) {
      double mono = 0.0;
      for (int c = 0; c < info.channels; ++c) {
        const float x = block[size_t(i) * size_t(info.channels) + size_t(c)];
        clipped += std::fabs(x) >= kFullScale;
        mono += x;
      }
      const double y = low_pass(high_pass(mono / info.channels));
      power += y * y;
      if (++n == frame_end) {
        emit(frame_end - FrameStart(frame, info.samplerate));
        frame_end = FrameStart(++frame + 1, info.samplerate);
      }
    }
    if (n > max_samples) {
      return Status::Error(source + ": more than the " + Seconds(kMaxAudioSeconds) +
                           " of audio gazebake reads");
    }
  }
  if (n > FrameStart(frame, info.samplerate)) emit(n - FrameStart(frame, info.samplerate));
  if (n == 0) return Status::Error(source + ": holds no audio samples");
  if (info.frames != SF_COUNT_MAX && n < info.frames) {
    return Status::Error(source + ": truncated: its header claims " + Seconds(claimed_s) +
                         ", the file holds " + Seconds(double(n) / info.samplerate));
  }
  if (double(clipped) >= kMaxClippedShare * double(n) * info.channels) {
    return Status::Error(source + ": clipped: " + std::to_string(clipped) + " of " +
                         std::to_string(n * info.channels) +
                         " samples at full scale (a square wave, or a recording too loud to "
                         "tell speech in)");
  }
  levels.samples = n;
  return levels;
}

Result<AudioLevels> ReadAudioLevels(const std::string& path, const SpeechSettings& settings) {
  Result<std::string> bytes = ReadTextFile(path);
  if (!bytes.ok()) return bytes.status();
  return ParseAudioLevels(bytes.value(), path, settings);
}

namespace {

int Frames(double seconds) { return int(std::lround(seconds * SpeechSettings::kFramesPerSecond)); }

// The noise floor per frame: the quantile of the levels within the window
// around it, computed for blocks of half a second.
std::vector<float> NoiseFloor(const std::vector<float>& level, const SpeechSettings& settings) {
  constexpr size_t kBlock = SpeechSettings::kFramesPerSecond / 2;
  const auto half = size_t(Frames(settings.noise_window_s / 2.0));
  std::vector<float> floor(level.size());
  std::vector<float> window;
  for (size_t start = 0; start < level.size(); start += kBlock) {
    const size_t centre = std::min(level.size() - 1, start + kBlock / 2);
    const size_t from = centre > half ? centre - half : 0;
    const size_t to = std::min(level.size(), centre + half + 1);
    window.assign(level.begin() + long(from), level.begin() + long(to));
    const auto at = size_t(settings.noise_quantile * double(window.size() - 1));
    std::nth_element(window.begin(), window.begin() + long(at), window.end());
    std::fill(floor.begin() + long(start),
              floor.begin() + long(std::min(level.size(), start + kBlock)), window[at]);
  }
  return floor;
}

float LevelAt(const AudioLevels& file, size_t k) {
  return k < file.level_db.size() ? file.level_db[k] : -200.0f;
}

// The level (dB) of the mean power of the frames within `half` of frame k.
double Smoothed(const std::vector<float>& level, size_t k, size_t half) {
  double power = 0.0;
  size_t count = 0;
  for (size_t j = k > half ? k - half : 0; j <= k + half && j < level.size(); ++j) {
    power += std::pow(10.0, double(level[j]) / 10.0);
    ++count;
  }
  return 10.0 * std::log10(power / double(count));
}

using Run = std::pair<size_t, size_t>;  // frames [first, end)

// Joins runs separated by fewer than `gap` frames.
std::vector<Run> Joined(const std::vector<Run>& runs, size_t gap) {
  std::vector<Run> out;
  for (const Run& run : runs) {
    if (!out.empty() && run.first - out.back().second < gap) {
      out.back().second = run.second;
    } else {
      out.push_back(run);
    }
  }
  return out;
}

}  // namespace

std::vector<std::vector<SpeechSpan>> DetectSpeech(const std::vector<AudioLevels>& files,
                                                  const SpeechSettings& settings) {
  std::vector<std::vector<float>> floors;
  floors.reserve(files.size());
  for (const AudioLevels& file : files) floors.push_back(NoiseFloor(file.level_db, settings));
  auto above = [&](size_t i, size_t k, double margin_db) {
    return k < files[i].level_db.size() &&
           files[i].level_db[k] >=
               std::max(double(floors[i][k]) + margin_db, settings.silence_dbfs);
  };
  // Another file's own voice, this much louder here: this file hears it leak.
  auto crosstalk = [&](size_t i, size_t k) {
    for (size_t j = 0; j < files.size(); ++j) {
      if (j != i && above(j, k, settings.onset_above_noise_db) &&
          LevelAt(files[j], k) > LevelAt(files[i], k) + settings.crosstalk_db) {
        return true;
      }
    }
    return false;
  };
  std::vector<std::vector<SpeechSpan>> out(files.size());
  const size_t max_extend = size_t(Frames(settings.max_extend_s));
  for (size_t i = 0; i < files.size(); ++i) {
    const size_t n = files[i].level_db.size();
    std::vector<Run> runs;
    for (size_t k = 0; k < n; ++k) {
      if (!above(i, k, settings.onset_above_noise_db) || crosstalk(i, k)) continue;
      if (!runs.empty() && runs.back().second == k) {
        ++runs.back().second;
      } else {
        runs.push_back({k, k + 1});
      }
    }
    runs = Joined(runs, size_t(Frames(settings.hangover_s)));
    runs = Joined(runs, size_t(Frames(settings.min_gap_s)));
    for (Run& run : runs) {
      const double quietest = *std::max_element(files[i].level_db.begin() + long(run.first),
                                                files[i].level_db.begin() + long(run.second)) -
                              settings.edge_below_peak_db;
      // A quiet tail heard in a silent room is not the voice's (as a noisy
      // room would hide it): each edge no quieter than that.
      while (run.second - run.first > 1 && files[i].level_db[run.first] < quietest) ++run.first;
      while (run.second - run.first > 1 && files[i].level_db[run.second - 1] < quietest) {
        --run.second;
      }
      auto extendable = [&](size_t k) {
        if (crosstalk(i, k)) return false;
        // Where noise is heard, a quiet syllable shows in the level's mean over
        // the frames around it before in any one of them.
        if (floors[i][k] > settings.silence_dbfs) {
          return Smoothed(files[i].level_db, k, size_t(Frames(settings.noisy_edge_window_s))) >=
                     double(floors[i][k]) + settings.extend_above_noise_db &&
                 files[i].level_db[k] >= quietest - settings.noisy_edge_slack_db;
        }
        return above(i, k, settings.extend_above_noise_db) && files[i].level_db[k] >= quietest;
      };
      for (size_t steps = 0; steps < max_extend && run.first > 0 && extendable(run.first - 1);
           ++steps) {
        --run.first;
      }
      for (size_t steps = 0; steps < max_extend && run.second < n && extendable(run.second);
           ++steps) {
        ++run.second;
      }
    }
    runs = Joined(runs, size_t(Frames(settings.min_gap_s)));
    for (const Run& run : runs) {
      if (run.second - run.first < size_t(Frames(settings.min_utterance_s))) continue;
      constexpr int64_t kMsPerFrame = 1000 / SpeechSettings::kFramesPerSecond;
      out[i].push_back({int64_t(run.first) * kMsPerFrame, int64_t(run.second) * kMsPerFrame});
    }
  }
  return out;
}

Result<SpeechSource> ParseSpeechArgument(const std::string& argument) {
  const size_t equals = argument.find('=');
  if (equals == std::string::npos || equals == 0 || equals + 1 == argument.size()) {
    return Status::Error("--speech: '" + argument +
                         "' is not NAME=FILE (a target's id, or self, and its recording)");
  }
  return SpeechSource{argument.substr(0, equals), argument.substr(equals + 1)};
}

Result<SpokenConversation> ConversationFromSpeech(const std::vector<SpeechSource>& sources,
                                                  const std::vector<SceneTarget>& targets,
                                                  const SpeechSettings& settings) {
  SpokenConversation spoken;
  std::vector<int> speaker_index;
  std::vector<AudioLevels> files;
  std::map<std::string, size_t> seen;
  for (const SpeechSource& source : sources) {
    int index = kCharacterSpeaks;
    if (source.speaker != "self") {
      const auto found = std::find_if(targets.begin(), targets.end(), [&](const SceneTarget& t) {
        return t.id == source.speaker && t.kind == TargetKind::kPerson;
      });
      if (found == targets.end()) {
        return Status::Error("--speech " + source.speaker + "=" + source.path + ": '" +
                             source.speaker + "' is not a person of the scene, nor self");
      }
      index = int(found - targets.begin());
    }
    if (!seen.emplace(source.speaker, files.size()).second) {
      return Status::Error("--speech " + source.speaker + "=" + source.path + ": '" +
                           source.speaker + "' has a recording already");
    }
    Result<AudioLevels> levels = ReadAudioLevels(source.path, settings);
    if (!levels.ok()) return levels.status();
    spoken.speakers.push_back(source.speaker);
    spoken.paths.push_back(source.path);
    spoken.hashes.push_back(levels.value().hash);
    files.push_back(std::move(levels).value());
    speaker_index.push_back(index);
  }
  const std::vector<std::vector<SpeechSpan>> spans = DetectSpeech(files, settings);
  struct Entry {
    int64_t t0_ms, t1_ms;
    size_t file;
  };
  std::vector<Entry> entries;
  for (size_t i = 0; i < spans.size(); ++i) {
    for (const SpeechSpan& span : spans[i]) entries.push_back({span.t0_ms, span.t1_ms, i});
  }
  std::stable_sort(entries.begin(), entries.end(), [](const Entry& a, const Entry& b) {
    return a.t0_ms != b.t0_ms ? a.t0_ms < b.t0_ms : a.file < b.file;
  });
  for (const Entry& entry : entries) {
    spoken.conversation.push_back(
        {speaker_index[entry.file], double(entry.t0_ms) / 1000.0, double(entry.t1_ms) / 1000.0});
  }
  return spoken;
}

std::string ConversationJson(const std::vector<Utterance>& conversation,
                             const std::vector<SceneTarget>& targets) {
  auto milliseconds = [](double t) {
    const auto ms = int64_t(std::llround(t * 1000.0));
    char text[40];
    std::snprintf(text, sizeof(text), "%s%lld.%03lld", ms < 0 ? "-" : "",
                  (long long)(std::llabs(ms) / 1000), (long long)(std::llabs(ms) % 1000));
    return std::string(text);
  };
  std::string out = "{\"conversation\": [";
  for (size_t i = 0; i < conversation.size(); ++i) {
    const Utterance& u = conversation[i];
    const std::string speaker =
        u.speaker == kCharacterSpeaks ? "self" : targets[size_t(u.speaker)].id;
    out += std::string(i ? ",\n" : "\n") + "  {\"speaker\": " + nlohmann::json(speaker).dump() +
           ", \"t0\": " + milliseconds(u.t0) + ", \"t1\": " + milliseconds(u.t1) + "}";
  }
  out += conversation.empty() ? "]}\n" : "\n]}\n";
  return out;
}

}  // namespace gazebake::io
