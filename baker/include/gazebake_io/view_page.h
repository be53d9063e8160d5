#pragma once
// `gazebake view`: one self-contained HTML page that plays a bake in the
// browser (three.js built in, no network, works from file://): the character
// or a stand-in head, the viewer on its path, gaze rays, a timeline with
// play/pause/scrub and speed, an event strip and the heat map
// (docs/pictures.md).
#include <string>

#include "gazebake/status.h"
#include "gazebake_io/viewer_io.h"

namespace gazebake::io {

struct ViewOptions {
  std::string input_path;  // a track (.json) or a baked character (.glb, .vrm, .gltf)
  std::string out_path;    // .html
  // A baked character's track (the same bake's .json): the events, the heat map.
  std::string track_path;
  std::string animation = "gaze";  // a baked character's gaze animation
  std::string rig_path;            // a baked character's rig file (default: detect)
  // The viewer, to show it on its path (optional).
  std::string viewer_path;
  ViewerSource viewer;
  // Or the bake's scene: every target on its path, the gaze rays to the one
  // looked at (when the track says; docs/scene-format.md).
  std::string scene_path;
  std::string face_layout_path;  // empty: the default layout
  // The baked character, the viewer and a scene's glTF trajectories.
  OutsideUris outside_uris = OutsideUris::kRefused;
};

// The page's bytes. Errors name the file and field.
Result<std::string> RenderViewPage(const ViewOptions& options);
// Renders and writes the page atomically.
Status RunViewJob(const ViewOptions& options);

}  // namespace gazebake::io
