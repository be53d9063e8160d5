#pragma once
// The bounds on the work one bake may ask for. Inputs beyond them are refused
// with a message before any work starts (docs/development.md, "Limits").
#include <cstddef>

namespace gazebake {

// The longest bake: one day of trajectory time.
inline constexpr double kMaxBakeDurationS = 86400.0;
// The most output frames in one bake (10 hours at 60 fps is 2.16 million).
inline constexpr size_t kMaxBakeFrames = 4'000'000;
// Viewer and character coordinates beyond this many metres from the origin are
// refused: a trajectory 10 km away is a unit or file mistake, not a scene.
inline constexpr double kMaxCoordinateM = 10000.0;
// The closest the viewer's tracked head may come to the character's eyes.
inline constexpr double kMinViewerDistanceM = 0.15;
// Times in any input are within ±this many seconds (about 11.6 days).
inline constexpr double kMaxAbsoluteTimeS = 1.0e6;

}  // namespace gazebake
