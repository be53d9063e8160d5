#pragma once
// The pieces of a track's text that TrackToJson and TrackStreamWriter share
// (docs/track-format.md), and the names the reader matches.
#include <string>
#include <vector>

#include "gazebake/scene.h"
#include "gazebake/track.h"
#include "gazebake_io/track_io.h"

namespace gazebake::io {

// Fixed decimals per kind of value.
constexpr int kTimeDecimals = 6;
constexpr int kAngleDecimals = 4;
constexpr int kBlinkDecimals = 4;
constexpr int kScaleDecimals = 6;
constexpr int kQuaternionDecimals = 7;
constexpr int kFaceDecimals = 5;  // 10 micrometres

// "up", "side", "down" ("none" for kNone).
const char* AversionName(Aversion aversion);

// One event's line (no trailing comma); `scene`: version 2's, whose target ids
// the events name; null for version 1.
void AppendEvent(std::string& out, const GazeEvent& event, const Scene* scene);

// The track's opening: format, provenance and settings, up to its events.
void AppendTrackOpening(std::string& out, const TrackHeader& header);

// One array of "frames": numbers at a precision, or quaternions, or integers.
struct FrameColumn {
  const char* name;
  const std::vector<double>* numbers = nullptr;
  int decimals = 0;
  const std::vector<Quat>* quaternions = nullptr;
  const std::vector<int>* integers = nullptr;
};

// The frames' arrays in the order they are written.
std::vector<FrameColumn> FrameColumns(const TrackFrames& frames);

// A column's values, comma-separated; after earlier values (`continued`) a comma first.
void AppendColumnValues(std::string& out, const FrameColumn& column, bool continued);
// `    "name": [` and `]` (with a comma unless `last`).
void AppendColumnStart(std::string& out, const FrameColumn& column);
void AppendColumnEnd(std::string& out, bool last);

}  // namespace gazebake::io
