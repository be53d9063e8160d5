#include "gazebake_io/progress_line.h"

#include <cmath>
#include <cstdio>

namespace gazebake::io {
namespace {

std::string MinutesSeconds(double seconds) {
  const long long whole = std::llround(std::max(0.0, seconds));
  char text[32];
  if (whole >= 3600) {
    std::snprintf(text, sizeof text, "%lld:%02lld:%02lld", whole / 3600, whole / 60 % 60,
                  whole % 60);
  } else {
    std::snprintf(text, sizeof text, "%lld:%02lld", whole / 60, whole % 60);
  }
  return text;
}

}  // namespace

std::string ProgressLine(size_t done, size_t total, double elapsed_s) {
  constexpr size_t kWidth = 24;
  const size_t filled = total == 0 ? kWidth : kWidth * std::min(done, total) / total;
  std::string line = "[" + std::string(filled, '#') + std::string(kWidth - filled, ' ') + "] ";
  line += std::to_string(done) + "/" + std::to_string(total) + " variants";
  if (done == 0 || elapsed_s <= 0.0) return line;
  const double rate = double(done) / elapsed_s;
  char text[64];
  std::snprintf(text, sizeof text, "  %.*f/s", rate < 10.0 ? 2 : 1, rate);
  line += text;
  if (done >= total) return line + "  done in " + MinutesSeconds(elapsed_s);
  return line + "  ETA " + MinutesSeconds(double(total - done) / rate);
}

}  // namespace gazebake::io
