// libFuzzer target: the track reader, and the heat map and stats of what it accepts.
#include <cstddef>
#include <cstdint>
#include <string>

#include "gazebake_io/pictures.h"
#include "gazebake_io/track_io.h"
#include "gazebake_io/track_stats.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  const auto track = gazebake::io::ParseTrackJson(text, "fuzz.json");
  if (track.ok()) {
    (void)gazebake::io::AccumulateHeatmap(track.value());
    (void)gazebake::io::RegionShares(track.value(), gazebake::io::DefaultFaceRegions());
    const gazebake::io::TrackStats stats = gazebake::io::MeasureTrack(track.value());
    (void)gazebake::io::StatsText(stats, track.value(), "fuzz.json");
    (void)gazebake::io::StatsJson(stats, "fuzz.json");
  }
  return 0;
}
