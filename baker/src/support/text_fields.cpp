#include "gazebake_io/text_fields.h"

#include <cctype>
#include <charconv>
#include <cstdio>
#include <string>

namespace gazebake::io {

std::string_view TrimField(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r'))
    s.remove_suffix(1);
  return s;
}

bool ParseDecimal(std::string_view text, double& out) {
  text = TrimField(text);
  // One sign at most: from_chars takes no '+', so it is dropped first, and
  // what follows must not be a sign again ("+-1" is not -1).
  if (!text.empty() && text.front() == '+') {
    text.remove_prefix(1);
    if (!text.empty() && (text.front() == '-' || text.front() == '+')) return false;
  }
  if (text.empty()) return false;
  const auto result = std::from_chars(text.data(), text.data() + text.size(), out);
  return result.ec == std::errc() && result.ptr == text.data() + text.size();
}

bool NextLine(std::string_view text, size_t& position, std::string_view& line) {
  if (position >= text.size()) return false;
  size_t end = text.find('\n', position);
  if (end == std::string_view::npos) end = text.size();
  line = text.substr(position, end - position);
  position = end + 1;
  return true;
}

std::string LineTooLong(const std::string& where) {
  return where + ": the line is longer than " + std::to_string(kMaxLineBytes) + " bytes";
}

std::string FormatSetting(double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%g", value);
  return text;
}

std::string LowerAscii(std::string text) {
  for (char& c : text) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return text;
}

}  // namespace gazebake::io
