// libFuzzer target: the batch manifest reader (without the files it names).
#include <cstddef>
#include <cstdint>
#include <string>

#include "gazebake_io/batch_job.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  (void)gazebake::io::ParseManifestJson(text, "fuzz.json");
  return 0;
}
