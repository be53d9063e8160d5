// libFuzzer target: the track reader, and the heat map and stats of what it
// accepts; and the round trip: a track it accepts, written (TrackToJson) and
// read again, is the same track within the decimals the format writes
// (times 1e-6 s, angles and blink 1e-4, face points 1e-5 m, quaternions
// 1e-7 and then normalised by the reader), and its discrete parts exactly.
// (Not the same bytes: the reader normalises each quaternion, so a rounded
// one may come back one unit off in its last decimal.) And what is kept does
// not change the verdict: read keeping only what stats or the pictures use,
// the same text is accepted or refused with the same message, and stats of
// the lean read are those of the whole.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <vector>

#include "gazebake_io/pictures.h"
#include "gazebake_io/track_io.h"
#include "gazebake_io/track_stats.h"

namespace {

bool Near(const std::vector<double>& a, const std::vector<double>& b, double step) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i) {
    if (!(std::fabs(a[i] - b[i]) <= step)) return false;
  }
  return true;
}

bool Near(const std::vector<gazebake::Quat>& a, const std::vector<gazebake::Quat>& b) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i) {
    if (!((a[i].coeffs() - b[i].coeffs()).cwiseAbs().maxCoeff() <= 1e-6)) return false;
  }
  return true;
}

bool SameWithinTheFormatsDecimals(const gazebake::io::LoadedTrack& a,
                                  const gazebake::io::LoadedTrack& b) {
  const gazebake::TrackFrames& x = a.track.frames;
  const gazebake::TrackFrames& y = b.track.frames;
  const bool frames =
      Near(x.t, y.t, 1e-6) && Near(x.eye_yaw_deg, y.eye_yaw_deg, 1e-4) &&
      Near(x.eye_pitch_deg, y.eye_pitch_deg, 1e-4) && Near(x.head_yaw_deg, y.head_yaw_deg, 1e-4) &&
      Near(x.head_pitch_deg, y.head_pitch_deg, 1e-4) && Near(x.blink, y.blink, 1e-4) &&
      Near(x.gaze_face_x, y.gaze_face_x, 1e-5) && Near(x.gaze_face_y, y.gaze_face_y, 1e-5) &&
      Near(x.torso_yaw_deg, y.torso_yaw_deg, 1e-4) &&
      Near(x.lid_pitch_deg, y.lid_pitch_deg, 1e-4) &&
      Near(x.head_roll_deg, y.head_roll_deg, 1e-4) &&
      Near(x.left_eye_rotation, y.left_eye_rotation) &&
      Near(x.right_eye_rotation, y.right_eye_rotation) && Near(x.head_rotation, y.head_rotation) &&
      Near(x.torso_rotation, y.torso_rotation) && x.gaze_target == y.gaze_target &&
      x.gaze_averted == y.gaze_averted;
  if (!frames || a.track.events.size() != b.track.events.size()) return false;
  for (size_t i = 0; i < a.track.events.size(); ++i) {
    const gazebake::GazeEvent& e = a.track.events[i];
    const gazebake::GazeEvent& f = b.track.events[i];
    if (e.type != f.type || e.region != f.region || e.from != f.from || e.to != f.to ||
        e.truncated != f.truncated || e.target != f.target || e.aversion != f.aversion ||
        !(std::fabs(e.t0 - f.t0) <= 1e-6) || !(std::fabs(e.t1 - f.t1) <= 1e-6)) {
      return false;
    }
  }
  return a.header.seed == b.header.seed && a.header.model_name == b.header.model_name &&
         a.bones.size() == b.bones.size();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  const auto track = gazebake::io::ParseTrackJson(text, "fuzz.json");
  for (const gazebake::io::TrackKeep& keep :
       {gazebake::io::StatsTrackKeep(), gazebake::io::PictureTrackKeep()}) {
    const auto lean = gazebake::io::ParseTrackJson(text, "fuzz.json", keep);
    if (lean.ok() != track.ok()) std::abort();
    if (!lean.ok() && lean.status().message() != track.status().message()) std::abort();
  }
  if (track.ok()) {
    const auto lean =
        gazebake::io::ParseTrackJson(text, "fuzz.json", gazebake::io::StatsTrackKeep());
    if (gazebake::io::StatsJson(gazebake::io::MeasureTrack(lean.value()), "fuzz.json") !=
        gazebake::io::StatsJson(gazebake::io::MeasureTrack(track.value()), "fuzz.json")) {
      std::abort();
    }
    (void)gazebake::io::AccumulateHeatmap(track.value());
    (void)gazebake::io::RegionShares(track.value(), gazebake::io::DefaultFaceRegions());
    const gazebake::io::TrackStats stats = gazebake::io::MeasureTrack(track.value());
    (void)gazebake::io::StatsText(stats, track.value(), "fuzz.json");
    (void)gazebake::io::StatsJson(stats, "fuzz.json");
    const gazebake::io::LoadedTrack& read = track.value();
    // The round trip, for tracks with every channel the writer writes (the
    // reader also takes tracks without the optional quaternions).
    const gazebake::TrackFrames& f = read.track.frames;
    const size_t n = f.t.size();
    if (f.left_eye_rotation.size() != n || f.right_eye_rotation.size() != n ||
        f.head_rotation.size() != n || f.torso_rotation.size() != f.torso_yaw_deg.size()) {
      return 0;
    }
    const std::string written = gazebake::io::TrackToJson(read.track, read.header, read.bones);
    const auto again = gazebake::io::ParseTrackJson(written, "written.json");
    if (!again.ok()) std::abort();  // what it accepts, written, it reads back
    if (!SameWithinTheFormatsDecimals(read, again.value())) std::abort();
  }
  return 0;
}
