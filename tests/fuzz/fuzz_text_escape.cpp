// libFuzzer target: the escaping every text output goes through
// (support/text_escape.cpp). Any UTF-8 text written as a JSON string reads
// back identical; JSON made script-safe parses to the same value and holds no
// '<', '>' or '&'; a terminal message holds no control byte but tab and newline.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <string>

#include "gazebake_io/text_escape.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  const std::string terminal = gazebake::io::TerminalSafe(text);
  for (char c : terminal) {
    const auto byte = static_cast<unsigned char>(c);
    if ((byte < 0x20 && c != '\n' && c != '\t') || byte == 0x7F) std::abort();
  }
  if (!gazebake::io::IsUtf8(terminal)) std::abort();
  if (!gazebake::io::IsUtf8(text)) return 0;
  const std::string quoted = gazebake::io::JsonQuoted(text);
  const nlohmann::json parsed = nlohmann::json::parse(quoted);  // throws (and fails) if invalid
  if (parsed.get<std::string>() != text) std::abort();
  const nlohmann::json object = {{"name", text}, {"names", {text, text + "</script>"}}};
  const std::string safe = gazebake::io::ScriptSafeJson(object.dump());
  if (safe.find_first_of("<>&") != std::string::npos) std::abort();
  if (nlohmann::json::parse(safe) != object) std::abort();
  return 0;
}
