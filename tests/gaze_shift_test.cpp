// Gaze shifts as people make them (docs/model.md, "Gaze shifts", "Pursuit",
// "Turn-taking"), measured from the baked frames alone: the gaze is the
// frames' head and eye angles posed on the character, the targets are where
// their trajectories put them. The model's own events are not read.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <deque>
#include <numeric>
#include <stdexcept>
#include <vector>

#include "gazebake/simulation.h"
#include "gazebake_io/scene_io.h"
#include "parts/geometry.h"
#include "test_support.h"

namespace gazebake {
namespace {

constexpr double kFps = 250.0;
// Faster than this, the gaze is moving (a saccade); 30 deg/s is the usual
// velocity threshold (Salvucci & Goldberg 2000), well above the VOR's residue.
constexpr double kSaccadeSpeedDegS = 30.0;

double AngleDeg(const Vec3& a, const Vec3& b) { return RadToDeg(AngleBetween(a, b)); }

double Percentile(std::vector<double> values, double p) {
  if (values.empty()) return 0.0;
  std::sort(values.begin(), values.end());
  const size_t k = std::min(values.size() - 1, static_cast<size_t>(p * double(values.size())));
  return values[k];
}
double MeanOf(const std::vector<double>& v) {
  return v.empty() ? 0.0 : std::accumulate(v.begin(), v.end(), 0.0) / double(v.size());
}
double SdOf(const std::vector<double>& v) {
  const double m = MeanOf(v);
  double s = 0.0;
  for (double x : v) s += (x - m) * (x - m);
  return v.size() > 1 ? std::sqrt(s / double(v.size() - 1)) : 0.0;
}

// The gaze in each frame, posed on the default character: where it starts
// (the cyclopean eye), where it points, and the head's rotation in the world.
struct PosedGaze {
  PosedGaze(const TrackFrames& f, const GazeModel& model, std::vector<FaceLayout> layouts)
      : geometry(character, std::move(layouts), model) {
    const bool torso = f.torso_yaw_deg.size() == f.size();
    const bool roll = f.head_roll_deg.size() == f.size();
    for (size_t i = 0; i < f.size(); ++i) {
      const parts::HeadPose pose = geometry.PoseFor(
          {DegToRad(f.head_yaw_deg[i]), DegToRad(f.head_pitch_deg[i])},
          torso ? DegToRad(f.torso_yaw_deg[i]) : 0.0, roll ? DegToRad(f.head_roll_deg[i]) : 0.0);
      origin.push_back(pose.cyclopean);
      head.push_back(pose.world);
      gaze.push_back(pose.world *
                     YawPitchDirection({DegToRad(f.eye_yaw_deg[i]), DegToRad(f.eye_pitch_deg[i])}));
      eye_off_centre_deg.push_back(
          AngleDeg(YawPitchDirection({DegToRad(f.eye_yaw_deg[i]), DegToRad(f.eye_pitch_deg[i])}),
                   Vec3::UnitZ()));
    }
    for (size_t i = 0; i + 1 < f.size(); ++i) {
      speed_deg_s.push_back(AngleDeg(gaze[i], gaze[i + 1]) / (f.t[i + 1] - f.t[i]));
    }
    speed_deg_s.push_back(0.0);
  }
  // How far the gaze at frame i is from the centre of `target`'s face, posed at `pose`.
  double OffFaceDeg(size_t i, const ViewerPose& pose, int target) const {
    return AngleDeg(gaze[i], (geometry.FaceCentre(pose, target) - origin[i]).normalized());
  }
  PosedGaze(const PosedGaze&) = delete;
  PosedGaze& operator=(const PosedGaze&) = delete;
  const CharacterHead character;  // the default character (Geometry holds a reference)
  parts::Geometry geometry;
  std::vector<Vec3> origin, gaze;
  std::vector<Quat> head;
  std::vector<double> speed_deg_s, eye_off_centre_deg;
};

// The bundled conversation (two listeners 44 deg apart and a ball), baked
// with `model` at 250 fps for its ten minutes.
struct ConversationBake {
  ConversationBake(const GazeModel& model_in, uint64_t seed, double fps_in = kFps)
      : model(model_in), fps(fps_in) {
    auto read =
        io::LoadScene(testing::SourcePath("examples/conversation/scene.json"), DefaultFaceLayout());
    if (!read.ok()) throw std::runtime_error(read.status().message());
    loaded = std::move(read).value();
    for (const RawTrajectory& raw : loaded.trajectories) trajectories.emplace_back(raw);
    TargetTrajectories targets;
    for (const ViewerTrajectory& trajectory : trajectories) targets.push_back(&trajectory);
    BakeSpec spec;
    spec.model = model;
    spec.scene = loaded.scene;
    spec.settings.duration_s = 600.0;
    spec.settings.fps = fps;
    spec.settings.seed = seed;
    const Status valid = ValidateBake(spec, targets);
    if (!valid.ok()) throw std::runtime_error(valid.message());
    track = RunBake(spec, targets);
    std::vector<FaceLayout> layouts;
    for (const SceneTarget& target : loaded.scene.targets) layouts.push_back(target.layout);
    posed.emplace(track.frames, model, layouts);
  }
  bool IsPerson(int target) const {
    return target >= 0 && loaded.scene.targets[size_t(target)].kind == TargetKind::kPerson;
  }
  ViewerPose PoseOf(int target, double t) const { return trajectories[size_t(target)].Sample(t); }
  GazeModel model;
  double fps;
  io::LoadedScene loaded;
  std::deque<ViewerTrajectory> trajectories;
  GazeTrack track;
  std::optional<PosedGaze> posed;
};

// One large shift of the gaze from one person's face to another's.
struct MeasuredShift {
  double amplitude_deg = 0.0;             // from the gaze at the start to the new face
  bool landed = false;                    // on the new face within 1.5 s
  int saccades = 0;                       // movements of 1 deg or more until it landed
  double land_ms = 0.0;                   // start to the end of the movement that lands it
                                          // (within 3 deg of where it settles)
  double head_share_1s = 0.0;             // the head's turn in the first second over the amplitude
  std::optional<double> head_latency_ms;  // head start (above 10 deg/s) after the gaze
};

// Every change of the gaze from one person to another (the frames'
// gaze_target says whom; the angles say how the gaze got there).
std::vector<MeasuredShift> MeasureShifts(const ConversationBake& bake) {
  const TrackFrames& f = bake.track.frames;
  const PosedGaze& g = *bake.posed;
  const size_t n = f.size();
  const size_t settle = size_t(0.06 * kFps);
  std::vector<MeasuredShift> shifts;
  for (size_t i = 1; i + size_t(1.6 * kFps) < n; ++i) {
    const int from = f.gaze_target[i - 1], to = f.gaze_target[i];
    if (from == to || !bake.IsPerson(from) || !bake.IsPerson(to)) continue;
    if (f.gaze_averted[i] || f.gaze_averted[i - 1]) continue;
    // The movement's first frame, near the change.
    size_t s = i >= size_t(0.06 * kFps) ? i - size_t(0.06 * kFps) : 0;
    while (s < i + size_t(0.1 * kFps) && g.speed_deg_s[s] <= kSaccadeSpeedDegS) ++s;
    if (g.speed_deg_s[s] <= kSaccadeSpeedDegS) continue;
    MeasuredShift m;
    m.amplitude_deg = g.OffFaceDeg(s, bake.PoseOf(to, f.t[s]), to);
    // Where it settles: the first time on the new face (within 6 deg of its
    // centre) and still for 60 ms.
    size_t settled = n;
    for (size_t k = s; k < s + size_t(1.5 * kFps); ++k) {
      if (g.OffFaceDeg(k, bake.PoseOf(to, f.t[k]), to) > 6.0) continue;
      bool still = true;
      for (size_t q = k; q < k + settle && still; ++q)
        still = g.speed_deg_s[q] <= kSaccadeSpeedDegS;
      if (still) {
        settled = k + settle;
        break;
      }
    }
    if (settled < n) {
      m.landed = true;
      size_t land = s;
      while (AngleDeg(g.gaze[land], g.gaze[settled]) > 3.0 ||
             g.speed_deg_s[land] > kSaccadeSpeedDegS) {
        ++land;
      }
      m.land_ms = 1000.0 * (f.t[land] - f.t[s]);
      // Movements (runs above the threshold) that start before it lands and
      // cover a degree or more.
      for (size_t k = s; k <= land;) {
        if (g.speed_deg_s[k] <= kSaccadeSpeedDegS) {
          ++k;
          continue;
        }
        size_t end = k;
        while (end < n - 1 && g.speed_deg_s[end] > kSaccadeSpeedDegS) ++end;
        if (AngleDeg(g.gaze[k], g.gaze[end]) >= 1.0) ++m.saccades;
        k = end + 1;
      }
    }
    const size_t second = std::min(n - 1, s + size_t(kFps));
    m.head_share_1s = RadToDeg(g.head[s].angularDistance(g.head[second])) / m.amplitude_deg;
    for (size_t k = s; k < second; ++k) {
      const double head_speed =
          RadToDeg(g.head[k].angularDistance(g.head[k + 1])) / (f.t[k + 1] - f.t[k]);
      if (head_speed > 10.0) {
        m.head_latency_ms = 1000.0 * (f.t[k] - f.t[s]);
        break;
      }
    }
    shifts.push_back(m);
  }
  return shifts;
}

// Three seeds of attentive (built in place: the posed gaze refers to its character).
const std::deque<ConversationBake>& AttentiveBakes() {
  static const std::deque<ConversationBake> bakes = [] {
    std::deque<ConversationBake> out;
    for (uint64_t seed = 1; seed <= 3; ++seed) out.emplace_back(AttentiveModel(), seed);
    return out;
  }();
  return bakes;
}

TEST(GazeShifts, LargeShiftsBetweenListenersAreOneGazeSaccadeThatLandsInHumanTime) {
  std::vector<MeasuredShift> large;
  for (const ConversationBake& bake : AttentiveBakes()) {
    for (const MeasuredShift& m : MeasureShifts(bake)) {
      if (m.amplitude_deg > 25.0) large.push_back(m);
    }
  }
  ASSERT_GT(large.size(), 100u);
  size_t one = 0, landed = 0;
  std::vector<double> land_ms_40_50, share_40_50, latencies;
  for (const MeasuredShift& m : large) {
    landed += m.landed;
    one += m.landed && m.saccades == 1;
    if (m.landed && m.amplitude_deg >= 40.0 && m.amplitude_deg <= 50.0) {
      land_ms_40_50.push_back(m.land_ms);
      share_40_50.push_back(m.head_share_1s);
    }
    if (m.head_latency_ms) latencies.push_back(*m.head_latency_ms);
  }
  const double one_share = double(one) / double(large.size());
  std::printf(
      "%zu shifts over 25 deg: %.3f in one saccade, %.3f landed; at 40-50 deg (%zu): "
      "land median %.0f ms (p10 %.0f, p90 %.0f), head share in 1 s mean %.2f (p10 %.2f); "
      "head latency mean %.0f ms sd %.0f (%zu)\n",
      large.size(), one_share, double(landed) / double(large.size()), land_ms_40_50.size(),
      Percentile(land_ms_40_50, 0.5), Percentile(land_ms_40_50, 0.1),
      Percentile(land_ms_40_50, 0.9), MeanOf(share_40_50), Percentile(share_40_50, 0.1),
      MeanOf(latencies), SdOf(latencies), latencies.size());
  EXPECT_GE(one_share, 0.90);
  ASSERT_GT(land_ms_40_50.size(), 50u);
  // Head-free gaze shifts of 40-50 deg take about 130-180 ms (Guitton & Volle
  // 1987; Freedman & Sparks 1997): the median within, the spread about it.
  EXPECT_GE(Percentile(land_ms_40_50, 0.5), 130.0);
  EXPECT_LE(Percentile(land_ms_40_50, 0.5), 180.0);
  EXPECT_GE(Percentile(land_ms_40_50, 0.1), 100.0);
  EXPECT_LE(Percentile(land_ms_40_50, 0.9), 230.0);
  // The head carries most of a 40-50 deg shift within a second (Freedman &
  // Sparks 1997: about 60-70% at that amplitude).
  EXPECT_GT(MeanOf(share_40_50), 0.5);
  // It starts after the eyes, tens of ms later, and not like clockwork.
  ASSERT_GT(latencies.size(), 50u);
  EXPECT_GE(MeanOf(latencies), 20.0);
  EXPECT_LE(MeanOf(latencies), 80.0);
  EXPECT_GE(SdOf(latencies), 20.0);  // a fixed latency measures about 17 ms here
}

TEST(GazeShifts, TheEyesStayNearTheCentreOfTheOrbit) {
  size_t off = 0, frames = 0;
  for (const ConversationBake& bake : AttentiveBakes()) {
    for (double deg : bake.posed->eye_off_centre_deg) off += deg > 15.0;
    frames += bake.posed->eye_off_centre_deg.size();
  }
  const double share = double(off) / double(frames);
  // And natural with a viewer walking around the character (examples/walkaround.json).
  size_t walk_off = 0, walk_frames = 0;
  for (uint64_t seed = 1; seed <= 3; ++seed) {
    const GazeTrack track = testing::Bake(NaturalModel(), testing::Walkaround(), seed, -1.0, 60.0);
    const PosedGaze posed(track.frames, NaturalModel(), {DefaultFaceLayout()});
    for (double deg : posed.eye_off_centre_deg) walk_off += deg > 15.0;
    walk_frames += posed.eye_off_centre_deg.size();
  }
  const double walk_share = double(walk_off) / double(walk_frames);
  std::printf("eyes over 15 deg off-centre: %.4f of the conversation, %.4f of the walk\n", share,
              walk_share);
  EXPECT_LT(share, 0.10);
  EXPECT_LT(walk_share, 0.10);
}

// A viewer 1.6 m away who walks an arc of 120 deg about the character at
// `speed_deg_s`, pauses 1 s, walks back, and so on for `passes` passes,
// facing the character throughout. Keyframes every 10 ms.
RawTrajectory ArcViewer(double speed_deg_s, int passes,
                        std::vector<std::pair<double, double>>* moving) {
  constexpr double kRadius = 1.6, kHalfArcDeg = 60.0, kPauseS = 1.0;
  const double pass_s = 2.0 * kHalfArcDeg / speed_deg_s;
  RawTrajectory raw;
  auto at = [&](double t, double deg) {
    const double a = DegToRad(deg);
    raw.keyframes.push_back({t, Vec3(kRadius * std::sin(a), 1.65, kRadius * std::cos(a)),
                             Quat(Eigen::AngleAxisd(a, Vec3::UnitY()))});
  };
  double t = 0.0;
  for (int p = 0; p < passes; ++p) {
    const double from = p % 2 == 0 ? -kHalfArcDeg : kHalfArcDeg;
    const double sign = p % 2 == 0 ? 1.0 : -1.0;
    at(t, from);
    t += kPauseS;
    moving->emplace_back(t, t + pass_s);
    const int steps = static_cast<int>(std::ceil(pass_s / 0.01));
    for (int k = 0; k <= steps; ++k) {
      at(t + pass_s * k / steps, from + sign * 2.0 * kHalfArcDeg * k / steps);
    }
    t += pass_s + 1e-3;
  }
  at(t + kPauseS, passes % 2 == 0 ? -kHalfArcDeg : kHalfArcDeg);
  return raw;
}

// While the viewer walks (from 0.4 s after each start, past pursuit's
// latency): how far the gaze is from the point it fixates, in degrees. The
// gaze's point on the viewer's face plane (in the face's frame) is followed;
// between saccades (that point moving faster than 20 deg/s) it should stay
// where it landed, 30 ms after the saccade.
// `watched` counts the frames looked at (in runs or not): a gaze that does
// not keep up moves over the face as fast as a saccade and falls out of the
// runs, so the share of frames in runs says whether it was held.
std::vector<double> FixationErrorsDeg(double speed_deg_s, uint64_t seed, size_t* watched) {
  std::vector<std::pair<double, double>> moving;
  const RawTrajectory raw = ArcViewer(speed_deg_s, 8, &moving);
  const ViewerTrajectory viewer(raw);
  const GazeModel model = NaturalModel();
  const GazeTrack track = testing::Bake(model, raw, seed, -1.0, kFps);
  const TrackFrames& f = track.frames;
  const PosedGaze posed(f, model, {DefaultFaceLayout()});
  std::vector<Vec3> on_face(f.size());
  std::vector<double> distance(f.size());
  for (size_t i = 0; i < f.size(); ++i) {
    const ViewerPose pose = viewer.Sample(f.t[i]);
    const Vec3 centre = posed.geometry.FaceCentre(pose, 0);
    const Vec3 normal = pose.rotation * Vec3::UnitZ();
    const Vec3 o = posed.origin[i], d = posed.gaze[i];
    const Vec3 hit = o + d * ((centre - o).dot(normal) / d.dot(normal));
    on_face[i] = pose.rotation.conjugate() * (hit - centre);
    distance[i] = (centre - o).norm();
  }
  auto degrees = [&](size_t i, const Vec3& a, const Vec3& b) {
    return RadToDeg(std::atan2((a - b).norm(), distance[i]));
  };
  std::vector<double> errors;
  const size_t skip = size_t(0.03 * kFps);
  for (const auto& [t0, t1] : moving) {
    size_t i = size_t(std::ceil((t0 + 0.4) * kFps));
    const size_t end = std::min(f.size() - 1, size_t(t1 * kFps));
    *watched += end > i ? end - i : 0;
    while (i < end) {
      // A run between saccades.
      size_t run_end = i;
      while (run_end < end &&
             degrees(run_end, on_face[run_end + 1], on_face[run_end]) * kFps <= 20.0) {
        ++run_end;
      }
      if (run_end > i + skip) {
        const Vec3 anchor = on_face[i + skip];
        for (size_t k = i + skip; k < run_end; ++k)
          errors.push_back(degrees(k, on_face[k], anchor));
      }
      i = run_end + 1;
    }
  }
  return errors;
}

TEST(Pursuit, AViewerWalkingAnArcAt45And90DegPerSecondStaysFixated) {
  for (const double speed : {45.0, 90.0}) {
    std::vector<double> errors;
    size_t watched = 0;
    for (uint64_t seed = 1; seed <= 3; ++seed) {
      const std::vector<double> e = FixationErrorsDeg(speed, seed, &watched);
      errors.insert(errors.end(), e.begin(), e.end());
    }
    const double held = double(errors.size()) / double(watched);
    std::printf(
        "viewer at %.0f deg/s: %.2f of the walk between saccades; off the fixated point "
        "p50 %.2f p95 %.2f max %.2f deg\n",
        speed, held, Percentile(errors, 0.5), Percentile(errors, 0.95), Percentile(errors, 1.0));
    EXPECT_GT(held, 0.7) << speed << " deg/s: the gaze slides over the face";
    EXPECT_LT(Percentile(errors, 0.95), 1.0) << speed << " deg/s";
  }
}

// Twelve seeds of attentive at 60 fps: enough turns to count rates.
const std::deque<ConversationBake>& TurnTakingBakes() {
  static const std::deque<ConversationBake> bakes = [] {
    std::deque<ConversationBake> out;
    for (uint64_t seed = 101; seed <= 112; ++seed) out.emplace_back(AttentiveModel(), seed, 60.0);
    return out;
  }();
  return bakes;
}

bool CharacterSpeaksAt(const Scene& scene, double t) {
  for (const Utterance& u : scene.conversation) {
    if (u.speaker == kCharacterSpeaks && u.t0 <= t && t < u.t1) return true;
  }
  return false;
}

TEST(TurnTaking, ListenersOftenLookAtTheNextSpeakerBeforeTheTurnAndLaterWithAVaryingLatency) {
  const ConversationAttention law = std::get<ConversationAttention>(AttentiveModel().attention);
  size_t turns = 0, anticipated = 0;
  std::vector<double> late_s;
  for (const ConversationBake& bake : TurnTakingBakes()) {
    const TrackFrames& f = bake.track.frames;
    const Scene& scene = bake.loaded.scene;
    const double fps = bake.fps;
    auto frame = [&](double t) { return std::min(f.size() - 1, size_t(std::max(0.0, t) * fps)); };
    const std::vector<Utterance>& conversation = scene.conversation;
    for (size_t u = 1; u < conversation.size(); ++u) {
      const Utterance& turn = conversation[u];
      const Utterance& before = conversation[u - 1];
      // A turn passing from someone else to this person, the character silent around it.
      if (turn.speaker == kCharacterSpeaks || before.speaker == kCharacterSpeaks ||
          before.speaker == turn.speaker || turn.t1 + 2.0 > f.t.back()) {
        continue;
      }
      const double window = law.anticipation_max_s + 0.05;
      bool silent = true;
      for (double t = turn.t0 - window; t < turn.t0 + 1.0; t += 0.01) {
        silent = silent && !CharacterSpeaksAt(scene, t);
      }
      if (!silent) continue;
      // Not already on the new speaker as the window opens.
      const size_t open = frame(turn.t0 - window);
      if (f.gaze_target[open] == turn.speaker && !f.gaze_averted[open]) continue;
      std::optional<double> arrival;
      for (size_t i = open; i < frame(turn.t0 + 2.0); ++i) {
        if (f.gaze_target[i] == turn.speaker && !f.gaze_averted[i]) {
          arrival = f.t[i];
          break;
        }
      }
      if (!arrival) continue;
      ++turns;
      if (*arrival < turn.t0) {
        ++anticipated;
      } else {
        late_s.push_back(*arrival - turn.t0);
      }
    }
  }
  const double share = double(anticipated) / double(std::max<size_t>(turns, 1));
  std::printf(
      "%zu turns: %.2f anticipated (stated %.2f); after the turn: median %.3f s, "
      "p10 %.3f, p90 %.3f, sd %.3f\n",
      turns, share, law.anticipation_share, Percentile(late_s, 0.5), Percentile(late_s, 0.1),
      Percentile(late_s, 0.9), SdOf(late_s));
  ASSERT_GT(turns, 100u);
  // Binomial: 0.4 of 100+ turns has a standard error under 0.05.
  EXPECT_NEAR(share, law.anticipation_share, 0.1);
  // The others arrive after the latency, log-normal of mean 0.3 s (its median
  // exp(-sigma^2 / 2) of that), not like clockwork.
  const double sigma2 = std::log1p(law.speaker_latency_cv * law.speaker_latency_cv);
  EXPECT_NEAR(Percentile(late_s, 0.5), law.speaker_latency_s * std::exp(-sigma2 / 2.0), 0.06);
  EXPECT_GT(SdOf(late_s), 0.05);
}

TEST(TurnTaking, TheSpeakerLooksAtAListenerAsAnUtteranceEnds) {
  size_t end_on = 0, end_frames = 0, all_on = 0, all_frames = 0;
  for (const ConversationBake& bake : TurnTakingBakes()) {
    const TrackFrames& f = bake.track.frames;
    for (const Utterance& u : bake.loaded.scene.conversation) {
      if (u.speaker != kCharacterSpeaks || u.t1 > f.t.back()) continue;
      for (size_t i = size_t(u.t0 * bake.fps); i < size_t(u.t1 * bake.fps); ++i) {
        const bool on = bake.IsPerson(f.gaze_target[i]) && !f.gaze_averted[i];
        all_on += on;
        ++all_frames;
        if (f.t[i] >= u.t1 - 1.0) end_on += on, ++end_frames;
      }
    }
  }
  const double end_share = double(end_on) / double(end_frames);
  const double share = double(all_on) / double(all_frames);
  std::printf("speaking: on a listener %.2f of the time, %.2f in the last second\n", share,
              end_share);
  // Kendon (1967): speakers look up at the listener as they finish.
  EXPECT_GT(end_share, share + 0.2);
  EXPECT_GT(end_share, 0.6);
}

TEST(TurnTaking, TheCharacterBlinksMoreWhileSpeakingThanWhileListening) {
  double speaking_s = 0.0, listening_s = 0.0;
  size_t speaking_blinks = 0, listening_blinks = 0;
  for (const ConversationBake& bake : TurnTakingBakes()) {
    const TrackFrames& f = bake.track.frames;
    const Scene& scene = bake.loaded.scene;
    for (size_t i = 1; i < f.size(); ++i) {
      const bool speaking = CharacterSpeaksAt(scene, f.t[i]);
      bool listening = false;
      for (const Utterance& u : scene.conversation) {
        listening = listening || (u.speaker != kCharacterSpeaks && u.t0 <= f.t[i] && f.t[i] < u.t1);
      }
      listening = listening && !speaking;
      const double dt = f.t[i] - f.t[i - 1];
      const bool onset = f.blink[i - 1] < 0.2 && f.blink[i] >= 0.2;  // the lids start to close
      if (speaking) speaking_s += dt, speaking_blinks += onset;
      if (listening) listening_s += dt, listening_blinks += onset;
    }
  }
  const double speaking_rate = 60.0 * double(speaking_blinks) / speaking_s;
  const double listening_rate = 60.0 * double(listening_blinks) / listening_s;
  std::printf("blinks per minute: %.1f speaking (%zu), %.1f listening (%zu)\n", speaking_rate,
              speaking_blinks, listening_rate, listening_blinks);
  // Bentivoglio et al. (1997): about 26 a minute talking, 17 at rest; the
  // model's factor is 1.5 (gaze-evoked blinks come on top of both).
  EXPECT_GT(speaking_rate, 1.2 * listening_rate);
}

}  // namespace
}  // namespace gazebake
