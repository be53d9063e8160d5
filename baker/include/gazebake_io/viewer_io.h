#pragma once
// Viewer trajectories from files (docs/viewer-formats.md):
//  - CSV with the header t,px,py,pz,qx,qy,qz,qw
//  - JSON {"keyframes":[{"t":0,"position":[x,y,z],"rotation":[x,y,z,w]}]}
#include <string>

#include "gazebake/status.h"
#include "gazebake/trajectory.h"

namespace gazebake::io {

Result<RawTrajectory> ParseViewerCsv(const std::string& text, const std::string& source);
Result<RawTrajectory> ParseViewerJson(const std::string& text, const std::string& source);
// Fails unless the path ends in .csv or .json (any case).
Status CheckViewerExtension(const std::string& path);
// Picks the format by the extension of `path` (.csv, .json), parses and validates.
Result<RawTrajectory> ParseViewerText(const std::string& text, const std::string& path);
// Picks the format by extension (.csv, .json), parses and validates.
Result<RawTrajectory> ReadViewerFile(const std::string& path);

}  // namespace gazebake::io
