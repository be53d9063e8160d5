#include "gazebake/face_layout.h"

#include <cmath>
#include <string>

namespace gazebake {
namespace {
constexpr double kMaxOffsetMetres = 0.5;  // a face is not half a metre wide

bool IsFinite(const Vec3& v) {
  return std::isfinite(v.x()) && std::isfinite(v.y()) && std::isfinite(v.z());
}
}  // namespace

FaceLayout DefaultFaceLayout() {
  FaceLayout layout;
  layout.tracked_to_origin = Vec3::Zero();
  auto set = [&](Region region, double x, double y, double z) {
    layout.region_offsets[RegionIndex(region)] = Vec3(x, y, z);
  };
  set(Region::kPLE, -0.032, 0.0, 0.0);
  set(Region::kPRE, 0.032, 0.0, 0.0);
  set(Region::kPUP, 0.0, 0.06, 0.01);
  set(Region::kPN, 0.0, -0.04, -0.02);
  set(Region::kPM, 0.0, -0.075, 0.0);
  set(Region::kPDN, 0.0, -0.115, 0.01);
  set(Region::kPFL, -0.06, -0.04, 0.02);
  set(Region::kPFR, 0.06, -0.04, 0.02);
  return layout;
}

Status ValidateFaceLayout(const FaceLayout& layout) {
  if (!IsFinite(layout.tracked_to_origin)) {
    return Status::Error("tracked_to_origin: not a finite vector");
  }
  for (Region region : kAllRegions) {
    const Vec3& offset = layout.Offset(region);
    const std::string field = "regions." + std::string(RegionCode(region));
    if (!IsFinite(offset)) return Status::Error(field + ": not a finite vector");
    if (offset.norm() > kMaxOffsetMetres) {
      return Status::Error(field + ": more than 0.5 m from the face origin");
    }
  }
  return Status::Ok();
}

}  // namespace gazebake
