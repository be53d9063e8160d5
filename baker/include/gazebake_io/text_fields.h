#pragma once
// Small helpers for the text formats: trimming a field, reading a decimal number.
#include <string>
#include <string_view>

namespace gazebake::io {

// Without surrounding spaces, tabs and a trailing carriage return.
std::string_view TrimField(std::string_view field);
// The whole trimmed field as a decimal number (locale-independent; "nan" and
// "inf" are read as such, for the caller to reject with its own message).
bool ParseDecimal(std::string_view field, double& out);
// ASCII lower case (file extensions, names).
std::string LowerAscii(std::string text);
// A setting as a message shows it: shortest %g form (0.05, 1e+09, nan).
std::string FormatSetting(double value);

}  // namespace gazebake::io
