// libFuzzer target: the gazebake-head file reader.
#include <cstddef>
#include <cstdint>
#include <string>

#include "gazebake_io/character_head_io.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  (void)gazebake::io::ParseHeadFileJson(text, "fuzz.json");
  return 0;
}
