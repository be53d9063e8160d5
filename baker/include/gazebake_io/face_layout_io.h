#pragma once
// The face-layout file "gazebake-face-layout" (docs/face-layout.md): a viewer's
// calibration of where the eight regions are relative to the tracked head.
#include <string>

#include "gazebake/face_layout.h"
#include "gazebake/status.h"

namespace gazebake::io {

Result<FaceLayout> ParseFaceLayoutJson(const std::string& text, const std::string& source);
Result<FaceLayout> LoadFaceLayout(const std::string& path);

}  // namespace gazebake::io
