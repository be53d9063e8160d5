#pragma once
// Who speaks when, from the dialogue's recordings (docs/speech.md): each
// speaker's file read with libsndfile (WAV, FLAC, OGG and what else it reads;
// any rate from 8 kHz, any depth and channel count, mixed to mono), its level
// per 10 ms frame, and voice-activity detection across the files into the
// scene's conversation.
#include <cstdint>
#include <string>
#include <vector>

#include "gazebake/scene.h"
#include "gazebake/status.h"

namespace gazebake::io {

// Every parameter of the detection, named and stated (docs/speech.md).
struct SpeechSettings {
  // Frames of 10 ms: utterances start and end on them.
  static constexpr int kFramesPerSecond = 100;
  // Levels are of the band where speech is loudest against room noise and
  // hiss: rumble, hum and DC below, hiss above, taken out first.
  double high_pass_hz = 250.0;
  double low_pass_hz = 3500.0;  // at most 0.45 of the sample rate
  // The noise floor at a frame: this quantile of the frame levels within
  // noise_window_s around it (speech pauses between words reach the floor).
  double noise_quantile = 0.05;
  double noise_window_s = 30.0;
  double onset_above_noise_db = 12.0;  // a frame this far above the floor starts speech
  double extend_above_noise_db = 3.0;  // an utterance extends over frames this far above
  double max_extend_s = 0.15;          // and by at most this much either side
  // and over frames at most this far under the loudest of its run: a voice's
  // own edges, not the breath and room after it.
  double edge_below_peak_db = 30.0;
  // Where the floor is noise (above silence_dbfs), the extension decides on
  // the mean power of the frames within noisy_edge_window_s either side,
  // over frames down to noisy_edge_slack_db under that bound: a quiet
  // syllable in noise shows in the mean before it does in one frame.
  double noisy_edge_window_s = 0.02;
  double noisy_edge_slack_db = 10.0;
  double silence_dbfs = -70.0;  // nothing quieter is speech, whatever the floor
  // Another file this much louder at a frame: this file hears that voice
  // leaking into its microphone (crosstalk), not its own speaker.
  double crosstalk_db = 10.0;
  double hangover_s = 0.08;      // dips shorter than this do not end an utterance
  double min_gap_s = 0.3;        // utterances closer than this are merged
  double min_utterance_s = 0.2;  // shorter ones (clicks, breaths) are dropped
};

// One recording: its level per frame (dBFS of the high-passed mono mix).
struct AudioLevels {
  std::string source;  // the file, as given
  std::string hash;    // FNV-1a 64 of the file's bytes
  int sample_rate = 0;
  int channels = 0;
  int64_t samples = 0;  // per channel
  std::vector<float> level_db;
};

// Limits: 8,000 to 384,000 Hz, 1 to 64 channels, at most kMaxAudioSeconds.
constexpr double kMaxAudioSeconds = 4.0 * 3600.0;

// Reads `bytes` (a whole audio file) named `source` in messages: a clear
// error for what is not audio, empty, truncated (its header claims more than
// it holds), at a rate outside the limits, or clipped (a square wave, not a
// voice: a tenth or more of its samples at full scale).
Result<AudioLevels> ParseAudioLevels(const std::string& bytes, const std::string& source,
                                     const SpeechSettings& settings);
Result<AudioLevels> ReadAudioLevels(const std::string& path, const SpeechSettings& settings);

// A span of speech in milliseconds from the recordings' start.
struct SpeechSpan {
  int64_t t0_ms = 0;
  int64_t t1_ms = 0;
};

// Per file, its speaker's utterances: the files are the recordings of one
// dialogue, each a speaker's microphone, starting together.
std::vector<std::vector<SpeechSpan>> DetectSpeech(const std::vector<AudioLevels>& files,
                                                  const SpeechSettings& settings);

// One speaker's recording: the target id (or "self", the character) and the file.
struct SpeechSource {
  std::string speaker;
  std::string path;
};

// "NAME=FILE" as the command line gives it.
Result<SpeechSource> ParseSpeechArgument(const std::string& argument);

// The conversation the recordings give, ordered by start (then by the order
// of `sources`): utterances of each speaker, times in seconds of whole
// milliseconds, with speaker indices of `targets` (kCharacterSpeaks for
// "self"); a speaker that is not a person of them is an error. Also each
// file's hash, in order.
struct SpokenConversation {
  std::vector<Utterance> conversation;
  std::vector<std::string> speakers;  // as given, in `sources` order
  std::vector<std::string> paths;
  std::vector<std::string> hashes;
};
Result<SpokenConversation> ConversationFromSpeech(const std::vector<SpeechSource>& sources,
                                                  const std::vector<SceneTarget>& targets,
                                                  const SpeechSettings& settings);

// The conversation as the scene file's "conversation" entries (JSON), which
// a scene file given back to the baker reads as the same utterances.
std::string ConversationJson(const std::vector<Utterance>& conversation,
                             const std::vector<SceneTarget>& targets);

}  // namespace gazebake::io
