#include "gazebake_io/track_stats.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <initializer_list>
#include <nlohmann/json.hpp>
#include <string_view>

namespace gazebake::io {
namespace {

// Speeds and microsaccades need frames this dense (a 4-degree saccade lasts
// about 30 ms: 6 frames at 200 fps).
constexpr double kDenseFps = 200.0;
// A gaze shift is the saccade and what the gaze does in this time after it
// (the head catching up, the eyes riding on it).
constexpr double kShiftWindowS = 0.4;
// A blink belongs to a head shift when it starts this close to the shift's start.
constexpr double kShiftBlinkWindowS = 0.05;
// Within fixations, a microsaccade is where the gaze speed rises past this,
// measured on the viewer's face at this distance.
constexpr double kMicrosaccadeSpeedDegS = 10.0;
constexpr double kNominalDistanceM = 1.2;
// A head shift that starts this soon after a saccade started is that gaze
// shift's head movement (head lags are tens of milliseconds).
constexpr double kHeadLagWindowS = 0.1;
// Gaze movement: faster than this in the body's frame (the usual velocity
// threshold; Salvucci & Goldberg 2000); movements closer than kStallS going
// the same way are one gaze shift that stalled.
constexpr double kGazeMovingDegS = 30.0;
constexpr double kStallS = 0.25;
// A leap of the gaze point on the viewer's face this large within one frame,
// during a fixation, is the viewer jumping (degrees at the nominal distance).
constexpr double kViewerJumpDeg = 2.0;

double Mean(const std::vector<double>& values) {
  double sum = 0.0;
  for (double v : values) sum += v;
  return values.empty() ? 0.0 : sum / double(values.size());
}

double Median(std::vector<double> values) {
  std::sort(values.begin(), values.end());
  const size_t n = values.size();
  return n % 2 == 1 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
}

// Coefficient of variation with the sample standard deviation.
// The sample standard deviation (at least two values).
double Sd(const std::vector<double>& values) {
  const double mean = Mean(values);
  double squares = 0.0;
  for (double v : values) squares += (v - mean) * (v - mean);
  return std::sqrt(squares / double(values.size() - 1));
}

double Cv(const std::vector<double>& values) { return Sd(values) / Mean(values); }

// The head's roll about its forward (degrees, as the track's head_roll_deg).
Quat Roll(double roll_deg) { return Quat(Eigen::AngleAxisd(DegToRad(roll_deg), Vec3::UnitZ())); }

bool HasRoll(const TrackFrames& f) { return f.head_roll_deg.size() == f.size(); }

// The head relative to the body at frame i, with its roll where the track has it.
Quat HeadAt(const TrackFrames& f, size_t i) {
  const Quat head = YawPitchRotation({DegToRad(f.head_yaw_deg[i]), DegToRad(f.head_pitch_deg[i])});
  return HasRoll(f) ? head * Roll(f.head_roll_deg[i]) : head;
}

// The frame at or before t (the first frame before the track starts).
size_t FrameAtOrBefore(const TrackFrames& f, double t) {
  const auto it = std::upper_bound(f.t.begin(), f.t.end(), t);
  return it == f.t.begin() ? 0 : size_t(it - f.t.begin()) - 1;
}

// Angles interpolated linearly between frames.
struct Pose {
  Vec3 gaze;
  Quat head;           // relative to the body
  Quat head_on_torso;  // relative to the torso (the head's own turn)
};
Pose PoseAt(const TrackFrames& f, double t) {
  const size_t i = FrameAtOrBefore(f, t);
  const size_t j = std::min(i + 1, f.size() - 1);
  const double span = f.t[j] - f.t[i];
  const double u = span > 0.0 ? std::clamp((t - f.t[i]) / span, 0.0, 1.0) : 0.0;
  auto lerp = [&](const std::vector<double>& v) { return DegToRad(v[i] + u * (v[j] - v[i])); };
  Quat head = YawPitchRotation({lerp(f.head_yaw_deg), lerp(f.head_pitch_deg)});
  if (HasRoll(f)) head = head * Roll(RadToDeg(lerp(f.head_roll_deg)));
  const double torso = f.torso_yaw_deg.size() == f.size() ? lerp(f.torso_yaw_deg) : 0.0;
  const Quat on_torso = YawPitchRotation({lerp(f.head_yaw_deg) - torso, lerp(f.head_pitch_deg)});
  return {head * YawPitchDirection({lerp(f.eye_yaw_deg), lerp(f.eye_pitch_deg)}), head, on_torso};
}

double AngleDeg(const Vec3& a, const Vec3& b) { return RadToDeg(AngleBetween(a, b)); }

std::vector<const GazeEvent*> Complete(const GazeTrack& track, EventType type) {
  std::vector<const GazeEvent*> out;
  for (const GazeEvent& e : track.events) {
    if (e.type == type && !e.truncated && e.t1 > e.t0) out.push_back(&e);
  }
  return out;
}

std::string Number(double value, int decimals) {
  char text[64];
  std::snprintf(text, sizeof text, "%.*f", decimals, value);
  return text;
}

// Pieces joined by appending (GCC 12 at -O3 warns falsely on "literal" + a
// temporary string).
std::string Cat(std::initializer_list<std::string_view> pieces) {
  std::string out;
  for (std::string_view piece : pieces) out.append(piece);
  return out;
}

// "0-15", "40+": a bin of degrees.
std::string BinLabel(double low, double high) {
  return high < 180 ? Cat({Number(low, 0), "-", Number(high, 0)}) : Cat({Number(low, 0), "+"});
}

class Measurer {
 public:
  explicit Measurer(const LoadedTrack& loaded)
      : track_(loaded.track),
        f_(loaded.track.frames),
        fps_(loaded.header.fps),
        duration_s_(loaded.header.duration_s),
        dense_(loaded.header.fps >= kDenseFps) {}

  TrackStats Run() {
    Saccades();
    Fixations();
    HeadCoordination();
    GazeShifts();
    Blinks();
    JumpLatency();
    Lids();
    Limits();
    return std::move(stats_);
  }

 private:
  void Add(std::string key, std::string label, std::optional<double> value, size_t count,
           std::string reference, std::string note = "") {
    stats_.measures.push_back(
        {std::move(key), std::move(label), value, count, std::move(reference), std::move(note)});
  }
  std::string SparseNote() const {
    return Cat({"needs frames at >= 200 fps (this track: ", Number(fps_, 0),
                " fps); bake with --fps 500 to measure"});
  }

  void Saccades() {
    const std::vector<const GazeEvent*> saccades = Complete(track_, EventType::kSaccade);
    struct Measured {
      double amplitude_deg, duration_ms;
      std::optional<double> peak_deg_s, peak_fraction;
    };
    std::vector<Measured> measured;
    for (const GazeEvent* e : saccades) {
      Measured m{AngleDeg(PoseAt(f_, e->t0).gaze, PoseAt(f_, e->t1).gaze), 1000.0 * (e->t1 - e->t0),
                 std::nullopt, std::nullopt};
      if (dense_) {
        double peak = -1.0, at = 0.0;
        for (size_t i = FrameAtOrBefore(f_, e->t0); i + 1 < f_.size() && f_.t[i] < e->t1; ++i) {
          const double speed =
              AngleDeg(GazeInBody(f_, i), GazeInBody(f_, i + 1)) / (f_.t[i + 1] - f_.t[i]);
          if (speed > peak) peak = speed, at = 0.5 * (f_.t[i] + f_.t[i + 1]);
        }
        if (peak >= 0.0) {
          m.peak_deg_s = peak;
          m.peak_fraction = std::clamp((at - e->t0) / (e->t1 - e->t0), 0.0, 1.0);
        }
      }
      measured.push_back(m);
    }
    Add("saccades", "saccades (complete)", double(measured.size()), measured.size(), "");
    for (double centre : {2.0, 4.0, 5.0, 7.0, 10.0, 20.0}) {
      std::vector<double> durations, peaks;
      for (const Measured& m : measured) {
        if (std::fabs(m.amplitude_deg - centre) > 0.2 * centre) continue;
        durations.push_back(m.duration_ms);
        if (m.peak_deg_s) peaks.push_back(*m.peak_deg_s);
      }
      const std::string at = Number(centre, 0);
      const double duration_ref = 21.0 + 2.2 * centre;
      const double peak_ref = 473.0 * (1.0 - std::exp(-centre / 7.8));
      Add("saccade_duration_ms_at_" + at + "deg", "saccade duration at " + at + " deg (ms)",
          durations.empty() ? std::nullopt : std::optional<double>(Mean(durations)),
          durations.size(), Number(duration_ref, 1) + " (21 ms + 2.2 ms/deg)",
          durations.empty() ? "no saccade within 20% of " + at + " deg" : "");
      std::string peak_note = !dense_         ? SparseNote()
                              : peaks.empty() ? "no saccade within 20% of " + at + " deg"
                                              : "";
      Add("saccade_peak_speed_deg_s_at_" + at + "deg",
          "saccade peak speed at " + at + " deg (deg/s)",
          peaks.empty() ? std::nullopt : std::optional<double>(Mean(peaks)), peaks.size(),
          Number(peak_ref, 0) + " (473 (1 - exp(-A / 7.8)))", peak_note);
    }
    std::vector<double> fractions;
    for (const Measured& m : measured) {
      if (m.peak_fraction && m.amplitude_deg >= 2.0) fractions.push_back(*m.peak_fraction);
    }
    Add("saccade_peak_time_fraction", "time of peak speed within the saccade (0 onset, 1 end)",
        fractions.empty() ? std::nullopt : std::optional<double>(Mean(fractions)), fractions.size(),
        "0.3-0.5 (a skewed bell: peak before the middle)",
        dense_ ? (fractions.empty() ? "no saccade of 2 deg or more" : "") : SparseNote());
  }

  void Fixations() {
    const std::vector<const GazeEvent*> fixations = Complete(track_, EventType::kFixation);
    std::vector<double> durations;
    durations.reserve(fixations.size());
    for (const GazeEvent* e : fixations) durations.push_back(e->t1 - e->t0);
    const size_t n = durations.size();
    const size_t short_ones =
        size_t(std::count_if(durations.begin(), durations.end(), [](double d) { return d < 0.1; }));
    auto value = [&](double v) { return n ? std::optional<double>(v) : std::nullopt; };
    Add("fixations", "fixations (complete)", double(n), n, "");
    Add("fixations_under_100ms_share", "share of fixations under 100 ms",
        value(double(short_ones) / double(std::max<size_t>(n, 1))), n,
        "rare in conversation (under 0.05)");
    Add("fixation_mean_s", "fixation duration, mean (s)", value(Mean(durations)), n, "");
    Add("fixation_median_s", "fixation duration, median (s)", value(n ? Median(durations) : 0.0), n,
        "");
    // Movement within fixations: microsaccades (onsets of fast movement) and their size.
    if (!dense_) {
      Add("microsaccades_per_s", "microsaccades within fixations (per s)", std::nullopt, 0,
          "1-2 per s of 0.1-0.5 deg", SparseNote());
      Add("microsaccade_size_deg", "microsaccade size (deg)", std::nullopt, 0, "0.1-0.5",
          SparseNote());
      return;
    }
    // On the viewer's face, where the gaze lands (the track's gaze_face_x/y):
    // smooth pursuit of a moving viewer and the head's turns do not move it;
    // only the eyes' own jumps off the fixated point do. Angles at the
    // nominal conversational distance.
    size_t onsets = 0;
    double time_s = 0.0;
    std::vector<double> sizes;
    auto on_face = [&](size_t i) { return Eigen::Vector2d(f_.gaze_face_x[i], f_.gaze_face_y[i]); };
    auto degrees = [](double metres) { return RadToDeg(std::atan2(metres, kNominalDistanceM)); };
    for (const GazeEvent* e : fixations) {
      const double from = e->t0 + 0.02, to = e->t1 - 0.02;
      if (to <= from) continue;
      time_s += to - from;
      bool moving = false;
      Eigen::Vector2d start;
      for (size_t i = FrameAtOrBefore(f_, from); i + 1 < f_.size() && f_.t[i + 1] <= to; ++i) {
        if (f_.t[i] < from) continue;
        const double step = degrees((on_face(i + 1) - on_face(i)).norm());
        const bool fast = step / (f_.t[i + 1] - f_.t[i]) >= kMicrosaccadeSpeedDegS;
        if (fast && !moving) ++onsets, start = on_face(i);
        if (!fast && moving) sizes.push_back(degrees((on_face(i) - start).norm()));
        moving = fast;
      }
    }
    Add("microsaccades_per_s", "microsaccades within fixations (per s)",
        time_s > 0.0 ? std::optional<double>(double(onsets) / time_s) : std::nullopt, onsets,
        "1-2 per s of 0.1-0.5 deg", "on the viewer's face, at 1.2 m");
    Add("microsaccade_size_deg", "microsaccade size (deg)",
        sizes.empty() ? std::nullopt : std::optional<double>(Mean(sizes)), sizes.size(), "0.1-0.5",
        sizes.empty() ? "no movement within fixations" : "");
  }

  void HeadCoordination() {
    const std::vector<const GazeEvent*> saccades = Complete(track_, EventType::kSaccade);
    const double end = f_.t.back();
    // Head share of gaze shifts, by gaze amplitude: shifts that start with the
    // head at rest (as Freedman & Sparks measured them), not those made while
    // the head is already turning after a moving viewer.
    const std::vector<std::pair<double, double>> head_spans = HeadShiftSpans();
    auto head_turning = [&](double t) {
      // The last merged span starting before t, by binary search.
      const auto after = std::upper_bound(head_spans.begin(), head_spans.end(),
                                          std::pair<double, double>(t, -1e300));
      return after != head_spans.begin() && t < (after - 1)->second;
    };
    const std::pair<double, double> bins[] = {{0, 15}, {15, 25}, {25, 40}, {40, 180}};
    std::vector<double> shares[4];
    for (size_t k = 0; k < saccades.size(); ++k) {
      if (head_turning(saccades[k]->t0)) continue;
      double until = std::min(saccades[k]->t1 + kShiftWindowS, end);
      if (k + 1 < saccades.size()) until = std::min(until, saccades[k + 1]->t0);
      const Pose a = PoseAt(f_, saccades[k]->t0), b = PoseAt(f_, until);
      const double gaze = AngleDeg(a.gaze, b.gaze);
      if (gaze < 1.0) continue;
      // The head's own share: on the torso, which may turn beneath it.
      const double head = RadToDeg(a.head_on_torso.angularDistance(b.head_on_torso));
      for (size_t bin = 0; bin < 4; ++bin) {
        if (gaze >= bins[bin].first && gaze < bins[bin].second) shares[bin].push_back(head / gaze);
      }
    }
    const char* references[] = {"about 0 (eyes alone)", "growing past 15-20 deg",
                                "growing (Freedman & Sparks 1997)", "most of the shift"};
    for (size_t bin = 0; bin < 4; ++bin) {
      const std::string range = BinLabel(bins[bin].first, bins[bin].second);
      Add("head_share_" + range + "deg", "head share of gaze shifts of " + range + " deg",
          shares[bin].empty() ? std::nullopt : std::optional<double>(Mean(shares[bin])),
          shares[bin].size(), references[bin],
          shares[bin].empty() ? "no gaze shift of that size" : "");
    }
    // Head start after the eyes: from the latest saccade start to the head shift's start.
    const std::vector<double> saccade_starts = SortedStarts(saccades);
    std::vector<double> lags;
    for (const GazeEvent* shift : Complete(track_, EventType::kHeadShift)) {
      const auto after =
          std::upper_bound(saccade_starts.begin(), saccade_starts.end(), shift->t0 + 1e-9);
      if (after == saccade_starts.begin()) continue;
      const double latest = *(after - 1);
      if (latest >= shift->t0 - kHeadLagWindowS) lags.push_back(1000.0 * (shift->t0 - latest));
    }
    Add("head_lag_ms", "head start after the eyes (ms)",
        lags.empty() ? std::nullopt : std::optional<double>(Mean(lags)), lags.size(),
        "20-50 ms later", lags.empty() ? "no head shift within 100 ms after a saccade" : "");
    Add("head_lag_sd_ms", "head start after the eyes, standard deviation (ms)",
        lags.size() > 1 ? std::optional<double>(Sd(lags)) : std::nullopt, lags.size(),
        "tens of ms: human latencies vary (Freedman & Sparks 1997)",
        lags.size() > 1 ? "" : "fewer than two head shifts after a saccade");
    // Head motion between shifts, the merged spans passed by a cursor as the frames go.
    const std::vector<std::pair<double, double>>& merged = head_spans;
    double squares = 0.0;
    size_t samples = 0;
    size_t span = 0;
    for (size_t i = 0; i + 1 < f_.size(); ++i) {
      while (span < merged.size() && merged[span].second < f_.t[i]) ++span;
      if (span < merged.size() && merged[span].first <= f_.t[i + 1]) continue;  // shifting
      const double speed =
          RadToDeg(HeadAt(f_, i).angularDistance(HeadAt(f_, i + 1))) / (f_.t[i + 1] - f_.t[i]);
      squares += speed * speed;
      ++samples;
    }
    Add("head_speed_between_shifts_deg_s", "head speed between shifts, RMS (deg/s)",
        samples ? std::optional<double>(std::sqrt(squares / double(samples))) : std::nullopt,
        samples, "small continuous motion (above 0)");
  }

  // Large gaze shifts seen in the frames alone (dense tracks): movements of
  // the gaze in the body's frame faster than 30 deg/s and of 1 deg or more;
  // those less than 250 ms apart going the same way are one shift that
  // stalled on the way (as when the eyes wait at the edge of their range for
  // the head). A fast pursuit counts as movement too.
  void GazeShifts() {
    const char* one_ref = "one gaze saccade: eyes lead, the head carries on (Guitton & Volle 1987)";
    const char* land_ref = "130-180 ms (Guitton & Volle 1987; Freedman & Sparks 1997)";
    if (!dense_) {
      Add("large_shift_one_saccade_share", "share of gaze shifts over 25 deg made in one saccade",
          std::nullopt, 0, one_ref, SparseNote());
      Add("gaze_shift_duration_ms_40_50deg", "gaze shift duration at 40-50 deg (ms)", std::nullopt,
          0, land_ref, SparseNote());
      return;
    }
    // Runs of frames whose gaze moves, with the gaze (in the body's frame) at
    // their ends: posed once per frame as the scan goes, never held per frame.
    struct Run {
      size_t a, b;
      Vec3 from, to;
    };
    auto speed = [&](const Vec3& here, const Vec3& next, size_t k) {
      return AngleDeg(here, next) / (f_.t[k + 1] - f_.t[k]);
    };
    std::vector<Run> runs;
    Vec3 here = f_.size() > 0 ? GazeInBody(f_, 0) : Vec3::Zero();
    for (size_t i = 0; i + 1 < f_.size();) {
      const Vec3 next = GazeInBody(f_, i + 1);
      if (speed(here, next, i) <= kGazeMovingDegS) {
        here = next;
        ++i;
        continue;
      }
      size_t b = i + 1;
      Vec3 at_b = next;
      while (b + 1 < f_.size()) {
        const Vec3 after = GazeInBody(f_, b + 1);
        if (speed(at_b, after, b) <= kGazeMovingDegS) break;
        at_b = after;
        ++b;
      }
      if (AngleDeg(here, at_b) >= 1.0) runs.push_back({i, b, here, at_b});
      here = at_b;
      i = b;
    }
    size_t large = 0, single = 0;
    std::vector<double> durations;
    for (size_t r = 0; r < runs.size();) {
      size_t last = r;
      // A later movement at least a fifth of the shift so far continues it (a
      // stall); a smaller one is a correction or a look within the face.
      while (last + 1 < runs.size() && f_.t[runs[last + 1].a] - f_.t[runs[last].b] < kStallS &&
             AngleDeg(runs[last + 1].from, runs[last + 1].to) >=
                 0.2 * AngleDeg(runs[r].from, runs[last].to) &&
             (runs[last + 1].to - runs[last + 1].from).dot(runs[last].to - runs[last].from) > 0.0) {
        ++last;
      }
      const double amplitude = AngleDeg(runs[r].from, runs[last].to);
      if (amplitude > 25.0) {
        ++large;
        single += last == r;
      }
      if (amplitude >= 40.0 && amplitude <= 50.0) {
        durations.push_back(1000.0 * (f_.t[runs[last].b] - f_.t[runs[r].a]));
      }
      r = last + 1;
    }
    Add("large_shift_one_saccade_share", "share of gaze shifts over 25 deg made in one saccade",
        large ? std::optional<double>(double(single) / double(large)) : std::nullopt, large,
        one_ref, large ? "" : "no gaze shift over 25 deg");
    Add("gaze_shift_duration_ms_40_50deg", "gaze shift duration at 40-50 deg (ms)",
        durations.empty() ? std::nullopt : std::optional<double>(Median(durations)),
        durations.size(), land_ref,
        durations.empty() ? "no gaze shift of 40-50 deg" : "the median, start to end of movement");
  }

  // The events' start times, sorted (for binary search).
  static std::vector<double> SortedStarts(const std::vector<const GazeEvent*>& events) {
    std::vector<double> starts;
    starts.reserve(events.size());
    for (const GazeEvent* e : events) starts.push_back(e->t0);
    std::sort(starts.begin(), starts.end());
    return starts;
  }

  // The head shifts' spans, merged and in time order.
  std::vector<std::pair<double, double>> HeadShiftSpans() const {
    std::vector<std::pair<double, double>> spans;
    for (const GazeEvent& e : track_.events) {
      if (e.type == EventType::kHeadShift) spans.emplace_back(e.t0, e.t1);
    }
    std::sort(spans.begin(), spans.end());
    std::vector<std::pair<double, double>> merged;
    for (const auto& span : spans) {
      if (!merged.empty() && span.first <= merged.back().second) {
        merged.back().second = std::max(merged.back().second, span.second);
      } else {
        merged.push_back(span);
      }
    }
    return merged;
  }

  void Blinks() {
    const std::vector<const GazeEvent*> blinks = Complete(track_, EventType::kBlink);
    const size_t n = blinks.size();
    std::vector<double> durations, starts;
    size_t complete = 0;
    for (const GazeEvent* e : blinks) {
      durations.push_back(1000.0 * (e->t1 - e->t0));
      double closure = 0.0;
      for (size_t i = FrameAtOrBefore(f_, e->t0); i < f_.size() && f_.t[i] <= e->t1; ++i) {
        closure = std::max(closure, f_.blink[i]);
      }
      complete += closure >= 0.99;
    }
    for (const GazeEvent& e : track_.events) {
      if (e.type == EventType::kBlink) starts.push_back(e.t0);
    }
    std::vector<double> intervals;
    for (size_t i = 1; i < starts.size(); ++i) intervals.push_back(starts[i] - starts[i - 1]);
    auto when = [](bool ok, double v) { return ok ? std::optional<double>(v) : std::nullopt; };
    Add("blinks_per_min", "blink rate (per minute)",
        when(duration_s_ > 0.0, 60.0 * double(n) / duration_s_), n,
        "17 at rest, 26 in conversation (Bentivoglio et al. 1997)");
    Add("blink_duration_mean_ms", "blink duration, mean (ms)", when(n > 0, Mean(durations)), n,
        "variable length");
    Add("blink_duration_cv", "blink duration, coefficient of variation",
        when(n > 1, n > 1 ? Cv(durations) : 0.0), n, "above 0 (variable length)");
    Add("blink_complete_share", "share of blinks that close the lids fully (in the frames)",
        when(n > 0, double(complete) / double(std::max<size_t>(n, 1))), n,
        "below 1 (some incomplete)",
        fps_ < 60.0 ? "from the frames: at low frame rates a frame may miss the closed phase" : "");
    Add("blink_interval_cv", "blink interval, coefficient of variation",
        when(intervals.size() > 1, intervals.size() > 1 ? Cv(intervals) : 0.0), intervals.size(),
        "more irregular than log-normal 3.5 +- 1.0 s (0.29)");
    // Gaze-evoked blinks: the share of head shifts that bring one, by the shift's size.
    const std::pair<double, double> bins[] = {{0, 20}, {20, 33}, {33, 180}};
    size_t with[3] = {0, 0, 0}, of[3] = {0, 0, 0};
    for (const GazeEvent* shift : Complete(track_, EventType::kHeadShift)) {
      const double size =
          RadToDeg(PoseAt(f_, shift->t0).head.angularDistance(PoseAt(f_, shift->t1).head));
      bool blinked = false;
      for (const GazeEvent& e : track_.events) {
        blinked |= e.type == EventType::kBlink && std::fabs(e.t0 - shift->t0) <= kShiftBlinkWindowS;
      }
      for (size_t bin = 0; bin < 3; ++bin) {
        if (size >= bins[bin].first && size < bins[bin].second) ++of[bin], with[bin] += blinked;
      }
    }
    const char* references[] = {"low for small shifts", "rising with size",
                                "about 0.97 above 33 deg (Evinger et al. 1994)"};
    for (size_t bin = 0; bin < 3; ++bin) {
      const std::string range = BinLabel(bins[bin].first, bins[bin].second);
      Add("head_shift_blink_share_" + range + "deg",
          "share of head shifts of " + range + " deg with a blink",
          when(of[bin] > 0, double(with[bin]) / double(std::max<size_t>(of[bin], 1))), of[bin],
          references[bin], of[bin] ? "" : "no head shift of that size");
    }
  }

  // Reaction to a viewer who jumps, seen in the track alone: during a
  // fixation the gaze point on the viewer's face leaps (the face moved; the
  // eyes did not), and the next saccade is the reaction. A model whose eyes
  // stay locked on the face shows no such leap.
  void JumpLatency() {
    std::vector<double> latencies;
    const std::vector<double> starts = SortedStarts(Complete(track_, EventType::kSaccade));
    auto degrees = [](double metres) { return RadToDeg(std::atan2(metres, kNominalDistanceM)); };
    for (const GazeEvent* e : Complete(track_, EventType::kFixation)) {
      for (size_t i = FrameAtOrBefore(f_, e->t0); i + 1 < f_.size() && f_.t[i + 1] <= e->t1; ++i) {
        if (f_.t[i] < e->t0) continue;
        const double leap = degrees(std::hypot(f_.gaze_face_x[i + 1] - f_.gaze_face_x[i],
                                               f_.gaze_face_y[i + 1] - f_.gaze_face_y[i]));
        if (leap < kViewerJumpDeg) continue;
        const auto next = std::lower_bound(starts.begin(), starts.end(), f_.t[i + 1]);
        if (next != starts.end() && *next - f_.t[i] < 1.0) {
          latencies.push_back(1000.0 * (*next - 0.5 * (f_.t[i] + f_.t[i + 1])));
        }
        break;  // one jump per fixation: the reaction ends it
      }
    }
    Add("viewer_jump_latency_ms", "reaction to a viewer who jumps (ms)",
        latencies.empty() ? std::nullopt : std::optional<double>(Mean(latencies)), latencies.size(),
        "150-250 ms, then a saccade",
        latencies.empty()
            ? Cat({"no leap of the gaze point on the face of ", Number(kViewerJumpDeg, 0),
                   " deg or more within a frame during a fixation (a locked gaze "
                   "follows a jumping viewer at once)"})
            : "");
  }

  // Lid-eye coordination: the least-squares slope of the lids' offset on the
  // eyes' pitch, and their correlation, over the frames outside blinks.
  void Lids() {
    const bool has = f_.lid_pitch_deg.size() == f_.size();
    double sx = 0, sy = 0, sxx = 0, syy = 0, sxy = 0;
    size_t n = 0;
    for (size_t i = 0; has && i < f_.size(); ++i) {
      if (f_.blink[i] > 0.01) continue;
      const double x = f_.eye_pitch_deg[i], y = f_.lid_pitch_deg[i];
      sx += x, sy += y, sxx += x * x, syy += y * y, sxy += x * y;
      ++n;
    }
    const double nd = double(n);
    const double vx = sxx - sx * sx / std::max(nd, 1.0);
    const double vy = syy - sy * sy / std::max(nd, 1.0);
    const double cxy = sxy - sx * sy / std::max(nd, 1.0);
    const bool measurable = has && n > 2 && vx > 1e-9;
    const std::string note = has ? (measurable ? "" : "the eyes' pitch does not vary")
                                 : "the track has no lid channel (the model's lids do not follow)";
    Add("lid_pitch_slope", "upper lid offset per degree of eye pitch",
        measurable ? std::optional<double>(cxy / vx) : std::nullopt, n,
        "about 1: the lid moves in register with the eye (Becker & Fuchs 1988)", note);
    Add("lid_pitch_correlation", "upper lid offset against eye pitch, correlation",
        measurable && vy > 1e-12 ? std::optional<double>(cxy / std::sqrt(vx * vy)) : std::nullopt,
        n, "close to 1", note);
  }

  // The largest angles in the track, against the limits of the model that made it.
  void Limits() {
    double eye = 0.0, head_in_torso = 0.0, torso = 0.0;
    size_t off_centre = 0;
    const bool has_torso = f_.torso_yaw_deg.size() == f_.size();
    for (size_t i = 0; i < f_.size(); ++i) {
      const double eye_deg = RadToDeg(AngleBetween(
          YawPitchDirection({DegToRad(f_.eye_yaw_deg[i]), DegToRad(f_.eye_pitch_deg[i])}),
          Vec3::UnitZ()));
      eye = std::max(eye, eye_deg);
      off_centre += eye_deg > 15.0;
      const double torso_yaw = has_torso ? f_.torso_yaw_deg[i] : 0.0;
      head_in_torso = std::max(head_in_torso, std::fabs(f_.head_yaw_deg[i] - torso_yaw));
      torso = std::max(torso, std::fabs(torso_yaw));
    }
    const size_t n = f_.size();
    Add("eye_angle_max_deg", "largest eye rotation from the head's forward (deg)", eye, n,
        "within the model's eye range (20 deg; 45 deg in a gaze shift with oculomotor_range_deg)");
    Add("eyes_off_centre_over_15deg_share", "share of the time the eyes are over 15 deg off centre",
        n ? std::optional<double>(double(off_centre) / double(n)) : std::nullopt, n,
        "under 0.10: the head carries large shifts, the eyes stay central (Stahl 1999)");
    Add("head_yaw_in_torso_max_deg", "largest head yaw relative to the torso (deg)", head_in_torso,
        n, "within the model's head yaw limit (76.4 deg in the presets)");
    const bool has_roll = f_.head_roll_deg.size() == f_.size();
    double roll_squares = 0.0;
    for (size_t i = 0; has_roll && i < f_.size(); ++i) {
      roll_squares += f_.head_roll_deg[i] * f_.head_roll_deg[i];
    }
    Add("head_roll_rms_deg", "head roll, RMS (deg)",
        has_roll && n > 0 ? std::optional<double>(std::sqrt(roll_squares / double(n)))
                          : std::nullopt,
        has_roll ? n : 0, "small continuous motion, never quite still",
        has_roll ? "" : "the track has no roll channel (the model's head does not roll)");
    Add("torso_yaw_max_deg", "largest torso yaw (deg)",
        has_torso ? std::optional<double>(torso) : std::nullopt, n,
        "within the torso's limit (40 deg in natural)",
        has_torso ? "" : "the track has no torso channel (the model's torso does not turn)");
  }

  const GazeTrack& track_;
  const TrackFrames& f_;
  const double fps_;
  const double duration_s_;
  const bool dense_;
  TrackStats stats_;
};

}  // namespace

Vec3 GazeInBody(const TrackFrames& frames, size_t i) {
  return HeadAt(frames, i) *
         YawPitchDirection({DegToRad(frames.eye_yaw_deg[i]), DegToRad(frames.eye_pitch_deg[i])});
}

namespace {

// A scene's measures (version-2 tracks), after the others.
void AddSceneMeasures(const LoadedTrack& loaded, TrackStats& stats) {
  const Scene& scene = *loaded.header.scene;
  const ConversationMeasures m = MeasureConversation(loaded.track, scene);
  auto add = [&](std::string key, std::string label, std::optional<double> value, size_t count,
                 std::string reference, std::string note = "") {
    stats.measures.push_back({std::move(key), std::move(label), value, count, std::move(reference),
                              value ? "" : std::move(note)});
  };
  auto some = [](bool present, double value) {
    return present ? std::optional<double>(value) : std::nullopt;
  };
  add("speaker_share", "share of listening time on the speaker's face",
      some(m.listening_frames > 0, m.speaker_share), m.listening_frames,
      "listeners look at the speaker about 75% of the time (Argyle & Cook 1976)",
      "the character never listens to anyone in this track");
  add("listening_glance_mean_s", "mean glance at the speaker while listening (s)",
      some(m.listening_glances > 0, m.listening_glance_s), m.listening_glances,
      "glances of about 3 s (Argyle & Cook 1976)", "no complete glance while listening");
  add("speaking_glance_mean_s", "mean glance at a listener while speaking (s)",
      some(m.speaking_glances > 0, m.speaking_glance_s), m.speaking_glances,
      "shorter than a listener's (Argyle & Cook 1976; Kendon 1967)",
      "no complete glance while speaking");
  add("speaking_aversion_rate_per_min", "aversions per minute while speaking",
      some(m.speaking_min > 0.0, m.aversion_rate_per_min), m.speaking_aversions,
      "speakers look away more than listeners (Argyle & Cook 1976)",
      "the character does not speak in this track");
  add("utterance_start_aversion_share", "share of the character's utterances begun looking away",
      some(m.utterances > 0, m.start_aversion_share), m.utterances,
      "speakers look away as a long utterance starts (Kendon 1967)",
      "the character does not speak in this track");
  add("speaking_blinks_per_min", "blink rate while speaking (per minute)",
      some(m.speaking_blinks > 0, m.speaking_blinks_per_min), m.speaking_blinks,
      "about 26 talking (Bentivoglio et al. 1997), above the listening rate",
      "the character does not speak (or blink) in this track");
  add("listening_blinks_per_min", "blink rate while listening (per minute)",
      some(m.listening_blinks > 0, m.listening_blinks_per_min), m.listening_blinks,
      "about 17 at rest (Bentivoglio et al. 1997)",
      "the character never listens (or blinks) in this track");
  add("utterance_end_look_share", "share of the last second of utterances on a listener",
      some(m.end_look_frames > 0, m.end_look_share), m.end_look_frames,
      "above the speaking average: speakers look up as they finish (Kendon 1967)",
      "the character does not finish an utterance in this track");
  add("anticipated_turn_share", "share of turns whose new speaker is looked at before they start",
      some(m.turns > 0, m.anticipated_turn_share), m.turns,
      "listeners often look to the next speaker before the turn (Holler & Kendrick 2015)",
      "no turn between two other people with the character silent");
  add("averted_share", "share of the time looking away (aversion)", m.averted_share,
      loaded.track.frames.size(), "more for shy characters, less for confident ones (model.md)");
  for (size_t i = 0; i < scene.targets.size(); ++i) {
    add("target_share." + scene.targets[i].id, "share of the time on '" + scene.targets[i].id + "'",
        m.target_share[i], loaded.track.frames.size(),
        scene.targets[i].kind == TargetKind::kPerson ? "a person of the scene"
                                                     : "an object of the scene");
  }
}

}  // namespace

TrackKeep StatsTrackKeep() {
  TrackKeep keep;
  keep.rotations = false;
  keep.bones = false;
  return keep;
}

TrackStats MeasureTrack(const LoadedTrack& track) {
  if (track.track.frames.size() == 0) return {};
  TrackStats stats = Measurer(track).Run();
  if (track.header.scene && track.track.frames.gaze_target.size() == track.track.frames.size()) {
    AddSceneMeasures(track, stats);
  }
  return stats;
}

namespace {

// A length, and whether it ended (else it was cut short: at least this long).
struct Observed {
  double length = 0.0;
  bool complete = true;
};

// The mean of lengths some of which are cut short, by the Kaplan-Meier
// estimate of their survival (restricted to the longest observed).
double KaplanMeierMean(std::vector<Observed> observed) {
  std::sort(observed.begin(), observed.end(), [](const Observed& a, const Observed& b) {
    return a.length < b.length || (a.length == b.length && a.complete && !b.complete);
  });
  double survival = 1.0, mean = 0.0, previous = 0.0;
  size_t at_risk = observed.size();
  for (const Observed& o : observed) {
    mean += survival * (o.length - previous);
    previous = o.length;
    if (o.complete) survival *= 1.0 - 1.0 / static_cast<double>(at_risk);
    --at_risk;
  }
  return mean;
}

bool IsPersonTarget(const Scene& scene, int target) {
  return target >= 0 && static_cast<size_t>(target) < scene.targets.size() &&
         scene.targets[static_cast<size_t>(target)].kind == TargetKind::kPerson;
}

// Blinks by speaking and listening, the end-of-utterance look and anticipated
// turns, from the frames (ConversationMeasures says what each is).
void MeasureTurnTaking(const TrackFrames& f, const Scene& scene,
                       const ConversationTimeline& timeline, ConversationMeasures& m) {
  const size_t n = f.size();
  if (n < 2) return;
  const double fps = 1.0 / (f.t[1] - f.t[0]);
  double speaking_frames = 0.0, listening_frames = 0.0;
  size_t end_on = 0;
  const std::vector<Utterance>& conversation = scene.conversation;
  auto someone_else_speaks = [&](double t) {
    for (const Utterance& u : conversation) {
      if (u.speaker != kCharacterSpeaks && u.t0 <= t && t < u.t1) return true;
    }
    return false;
  };
  for (size_t i = 1; i < n; ++i) {
    const bool speaking = timeline.CharacterSpeaks(f.t[i]);
    const bool listening = !speaking && someone_else_speaks(f.t[i]);
    const bool onset = f.blink[i - 1] < 0.2 && f.blink[i] >= 0.2;
    if (speaking) speaking_frames += 1.0, m.speaking_blinks += onset;
    if (listening) listening_frames += 1.0, m.listening_blinks += onset;
  }
  if (speaking_frames > 0.0) {
    m.speaking_blinks_per_min = 60.0 * fps * double(m.speaking_blinks) / speaking_frames;
  }
  if (listening_frames > 0.0) {
    m.listening_blinks_per_min = 60.0 * fps * double(m.listening_blinks) / listening_frames;
  }
  auto frame = [&](double t) {
    return std::min(n - 1, static_cast<size_t>(std::max(0.0, t - f.t[0]) * fps));
  };
  for (const Utterance& u : conversation) {
    if (u.speaker != kCharacterSpeaks || u.t1 > f.t.back()) continue;
    for (size_t i = frame(std::max(u.t0, u.t1 - 1.0)); i < n && f.t[i] < u.t1; ++i) {
      end_on += IsPersonTarget(scene, f.gaze_target[i]) && f.gaze_averted[i] == 0;
      ++m.end_look_frames;
    }
  }
  if (m.end_look_frames > 0) m.end_look_share = double(end_on) / double(m.end_look_frames);
  // Turns: the window opens 0.65 s before (past any anticipation).
  constexpr double kWindowS = 0.65;
  size_t anticipated = 0;
  for (size_t u = 1; u < conversation.size(); ++u) {
    const Utterance& turn = conversation[u];
    const Utterance& before = conversation[u - 1];
    if (turn.speaker == kCharacterSpeaks || before.speaker == kCharacterSpeaks ||
        before.speaker == turn.speaker || turn.t0 - kWindowS < f.t[0] ||
        turn.t0 + 2.0 > f.t.back()) {
      continue;
    }
    bool silent = true;
    for (double t = turn.t0 - kWindowS; t < turn.t0 + 1.0 && silent; t += 0.01) {
      silent = !timeline.CharacterSpeaks(t);
    }
    const size_t open = frame(turn.t0 - kWindowS);
    if (!silent || (f.gaze_target[open] == turn.speaker && f.gaze_averted[open] == 0)) continue;
    for (size_t i = open; i < frame(turn.t0 + 2.0); ++i) {
      if (f.gaze_target[i] == turn.speaker && f.gaze_averted[i] == 0) {
        ++m.turns;
        anticipated += f.t[i] < turn.t0;
        break;
      }
    }
  }
  if (m.turns > 0) m.anticipated_turn_share = double(anticipated) / double(m.turns);
}

}  // namespace

ConversationMeasures MeasureConversation(const GazeTrack& track, const Scene& scene,
                                         double listen_after_s) {
  ConversationMeasures m;
  // Who speaks: the character while its utterances last; it listens to a
  // person from listen_after_s into theirs, silent itself.
  const ConversationTimeline timeline(scene.conversation, listen_after_s);
  auto speaks = [&](double t) { return timeline.CharacterSpeaks(t); };
  auto listened_to = [&](double t) { return speaks(t) ? -1 : timeline.Heard(t); };
  const TrackFrames& f = track.frames;
  const size_t n = f.size();
  m.target_share.assign(scene.targets.size(), 0.0);
  size_t on_speaker = 0, averted = 0, speaking_frames = 0;
  for (size_t i = 0; i < n; ++i) {
    const int target = f.gaze_target[i];
    const bool away = f.gaze_averted[i] != 0;
    if (away) {
      ++averted;
    } else if (target >= 0 && static_cast<size_t>(target) < scene.targets.size()) {
      m.target_share[static_cast<size_t>(target)] += 1.0;
    }
    if (speaks(f.t[i])) ++speaking_frames;
    const int speaker = listened_to(f.t[i]);
    if (speaker >= 0) {
      ++m.listening_frames;
      if (!away && target == speaker) ++on_speaker;
    }
  }
  if (n > 0) {
    for (double& share : m.target_share) share /= static_cast<double>(n);
    m.averted_share = static_cast<double>(averted) / static_cast<double>(n);
  }
  if (m.listening_frames > 0) {
    m.speaker_share = static_cast<double>(on_speaker) / static_cast<double>(m.listening_frames);
  }
  const double fps = n > 1 ? 1.0 / (f.t[1] - f.t[0]) : 1.0;
  m.speaking_min = static_cast<double>(speaking_frames) / fps / 60.0;
  // Fixations in order: aversions while speaking, glances, first looks.
  std::vector<const GazeEvent*> fixations;
  for (const GazeEvent& event : track.events) {
    if (event.type == EventType::kFixation) fixations.push_back(&event);
  }
  // An aversion is one look away: its fixations (a catch-up saccade may split
  // it) share their target and offset.
  auto same_aversion = [](const GazeEvent& a, const GazeEvent& b) {
    return a.aversion == b.aversion && a.target == b.target &&
           a.eye_rotation.yaw == b.eye_rotation.yaw && a.eye_rotation.pitch == b.eye_rotation.pitch;
  };
  for (size_t i = 0; i < fixations.size(); ++i) {
    const GazeEvent& fixation = *fixations[i];
    if (fixation.aversion == Aversion::kNone) continue;
    if (i > 0 && same_aversion(*fixations[i - 1], fixation)) continue;
    if (speaks(fixation.t0)) ++m.speaking_aversions;
  }
  if (m.speaking_min > 0.0) {
    m.aversion_rate_per_min = static_cast<double>(m.speaking_aversions) / m.speaking_min;
  }
  size_t start_aversions = 0;
  auto by_start = [](const GazeEvent* e, double t) { return e->t0 < t; };
  for (const Utterance& u : scene.conversation) {
    if (u.speaker != kCharacterSpeaks) continue;
    // The first look that starts in the utterance's first moments.
    const auto first = std::lower_bound(fixations.begin(), fixations.end(), u.t0, by_start);
    if (first == fixations.end() || (*first)->t0 > u.t0 + listen_after_s) continue;
    ++m.utterances;
    if ((*first)->aversion != Aversion::kNone) ++start_aversions;
  }
  if (m.utterances > 0) {
    m.start_aversion_share = static_cast<double>(start_aversions) / double(m.utterances);
  }
  // A glance runs from the start of the saccade that brings the eyes to the
  // face to the end of its last fixation (as the attention draws its length);
  // one that ends as an utterance starts was cut short by it and is left out.
  std::vector<double> saccade_start_before;  // per fixation: the saccade before it starts
  {
    double last_saccade = 0.0;
    size_t k = 0;
    for (const GazeEvent& event : track.events) {
      if (event.type == EventType::kSaccade) last_saccade = event.t0;
      if (event.type == EventType::kFixation) {
        saccade_start_before.push_back(std::min(last_saccade, fixations[k]->t0));
        ++k;
      }
    }
  }
  std::vector<double> starts;
  for (const Utterance& u : scene.conversation) starts.push_back(u.t0);
  std::sort(starts.begin(), starts.end());
  auto cut_by_utterance = [&](double t) {
    // An utterance that starts from listen_after_s + 0.2 before t to 0.2 after it.
    const auto at = std::lower_bound(starts.begin(), starts.end(), t - listen_after_s - 0.2);
    return at != starts.end() && *at <= t + 0.2;
  };
  std::vector<Observed> listening, speaking;
  for (size_t i = 0; i < fixations.size();) {
    const GazeEvent& first = *fixations[i];
    const bool face = first.aversion == Aversion::kNone && first.region.has_value() &&
                      IsPersonTarget(scene, first.target);
    size_t j = i + 1;
    if (!face) {
      i = j;
      continue;
    }
    while (j < fixations.size() && fixations[j]->target == first.target &&
           fixations[j]->aversion == Aversion::kNone) {
      ++j;
    }
    const GazeEvent& last = *fixations[j - 1];
    // Complete: another look follows it (the bake's end did not cut it), and
    // it started after the bake's first fixation.
    // (One followed by a look at an object may have been cut short by the
    // object's motion, or not: left out.)
    const bool object_next =
        j < fixations.size() && fixations[j]->target >= 0 &&
        static_cast<size_t>(fixations[j]->target) < scene.targets.size() &&
        scene.targets[static_cast<size_t>(fixations[j]->target)].kind == TargetKind::kObject;
    // A glance an utterance cuts is known to be at least that long: the mean
    // comes from the Kaplan-Meier estimate of their lengths (a long glance is
    // likelier to be cut, so leaving cut ones out would bias the mean low).
    if (j < fixations.size() && i > 0 && !object_next) {
      const Observed glance{last.t1 - saccade_start_before[i], !cut_by_utterance(last.t1)};
      if (listened_to(first.t0) == first.target) {
        listening.push_back(glance);
        m.listening_glances += glance.complete;
      } else if (speaks(first.t0)) {
        speaking.push_back(glance);
        m.speaking_glances += glance.complete;
      }
    }
    i = j;
  }
  if (m.listening_glances > 0) m.listening_glance_s = KaplanMeierMean(listening);
  if (m.speaking_glances > 0) m.speaking_glance_s = KaplanMeierMean(speaking);
  MeasureTurnTaking(f, scene, timeline, m);
  return m;
}

std::string StatsText(const TrackStats& stats, const LoadedTrack& track, const std::string& path) {
  std::string out = Cat({path, ": ", Number(track.header.duration_s, 3), " s at ",
                         Number(track.header.fps, 0), " fps, model ", track.header.model_name,
                         ", seed ", std::to_string(track.header.seed), "\n"});
  char line[512];
  std::snprintf(line, sizeof line, "%-58s %10s %6s  %s\n", "measure", "value", "n", "reference");
  out += line;
  for (const StatsMeasure& m : stats.measures) {
    const std::string value = m.value ? Number(*m.value, 3) : "-";
    std::snprintf(line, sizeof line, "%-58s %10s %6zu  %s\n", m.label.c_str(), value.c_str(),
                  m.count, m.reference.c_str());
    out += line;
    if (!m.note.empty()) out.append("    (").append(m.note).append(")\n");
  }
  return out;
}

std::string StatsJson(const TrackStats& stats, const std::string& path) {
  nlohmann::ordered_json doc;
  doc["format"] = "gazebake-stats";
  doc["version"] = 1;
  doc["track"] = path;
  doc["measures"] = nlohmann::ordered_json::array();
  for (const StatsMeasure& m : stats.measures) {
    nlohmann::ordered_json item;
    item["key"] = m.key;
    item["label"] = m.label;
    item["value"] = m.value ? nlohmann::ordered_json(*m.value) : nlohmann::ordered_json(nullptr);
    item["count"] = m.count;
    item["reference"] = m.reference;
    if (!m.note.empty()) item["note"] = m.note;
    doc["measures"].push_back(item);
  }
  return doc.dump(2) + "\n";
}

}  // namespace gazebake::io
