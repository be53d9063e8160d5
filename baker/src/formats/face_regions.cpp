#include "gazebake_io/face_regions.h"

#include <cmath>

#include "gazebake_io/file_io.h"
#include "support/json_fields.h"

namespace gazebake::io {

std::optional<Region> FaceRegions::RegionAt(double x, double y) const {
  for (Region region : kAllRegions) {
    if (regions[size_t(RegionIndex(region))].Contains(x, y)) return region;
  }
  return std::nullopt;
}

FaceRegions DefaultFaceRegions() {
  FaceRegions r;
  r.face = {-0.1, -0.16, 0.1, 0.12};
  auto set = [&](Region region, double x0, double y0, double x1, double y1) {
    r.regions[size_t(RegionIndex(region))] = {x0, y0, x1, y1};
  };
  set(Region::kPUP, -0.06, 0.025, 0.06, 0.09);
  set(Region::kPLE, -0.055, -0.02, -0.012, 0.025);
  set(Region::kPRE, 0.012, -0.02, 0.055, 0.025);
  set(Region::kPN, -0.02, -0.055, 0.02, -0.02);
  set(Region::kPFL, -0.08, -0.075, -0.02, -0.02);
  set(Region::kPFR, 0.02, -0.075, 0.08, -0.02);
  set(Region::kPM, -0.02, -0.095, 0.02, -0.055);
  set(Region::kPDN, -0.03, -0.135, 0.03, -0.095);
  return r;
}

namespace {

Result<FaceRect> ParseRect(const nlohmann::json& value, const std::string& where) {
  if (!value.is_array() || value.size() != 4) {
    return Status::Error(where + ": expected [x0, y0, x1, y1]");
  }
  std::array<double, 4> v{};
  for (size_t i = 0; i < 4; ++i) {
    if (!value[i].is_number() || !std::isfinite(value[i].get<double>())) {
      return Status::Error(where + ": expected 4 finite numbers");
    }
    v[i] = value[i].get<double>();
  }
  if (!(v[0] < v[2]) || !(v[1] < v[3])) return Status::Error(where + ": needs x0 < x1 and y0 < y1");
  return FaceRect{v[0], v[1], v[2], v[3]};
}

}  // namespace

Result<FaceRegions> ParseFaceRegionsJson(const std::string& text, const std::string& source) {
  Result<nlohmann::json> parsed = ParseJsonText(text, source);
  if (!parsed.ok()) return parsed.status();
  if (Status s = ExpectObject(parsed.value(), source, ""); !s.ok()) return s;
  const JsonObject root(parsed.value(), source, "");
  if (Status s = root.OnlyFields({"format", "version", "face", "regions"}); !s.ok()) return s;
  std::string format;
  if (Status s = root.String("format", format, true); !s.ok()) return s;
  if (format != "gazebake-face-regions")
    return root.Error("format", "expected \"gazebake-face-regions\"");
  double version = 0;
  if (Status s = root.Number("version", version, true); !s.ok()) return s;
  if (version != 1) return root.Error("version", "this gazebake reads face regions of version 1");
  FaceRegions result;
  if (!root.Has("face")) return root.Error("face", "missing");
  Result<FaceRect> face = ParseRect(parsed.value()["face"], source + ": face");
  if (!face.ok()) return face.status();
  result.face = face.value();
  const nlohmann::json* regions = nullptr;
  if (Status s = root.Object("regions", regions, true); !s.ok()) return s;
  for (const auto& item : regions->items()) {
    if (!RegionFromCode(item.key())) {
      return Status::Error(source + ": regions." + item.key() + ": unknown region code");
    }
  }
  for (Region region : kAllRegions) {
    const std::string code(RegionCode(region));
    const std::string where = source + ": regions." + code;
    if (!regions->contains(code)) return Status::Error(where + ": missing");
    Result<FaceRect> rect = ParseRect((*regions)[code], where);
    if (!rect.ok()) return rect.status();
    const FaceRect& r = rect.value();
    const FaceRect& f = result.face;
    if (r.x0 < f.x0 || r.x1 > f.x1 || r.y0 < f.y0 || r.y1 > f.y1) {
      return Status::Error(where + ": leaves the face");
    }
    result.regions[size_t(RegionIndex(region))] = r;
  }
  for (int a = 0; a < kRegionCount; ++a) {
    for (int b = a + 1; b < kRegionCount; ++b) {
      const FaceRect& p = result.regions[size_t(a)];
      const FaceRect& q = result.regions[size_t(b)];
      if (p.x0 < q.x1 && q.x0 < p.x1 && p.y0 < q.y1 && q.y0 < p.y1) {
        return Status::Error(source + ": regions." +
                             std::string(RegionCode(kAllRegions[size_t(a)])) + " and regions." +
                             std::string(RegionCode(kAllRegions[size_t(b)])) + " overlap");
      }
    }
  }
  return result;
}

Result<FaceRegions> LoadFaceRegions(const std::string& path) {
  Result<std::string> text = ReadTextFile(path);
  if (!text.ok()) return text.status();
  return ParseFaceRegionsJson(text.value(), path);
}

}  // namespace gazebake::io
