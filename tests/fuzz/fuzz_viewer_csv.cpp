// libFuzzer target: the viewer CSV reader.
#include <cstddef>
#include <cstdint>
#include <string>

#include "gazebake_io/viewer_io.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  (void)gazebake::io::ParseViewerCsv(text, "fuzz.csv");
  return 0;
}
