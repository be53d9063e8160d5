// libFuzzer target: the face-region rectangles reader (heatmap, fit).
#include <cstddef>
#include <cstdint>
#include <string>

#include "gazebake_io/face_regions.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  (void)gazebake::io::ParseFaceRegionsJson(text, "fuzz.json");
  return 0;
}
