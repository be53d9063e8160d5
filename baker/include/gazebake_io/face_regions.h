#pragma once
// Region rectangles on the viewer's face plane: how the paper labels a gaze
// point or fixation by the region it falls in (MODEL.md §7, Fig. 2). Used by the
// heat map and by fitting from raw gaze samples (docs/fitting.md).
#include <array>
#include <optional>
#include <string>

#include "gazebake/regions.h"
#include "gazebake/status.h"

namespace gazebake::io {

// Face-plane coordinates: metres, +X the viewer's right, +Y up, origin between
// the viewer's eyes (the face layout's frame).
struct FaceRect {
  double x0 = 0, y0 = 0, x1 = 0, y1 = 0;  // x0 < x1, y0 < y1
  bool Contains(double x, double y) const { return x >= x0 && x < x1 && y >= y0 && y < y1; }
};

struct FaceRegions {
  FaceRect face;                               // the whole face
  std::array<FaceRect, kRegionCount> regions;  // in Region order
  std::optional<Region> RegionAt(double x, double y) const;
};

// Rectangles around the default face layout's region centres.
FaceRegions DefaultFaceRegions();
// The file format "gazebake-face-regions": {"format", "version": 1, "face": [x0,y0,x1,y1],
// "regions": {"PUP": [x0,y0,x1,y1], ...}}. Rectangles must lie in the face and not overlap.
Result<FaceRegions> ParseFaceRegionsJson(const std::string& text, const std::string& source);
Result<FaceRegions> LoadFaceRegions(const std::string& path);

}  // namespace gazebake::io
