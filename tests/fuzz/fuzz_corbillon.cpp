// libFuzzer target: the Corbillon et al. headset trace reader.
#include <cstddef>
#include <cstdint>
#include <string>

#include "gazebake_io/viewer_io.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  (void)gazebake::io::ParseCorbillonTrace(text, "fuzz.txt", gazebake::Vec3(0.0, 1.65, 1.2));
  return 0;
}
