// libFuzzer target: the face-layout file reader.
#include <cstddef>
#include <cstdint>
#include <string>

#include "gazebake_io/face_layout_io.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  (void)gazebake::io::ParseFaceLayoutJson(text, "fuzz.json");
  return 0;
}
