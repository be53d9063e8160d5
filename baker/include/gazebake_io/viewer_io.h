#pragma once
// Viewer trajectories from files (docs/viewer-formats.md):
//  - CSV with the header t,px,py,pz,qx,qy,qz,qw
//  - JSON {"keyframes":[{"t":0,"position":[x,y,z],"rotation":[x,y,z,w]}]}
//  - headset recordings and glTF nodes (ViewerSource)
#include <string>

#include "gazebake/status.h"
#include "gazebake/trajectory.h"
#include "gazebake_io/outside_uris.h"

namespace gazebake::io {

// How a CSV or JSON viewer file's numbers are meant.
enum class ViewerConvention {
  kGazebake,  // right-handed, +Y up, the viewer looking along its -Z
  kUnity,     // Unity's left-handed frame: +Y up, +Z forward; mirrored in Z on reading
};

// Where the viewer comes from. The format follows the file's extension:
// .csv, .json (keyframes), .txt (a Corbillon et al. headset recording),
// .glb/.gltf (a node of a glTF scene, e.g. an animated camera).
struct ViewerSource {
  std::string path;
  ViewerConvention convention = ViewerConvention::kGazebake;  // .csv and .json
  Vec3 position = Vec3(0.0, 1.65, 1.2);  // .txt: orientation-only recordings stand here
  std::string node;                      // .glb/.gltf: the node that is the viewer's head
  int node_index = -1;                   // .glb/.gltf: the node by index instead (>= 0)
  std::string animation;                 // .glb/.gltf: default the first moving the node
  double sample_rate_hz = 60.0;          // .glb/.gltf: how often the node is sampled
  OutsideUris outside_uris = OutsideUris::kRefused;  // .gltf: buffers outside its folder
};

Result<RawTrajectory> ParseViewerCsv(const std::string& text, const std::string& source);
Result<RawTrajectory> ParseViewerJson(const std::string& text, const std::string& source);
// A Corbillon et al. (MMSys'18) navigation trace: `timestamp viewpoint w x y z` or the
// equivalent `timestamp viewpoint yaw pitch roll` (docs/viewer-formats.md).
Result<RawTrajectory> ParseCorbillonTrace(const std::string& text, const std::string& source,
                                          const Vec3& position);
// The world pose of a glTF node over one of the file's animations.
Result<RawTrajectory> ParseGltfViewer(const std::string& bytes, const ViewerSource& source);

// Fails unless the path's extension is a viewer format and the options fit it.
Status CheckViewerSource(const ViewerSource& source);
// Parses the file's bytes as the source says, converts and validates.
Result<RawTrajectory> ParseViewerBytes(const std::string& bytes, const ViewerSource& source);
Result<RawTrajectory> ReadViewer(const ViewerSource& source);
// The same with the FNV-1a hash of the file's bytes (a track's viewer_hash).
// The line-based formats (.csv, .txt) are read line by line from the file,
// never holding its text.
struct HashedViewer {
  RawTrajectory raw;
  std::string hash;
};
Result<HashedViewer> ReadHashedViewer(const ViewerSource& source);
inline Result<RawTrajectory> ReadViewerFile(const std::string& path) {
  ViewerSource source;
  source.path = path;
  return ReadViewer(source);
}

}  // namespace gazebake::io
