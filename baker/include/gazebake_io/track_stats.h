#pragma once
// `gazebake stats`: a bake measured as an eye-movement scientist would, with
// the reference each figure is compared with (docs/stats.md). Pure analysis
// of a loaded track; nothing here reads or writes files.
#include <optional>
#include <string>
#include <vector>

#include "gazebake_io/track_io.h"

namespace gazebake::io {

struct StatsMeasure {
  std::string key;              // stable name for scripts (--json)
  std::string label;            // for people, with its unit
  std::optional<double> value;  // empty: not measurable from this track (see note)
  size_t count = 0;             // how many events or samples it comes from
  std::string reference;        // the human reference and its source
  std::string note;             // why a value is missing, or how it was measured
};

struct TrackStats {
  std::vector<StatsMeasure> measures;
};

// The gaze in the body's frame at frame i: the head's rotation applied to the
// cyclopean eye direction (both from the track's angles).
Vec3 GazeInBody(const TrackFrames& frames, size_t i);

TrackStats MeasureTrack(const LoadedTrack& track);

// A table for a terminal, and the same as JSON (fixed key order).
std::string StatsText(const TrackStats& stats, const LoadedTrack& track, const std::string& path);
std::string StatsJson(const TrackStats& stats, const std::string& path);

}  // namespace gazebake::io
