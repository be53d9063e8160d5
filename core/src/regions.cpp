#include "gazebake/regions.h"

namespace gazebake {
namespace {
constexpr std::array<std::string_view, kRegionCount> kCodes = {"PUP", "PLE", "PRE", "PFL",
                                                               "PFR", "PN",  "PM",  "PDN"};
constexpr std::array<std::string_view, kRegionCount> kDescriptions = {
    "forehead",           "left eye", "right eye", "left side of face",
    "right side of face", "nose tip", "mouth",     "chin"};
}  // namespace

std::string_view RegionCode(Region region) { return kCodes[RegionIndex(region)]; }
std::string_view RegionDescription(Region region) { return kDescriptions[RegionIndex(region)]; }

std::optional<Region> RegionFromCode(std::string_view code) {
  for (Region region : kAllRegions) {
    if (RegionCode(region) == code) return region;
  }
  return std::nullopt;
}

}  // namespace gazebake
