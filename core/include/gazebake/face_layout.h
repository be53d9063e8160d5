#pragma once
// Where the eight regions are on the viewer's face (MODEL.md §2).
#include <array>

#include "gazebake/gaze_math.h"
#include "gazebake/regions.h"
#include "gazebake/status.h"

namespace gazebake {

// Offsets in the viewer's head frame: origin between the viewer's eyes, +X the
// viewer's right, +Y up, the viewer looking along -Z, metres.
struct FaceLayout {
  // From the tracked head pose (the HMD) to the layout origin, in the head frame.
  Vec3 tracked_to_origin = Vec3::Zero();
  std::array<Vec3, kRegionCount> region_offsets{};

  const Vec3& Offset(Region region) const { return region_offsets[RegionIndex(region)]; }
};

// Adult anthropometry, the defaults of MODEL.md §2.
FaceLayout DefaultFaceLayout();
// Field names in messages are those of the face-layout file format.
Status ValidateFaceLayout(const FaceLayout& layout);

}  // namespace gazebake
