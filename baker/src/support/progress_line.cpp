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
  // Appended piece by piece: GCC 12 -O3 warns falsely (-Wrestrict) on "[" + string.
  std::string line = "[";
  line.append(filled, '#').append(kWidth - filled, ' ').append("] ");
  line.append(std::to_string(done)).append("/").append(std::to_string(total)).append(" variants");
  if (done == 0 || elapsed_s <= 0.0) return line;
  const double rate = double(done) / elapsed_s;
  char text[64];
  std::snprintf(text, sizeof text, "  %.*f/s", rate < 10.0 ? 2 : 1, rate);
  line += text;
  if (done >= total) return line.append("  done in ").append(MinutesSeconds(elapsed_s));
  return line.append("  ETA ").append(MinutesSeconds(double(total - done) / rate));
}

}  // namespace gazebake::io
