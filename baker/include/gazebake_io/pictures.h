#pragma once
// Pictures of a bake (docs/pictures.md): a preview of the motion over time and
// a heat map of where the gaze lands on the viewer's face (the paper's Fig. 8).
// Drawn with cairo (Debian's libcairo2), as SVG or PNG by the output's extension.
#include <array>
#include <string>
#include <vector>

#include "gazebake/status.h"
#include "gazebake_io/face_regions.h"
#include "gazebake_io/track_io.h"

namespace gazebake::io {

Status WritePreview(const LoadedTrack& track, const std::string& out_path);
// What WritePreview and WriteHeatmap read of a track: the angles, blink, gaze
// point and scene channels, no rotations, torso, lids or bones (for LoadTrack).
TrackKeep PictureTrackKeep();

// Time spent by the gaze on each cell of the face plane.
struct HeatmapGrid {
  double x0 = -0.12, y0 = -0.17;  // metres, the grid's lower-left corner
  double cell = 0.002;            // metres
  int width = 120, height = 150;
  std::vector<double> seconds;  // row-major from y0 up, width * height
  double total_seconds = 0.0;   // including gaze outside the grid
};

// A scene's track (version 2) counts only frames on a person's face, not
// averted: every person's, or with `target_id` that person's alone.
HeatmapGrid AccumulateHeatmap(const LoadedTrack& track, const std::string& target_id = "");
// The share of gaze time (of all the track's time) in each region's rectangle.
std::array<double, kRegionCount> RegionShares(const LoadedTrack& track, const FaceRegions& regions,
                                              const std::string& target_id = "");
// Fails unless `target_id` is empty or a person of the track's scene.
Status CheckHeatmapTarget(const LoadedTrack& track, const std::string& target_id);

Status WriteHeatmap(const LoadedTrack& track, const FaceRegions& regions,
                    const std::string& out_path, const std::string& target_id = "");
// The heat map's bytes, of the kind `name`'s extension says (.svg, .png).
Result<std::string> RenderHeatmap(const LoadedTrack& track, const FaceRegions& regions,
                                  const std::string& name, const std::string& target_id = "");

}  // namespace gazebake::io
