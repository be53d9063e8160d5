#pragma once
// The batch's progress line on a terminal: count, rate and time left.
#include <cstddef>
#include <string>

namespace gazebake::io {

// "[#######                 ] 240/1000 variants  41.3/s  ETA 0:18", for
// `done` of `total` after `elapsed_s` seconds (no rate or ETA before the first
// variant, "done in M:SS" at the end).
std::string ProgressLine(size_t done, size_t total, double elapsed_s);

}  // namespace gazebake::io
