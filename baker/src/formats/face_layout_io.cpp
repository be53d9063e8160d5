#include "gazebake_io/face_layout_io.h"

#include "gazebake_io/file_io.h"
#include "support/json_fields.h"

namespace gazebake::io {

Result<FaceLayout> ParseFaceLayoutJson(const std::string& text, const std::string& source) {
  Result<nlohmann::json> parsed = ParseJsonText(text, source);
  if (!parsed.ok()) return parsed.status();
  if (Status s = ExpectObject(parsed.value(), source, ""); !s.ok()) return s;
  const JsonObject root(parsed.value(), source, "");
  if (Status s = root.OnlyFields({"format", "version", "tracked_to_origin", "regions"}); !s.ok()) {
    return s;
  }
  std::string format;
  if (Status s = root.String("format", format, true); !s.ok()) return s;
  if (format != "gazebake-face-layout") {
    return root.Error("format", "expected \"gazebake-face-layout\"");
  }
  double version = 0;
  if (Status s = root.Number("version", version, true); !s.ok()) return s;
  if (version != 1) return root.Error("version", "this gazebake reads face layouts of version 1");
  // A calibration overrides all: every region must be given.
  FaceLayout layout;
  if (Status s = root.Vector3("tracked_to_origin", layout.tracked_to_origin, true); !s.ok()) {
    return s;
  }
  const nlohmann::json* regions = nullptr;
  if (Status s = root.Object("regions", regions, true); !s.ok()) return s;
  const JsonObject region_object(*regions, source, "regions");
  for (const auto& item : regions->items()) {
    if (!RegionFromCode(item.key())) return region_object.Error(item.key(), "unknown region code");
  }
  for (Region region : kAllRegions) {
    const std::string code(RegionCode(region));
    if (Status s = region_object.Vector3(code, layout.region_offsets[RegionIndex(region)], true);
        !s.ok()) {
      return s;
    }
  }
  if (Status s = ValidateFaceLayout(layout); !s.ok()) {
    return Status::Error(source + ": " + s.message());
  }
  return layout;
}

Result<FaceLayout> LoadFaceLayout(const std::string& path) {
  Result<std::string> text = ReadTextFile(path);
  if (!text.ok()) return text.status();
  return ParseFaceLayoutJson(text.value(), path);
}

}  // namespace gazebake::io
