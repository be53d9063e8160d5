// libFuzzer target: the scene file reader. Trajectory paths resolve against
// the bundled conversation example, so a mutated scene may read real files.
#include <cstddef>
#include <cstdint>
#include <string>

#include "gazebake_io/scene_io.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  (void)gazebake::io::ParseSceneJson(text, "fuzz.json",
                                     GAZEBAKE_SOURCE_DIR "/examples/conversation",
                                     gazebake::DefaultFaceLayout());
  return 0;
}
