#include "gazebake_io/bake_job.h"

#include <filesystem>

#include "gazebake/simulation.h"
#include "gazebake_io/face_layout_io.h"
#include "gazebake_io/file_io.h"
#include "gazebake_io/model_io.h"
#include "gazebake_io/track_io.h"
#include "gazebake_io/viewer_io.h"

namespace gazebake::io {
namespace {

std::string Lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

}  // namespace

Result<BakeSummary> RunBakeJob(const BakeOptions& options) {
  const std::string extension = Lower(std::filesystem::path(options.out_path).extension().string());
  if (extension != ".json") {
    return Status::Error(options.out_path + ": the output must be a track file ending in .json");
  }
  if (SameFile(options.out_path, options.viewer_path)) {
    return Status::Error(options.out_path + ": the output would overwrite the viewer file");
  }
  if (Status s = CheckViewerExtension(options.viewer_path); !s.ok()) return s;
  Result<std::string> viewer_text = ReadTextFile(options.viewer_path);
  if (!viewer_text.ok()) return viewer_text.status();
  Result<RawTrajectory> raw = ParseViewerText(viewer_text.value(), options.viewer_path);
  if (!raw.ok()) return raw.status();
  Result<GazeModel> model = LoadModel(options.model);
  if (!model.ok()) return model.status();

  BakeSpec spec;
  spec.model = model.value();
  if (!options.face_layout_path.empty()) {
    Result<FaceLayout> layout = LoadFaceLayout(options.face_layout_path);
    if (!layout.ok()) return layout.status();
    spec.layout = layout.value();
  }
  const ViewerTrajectory viewer(raw.value());
  BakeSettings& settings = spec.settings;
  settings.seed = options.seed;
  settings.fps = options.fps;
  settings.start_s = options.start_s.value_or(viewer.StartTime());
  settings.duration_s = options.duration_s.value_or(viewer.EndTime() - settings.start_s);
  if (Status s = ValidateBake(spec, viewer); !s.ok()) {
    return Status::Error(options.viewer_path + ": " + s.message());
  }

  const GazeTrack track = RunBake(spec, viewer);

  TrackHeader header;
  header.seed = settings.seed;
  header.model_name = spec.model.name;
  header.model_hash = ModelHash(spec.model);
  header.viewer_hash = Fnv1aHex(viewer_text.value());
  header.fps = settings.fps;
  header.start_s = settings.start_s;
  header.duration_s = settings.duration_s;
  header.simulation_rate_hz = settings.simulation_rate_hz;
  if (Status s = WriteFileAtomically(options.out_path, TrackToJson(track, header)); !s.ok()) {
    return s;
  }

  BakeSummary summary;
  summary.frames = track.frames.size();
  summary.duration_s = settings.duration_s;
  for (const GazeEvent& event : track.events) {
    summary.fixations += event.type == EventType::kFixation;
    summary.blinks += event.type == EventType::kBlink;
    summary.head_shifts += event.type == EventType::kHeadShift;
  }
  return summary;
}

}  // namespace gazebake::io
