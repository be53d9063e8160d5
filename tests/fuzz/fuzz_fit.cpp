// libFuzzer target: the fit inputs: fixation CSV and raw samples (with I-DT), then the fit.
#include <cstddef>
#include <cstdint>
#include <string>

#include "gazebake_io/face_regions.h"
#include "gazebake_io/fit.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  gazebake::io::FitOptions options;
  options.smoothing = 1.0;
  options.bootstrap = 2;
  if (text.rfind("session,t,", 0) == 0) {
    const auto raw = gazebake::io::ParseGazeSampleCsv(text, "fuzz.csv");
    if (!raw.ok()) return 0;
    const auto detected = gazebake::io::DetectFixations(
        raw.value(), gazebake::io::DefaultFaceRegions(), gazebake::io::FixationDetection{});
    if (detected.ok()) (void)gazebake::io::FitModel(detected.value().sessions, options);
    return 0;
  }
  const auto sessions = gazebake::io::ParseFixationCsv(text, "fuzz.csv");
  if (sessions.ok()) (void)gazebake::io::FitModel(sessions.value(), options);
  return 0;
}
