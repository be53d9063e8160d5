// libFuzzer target: the recordings' reader (libsndfile over bytes in memory:
// WAV, FLAC, OGG, ...) and the voice-activity detection over what it reads.
#include <cstddef>
#include <cstdint>
#include <string>

#include "gazebake_io/speech.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  const gazebake::io::SpeechSettings settings;
  auto levels = gazebake::io::ParseAudioLevels(bytes, "fuzz.wav", settings);
  if (levels.ok()) (void)gazebake::io::DetectSpeech({levels.value()}, settings);
  return 0;
}
