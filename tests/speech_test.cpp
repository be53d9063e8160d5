// Who speaks when, from the recordings (baker/src/formats/speech.cpp), on
// dialogues the tests make themselves: voices by espeak-ng, noise by sox,
// mixed here with known gains and placed at known times; compared with an
// independent detector (WebRTC's VAD, npm @echogarden/fvad-wasm).
#include <gtest/gtest.h>
#include <sndfile.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "gazebake_io/speech.h"
#include "test_support.h"

namespace gazebake {
namespace {

using io::SpeechSpan;
using testing::RunShell;
using testing::TempDir;

// Mono samples at a rate.
struct Audio {
  int rate = 0;
  std::vector<float> samples;
};

Audio ReadWav(const std::string& path) {
  SF_INFO info{};
  SNDFILE* file = sf_open(path.c_str(), SFM_READ, &info);
  EXPECT_NE(file, nullptr) << path << ": " << sf_strerror(nullptr);
  Audio audio;
  if (file == nullptr) return audio;
  audio.rate = info.samplerate;
  std::vector<float> all(size_t(info.frames) * size_t(info.channels));
  sf_readf_float(file, all.data(), info.frames);
  sf_close(file);
  for (sf_count_t i = 0; i < info.frames; ++i) {
    double sum = 0.0;
    for (int c = 0; c < info.channels; ++c)
      sum += all[size_t(i) * size_t(info.channels) + size_t(c)];
    audio.samples.push_back(float(sum / info.channels));
  }
  return audio;
}

void WriteWav(const std::string& path, const Audio& audio,
              int format = SF_FORMAT_WAV | SF_FORMAT_PCM_16) {
  SF_INFO info{};
  info.samplerate = audio.rate;
  info.channels = 1;
  info.format = format;
  SNDFILE* file = sf_open(path.c_str(), SFM_WRITE, &info);
  ASSERT_NE(file, nullptr) << path << ": " << sf_strerror(nullptr);
  sf_command(file, SFC_SET_CLIPPING, nullptr, SF_TRUE);
  sf_writef_float(file, audio.samples.data(), sf_count_t(audio.samples.size()));
  sf_close(file);
}

double Rms(const std::vector<float>& x, size_t from, size_t to) {
  double sum = 0.0;
  for (size_t i = from; i < to; ++i) sum += double(x[i]) * x[i];
  return std::sqrt(sum / double(std::max<size_t>(1, to - from)));
}

// Where a clean clip's voice is: its first and last 10 ms frame within 30 dB
// of its loudest frame (the truth the detector is measured against; the
// quieter breath and release of espeak-ng's voices, 30 to 40 dB down, is
// under the noise at 20 dB SNR already).
std::pair<double, double> VoicedSpan(const Audio& clip) {
  const size_t frame = size_t(clip.rate / 100);
  std::vector<double> level;
  for (size_t at = 0; at + frame <= clip.samples.size(); at += frame) {
    level.push_back(20.0 * std::log10(Rms(clip.samples, at, at + frame) + 1e-9));
  }
  const double loudest = *std::max_element(level.begin(), level.end());
  size_t first = 0, last = level.size() - 1;
  while (level[first] < loudest - 30.0) ++first;
  while (level[last] < loudest - 30.0) --last;
  return {double(first) / 100.0, double(last + 1) / 100.0};
}

struct Line {
  int speaker;
  double at_s;  // where the clip is placed
  const char* text;
};

// A three-person dialogue of 16 lines, with one overlap (lines 6 and 7).
const std::vector<Line> kDialogue = {
    {0, 0.8, "Good morning, I brought the plans for the new garden."},
    {1, 4.6, "Wonderful. Let us look at them together after lunch."},
    {2, 8.9, "Did anyone remember to water the tomatoes yesterday?"},
    {0, 12.7, "I did, in the evening, when it was cooler."},
    {1, 16.0, "Then they should be fine until the weekend."},
    {2, 19.6, "I am not so sure. The soil looked very dry this morning."},
    {0, 23.9, "We could put down some straw to keep the water in."},
    {1, 25.4, "Straw attracts mice, though."},
    {2, 29.5, "Mice are the least of our worries right now."},
    {0, 33.0, "Fine. What about the fence on the north side?"},
    {1, 36.7, "It needs two new posts and a coat of paint."},
    {2, 40.4, "I can pick up the paint on my way home."},
    {0, 43.6, "Thank you. Green, like the shed, please."},
    {1, 47.2, "Of course. Anything else we should buy?"},
    {2, 50.8, "Seeds for the autumn beds, and maybe a new hose."},
    {0, 54.6, "Let us make a list and share it tonight."},
};
constexpr const char* kVoices[] = {"en", "en+f2", "en-us+m3"};
constexpr double kDialogueS = 60.0;

struct Truth {
  double t0, t1;
};

// The dialogue's clips, made once: each line's voice at 22.05 kHz and where
// its voice is.
class Dialogue {
 public:
  static Dialogue& Get() {
    static Dialogue dialogue;
    return dialogue;
  }
  const TempDir& dir() const { return dir_; }
  std::vector<Audio> clips;
  std::vector<Truth> truth;  // per line, in the dialogue's time
  int rate = 0;
  std::string error;

  // Per speaker, its own voice alone over the whole dialogue.
  std::vector<std::vector<float>> Voices() const {
    std::vector<std::vector<float>> voice(3, std::vector<float>(size_t(kDialogueS * rate)));
    for (size_t i = 0; i < kDialogue.size(); ++i) {
      const size_t at = size_t(kDialogue[i].at_s * rate);
      for (size_t k = 0; k < clips[i].samples.size() && at + k < voice[0].size(); ++k) {
        voice[size_t(kDialogue[i].speaker)][at + k] += clips[i].samples[k];
      }
    }
    return voice;
  }

 private:
  Dialogue() {
    for (size_t i = 0; i < kDialogue.size(); ++i) {
      const std::string path = dir_.Path("line" + std::to_string(i) + ".wav");
      const auto made = RunShell(std::string("espeak-ng -v ") + kVoices[kDialogue[i].speaker] +
                                 " -w '" + path + "' '" + kDialogue[i].text + "'");
      if (made.exit_code != 0) {
        error = "espeak-ng failed: " + made.out;
        return;
      }
      clips.push_back(ReadWav(path));
      rate = clips.back().rate;
      const auto [t0, t1] = VoicedSpan(clips.back());
      truth.push_back({kDialogue[i].at_s + t0, kDialogue[i].at_s + t1});
    }
  }
  TempDir dir_;
};

enum class Noise { kNone, kWhite, kPink };

struct Condition {
  const char* name;
  Noise noise;
  double snr_db;        // speech to noise, per file
  double crosstalk_db;  // the other voices in each file
  const char* sox_out;  // sox's output format after the mix ("": 22.05 kHz mono as made)
  // The share of onsets and offsets within 60 ms it must reach: the goal of
  // 0.95 where it is met; below it, what is measured now (a regression bound;
  // docs/speech.md says what is missing).
  double min_share;
};

// Writes each speaker's file for `condition` into the dialogue's folder.
std::vector<std::string> MakeFiles(const Condition& condition) {
  const Dialogue& d = Dialogue::Get();
  const std::vector<std::vector<float>> voices = d.Voices();
  std::vector<std::string> paths;
  for (size_t s = 0; s < 3; ++s) {
    Audio file{d.rate, voices[s]};
    if (std::isfinite(condition.crosstalk_db)) {
      const double gain = std::pow(10.0, condition.crosstalk_db / 20.0);
      for (size_t o = 0; o < 3; ++o) {
        if (o == s) continue;
        for (size_t k = 0; k < file.samples.size(); ++k)
          file.samples[k] += float(gain * voices[o][k]);
      }
    }
    const std::string base = d.dir().Path(std::string(condition.name) + "_" + std::to_string(s));
    if (condition.noise != Noise::kNone) {
      // The speaker's speech level over its own lines.
      double sum = 0.0;
      size_t count = 0;
      for (size_t i = 0; i < kDialogue.size(); ++i) {
        if (size_t(kDialogue[i].speaker) != s) continue;
        for (size_t k = size_t(d.truth[i].t0 * d.rate); k < size_t(d.truth[i].t1 * d.rate); ++k) {
          sum += double(voices[s][k]) * voices[s][k];
          ++count;
        }
      }
      const double speech_rms = std::sqrt(sum / double(count));
      const std::string noise_path = base + "_noise.wav";
      RunShell("sox -R -n -r " + std::to_string(d.rate) + " -b 16 -c 1 '" + noise_path +
               "' synth " + std::to_string(kDialogueS) +
               (condition.noise == Noise::kWhite ? " whitenoise" : " pinknoise") + " vol 0.3");
      const Audio noise = ReadWav(noise_path);
      const double noise_rms = Rms(noise.samples, 0, noise.samples.size());
      const double gain = speech_rms / std::pow(10.0, condition.snr_db / 20.0) / noise_rms;
      for (size_t k = 0; k < file.samples.size() && k < noise.samples.size(); ++k) {
        file.samples[k] += float(gain * noise.samples[k]);
      }
    }
    const std::string mixed = base + "_mix.wav";
    WriteWav(mixed, file);
    std::string path = mixed;
    if (*condition.sox_out != '\0') {
      path = base + ".wav";
      RunShell("sox '" + mixed + "' " + condition.sox_out + " '" + path + "'");
    }
    paths.push_back(path);
  }
  return paths;
}

struct Measured {
  size_t edges = 0, within = 0;
  size_t crosstalk = 0;  // detected utterances with no line of that speaker under them
  std::string report;
};

Measured Measure(const std::vector<std::vector<SpeechSpan>>& detected) {
  const Dialogue& d = Dialogue::Get();
  Measured m;
  for (size_t s = 0; s < 3; ++s) {
    for (const SpeechSpan& span : detected[s]) {
      const double t0 = double(span.t0_ms) / 1000.0, t1 = double(span.t1_ms) / 1000.0;
      bool owned = false;
      for (size_t i = 0; i < kDialogue.size(); ++i) {
        owned |= size_t(kDialogue[i].speaker) == s && t0 < d.truth[i].t1 && d.truth[i].t0 < t1;
      }
      if (!owned) {
        ++m.crosstalk;
        m.report += "  speaker " + std::to_string(s) + ": an utterance at " + std::to_string(t0) +
                    "-" + std::to_string(t1) + " s that is not theirs\n";
      }
    }
    for (size_t i = 0; i < kDialogue.size(); ++i) {
      if (size_t(kDialogue[i].speaker) != s) continue;
      // The detected utterances under the line: the first's start and the
      // last's end (a line may hold pauses long enough to part it).
      const SpeechSpan* first = nullptr;
      const SpeechSpan* last = nullptr;
      for (const SpeechSpan& span : detected[s]) {
        if (double(span.t1_ms) / 1000.0 <= d.truth[i].t0 ||
            double(span.t0_ms) / 1000.0 >= d.truth[i].t1) {
          continue;
        }
        if (first == nullptr) first = &span;
        last = &span;
      }
      m.edges += 2;
      if (first == nullptr) {
        m.report += "  line " + std::to_string(i) + ": not detected\n";
        continue;
      }
      const double onset = double(first->t0_ms) / 1000.0 - d.truth[i].t0;
      const double offset = double(last->t1_ms) / 1000.0 - d.truth[i].t1;
      m.within += std::fabs(onset) <= 0.060;
      m.within += std::fabs(offset) <= 0.060;
      char line[160];
      std::snprintf(line, sizeof(line),
                    "  line %2zu (speaker %zu): onset %+.3f s, offset %+.3f s\n", i, s, onset,
                    offset);
      m.report += line;
    }
  }
  return m;
}

std::vector<std::vector<SpeechSpan>> Detect(const std::vector<std::string>& paths) {
  std::vector<io::AudioLevels> files;
  for (const std::string& path : paths) {
    auto levels = io::ReadAudioLevels(path, io::SpeechSettings{});
    EXPECT_TRUE(levels.ok()) << levels.status().message();
    if (!levels.ok()) return {};
    files.push_back(std::move(levels).value());
  }
  return io::DetectSpeech(files, io::SpeechSettings{});
}

class SpeechConditions : public ::testing::TestWithParam<Condition> {};

// Every condition the issue names: clean with crosstalk at -20 dB, white and
// pink noise at 20 and 10 dB SNR (crosstalk too), a 44.1 kHz stereo file and
// an 8 kHz mono one.
TEST_P(SpeechConditions, OnsetsAndOffsetsWithin60MsAndNoCrosstalk) {
  ASSERT_TRUE(Dialogue::Get().error.empty()) << Dialogue::Get().error;
  const Condition& condition = GetParam();
  const Measured m = Measure(Detect(MakeFiles(condition)));
  const double share = double(m.within) / double(m.edges);
  std::printf("%s: %zu of %zu onsets and offsets within 60 ms (%.3f); %zu crosstalk utterances\n%s",
              condition.name, m.within, m.edges, share, m.crosstalk, m.report.c_str());
  EXPECT_GE(share, condition.min_share) << m.report;
  EXPECT_EQ(m.crosstalk, 0u) << m.report;
}

INSTANTIATE_TEST_SUITE_P(
    Dialogues, SpeechConditions,
    ::testing::Values(Condition{"clean", Noise::kNone, 0.0, -20.0, "", 0.95},
                      Condition{"white20", Noise::kWhite, 20.0, -20.0, "", 0.95},
                      Condition{"white10", Noise::kWhite, 10.0, -20.0, "", 0.70},
                      Condition{"pink20", Noise::kPink, 20.0, -20.0, "", 0.95},
                      Condition{"pink10", Noise::kPink, 10.0, -20.0, "", 0.80},
                      Condition{"stereo44k", Noise::kWhite, 20.0, -20.0, "-r 44100 -c 2", 0.95},
                      Condition{"mono8k", Noise::kPink, 20.0, -20.0, "-r 8000 -c 1", 0.93}),
    [](const ::testing::TestParamInfo<Condition>& param) { return std::string(param.param.name); });

// WebRTC's VAD (npm @echogarden/fvad-wasm 0.2.0, pinned by
// tests/speech/package-lock.json), an independent detector, on each
// speaker's own voice alone: the 10 ms frames inside our utterances and those
// it calls speech agree on at least 90% of the frames.
TEST(Speech, FramesAgreeWithWebRtcVadOnCleanFiles) {
  ASSERT_TRUE(Dialogue::Get().error.empty()) << Dialogue::Get().error;
  const std::string script = testing::SourcePath("tests/speech/fvad_frames.mjs");
  ASSERT_TRUE(std::filesystem::exists(
      testing::SourcePath("tests/speech/node_modules/@echogarden/fvad-wasm")))
      << "run tools/install-deps.sh --test (npm @echogarden/fvad-wasm)";
  const std::vector<std::string> paths = MakeFiles(
      Condition{"alone", Noise::kNone, 0.0, -std::numeric_limits<double>::infinity(), "", 0.0});
  const std::vector<std::vector<SpeechSpan>> detected = Detect(paths);
  ASSERT_EQ(detected.size(), 3u);
  size_t agree = 0, frames = 0;
  for (size_t s = 0; s < 3; ++s) {
    const std::string at16k = paths[s] + ".16k.wav";
    ASSERT_EQ(RunShell("sox '" + paths[s] + "' -r 16000 -b 16 -c 1 '" + at16k + "'").exit_code, 0);
    const auto webrtc = RunShell("node '" + script + "' '" + at16k + "' 2");
    ASSERT_EQ(webrtc.exit_code, 0) << webrtc.out;
    const std::string decisions = webrtc.out.substr(0, webrtc.out.find('\n'));
    size_t file_agree = 0;
    for (size_t k = 0; k < decisions.size(); ++k) {
      bool ours = false;
      for (const SpeechSpan& span : detected[s]) {
        ours |= span.t0_ms <= int64_t(k) * 10 && int64_t(k) * 10 < span.t1_ms;
      }
      file_agree += ours == (decisions[k] == '1');
    }
    std::printf("speaker %zu: %zu of %zu frames agree (%.3f)\n", s, file_agree, decisions.size(),
                double(file_agree) / double(decisions.size()));
    agree += file_agree;
    frames += decisions.size();
  }
  EXPECT_GE(double(agree) / double(frames), 0.90);
}

// The dialogue's clean files as self, ann and ben, in a scene of two still
// listeners; the scene without a conversation, as `gazebake speech` checks
// names against.
struct SpokenScene {
  std::vector<std::string> recordings;  // NAME=FILE
  std::string scene;
};

SpokenScene MakeSpokenScene(const TempDir& dir) {
  const std::vector<std::string> files =
      MakeFiles(Condition{"scene", Noise::kNone, 0.0, -20.0, "", 0.0});
  SpokenScene spoken;
  const char* names[] = {"self", "ann", "ben"};
  for (size_t i = 0; i < 3; ++i)
    spoken.recordings.push_back(names[i] + std::string("=") + files[i]);
  spoken.scene = dir.Path("scene.json");
  dir.Write("scene.json", R"({"format": "gazebake-scene", "version": 1, "targets": [
      {"id": "ann", "kind": "person", "position": [0.4, 1.6, 1.2]},
      {"id": "ben", "kind": "person", "position": [-0.4, 1.6, 1.2]}]})");
  return spoken;
}

std::vector<std::string> With(std::vector<std::string> args, const std::vector<std::string>& more) {
  args.insert(args.end(), more.begin(), more.end());
  return args;
}

// The track's text without its "speech" block (the recordings' hashes).
std::string WithoutSpeech(const std::string& track) {
  const size_t start = track.find("  \"speech\": [\n");
  if (start == std::string::npos) return track;
  const size_t end = track.find("  ],\n", start);
  return track.substr(0, start) + track.substr(end + 5);
}

// `gazebake speech` prints the timeline as a scene's conversation; baking
// the scene with those entries gives the bytes of baking it with --speech
// (the track says, besides, which recordings it came from).
TEST(SpeechCli, ABakeFromTheRecordingsEqualsTheBakeFromThePrintedTimeline) {
  ASSERT_TRUE(Dialogue::Get().error.empty()) << Dialogue::Get().error;
  TempDir dir;
  const SpokenScene spoken = MakeSpokenScene(dir);
  const auto printed =
      testing::RunCli(With({"speech", "--scene", spoken.scene}, spoken.recordings));
  ASSERT_EQ(printed.exit_code, 0) << printed.err;
  ASSERT_EQ(printed.out.rfind("{\"conversation\": [", 0), 0u) << printed.out;
  EXPECT_NE(printed.err.find("(ann): 5 utterances"), std::string::npos) << printed.err;
  // The printed entries, pasted into the scene.
  std::string scene = testing::ReadFile(spoken.scene);
  scene = scene.substr(0, scene.rfind('}')) + ", " +
          printed.out.substr(1, printed.out.rfind('}') - 1) + "}";
  dir.Write("pasted.json", scene);
  for (const std::string out : {"track.json", "take.vrma"}) {
    const auto from_speech = testing::RunCli(
        With({"bake", "--scene", spoken.scene, "--duration", "60", "--out", dir.Path("a_" + out)},
             With({"--speech", spoken.recordings[0], "--speech", spoken.recordings[1]},
                  {"--speech", spoken.recordings[2]})));
    ASSERT_EQ(from_speech.exit_code, 0) << from_speech.err;
    const auto from_timeline = testing::RunCli({"bake", "--scene", dir.Path("pasted.json"),
                                                "--duration", "60", "--out", dir.Path("b_" + out)});
    ASSERT_EQ(from_timeline.exit_code, 0) << from_timeline.err;
    const std::string a = testing::ReadFile(dir.Path("a_" + out));
    const std::string b = testing::ReadFile(dir.Path("b_" + out));
    if (out == "track.json") {
      EXPECT_NE(a.find("\"speech\": [\n    {\"speaker\": \"self\", \"hash\": "), std::string::npos);
      EXPECT_EQ(b.find("\"speech\""), std::string::npos);
      EXPECT_TRUE(WithoutSpeech(a) == b) << out << " differs beyond the speech block";
    } else {
      EXPECT_TRUE(a == b) << out << " differs";
    }
  }
}

// A batch records each recording's hash; rerun refuses once one is edited.
TEST(SpeechCli, RerunNoticesAnEditedRecording) {
  ASSERT_TRUE(Dialogue::Get().error.empty()) << Dialogue::Get().error;
  TempDir dir;
  const SpokenScene spoken = MakeSpokenScene(dir);
  const auto batch = testing::RunCli(
      {"batch", "--scene", spoken.scene, "--speech", spoken.recordings[0], "--speech",
       spoken.recordings[1], "--speech", spoken.recordings[2], "--duration", "20", "--seeds", "1-2",
       "--out", dir.Path("take_{seed}.json"), "--manifest", dir.Path("m.json")});
  ASSERT_EQ(batch.exit_code, 0) << batch.err;
  const std::string manifest = testing::ReadFile(dir.Path("m.json"));
  EXPECT_NE(manifest.find("\"speech\""), std::string::npos) << manifest;
  const auto same =
      testing::RunCli({"rerun", dir.Path("m.json"), "--out", dir.Path("again_{seed}.json")});
  ASSERT_EQ(same.exit_code, 0) << same.err;
  EXPECT_EQ(testing::ReadFile(dir.Path("again_1.json")),
            testing::ReadFile(dir.Path("take_1.json")));
  // Ann's recording edited: one sample changed.
  const std::string ann = spoken.recordings[1].substr(4);
  std::string bytes = testing::ReadFile(ann);
  bytes[bytes.size() / 2] ^= 0x01;
  dir.Write("edited.tmp", bytes);
  std::filesystem::rename(dir.Path("edited.tmp"), ann);
  const auto edited =
      testing::RunCli({"rerun", dir.Path("m.json"), "--out", dir.Path("third_{seed}.json")});
  EXPECT_EQ(edited.exit_code, 2);
  EXPECT_NE(edited.err.find("has changed"), std::string::npos) << edited.err;
  EXPECT_FALSE(std::filesystem::exists(dir.Path("third_1.json")));
}

// A WAV header of 44 bytes: PCM, `channels`, `rate`, 16-bit, a data chunk
// that claims `data_bytes`.
std::string WavHeader(int channels, uint32_t rate, uint32_t data_bytes) {
  std::string h = "RIFF";
  auto u32 = [&](uint32_t v) {
    for (int i = 0; i < 4; ++i) h += char((v >> (8 * i)) & 0xff);
  };
  auto u16 = [&](uint16_t v) { h += char(v & 0xff), h += char(v >> 8); };
  u32(36 + data_bytes);
  h += "WAVEfmt ";
  u32(16), u16(1), u16(uint16_t(channels)), u32(rate), u32(rate * 2 * uint32_t(channels));
  u16(uint16_t(2 * channels)), u16(16);
  h += "data";
  u32(data_bytes);
  return h;
}

std::string Samples16(size_t count, int16_t (*value)(size_t)) {
  std::string out;
  for (size_t i = 0; i < count; ++i) {
    const int16_t v = value(i);
    out += char(v & 0xff), out += char((v >> 8) & 0xff);
  }
  return out;
}

struct HostileRecording {
  const char* name;
  std::string bytes;
  const char* says;  // in the one error line
};

// Each bad recording: one clear line naming the file, exit status 2, and a
// bake that would use it writes nothing. Silence is not an error: an empty
// timeline, said.
TEST(SpeechCli, BadRecordingsAreOneClearErrorAndWriteNothing) {
  TempDir dir;
  dir.Write("scene.json", R"({"format": "gazebake-scene", "version": 1, "targets": [
      {"id": "ann", "kind": "person", "position": [0.4, 1.6, 1.2]}]})");
  const std::vector<HostileRecording> cases = {
      {"text.wav", "speaker,t0,t1\nann,1,2\n", "not audio that libsndfile reads"},
      {"empty.wav", "", "the file is empty"},
      {"gigabytes.wav",
       WavHeader(1, 16000, 0xfffffff0u) + Samples16(1600, [](size_t) { return int16_t(100); }),
       "truncated"},
      {"one_hertz.wav", WavHeader(1, 1, 200) + Samples16(100, [](size_t) { return int16_t(0); }),
       "a sample rate of 1 Hz"},
      {"square.wav",
       WavHeader(1, 16000, 32000) +
           Samples16(16000, [](size_t i) { return int16_t((i / 40) % 2 ? 32767 : -32768); }),
       "clipped"},
  };
  for (const HostileRecording& c : cases) {
    dir.Write(c.name, c.bytes);
    const auto speech = testing::RunCli({"speech", std::string("ann=") + dir.Path(c.name)});
    EXPECT_EQ(speech.exit_code, 2) << c.name << ": " << speech.out;
    EXPECT_NE(speech.err.find(c.says), std::string::npos) << c.name << ": " << speech.err;
    EXPECT_NE(speech.err.find(dir.Path(c.name)), std::string::npos) << speech.err;
    EXPECT_EQ(std::count(speech.err.begin(), speech.err.end(), '\n'), 1) << speech.err;
    const auto bake = testing::RunCli({"bake", "--scene", dir.Path("scene.json"), "--speech",
                                       std::string("ann=") + dir.Path(c.name), "--duration", "5",
                                       "--out", dir.Path("out.json")});
    EXPECT_EQ(bake.exit_code, 2) << c.name;
    EXPECT_NE(bake.err.find(c.says), std::string::npos) << c.name << ": " << bake.err;
    EXPECT_FALSE(std::filesystem::exists(dir.Path("out.json"))) << c.name;
    std::filesystem::remove(dir.Path("out.json"));
  }
  dir.Write("silence.wav",
            WavHeader(1, 16000, 64000) + Samples16(32000, [](size_t) { return int16_t(0); }));
  const auto silence = testing::RunCli({"speech", "ann=" + dir.Path("silence.wav")});
  EXPECT_EQ(silence.exit_code, 0) << silence.err;
  EXPECT_EQ(silence.out, "{\"conversation\": []}\n");
  EXPECT_NE(silence.err.find("no speech found: an empty timeline"), std::string::npos)
      << silence.err;
  // Names: NAME=FILE, a person of the scene, once each.
  for (const auto& [args, says] : std::vector<std::pair<std::vector<std::string>, std::string>>{
           {{"speech", "ann"}, "is not NAME=FILE"},
           {{"speech", "--scene", dir.Path("scene.json"), "bob=" + dir.Path("silence.wav")},
            "'bob' is not a person of the scene"},
           {{"speech", "ann=" + dir.Path("silence.wav"), "ann=" + dir.Path("silence.wav")},
            "'ann' has a recording already"}}) {
    const auto run = testing::RunCli(args);
    EXPECT_EQ(run.exit_code, 2) << says;
    EXPECT_NE(run.err.find(says), std::string::npos) << run.err;
  }
}

}  // namespace
}  // namespace gazebake
