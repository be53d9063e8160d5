#pragma once
// Small helpers for the text formats: trimming a field, reading a decimal number.
#include <cstddef>
#include <string>
#include <string_view>

namespace gazebake::io {

// Without surrounding spaces, tabs and a trailing carriage return.
std::string_view TrimField(std::string_view field);
// The whole trimmed field as a decimal number (locale-independent; "nan" and
// "inf" are read as such, for the caller to reject with its own message).
bool ParseDecimal(std::string_view field, double& out);
// The longest line a line-based input may have (a trajectory or fixation row
// is under 200 bytes): longer lines are refused before they are split.
constexpr size_t kMaxLineBytes = size_t(1) << 16;
// The line of `text` that starts at `position` (without its '\n'), and
// `position` moved past it; false when `position` is at the end.
bool NextLine(std::string_view text, size_t& position, std::string_view& line);
// "SOURCE:N: the line is longer than 65536 bytes" for a line over kMaxLineBytes.
std::string LineTooLong(const std::string& where);

// ASCII lower case (file extensions, names).
std::string LowerAscii(std::string text);
// A setting as a message shows it: shortest %g form (0.05, 1e+09, nan).
std::string FormatSetting(double value);

}  // namespace gazebake::io
