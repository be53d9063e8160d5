// libFuzzer target: the model file reader (and writing back what it accepts).
#include <cstddef>
#include <cstdint>
#include <string>

#include "gazebake_io/model_io.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  const auto model = gazebake::io::ParseModelJson(text, "fuzz.json");
  if (model.ok()) (void)gazebake::io::ModelToJson(model.value());
  return 0;
}
