#pragma once
// One escaping path for every text gazebake writes (docs/development.md,
// "Text in outputs"): names and ids from untrusted files reach JSON tracks,
// HTML pages and the terminal, and must come back out as the same text.
#include <string>
#include <string_view>

namespace gazebake::io {

// A JSON string literal, quotes included: '"' and '\' escaped, every control
// character (U+0000-U+001F, U+007F) and U+2028/U+2029 as \uXXXX (or \n, \t,
// ...). Bytes that are not UTF-8 are kept as they are (the callers' text is
// valid UTF-8: it comes from JSON, glTF or checked CSV cells).
std::string JsonQuoted(std::string_view text);

// JSON text made safe inside an HTML <script> element: '<', '>' and '&' (only
// ever inside strings in JSON) become \u003c, \u003e, \u0026, and U+2028/9
// \u2028/\u2029, so no sequence ("</script>", "<!--") changes the HTML
// parser's state. The JSON value is unchanged.
std::string ScriptSafeJson(std::string_view json);

// Text for HTML element content and attribute values: & < > " ' as entities.
std::string HtmlEscaped(std::string_view text);

// A message for a terminal: control characters (ESC, BEL, CR, ...) shown as
// \xNN, and bytes that are not UTF-8 as \xNN too; tabs and newlines kept.
std::string TerminalSafe(std::string_view text);

// Whether `text` is well-formed UTF-8 (no overlong forms, no surrogates).
bool IsUtf8(std::string_view text);

}  // namespace gazebake::io
