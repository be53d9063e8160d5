// libFuzzer target: a glTF/GLB scene read as the viewer (a node and its animation).
#include <cstddef>
#include <cstdint>
#include <string>

#include "gazebake_io/viewer_io.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  gazebake::io::ViewerSource source;
  source.path = "fuzz.gltf";
  source.node = "ViewerCamera";
  (void)gazebake::io::ParseGltfViewer(text, source);
  return 0;
}
