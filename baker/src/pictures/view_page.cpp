#include "gazebake_io/view_page.h"

#include <cmath>
#include <nlohmann/json.hpp>

#include "gazebake/character.h"
#include "gazebake/face_layout.h"
#include "gazebake/limits.h"
#include "gazebake/regions.h"
#include "gazebake/trajectory.h"
#include "gazebake_io/bake_job.h"
#include "gazebake_io/face_layout_io.h"
#include "gazebake_io/file_io.h"
#include "gazebake_io/pictures.h"
#include "gazebake_io/rig.h"
#include "gazebake_io/scene_io.h"
#include "gazebake_io/text_escape.h"
#include "gazebake_io/text_fields.h"
#include "gazebake_io/track_io.h"
#include "gltf/character_support.h"
#include "gltf/glb_container.h"

namespace gazebake::io {

extern const unsigned char kPreviewBundle[];
extern const std::size_t kPreviewBundleSize;

namespace {

using nlohmann::ordered_json;

ordered_json Vec3Json(const Vec3& v) { return {v.x(), v.y(), v.z()}; }
ordered_json QuatJson(const Quat& q) { return {q.x(), q.y(), q.z(), q.w()}; }

ordered_json QuaternionsJson(const std::vector<Quat>& rotations) {
  ordered_json flat = ordered_json::array();
  for (const Quat& q : rotations) {
    for (double c : {q.x(), q.y(), q.z(), q.w()}) flat.push_back(c);
  }
  return flat;
}

ordered_json EventsJson(const GazeTrack& track) {
  ordered_json events = ordered_json::array();
  for (const GazeEvent& event : track.events) {
    ordered_json item = {{"type", EventTypeName(event.type)}, {"t0", event.t0}, {"t1", event.t1}};
    if (event.region) item["region"] = std::string(RegionCode(*event.region));
    events.push_back(item);
  }
  return events;
}

// The baked character's animation: its provenance gives the bake's time span.
Result<ordered_json> GazeProvenance(const GltfCharacter& character, const std::string& name) {
  const auto animations = character.json.find("animations");
  if (animations != character.json.end() && animations->is_array()) {
    for (const ordered_json& animation : *animations) {
      if (animation.value("name", std::string()) != name) continue;
      if (!animation.contains("extras") || !animation["extras"].is_object() ||
          !animation["extras"].contains("gazebake") ||
          !animation["extras"]["gazebake"].is_object()) {
        return Status::Error(character.path + ": animation '" + name +
                             "' has no extras.gazebake: not a gazebake bake");
      }
      const ordered_json& provenance = animation["extras"]["gazebake"];
      for (const char* key : {"start_s", "duration_s", "fps"}) {
        if (!provenance.contains(key) || !provenance[key].is_number() ||
            !std::isfinite(provenance[key].get<double>())) {
          return Status::Error(character.path + ": animation '" + name + "': extras.gazebake." +
                               key + ": expected a number");
        }
      }
      if (!(provenance["duration_s"].get<double>() > 0.0) ||
          !(provenance["fps"].get<double>() > 0.0)) {
        return Status::Error(character.path + ": animation '" + name +
                             "': extras.gazebake: duration and fps must be positive");
      }
      // The page samples duration × fps frames: the bake's own limits, checked
      // before anything is allocated.
      const double start_s = provenance["start_s"].get<double>();
      const double duration_s = provenance["duration_s"].get<double>();
      const double fps = provenance["fps"].get<double>();
      const std::string field = character.path + ": animation '" + name + "': extras.gazebake.";
      if (std::abs(start_s) > kMaxAbsoluteTimeS) {
        return Status::Error(field + "start_s: " + FormatSetting(start_s) +
                             " is outside [-1e6, 1e6] s");
      }
      if (duration_s > kMaxBakeDurationS) {
        return Status::Error(field + "duration_s: " + FormatSetting(duration_s) +
                             " is outside (0, 86400] s");
      }
      if (fps < 1.0 || fps > 1000.0) {
        return Status::Error(field + "fps: " + FormatSetting(fps) + " is outside [1, 1000]");
      }
      if (duration_s * fps + 1.0 > double(kMaxBakeFrames)) {
        return Status::Error(field + "duration_s: " + FormatSetting(duration_s) + " s at " +
                             FormatSetting(fps) + " fps is more than " +
                             std::to_string(kMaxBakeFrames) + " frames");
      }
      return provenance;
    }
  }
  return Status::Error(character.path + ": no animation named '" + name +
                       "' (bake one, or name it with --animation)");
}

constexpr const char* kPageStyle = R"css(
body { margin: 0; font: 14px system-ui, sans-serif; color: #222; background: #fafafa; }
header { padding: 8px 12px; font-weight: 600; }
main { display: flex; gap: 12px; padding: 0 12px; }
#stage { flex: 3; min-width: 0; }
#view { width: 100%; height: 62vh; display: block; background: #f4f4f4; border: 1px solid #ddd; }
#controls { display: flex; gap: 8px; align-items: center; margin: 6px 0; }
#time { flex: 1; }
#strip-box { position: relative; }
#strip { width: 100%; height: 48px; display: block; border: 1px solid #ddd; cursor: pointer; }
#cursor { position: absolute; top: 0; bottom: 0; width: 2px; background: #000; pointer-events: none; }
#legend span { margin-right: 10px; white-space: nowrap; }
#legend i { display: inline-block; width: 10px; height: 10px; margin-right: 4px; }
aside { flex: 1; min-width: 220px; }
aside img { width: 100%; border: 1px solid #ddd; background: #fff; }
)css";

constexpr const char* kPageBody = R"html(
<main>
  <div id="stage">
    <canvas id="view"></canvas>
    <div id="controls">
      <button id="play">Play</button>
      <input id="time" type="range">
      <span id="time-label"></span>
      <select id="speed">
        <option value="0.25">0.25x</option><option value="0.5">0.5x</option>
        <option value="1" selected>1x</option><option value="2">2x</option>
      </select>
    </div>
    <div id="strip-box"><canvas id="strip" width="1200" height="48"></canvas><div id="cursor"></div></div>
    <div id="legend"></div>
  </div>
  <aside><img id="heatmap" alt="where the gaze lands on the viewer's face"></aside>
</main>
)html";

}  // namespace

namespace {

// The checks that need no file read: kinds, flags that contradict, the output.
Status ValidateView(const ViewOptions& options) {
  if (OutputExtension(options.out_path) != ".html") {
    return Status::Error(options.out_path + ": the page must be .html");
  }
  const std::string kind = OutputExtension(options.input_path);
  const bool is_track = kind == ".json";
  if (!is_track && kind != ".glb" && kind != ".vrm" && kind != ".gltf") {
    return Status::Error(options.input_path +
                         ": view a track (.json) or a baked character (.glb, .vrm, .gltf)");
  }
  if (is_track && !options.track_path.empty()) {
    return Status::Error("--track: the input is a track already");
  }
  const std::vector<std::string> inputs = {options.input_path, options.track_path,
                                           options.rig_path,   options.viewer_path,
                                           options.scene_path, options.face_layout_path};
  if (!options.viewer_path.empty() && !options.scene_path.empty()) {
    return Status::Error("--viewer and --scene both give what the character looks at: give one");
  }
  if (Status s = CheckOutputIsNotAnInput(options.out_path, inputs); !s.ok()) return s;
  return CheckOutputPath(options.out_path);
}

// The span the page plays, and the head it draws the gaze from.
struct Playback {
  double start_s = 0.0;
  double duration_s = 0.0;
  double fps = 30.0;
  CharacterHead head = DefaultCharacterHead();
};

// A track played on a stand-in head: its rotations and blink.
Status TrackPlayback(const LoadedTrack& track, const std::string& track_path, ordered_json& data,
                     Playback& playback) {
  const TrackFrames& frames = track.track.frames;
  if (frames.size() < 2) return Status::Error(track_path + ": the track has fewer than two frames");
  if (frames.head_rotation.empty() || frames.left_eye_rotation.empty() ||
      frames.right_eye_rotation.empty()) {
    return Status::Error(track_path +
                         ": frames: the preview needs left_eye_rotation, right_eye_rotation and "
                         "head_rotation");
  }
  playback.start_s = track.header.start_s;
  playback.duration_s = track.header.duration_s;
  playback.fps = track.header.fps;
  data["frames"] = {{"t", frames.t},
                    {"head_rotation", QuaternionsJson(frames.head_rotation)},
                    {"left_eye_rotation", QuaternionsJson(frames.left_eye_rotation)},
                    {"right_eye_rotation", QuaternionsJson(frames.right_eye_rotation)},
                    {"blink", frames.blink}};
  data["character"] = nullptr;
  return Status::Ok();
}

// A baked character (GLB) played by the page itself: the file, its rig's eyes.
Status CharacterPlayback(const ViewOptions& options, ordered_json& data, Playback& playback) {
  Result<GltfCharacter> loaded = LoadGltfCharacter(options.input_path, options.outside_uris);
  if (!loaded.ok()) return loaded.status();
  const GltfCharacter& character = loaded.value();
  Result<ordered_json> provenance = GazeProvenance(character, options.animation);
  if (!provenance.ok()) return provenance.status();
  playback.start_s = provenance.value()["start_s"].get<double>();
  playback.duration_s = provenance.value()["duration_s"].get<double>();
  playback.fps = provenance.value()["fps"].get<double>();
  Rig rig;
  if (!options.rig_path.empty()) {
    Result<RigDetection> from_file = LoadRig(options.rig_path, character);
    if (!from_file.ok()) return from_file.status();
    rig = from_file.value().rig;
  } else {
    const RigDetection detection = DetectRig(character);
    if (!detection.problems.empty()) return Status::Error(detection.problems.front());
    if (!detection.missing.empty()) {
      return Status::Error(options.input_path + ": found no " + detection.missing.front() +
                           "; give the rig file the bake used with --rig");
    }
    rig = detection.rig;
  }
  // The page draws the gaze from the eye nodes as the file plays.
  if (rig.left_eye.node < 0 || rig.right_eye.node < 0) {
    return Status::Error(options.input_path + ": " +
                         (rig.head_carries_gaze ? "has no eyes (its head carries the gaze)"
                                                : "has no eye nodes (blend-shape eyes)") +
                         ": the page draws the gaze from eye nodes; view the bake's track "
                         "instead (gazebake view TRACK.json --viewer FILE)");
  }
  playback.head = CharacterHeadFromRig(character, rig);
  // The page loads the file as a GLB; a .gltf's buffers would need its folder.
  if (!character.is_glb) {
    return Status::Error(options.input_path +
                         ": view a .glb or .vrm (bake to one, or convert: gazebake bake "
                         "writes any container)");
  }
  Result<std::string> bytes = ReadTextFile(options.input_path);
  if (!bytes.ok()) return bytes.status();
  data["character"] = {{"glb_base64", Base64(bytes.value())},
                       {"animation", options.animation},
                       {"left_eye_node", rig.left_eye.node},
                       {"right_eye_node", rig.right_eye.node},
                       {"body_forward", Vec3Json(rig.body_forward)}};
  return Status::Ok();
}

// A trajectory sampled at the frames, for the page.
ordered_json SampledTrajectory(const RawTrajectory& raw, const Playback& playback) {
  const ViewerTrajectory viewer(raw);
  const size_t count =
      static_cast<size_t>(std::floor(playback.duration_s * playback.fps + 1e-9)) + 1;
  ordered_json times = ordered_json::array();
  ordered_json positions = ordered_json::array();
  std::vector<Quat> rotations;
  for (size_t i = 0; i < count; ++i) {
    const double t = playback.start_s + double(i) / playback.fps;
    const ViewerPose pose = viewer.Sample(t);
    times.push_back(t);
    for (double c : {pose.position.x(), pose.position.y(), pose.position.z()}) {
      positions.push_back(c);
    }
    rotations.push_back(pose.rotation);
  }
  return ordered_json{
      {"t", times}, {"position", positions}, {"rotation", QuaternionsJson(rotations)}};
}

// The viewer, or a scene's targets (its first the viewer), on their paths.
Status TargetsJson(const ViewOptions& options, const FaceLayout& layout, const Playback& playback,
                   ordered_json& data) {
  data["viewer"] = nullptr;
  data["others"] = ordered_json::array();
  if (!options.viewer_path.empty()) {
    ViewerSource source = options.viewer;
    source.outside_uris = options.outside_uris;
    source.path = options.viewer_path;
    Result<RawTrajectory> raw = ReadViewer(source);
    if (!raw.ok()) return raw.status();
    data["viewer"] = SampledTrajectory(raw.value(), playback);
  }
  if (!options.scene_path.empty()) {
    Result<LoadedScene> scene = LoadScene(options.scene_path, layout, options.outside_uris);
    if (!scene.ok()) return scene.status();
    const LoadedScene& loaded = scene.value();
    data["viewer"] = SampledTrajectory(loaded.trajectories.front(), playback);
    for (size_t i = 1; i < loaded.trajectories.size(); ++i) {
      ordered_json other = SampledTrajectory(loaded.trajectories[i], playback);
      other["id"] = loaded.scene.targets[i].id;
      other["kind"] = loaded.scene.targets[i].kind == TargetKind::kPerson ? "person" : "object";
      data["others"].push_back(other);
    }
  }
  return Status::Ok();
}

// The page: its style, body and script, the data embedded so that no text in
// it can end the script.
std::string PageHtml(const ordered_json& data) {
  std::string page = "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n";
  page += "<title>" + HtmlEscaped(data["title"].get<std::string>()) + "</title>\n";
  page += "<style>";
  page += kPageStyle;
  page += "</style>\n</head>\n<body>\n<header id=\"title\"></header>";
  page += kPageBody;
  page += "<script>window.GAZEBAKE_DATA = ";
  page += ScriptSafeJson(data.dump());
  page += ";</script>\n<script>\n";
  page.append(reinterpret_cast<const char*>(kPreviewBundle), kPreviewBundleSize);
  page += "\n</script>\n</body>\n</html>\n";
  return page;
}

}  // namespace

// Validate, then read each input once into the page's data (its keys in the
// order the page has always had them), then the page.
Result<std::string> RenderViewPage(const ViewOptions& options) {
  if (Status s = ValidateView(options); !s.ok()) return s;
  const bool is_track = OutputExtension(options.input_path) == ".json";
  ordered_json data;
  data["title"] = "gazebake: " + std::filesystem::path(options.input_path).filename().string();
  std::optional<LoadedTrack> track;
  const std::string track_path = is_track ? options.input_path : options.track_path;
  if (!track_path.empty()) {
    // The page plays the rotations and blink beside the pictures' heatmap.
    TrackKeep keep = PictureTrackKeep();
    keep.rotations = true;
    Result<LoadedTrack> loaded = LoadTrack(track_path, keep);
    if (!loaded.ok()) return loaded.status();
    track = std::move(loaded).value();
  }
  Playback playback;
  if (Status s = is_track ? TrackPlayback(*track, track_path, data, playback)
                          : CharacterPlayback(options, data, playback);
      !s.ok()) {
    return s;
  }
  data["start_s"] = playback.start_s;
  data["duration_s"] = playback.duration_s;
  data["fps"] = playback.fps;
  const CharacterHead& head = playback.head;
  data["head"] = {{"pivot", Vec3Json(head.head_pivot)},
                  {"left_eye", Vec3Json(head.left_eye_offset)},
                  {"right_eye", Vec3Json(head.right_eye_offset)},
                  {"body_rotation", QuatJson(head.body_rotation)}};
  data["events"] = track ? EventsJson(track->track) : ordered_json::array();

  FaceLayout layout = DefaultFaceLayout();
  if (!options.face_layout_path.empty()) {
    Result<FaceLayout> loaded = LoadFaceLayout(options.face_layout_path);
    if (!loaded.ok()) return loaded.status();
    layout = loaded.value();
  }
  ordered_json regions = ordered_json::object();
  for (Region region : kAllRegions) {
    regions[std::string(RegionCode(region))] = Vec3Json(layout.Offset(region));
  }
  data["layout"] = {{"tracked_to_origin", Vec3Json(layout.tracked_to_origin)},
                    {"regions", regions}};
  if (Status s = TargetsJson(options, layout, playback, data); !s.ok()) return s;
  // What the gaze is on, per frame, for the rays' length (a scene's track).
  data["gaze_target"] = nullptr;
  if (track && track->track.frames.gaze_target.size() == track->track.frames.size()) {
    data["gaze_target"] = {{"t", track->track.frames.t},
                           {"target", track->track.frames.gaze_target}};
  }
  data["heatmap_svg_base64"] = nullptr;
  if (track) {
    Result<std::string> svg = RenderHeatmap(*track, DefaultFaceRegions(), "heatmap.svg");
    if (!svg.ok()) return svg.status();
    data["heatmap_svg_base64"] = Base64(svg.value());
  }
  return PageHtml(data);
}

Status RunViewJob(const ViewOptions& options) {
  Result<std::string> page = RenderViewPage(options);
  if (!page.ok()) return page.status();
  return WriteFileAtomically(options.out_path, page.value());
}

}  // namespace gazebake::io
