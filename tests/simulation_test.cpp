#include "gazebake/simulation.h"

#include <gtest/gtest-spi.h>
#include <gtest/gtest.h>

#include <functional>

#include <algorithm>
#include <cmath>

#include "gazebake_io/track_io.h"
#include "test_support.h"

namespace gazebake {
namespace {

using testing::Bake;
using testing::ExpectSameFrames;
using testing::SameEvents;
using testing::StillViewer;
using testing::Walkaround;

std::vector<GazeEvent> EventsOf(const GazeTrack& track, EventType type) {
  std::vector<GazeEvent> out;
  for (const GazeEvent& e : track.events) {
    if (e.type == type) out.push_back(e);
  }
  return out;
}

// The aim error (ACL-style named metric): the angle between where an eye points
// in a frame and the direction from that eye to the centre of the region of the
// fixation at that time, over fixation frames whose target is inside the eye range.
struct AimError {
  double worst_deg = 0.0;
  double worst_t = 0.0;
  size_t frames_checked = 0;
  size_t frames_with_head_moving = 0;  // where the VOR keeps the gaze on the target
};

AimError MeasureAimError(const GazeTrack& track, const RawTrajectory& raw, double eye_range_deg) {
  const ViewerTrajectory viewer(raw);
  const FaceLayout layout = DefaultFaceLayout();
  const CharacterHead character = DefaultCharacterHead();
  const TrackFrames& f = track.frames;
  AimError result;
  size_t frame = 0;
  for (const GazeEvent& fixation : EventsOf(track, EventType::kFixation)) {
    if (!fixation.region) continue;
    while (frame < f.size() && f.t[frame] < fixation.t0) ++frame;
    for (size_t i = frame; i < f.size() && f.t[i] <= fixation.t1; ++i) {
      const ViewerPose pose = viewer.Sample(f.t[i]);
      const Vec3 target = pose.position + pose.rotation * (layout.tracked_to_origin +
                                                           layout.Offset(*fixation.region));
      const Quat head = character.body_rotation * f.head_rotation[i];
      // Targets near or past the eye range are not reachable by the eyes alone
      // (the range limits the gaze from the point between the eyes).
      const Vec3 cyclopean =
          character.head_pivot +
          head * (0.5 * (character.left_eye_offset + character.right_eye_offset));
      const Vec3 target_in_head = head.conjugate() * (target - cyclopean).normalized();
      if (RadToDeg(AngleBetween(target_in_head, Vec3::UnitZ())) > eye_range_deg - 0.5) continue;
      for (int eye = 0; eye < 2; ++eye) {
        const Vec3 centre = character.head_pivot + head * (eye == 0 ? character.left_eye_offset
                                                                    : character.right_eye_offset);
        const Quat& local = eye == 0 ? f.left_eye_rotation[i] : f.right_eye_rotation[i];
        const Vec3 wanted = (target - centre).normalized();
        // Each eye has the range too: with near targets one eye reaches it first.
        if (RadToDeg(AngleBetween(head.conjugate() * wanted, Vec3::UnitZ())) >
            eye_range_deg - 0.5) {
          continue;
        }
        const double error = RadToDeg(AngleBetween(head * (local * Vec3::UnitZ()), wanted));
        ++result.frames_checked;
        if (i > 0 && std::fabs(f.head_yaw_deg[i] - f.head_yaw_deg[i - 1]) > 0.1) {
          ++result.frames_with_head_moving;
        }
        if (error > result.worst_deg) {
          result.worst_deg = error;
          result.worst_t = f.t[i];
        }
      }
    }
  }
  return result;
}

void AppendFrames(const TrackFrames& piece, TrackFrames& all) {
  auto append = [](const auto& from, auto& to) { to.insert(to.end(), from.begin(), from.end()); };
  append(piece.t, all.t);
  append(piece.eye_yaw_deg, all.eye_yaw_deg);
  append(piece.eye_pitch_deg, all.eye_pitch_deg);
  append(piece.head_yaw_deg, all.head_yaw_deg);
  append(piece.head_pitch_deg, all.head_pitch_deg);
  append(piece.blink, all.blink);
  append(piece.gaze_face_x, all.gaze_face_x);
  append(piece.gaze_face_y, all.gaze_face_y);
  append(piece.left_eye_rotation, all.left_eye_rotation);
  append(piece.right_eye_rotation, all.right_eye_rotation);
  append(piece.head_rotation, all.head_rotation);
  append(piece.torso_yaw_deg, all.torso_yaw_deg);
  append(piece.torso_rotation, all.torso_rotation);
  append(piece.lid_pitch_deg, all.lid_pitch_deg);
  append(piece.head_roll_deg, all.head_roll_deg);
}

class EveryPreset : public ::testing::TestWithParam<const char*> {};

TEST_P(EveryPreset, SameInputsAndSeedGiveByteIdenticalTracks) {
  const GazeModel model = PresetModel(GetParam()).value();
  const RawTrajectory raw = Walkaround();
  io::TrackHeader header;
  const std::string a = io::TrackToJson(Bake(model, raw, 11), header);
  EXPECT_EQ(a, io::TrackToJson(Bake(model, raw, 11), header));
  EXPECT_NE(a, io::TrackToJson(Bake(model, raw, 12), header));
}

TEST_P(EveryPreset, EventTimesDoNotDependOnTheFrameRate) {
  const GazeModel model = PresetModel(GetParam()).value();
  const RawTrajectory raw = Walkaround();
  const GazeTrack at24 = Bake(model, raw, 5, -1, 24);
  const GazeTrack at30 = Bake(model, raw, 5, -1, 30);
  const GazeTrack at60 = Bake(model, raw, 5, -1, 60);
  EXPECT_TRUE(SameEvents(at24.events, at30.events));
  EXPECT_TRUE(SameEvents(at30.events, at60.events));
  EXPECT_EQ(at24.frames.size(), 40u * 24 + 1);
  EXPECT_EQ(at60.frames.size(), 40u * 60 + 1);
  // And the poses agree where the frames coincide (t = k / 6 s).
  for (size_t k = 0; k < at30.frames.size(); k += 5) {
    ASSERT_NEAR(at30.frames.eye_yaw_deg[k], at60.frames.eye_yaw_deg[2 * k], 1e-9);
    ASSERT_NEAR(at30.frames.head_yaw_deg[k], at24.frames.head_yaw_deg[k * 4 / 5], 1e-9);
    ASSERT_NEAR(at30.frames.blink[k], at60.frames.blink[2 * k], 1e-12);
  }
}

// Skipping the steps in which nothing can change (BakeSettings::skip_still_steps)
// changes no bit of any event or frame: for a viewer who stands still, one who
// stands, steps aside and stands again, and the walkaround (always moving,
// walking behind the character: head shifts).
TEST_P(EveryPreset, SkippingStillStepsChangesNoBit) {
  const GazeModel model = PresetModel(GetParam()).value();
  RawTrajectory steps_aside;
  const Vec3 here(0.0, 1.65, 1.2), there(0.5, 1.6, 1.0);
  const Quat turned(Eigen::AngleAxisd(0.4, Vec3::UnitY()));
  steps_aside.keyframes = {{0.0, here, Quat::Identity()},
                           {20.0, here, Quat::Identity()},
                           {23.0, there, turned},
                           {60.0, there, turned}};
  const RawTrajectory still = StillViewer(120.0);
  const RawTrajectory walkaround = Walkaround();
  for (const RawTrajectory* raw :
       std::initializer_list<const RawTrajectory*>{&still, &steps_aside, &walkaround}) {
    const ViewerTrajectory viewer(*raw);
    GazeTrack tracks[2];
    for (const bool skip : {false, true}) {
      BakeSpec spec;
      spec.model = model;
      spec.settings.seed = 9;
      spec.settings.fps = 60.0;
      spec.settings.duration_s = viewer.EndTime();
      spec.settings.skip_still_steps = skip;
      ASSERT_TRUE(ValidateBake(spec, viewer).ok());
      tracks[skip] = RunBake(spec, viewer);
    }
    const GazeTrack& every = tracks[0];
    const GazeTrack& skipped = tracks[1];
    EXPECT_EQ(every.simulated_steps, std::llround(viewer.EndTime() * 1000.0));
    EXPECT_EQ(every.events.size(), skipped.events.size());
    // Models whose eyes hold a fixation exactly skip most steps while the
    // head rests, fewer while the viewer walks round and the head turns.
    // natural's fixational drift and idle sway move on every step, so it
    // skips none: a change that makes it skip (or skip wrongly) shows here,
    // and the frames below say whether the skipping kept the bits.
    if (std::string(GetParam()) == "natural") {
      EXPECT_EQ(skipped.simulated_steps, every.simulated_steps);
    } else if (raw == &walkaround) {
      EXPECT_LT(skipped.simulated_steps, every.simulated_steps * 9 / 10);
    } else {
      EXPECT_LT(skipped.simulated_steps, every.simulated_steps / 2);
    }
    std::printf("%s: %lld of %lld steps\n", GetParam(), skipped.simulated_steps,
                every.simulated_steps);
    ASSERT_TRUE(SameEvents(every.events, skipped.events));
    ExpectSameFrames(every.frames, skipped.frames);
  }
}

// A bake run in chunks (BakeRun) gives RunBake's frames and events to the bit,
// whatever the chunk: one frame (a chunk's first frame is computed afresh
// where a held fixation would repeat the frame before it), a few, many; the
// still viewer's frames are mostly repeats.
TEST_P(EveryPreset, BakingInChunksChangesNoBit) {
  const GazeModel model = PresetModel(GetParam()).value();
  const RawTrajectory still = StillViewer(30.0);
  const RawTrajectory walkaround = Walkaround();
  for (const RawTrajectory* raw :
       std::initializer_list<const RawTrajectory*>{&still, &walkaround}) {
    const ViewerTrajectory viewer(*raw);
    BakeSpec spec;
    spec.model = model;
    spec.settings.seed = 4;
    spec.settings.fps = 60.0;
    spec.settings.duration_s = viewer.EndTime();
    ASSERT_TRUE(ValidateBake(spec, viewer).ok());
    const GazeTrack whole = RunBake(spec, viewer);
    for (const size_t chunk : {size_t{1}, size_t{7}, size_t{1000}}) {
      BakeRun run(spec, viewer);
      TrackFrames all, piece;
      size_t chunks = 0;
      for (bool more = true; more;) {
        more = run.NextFrames(chunk, piece);
        if (more) {
          EXPECT_GE(piece.size(), chunk);
        }
        AppendFrames(piece, all);
        ++chunks;
      }
      const GazeTrack events = run.Finish();
      EXPECT_TRUE(events.frames.t.empty());
      EXPECT_EQ(events.simulated_steps, whole.simulated_steps);
      // (Skipped steps may put out many frames at once: a chunk is at least
      // as asked, up to the frames of a held fixation more.)
      EXPECT_GT(chunks, 1u) << chunk;
      ASSERT_TRUE(SameEvents(whole.events, events.events)) << chunk;
      ExpectSameFrames(whole.frames, all);
    }
    // Events taken as they become final, then Finish's: RunBake's, in order;
    // none taken later starts before the time given for those taken earlier.
    for (const size_t chunk : {size_t{1}, size_t{500}}) {
      BakeRun run(spec, viewer);
      TrackFrames piece;
      std::vector<GazeEvent> taken;
      std::vector<double> bounds;  // per event taken: the bound given with it
      size_t takes_with_events = 0;
      std::vector<double> blink_starts;
      for (const GazeEvent& event : whole.events) {
        if (event.type == EventType::kBlink) blink_starts.push_back(event.t0);
      }
      for (bool more = true; more;) {
        more = run.NextFrames(chunk, piece);
        // Every blink that starts by the last frame out is known, in order.
        const std::vector<BlinkStart>& blinks = run.BlinksSoFar();
        const size_t due = size_t(std::upper_bound(blink_starts.begin(), blink_starts.end(),
                                                   piece.t.empty() ? -1e300 : piece.t.back()) -
                                  blink_starts.begin());
        ASSERT_GE(blinks.size(), due);
        for (size_t i = 0; i < due; ++i) ASSERT_EQ(blinks[i].t0, blink_starts[i]);
        const size_t before = taken.size();
        const double bound = run.TakeEvents(taken);
        for (size_t i = before; i < taken.size(); ++i) EXPECT_LT(taken[i].t0, bound);
        takes_with_events += taken.size() > before;
        bounds.resize(taken.size(), bound);
        for (size_t i = 0; i < before; ++i) {
          ASSERT_LE(bounds[i], bound) << "the bound went back";
        }
      }
      const GazeTrack rest = run.Finish();
      for (size_t i = 0; i + 1 < bounds.size(); ++i) {
        // An event taken later starts no earlier than the earlier take's bound.
        if (bounds[i + 1] > bounds[i]) {
          EXPECT_GE(taken[i + 1].t0, bounds[i]) << i;
        }
      }
      // They come out along the way, once the first fixation has ended
      // (face-tracking's one fixation lasts the bake, and holds back the rest).
      if (std::count_if(whole.events.begin(), whole.events.end(), [](const GazeEvent& event) {
            return event.type == EventType::kFixation;
          }) > 1) {
        EXPECT_GT(takes_with_events, 1u) << chunk;
      }
      taken.insert(taken.end(), rest.events.begin(), rest.events.end());
      ASSERT_TRUE(SameEvents(whole.events, taken)) << chunk;
    }
  }
}

// Steps taken from a SharedSteps (a batch's variants share one) give RunBake's
// frames and events to the bit: still and walking viewers, a walking body;
// seeds and models differing from the spec it was made for. One that does not
// fit the bake (another window, head pivot, layout or body motion) is not
// used, and the bake is the same.
TEST_P(EveryPreset, SharedStepsChangeNoBit) {
  const GazeModel model = PresetModel(GetParam()).value();
  const RawTrajectory still = StillViewer(20.0);
  const RawTrajectory walkaround = Walkaround();
  BodyMotion walking;
  walking.rest = {Vec3(0, 1.45, 0), Quat::Identity()};
  for (double t : {0.0, 6.0, 12.0, 30.0}) {
    walking.poses.keyframes.push_back(
        {t, Vec3(0.05 * t, 1.45, 0.0), Quat(Eigen::AngleAxisd(0.02 * t, Vec3::UnitY()))});
  }
  for (const RawTrajectory* raw :
       std::initializer_list<const RawTrajectory*>{&still, &walkaround}) {
    const ViewerTrajectory viewer(*raw);
    const TargetTrajectories targets{&viewer};
    for (const bool body_moves : {false, true}) {
      BakeSpec made_for;
      made_for.model = PaperModel();
      made_for.settings.seed = 1;
      made_for.settings.fps = 60.0;
      made_for.settings.duration_s = std::min(viewer.EndTime(), 20.0);
      if (body_moves) made_for.body_motion = walking;
      ASSERT_TRUE(ValidateBake(made_for, targets).ok());
      const SharedSteps shared(made_for, targets);
      BakeSpec spec = made_for;
      spec.model = model;
      spec.settings.seed = 9;
      ASSERT_TRUE(shared.Fits(spec, targets));
      const GazeTrack alone = RunBake(spec, targets);
      const GazeTrack sharing = RunBake(spec, targets, shared);
      ASSERT_TRUE(SameEvents(alone.events, sharing.events)) << body_moves;
      ExpectSameFrames(alone.frames, sharing.frames);
      EXPECT_EQ(alone.simulated_steps, sharing.simulated_steps);

      std::vector<BakeSpec> misfits(4, spec);
      misfits[0].settings.duration_s -= 0.5;
      misfits[1].character.head_pivot.y() += 0.01;
      misfits[2].layout.region_offsets[RegionIndex(Region::kPN)].z() += 0.001;
      if (body_moves) {
        misfits[3].body_motion->poses.keyframes[1].position.x() += 0.01;
      } else {
        misfits[3].body_motion = walking;
      }
      for (const BakeSpec& misfit : misfits) {
        EXPECT_FALSE(shared.Fits(misfit, targets));
        const GazeTrack expected = RunBake(misfit, targets);
        const GazeTrack got = RunBake(misfit, targets, shared);
        ASSERT_TRUE(SameEvents(expected.events, got.events));
        ExpectSameFrames(expected.frames, got.frames);
      }
      const ViewerTrajectory copy(*raw);
      EXPECT_FALSE(shared.Fits(spec, TargetTrajectories{&copy}));
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Presets, EveryPreset,
                         ::testing::Values("paper", "natural", "simple", "face-tracking", "random"),
                         [](const ::testing::TestParamInfo<const char*>& param_info) {
                           std::string name = param_info.param;
                           for (char& c : name) {
                             if (c == '-') c = '_';
                           }
                           return name;
                         });

// A viewer who jumps 0.3 m sideways at t = 5 s, looked at by the face-tracking
// model: the paper's eyes follow within the step; with smooth pursuit they
// lag, and a catch-up saccade comes after the pursuit's latency.
TEST(Bake, SmoothPursuitReactsToAJumpingViewerAfterItsLatency) {
  RawTrajectory raw;
  const Vec3 before(0.0, 1.65, 1.2), after(0.3, 1.65, 1.2);
  raw.keyframes = {{0.0, before, Quat::Identity()},
                   {5.0, before, Quat::Identity()},
                   {5.001, after, Quat::Identity()},
                   {10.0, after, Quat::Identity()}};
  GazeModel model = FaceTrackingModel();
  model.blinks.spontaneous = false;
  const GazeTrack locked = Bake(model, raw, 1, 10.0, 100.0);
  model.pursuit = SmoothPursuit{};
  model.saccade = MainSequenceSaccadeLaw{};
  const GazeTrack pursuing = Bake(model, raw, 1, 10.0, 100.0);
  const size_t k = 510;  // t = 5.1 s
  ASSERT_NEAR(locked.frames.t[k], 5.1, 1e-9);
  auto off_nose_mm = [&](const GazeTrack& track) {
    const Vec3 nose = DefaultFaceLayout().Offset(Region::kPN);
    return 1000.0 * std::hypot(track.frames.gaze_face_x[k] - nose.x(),
                               track.frames.gaze_face_y[k] - nose.y());
  };
  EXPECT_LT(off_nose_mm(locked), 1.0);
  EXPECT_GT(off_nose_mm(pursuing), 10.0);
  std::vector<double> catch_ups;
  for (const GazeEvent& e : pursuing.events) {
    if (e.type == EventType::kSaccade) catch_ups.push_back(e.t0);
  }
  ASSERT_EQ(catch_ups.size(), 1u);
  EXPECT_GE(catch_ups[0] - 5.0, 0.15);
  EXPECT_LE(catch_ups[0] - 5.0, 0.25);
  // After it the eyes are on the nose again.
  EXPECT_LT(
      1000.0 * std::hypot(
                   pursuing.frames.gaze_face_x[600] - DefaultFaceLayout().Offset(Region::kPN).x(),
                   pursuing.frames.gaze_face_y[600] - DefaultFaceLayout().Offset(Region::kPN).y()),
      1.0);
}

TEST(Bake, ChangingBlinkSettingsLeavesFixationsUnchanged) {
  const RawTrajectory raw = Walkaround();
  GazeModel other = PaperModel();
  other.blinks.interval_mean_s = 2.0;
  other.blinks.close_s = 0.1;
  other.blinks.refractory_s = 1.0;
  other.blinks.on_gaze_shift = false;
  const GazeTrack a = Bake(PaperModel(), raw, 3);
  const GazeTrack b = Bake(other, raw, 3);
  EXPECT_TRUE(SameEvents(EventsOf(a, EventType::kFixation), EventsOf(b, EventType::kFixation)));
  EXPECT_TRUE(SameEvents(EventsOf(a, EventType::kSaccade), EventsOf(b, EventType::kSaccade)));
  EXPECT_FALSE(SameEvents(EventsOf(a, EventType::kBlink), EventsOf(b, EventType::kBlink)));
  EXPECT_EQ(a.frames.eye_yaw_deg, b.frames.eye_yaw_deg);
}

TEST(Bake, EventsAreOrderedAndInsideTheBake) {
  const GazeTrack track = Bake(PaperModel(), Walkaround(), 9);
  double previous = -1;
  for (const GazeEvent& e : track.events) {
    ASSERT_GE(e.t0, previous);
    ASSERT_LE(e.t0, e.t1);
    ASSERT_GE(e.t0, 0.0);
    ASSERT_LE(e.t1, 40.0);
    previous = e.t0;
  }
  // Fixations and saccades alternate without gaps: each fixation starts where the
  // saccade that reached it ends.
  double gaze_time = 0.0;
  for (const GazeEvent& e : track.events) {
    if (e.type != EventType::kFixation && e.type != EventType::kSaccade) continue;
    ASSERT_NEAR(e.t0, gaze_time, 1e-12);
    gaze_time = e.t1;
  }
  EXPECT_DOUBLE_EQ(gaze_time, 40.0);
}

TEST(Bake, WalkingViewerTurnsTheHeadWithinLimitsAndBringsGazeShiftBlinks) {
  const RawTrajectory raw = Walkaround();
  const GazeModel model = PaperModel();
  const GazeTrack track = Bake(model, raw, 1);
  const auto& yaw = track.frames.head_yaw_deg;
  const double max_yaw = *std::max_element(yaw.begin(), yaw.end());
  const double min_yaw = *std::min_element(yaw.begin(), yaw.end());
  // The viewer goes to 110 degrees left and 70 right.
  EXPECT_NEAR(max_yaw, model.head.yaw_limit_deg, 1e-6);  // the neck reaches its limit
  EXPECT_LT(min_yaw, -50.0);
  EXPECT_GE(min_yaw, -model.head.yaw_limit_deg);
  for (double pitch : track.frames.head_pitch_deg) {
    ASSERT_LE(std::fabs(pitch), model.head.pitch_limit_deg);
  }
  EXPECT_GE(EventsOf(track, EventType::kHeadShift).size(), 3u);
  size_t gaze_shift_blinks = 0;
  for (const GazeEvent& blink : EventsOf(track, EventType::kBlink)) {
    gaze_shift_blinks += blink.cause == BlinkCause::kGazeShift;
  }
  EXPECT_GE(gaze_shift_blinks, 2u);
  // Eyes stay within their range even when the viewer is beyond the neck's reach.
  for (size_t i = 0; i < track.frames.size(); ++i) {
    const double angle = std::hypot(track.frames.eye_yaw_deg[i], track.frames.eye_pitch_deg[i]);
    ASSERT_LE(RadToDeg(AngleBetween(YawPitchDirection({DegToRad(track.frames.eye_yaw_deg[i]),
                                                       DegToRad(track.frames.eye_pitch_deg[i])}),
                                    Vec3::UnitZ())),
              model.eye_range_deg + 1e-9)
        << "t=" << track.frames.t[i] << " " << angle;
    for (const Quat* q :
         {&track.frames.left_eye_rotation[i], &track.frames.right_eye_rotation[i]}) {
      ASSERT_LE(RadToDeg(AngleBetween(*q * Vec3::UnitZ(), Vec3::UnitZ())),
                model.eye_range_deg + 1e-9);
    }
  }
}

TEST(Bake, EyesPointAtTheFixatedRegion) {
  const RawTrajectory raw = Walkaround();
  const GazeModel model = PaperModel();
  const GazeTrack track = Bake(model, raw, 2);
  const AimError error = MeasureAimError(track, raw, model.eye_range_deg);
  // Measured 0.034 degrees (seed 2): frames interpolate 1 ms steps of a moving
  // viewer and head, and a frame just after a saccade's end can lie up to
  // finish_threshold_deg (0.1) off.
  EXPECT_GT(error.frames_checked, 1500u);
  EXPECT_GT(error.frames_with_head_moving, 100u);  // the head turns under resting eyes
  EXPECT_LT(error.worst_deg, 0.05) << "worst at t=" << error.worst_t;
}

TEST(Bake, StillViewerEyesPointAtTheRegionAlmostExactly) {
  const RawTrajectory raw = StillViewer(30);
  const GazeTrack track = Bake(PaperModel(), raw, 2);
  const AimError error = MeasureAimError(track, raw, 20.0);
  EXPECT_GT(error.frames_checked, 1000u);
  // Bounded by finish_threshold_deg: a fixation starts once the saccade is that close.
  EXPECT_LT(error.worst_deg, 0.1) << "worst at t=" << error.worst_t;
}

TEST(Bake, ConvergesOnNearTargets) {
  // Each eye aims from its own centre: at 0.7 m the eyes turn inward.
  RawTrajectory raw;
  raw.keyframes.push_back({0.0, Vec3(0, 1.6, 0.7), Quat::Identity()});
  raw.keyframes.push_back({5.0, Vec3(0, 1.6, 0.7), Quat::Identity()});
  const GazeTrack track = Bake(FaceTrackingModel(), raw, 0);
  const Vec3 left = track.frames.left_eye_rotation[10] * Vec3::UnitZ();
  const Vec3 right = track.frames.right_eye_rotation[10] * Vec3::UnitZ();
  // The left eye is at +X: it turns toward -X, the right eye toward +X.
  EXPECT_LT(left.x(), 0.0);
  EXPECT_GT(right.x(), 0.0);
  EXPECT_NEAR(RadToDeg(AngleBetween(left, right)), RadToDeg(2 * std::atan(0.032 / 0.64)), 0.3);
}

TEST(Bake, TrajectoryWindowIsChecked) {
  const ViewerTrajectory viewer(StillViewer(10));
  BakeSpec spec;
  spec.model = PaperModel();
  spec.settings.start_s = 2;
  spec.settings.duration_s = 9;
  Status s = ValidateBake(spec, viewer);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("after the viewer trajectory ends"), std::string::npos);
  spec.settings.start_s = -1;
  spec.settings.duration_s = 2;
  EXPECT_NE(ValidateBake(spec, viewer).message().find("before"), std::string::npos);
  spec.settings.start_s = 0;
  spec.settings.fps = 0;
  EXPECT_NE(ValidateBake(spec, viewer).message().find("fps"), std::string::npos);
  spec.settings.fps = 30;
  spec.settings.duration_s = 0;
  EXPECT_NE(ValidateBake(spec, viewer).message().find("duration"), std::string::npos);
}

TEST(Bake, StartOffsetBakesAWindow) {
  const RawTrajectory raw = StillViewer(20);
  const ViewerTrajectory viewer(raw);
  BakeSpec spec;
  spec.model = PaperModel();
  spec.settings.start_s = 5;
  spec.settings.duration_s = 2;
  const GazeTrack track = RunBake(spec, viewer);
  EXPECT_EQ(track.frames.size(), 61u);
  EXPECT_DOUBLE_EQ(track.frames.t.front(), 5.0);
  EXPECT_DOUBLE_EQ(track.frames.t.back(), 7.0);
  EXPECT_DOUBLE_EQ(track.events.front().t0, 5.0);
}

// Simulation step error (named metric): the same bake at 1 kHz and 4 kHz
// internal rate. Fixation durations are exact at any rate; a saccade's end is
// solved exactly for a still target but integrated for a moving one, so saccade
// durations differ by a fraction of a step. Absolute times accumulate those
// differences, so the metric is per event.
TEST(Bake, SimulationRateErrorIsSmall) {
  const RawTrajectory raw = Walkaround();
  const ViewerTrajectory viewer(raw);
  BakeSpec spec;
  spec.model = PaperModel();
  spec.settings.seed = 4;
  spec.settings.duration_s = 40;
  const GazeTrack coarse = RunBake(spec, viewer);
  spec.settings.simulation_rate_hz = 4000;
  const GazeTrack fine = RunBake(spec, viewer);
  const auto fixations_a = EventsOf(coarse, EventType::kFixation);
  const auto fixations_b = EventsOf(fine, EventType::kFixation);
  const size_t n = std::min(fixations_a.size(), fixations_b.size()) - 1;  // last is truncated
  ASSERT_GT(n, 150u);
  for (size_t i = 0; i < n; ++i) {
    ASSERT_EQ(fixations_a[i].region, fixations_b[i].region);
    ASSERT_NEAR(fixations_a[i].t1 - fixations_a[i].t0, fixations_b[i].t1 - fixations_b[i].t0, 1e-9);
  }
  const auto saccades_a = EventsOf(coarse, EventType::kSaccade);
  const auto saccades_b = EventsOf(fine, EventType::kSaccade);
  double worst = 0.0;
  size_t worst_index = 0;
  for (size_t i = 0; i + 1 < std::min(saccades_a.size(), saccades_b.size()); ++i) {
    const double difference =
        std::fabs((saccades_a[i].t1 - saccades_a[i].t0) - (saccades_b[i].t1 - saccades_b[i].t0));
    if (difference > worst) {
      worst = difference;
      worst_index = i;
    }
  }
  // Measured 4.4e-5 s: the saccade end is solved in closed form, so only the
  // head pose under the eyes differs between rates.
  EXPECT_LT(worst, 1e-4) << "worst saccade-duration difference " << worst << " s at saccade "
                         << worst_index << " (t=" << saccades_a[worst_index].t0 << ")";
}

TEST(SimpleModel, CyclesNoseRightEyeLeftEyeWithTheStudysDurations) {
  const GazeTrack track = Bake(SimpleModel(), StillViewer(30), 0);
  const auto fixations = EventsOf(track, EventType::kFixation);
  ASSERT_GT(fixations.size(), 40u);
  const Region cycle[] = {Region::kPN, Region::kPRE, Region::kPLE};
  const double durations[] = {0.45942, 0.40821, 0.40821};
  for (size_t i = 0; i < fixations.size(); ++i) {
    ASSERT_EQ(fixations[i].region, cycle[i % 3]) << i;
    if (fixations[i].truncated) continue;
    ASSERT_NEAR(fixations[i].t1 - fixations[i].t0, durations[i % 3], 1e-9) << i;
  }
}

TEST(FaceTrackingModel, LooksOnlyAtTheNose) {
  const GazeTrack track = Bake(FaceTrackingModel(), Walkaround(), 0);
  const auto fixations = EventsOf(track, EventType::kFixation);
  ASSERT_FALSE(fixations.empty());
  for (const GazeEvent& e : fixations) EXPECT_EQ(e.region, Region::kPN);
  EXPECT_TRUE(EventsOf(track, EventType::kSaccade).empty());
}

TEST(RandomModel, JumpsWithinRangeAtIntervalsUpToThreeSeconds) {
  const GazeTrack track = Bake(RandomModel(), StillViewer(600), 0);
  const auto fixations = EventsOf(track, EventType::kFixation);
  ASSERT_GT(fixations.size(), 300u);
  double sum = 0.0;
  size_t complete = 0;
  for (const GazeEvent& e : fixations) {
    EXPECT_FALSE(e.region.has_value());
    EXPECT_LE(std::fabs(RadToDeg(e.eye_rotation.yaw)), 20.0);
    EXPECT_LE(std::fabs(RadToDeg(e.eye_rotation.pitch)), 20.0);
    if (e.truncated) continue;
    const double interval = e.t1 - e.t0;
    ASSERT_GE(interval, 0.0);
    ASSERT_LE(interval, 3.0);
    sum += interval;
    ++complete;
  }
  // Uniform on [0, 3]: mean 1.5, SD sqrt(0.75); 4 standard errors.
  EXPECT_NEAR(sum / complete, 1.5, 4 * std::sqrt(0.75 / complete));
  // Eyes reach the drawn rotation: frames cover yaw and pitch out toward 20 degrees.
  const auto& yaw = track.frames.eye_yaw_deg;
  EXPECT_GT(*std::max_element(yaw.begin(), yaw.end()), 15.0);
  EXPECT_LT(*std::min_element(yaw.begin(), yaw.end()), -15.0);
}

TEST(RandomModel, HeadAlwaysFacesTheViewer) {
  const RawTrajectory raw = Walkaround();
  const GazeTrack track = Bake(RandomModel(), raw, 0);
  const ViewerTrajectory viewer(raw);
  // When the viewer is within the neck's reach and walking slowly, the head
  // follows within a few degrees (t in [0, 8] s: in front, then walking left).
  for (size_t i = 0; i < track.frames.size() && track.frames.t[i] < 8.0; ++i) {
    const Vec3 face =
        viewer.Sample(track.frames.t[i]).position +
        viewer.Sample(track.frames.t[i]).rotation * DefaultFaceLayout().Offset(Region::kPN);
    const YawPitch wanted = DirectionYawPitch(face - DefaultCharacterHead().head_pivot);
    ASSERT_NEAR(track.frames.head_yaw_deg[i], RadToDeg(wanted.yaw), 6.0) << track.frames.t[i];
  }
}

}  // namespace
}  // namespace gazebake

namespace gazebake {
namespace {

// The comparisons behind the "changes no bit" tests see every field: each
// mutation below, of one field, makes two tracks differ.
TEST(TestSupport, SameEventsSeesEveryFieldOfAnEvent) {
  const GazeEvent base;
  std::vector<std::function<void(GazeEvent&)>> mutations = {
      [](GazeEvent& e) { e.type = EventType::kBlink; },
      [](GazeEvent& e) { e.t0 = -0.0; },
      [](GazeEvent& e) { e.t1 = 1e-300; },
      [](GazeEvent& e) { e.truncated = true; },
      [](GazeEvent& e) { e.region = Region::kPN; },
      [](GazeEvent& e) { e.eye_rotation.yaw = 1e-9; },
      [](GazeEvent& e) { e.eye_rotation.pitch = -1e-9; },
      [](GazeEvent& e) { e.from = Region::kPLE; },
      [](GazeEvent& e) { e.to = Region::kPRE; },
      [](GazeEvent& e) { e.cause = BlinkCause::kGazeShift; },
      [](GazeEvent& e) { e.length_scale = std::nextafter(1.0, 2.0); },
      [](GazeEvent& e) { e.closure = 0.5; },
      [](GazeEvent& e) { e.target = 1; },
      [](GazeEvent& e) { e.aversion = Aversion::kUp; },
      [](GazeEvent& e) { e.from_target = 2; },
      [](GazeEvent& e) { e.to_target = 3; },
      [](GazeEvent& e) { e.from_aversion = Aversion::kSide; },
      [](GazeEvent& e) { e.to_aversion = Aversion::kDown; },
  };
  EXPECT_TRUE(testing::SameEvents({base}, {base}));
  for (size_t i = 0; i < mutations.size(); ++i) {
    GazeEvent changed = base;
    mutations[i](changed);
    EXPECT_FALSE(testing::SameEvents({base}, {changed})) << "mutation " << i;
  }
}

TEST(TestSupport, ExpectSameFramesSeesEveryChannelToTheBit) {
  TrackFrames frames;
  frames.t = {0.0};
  EXPECT_NONFATAL_FAILURE(
      {
        TrackFrames changed = frames;
        changed.t = {-0.0};
        testing::ExpectSameFrames(frames, changed);
      },
      "t");
  EXPECT_NONFATAL_FAILURE(
      {
        TrackFrames changed = frames;
        changed.gaze_target = {1};
        testing::ExpectSameFrames(frames, changed);
      },
      "gaze_target");
  EXPECT_NONFATAL_FAILURE(
      {
        TrackFrames changed = frames;
        changed.torso_rotation = {Quat::Identity()};
        testing::ExpectSameFrames(frames, changed);
      },
      "torso_rotation");
}

}  // namespace
}  // namespace gazebake
