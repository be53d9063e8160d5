#pragma once
// The eight regions of the viewer's face (MODEL.md §2), with the paper's codes.
#include <array>
#include <optional>
#include <string_view>

namespace gazebake {

// The order is the paper's matrix order: PUP PLE PRE PFL PFR PN PM PDN.
enum class Region : int { kPUP = 0, kPLE, kPRE, kPFL, kPFR, kPN, kPM, kPDN };
inline constexpr int kRegionCount = 8;

inline constexpr std::array<Region, kRegionCount> kAllRegions = {
    Region::kPUP, Region::kPLE, Region::kPRE, Region::kPFL,
    Region::kPFR, Region::kPN,  Region::kPM,  Region::kPDN};

constexpr int RegionIndex(Region region) { return static_cast<int>(region); }
std::string_view RegionCode(Region region);
std::string_view RegionDescription(Region region);
std::optional<Region> RegionFromCode(std::string_view code);

}  // namespace gazebake
