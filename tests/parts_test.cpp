// The simulation's parts (core/src/parts), each on its own: what it logs and
// when, against the model's numbers rather than against a replay of the loop.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "gazebake/blink.h"
#include "gazebake/model.h"
#include "parts/eyes.h"
#include "parts/geometry.h"
#include "parts/head.h"
#include "parts/lids.h"
#include "parts/torso.h"
#include "parts/viewer_in_body.h"
#include "test_support.h"

namespace gazebake {
namespace {

TEST(Lids, ABlinkAskedForWhileRefractoryIsDropped) {
  BlinkModel model;
  model.spontaneous = false;
  parts::Lids lids(model, FixedBlinks{}, 1);
  std::vector<GazeEvent> events;
  lids.Start(0.0);
  const double length = BlinkDuration(model);
  lids.Blink(1.0, BlinkCause::kGazeShift, events);
  lids.Blink(1.0 + length + model.refractory_s - 0.01, BlinkCause::kGazeShift, events);
  lids.Blink(1.0 + length + model.refractory_s + 0.01, BlinkCause::kGazeShift, events);
  ASSERT_EQ(events.size(), 2u);
  EXPECT_DOUBLE_EQ(events[0].t1 - events[0].t0, length);
  EXPECT_EQ(events[1].cause, BlinkCause::kGazeShift);
  EXPECT_DOUBLE_EQ(lids.ClosureAt(0.5), 0.0);
  EXPECT_DOUBLE_EQ(lids.ClosureAt(1.0 + model.close_s + 0.5 * model.closed_s), 1.0);
  EXPECT_DOUBLE_EQ(lids.ClosureAt(1.0 + length + 0.1), 0.0);
}

TEST(Lids, SpontaneousBlinksKeepTheirIntervalsAndTheRefractoryTime) {
  const BlinkModel model;
  parts::Lids lids(model, FixedBlinks{}, 7);
  std::vector<GazeEvent> events;
  lids.Start(0.0);
  for (int step = 1; step <= 600; ++step) lids.Advance(step, events);
  ASSERT_GT(events.size(), 100u);
  double sum = 0.0;
  for (size_t i = 1; i < events.size(); ++i) {
    EXPECT_GE(events[i].t0, events[i - 1].t1 + model.refractory_s - 1e-12);
    EXPECT_EQ(events[i].cause, BlinkCause::kSpontaneous);
    sum += events[i].t0 - events[i - 1].t0;
  }
  // Log-normal intervals of mean 3.5 s: 170 of them average within 5%.
  EXPECT_NEAR(sum / double(events.size() - 1), model.interval_mean_s, 0.05 * model.interval_mean_s);
}

TEST(Lids, VariableBlinksVaryInLengthAndDepthAndGazeShiftsBlinkByTheirSize) {
  BlinkModel model;
  const VariableBlinks variation;
  parts::Lids lids(model, variation, 9);
  std::vector<GazeEvent> events;
  lids.Start(0.0);
  for (int step = 1; step <= 7200; ++step) lids.Advance(step, events);  // two hours
  ASSERT_GT(events.size(), 1500u);
  std::vector<double> scales;
  size_t incomplete = 0;
  for (const GazeEvent& e : events) {
    scales.push_back(e.length_scale);
    EXPECT_NEAR(e.t1 - e.t0, BlinkDuration(model) * e.length_scale, 1e-12);
    if (e.closure < 1.0) {
      ++incomplete;
      EXPECT_GE(e.closure, variation.incomplete_closure_min);
      EXPECT_LE(e.closure, 0.95);
    }
  }
  double mean = 0.0, squares = 0.0;
  for (double v : scales) mean += v / double(scales.size());
  for (double v : scales) squares += (v - mean) * (v - mean) / double(scales.size() - 1);
  EXPECT_NEAR(mean, 1.0, 0.03);
  EXPECT_NEAR(std::sqrt(squares) / mean, variation.length_cv, 0.03);
  EXPECT_NEAR(double(incomplete) / double(events.size()), variation.incomplete_share, 0.03);
  // A blink's closed phase reaches its own closure.
  const auto partial = std::find_if(events.begin(), events.end(),
                                    [](const GazeEvent& e) { return e.closure < 1.0; });
  ASSERT_NE(partial, events.end());
  const double closed =
      partial->t0 + (model.close_s + 0.5 * model.closed_s) * partial->length_scale;
  EXPECT_NEAR(lids.ClosureAt(closed), partial->closure, 1e-12);
  // Gaze shifts: a blink about 96% of the time at 33 deg, 8% at 10 deg.
  BlinkModel no_spontaneous;
  no_spontaneous.spontaneous = false;
  for (const auto& [degrees, expected] : {std::pair{33.0, 0.963}, std::pair{10.0, 0.076}}) {
    parts::Lids shifts(no_spontaneous, variation, 4);
    std::vector<GazeEvent> blinks;
    shifts.Start(0.0);
    for (int k = 0; k < 2000; ++k) shifts.GazeShift(10.0 * k, degrees, blinks);
    EXPECT_NEAR(double(blinks.size()) / 2000.0, expected, 0.02) << degrees;
  }
}

TEST(ExponentialSaccade, EndsWhenWhatRemainsReachesTheThreshold) {
  const ExponentialSaccadeLaw model;
  parts::ExponentialSaccade saccade(model);
  const double threshold = DegToRad(model.finish_threshold_deg);
  for (double degrees : {1.0, 5.0, 20.0, 40.0}) {
    const double remaining = DegToRad(degrees);
    const double end = saccade.Start(2.0, remaining);
    EXPECT_NEAR(remaining * saccade.Left(end - 2.0), threshold, 1e-12) << degrees;
    EXPECT_GT(end, 2.0);
  }
  EXPECT_EQ(saccade.Start(2.0, 0.5 * threshold), 2.0);  // already there
  // Longer for larger amplitudes, as the paper's law gives.
  EXPECT_LT(saccade.Start(0.0, DegToRad(4.0)), saccade.Start(0.0, DegToRad(7.0)));
}

TEST(MainSequenceSaccade, DurationPeakSpeedAndPeakTimeFollowTheLaw) {
  const MainSequenceSaccadeLaw law;
  parts::MainSequenceSaccade saccade(law, 1);
  double worst_peak_error = 0.0, worst_at = 0.0;
  for (double degrees : {0.5, 2.0, 5.0, 10.0, 20.0, 40.0}) {
    const double end = saccade.Start(1.0, DegToRad(degrees));
    const double duration = law.duration_base_s + law.duration_per_deg_s * degrees;
    EXPECT_NEAR(end - 1.0, duration, 1e-12) << degrees;
    EXPECT_EQ(saccade.Left(0.0), 1.0);
    EXPECT_EQ(saccade.Left(duration), 0.0);
    // The speed, by differences at 0.1% of the duration.
    const double dt = duration / 1000.0;
    double peak = 0.0, peak_at = 0.0, previous = 1.0;
    for (int k = 1; k <= 1000; ++k) {
      const double left = saccade.Left(k * dt);
      EXPECT_LE(left, previous + 1e-15) << "moves back at " << degrees << " deg";
      const double speed = degrees * (previous - left) / dt;
      if (speed > peak) peak = speed, peak_at = (k - 0.5) / 1000.0;
      previous = left;
    }
    const double wanted =
        law.peak_speed_max_deg_s * (1.0 - std::exp(-degrees / law.peak_speed_scale_deg));
    const double error = std::fabs(peak / wanted - 1.0);
    if (error > worst_peak_error) worst_peak_error = error, worst_at = degrees;
    EXPECT_NEAR(peak_at, law.peak_time_fraction, 0.01) << degrees;
  }
  EXPECT_LT(worst_peak_error, 0.01) << "worst at " << worst_at << " deg";
}

TEST(Microsaccades, JumpAtTheirRateWithinTheirSizeAndKeepTheGazeNearTheTarget) {
  const MicrosaccadeFixation law;
  parts::Microsaccades micro(law, 3);
  micro.StartFixation(10.0);
  size_t jumps = 0;
  double worst_offset = 0.0, size_sum = 0.0;
  Eigen::Vector2d previous = micro.OffsetAt(10.0), jump_start = previous;
  bool jumping = false;
  const double dt = 0.001;
  for (int k = 1; k <= 120000; ++k) {  // a two-minute fixation
    const Eigen::Vector2d offset = micro.OffsetAt(10.0 + k * dt);
    worst_offset = std::max(worst_offset, offset.norm());
    const bool fast = (offset - previous).norm() / dt > 5.0;  // drift is 0.1 deg/s
    if (fast && !jumping) ++jumps, jump_start = previous;
    if (!fast && jumping) size_sum += (previous - jump_start).norm();
    jumping = fast;
    previous = offset;
  }
  EXPECT_NEAR(double(jumps) / 120.0, law.rate_hz, 0.15 * law.rate_hz);
  EXPECT_LE(worst_offset, law.max_offset_deg + 1e-12);
  // Sizes are uniform on [min, max]: their mean is (min + max) / 2 with a
  // standard error of (max - min) / sqrt(12 n). Within 4 of them (0.3 ± 0.04
  // for about 180 jumps); a size law that drew only the minimum, or half the
  // size, fails (mean 0.1 or 0.15, beyond 15 standard errors).
  const double mean_size = size_sum / double(jumps);
  const double expected_size = 0.5 * (law.size_min_deg + law.size_max_deg);
  const double standard_error =
      (law.size_max_deg - law.size_min_deg) / std::sqrt(12.0 * double(jumps));
  EXPECT_NEAR(mean_size, expected_size, 4.0 * standard_error) << jumps << " jumps";
  // A new fixation starts on the target.
  micro.StartFixation(200.0);
  EXPECT_EQ(micro.OffsetAt(200.0).norm(), 0.0);
}

struct Scene {
  GazeModel model = PaperModel();
  CharacterHead character = DefaultCharacterHead();
  FaceLayout layout = DefaultFaceLayout();
  parts::Geometry geometry{character, layout, model};
};

ViewerPose ViewerAtYaw(double degrees) {
  const double a = DegToRad(degrees);
  const Vec3 position(1.2 * std::sin(a), 1.65, 1.2 * std::cos(a));
  // Looking back at the character (the viewer looks along its -Z).
  return {position, Quat(Eigen::AngleAxisd(a, Vec3::UnitY()))};
}

TEST(Head, ShiftsWhenTheTargetLeavesTheEyeRangeAndLogsTheShiftWhenItSettles) {
  Scene scene;
  parts::Head head(scene.geometry, scene.model.head, TriggeredHead{}, 1);
  head.Start(0.0, ViewerAtYaw(0.0), 0);
  EXPECT_NEAR(head.angles().yaw, 0.0, 1e-9);
  FixationTarget nose;
  nose.region = Region::kPN;
  std::vector<GazeEvent> events;
  EXPECT_FALSE(head.Trigger(0.001, ViewerAtYaw(0.0), nose).has_value());
  head.Move(0.001, 0.001, true, events);
  // The viewer steps 60 degrees to the side: beyond the 20-degree eye range.
  const ViewerPose aside = ViewerAtYaw(60.0);
  const std::optional<double> shift = head.Trigger(0.002, aside, nose);
  ASSERT_TRUE(shift.has_value());
  EXPECT_NEAR(*shift, RadToDeg(scene.geometry.HeadGoal(aside, 0).yaw), 1e-9);
  double t = 0.002;
  head.Move(t, 0.001, true, events);
  while (events.empty() && t < 5.0) {
    t += 0.001;
    EXPECT_FALSE(head.Trigger(t, aside, nose).has_value());  // one shift at a time
    head.Move(t, 0.001, true, events);
  }
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(events[0].type, EventType::kHeadShift);
  EXPECT_DOUBLE_EQ(events[0].t0, 0.002);
  EXPECT_NEAR(RadToDeg(head.angles().yaw), RadToDeg(scene.geometry.HeadGoal(aside, 0).yaw),
              scene.model.head.settle_deg);
  EXPECT_GT(RadToDeg(head.angles().yaw), 30.0);
}

TEST(Head, GradedHeadTurnsItsShareOfALargeGazeShiftAfterItsLatencyAtItsSpeed) {
  Scene scene;
  const GradedHead law;
  parts::Head head(scene.geometry, scene.model.head, law, 1);
  head.Start(0.0, ViewerAtYaw(0.0), 0);
  std::vector<GazeEvent> events;
  const ViewerPose aside = ViewerAtYaw(50.0);
  const double to_face = RadToDeg(scene.geometry.HeadGoal(aside, 0).yaw);
  FixationTarget nose;
  // A small gaze shift: the eyes alone.
  head.GazeShiftStarted(1.0, 8.0, ViewerAtYaw(5.0), FixationTarget{});
  for (double t = 1.001; t < 1.2; t += 0.001) {
    EXPECT_FALSE(head.Trigger(t, ViewerAtYaw(5.0), nose).has_value());
    head.Move(t, 0.001, true, events);
  }
  EXPECT_TRUE(events.empty());
  EXPECT_NEAR(head.angles().yaw, 0.0, 1e-12);
  // A 40-degree gaze shift toward a viewer 50 degrees aside.
  head.GazeShiftStarted(2.0, 40.0, aside, FixationTarget{});
  const double share = std::max(
      law.share_max * (40.0 - law.share_onset_deg) / (law.share_full_deg - law.share_onset_deg),
      (to_face - 0.9 * scene.model.eye_range_deg) / to_face);
  double started = -1.0, fastest = 0.0, previous = 0.0;
  for (int k = 1; k <= 3000 && events.empty(); ++k) {
    const double t = 2.0 + 0.001 * k;
    if (head.Trigger(t, aside, nose).has_value()) started = t;
    head.Move(t, 0.001, true, events);
    const double yaw = RadToDeg(head.angles().yaw);
    fastest = std::max(fastest, (yaw - previous) / 0.001);
    previous = yaw;
  }
  EXPECT_NEAR(started, 2.0 + law.latency_s, 1e-9);
  ASSERT_EQ(events.size(), 1u);
  EXPECT_NEAR(events[0].t0, 2.0 + law.latency_s, 1e-12);
  EXPECT_NEAR(RadToDeg(head.angles().yaw), share * to_face, scene.model.head.settle_deg);
  EXPECT_LE(fastest, law.speed_per_deg_s * share * to_face + 1e-6);
  EXPECT_GT(fastest, 0.5 * law.speed_per_deg_s * share * to_face);
}

TEST(Torso, StaysStillWithinItsOnsetAndTurnsByTheExcessBeyondItWithinItsLimitAndSpeed) {
  Scene scene;
  const TurningTorso law;
  parts::Torso torso(scene.geometry, law);
  ASSERT_TRUE(torso.turns());
  torso.Start(ViewerAtYaw(30.0), 0);
  EXPECT_EQ(torso.yaw(), 0.0);
  // 40 degrees aside: within the onset, the torso stays.
  for (int k = 0; k < 2000; ++k) torso.Move(0.001, ViewerAtYaw(40.0), 0);
  EXPECT_EQ(torso.yaw(), 0.0);
  // 70 degrees aside (seen from the head's pivot): the torso takes the excess.
  const ViewerPose aside = ViewerAtYaw(70.0);
  const double face = RadToDeg(scene.geometry.FaceYaw(aside, 0));
  double fastest = 0.0;
  for (int k = 0; k < 5000; ++k) {
    const double before = torso.yaw();
    torso.Move(0.001, aside, 0);
    fastest = std::max(fastest, RadToDeg(torso.yaw() - before) / 0.001);
  }
  EXPECT_NEAR(RadToDeg(torso.yaw()), face - law.onset_yaw_deg, law.settle_deg);
  EXPECT_LE(fastest, law.max_speed_deg_s + 1e-9);
  EXPECT_GT(fastest, 0.3 * law.max_speed_deg_s);
  // Behind the character: at its limit, never past it.
  double widest = 0.0;
  for (int k = 0; k < 5000; ++k) {
    torso.Move(0.001, ViewerAtYaw(150.0), 0);
    widest = std::max(widest, RadToDeg(torso.yaw()));
  }
  EXPECT_NEAR(RadToDeg(torso.yaw()), law.yaw_limit_deg, law.settle_deg);
  EXPECT_LE(widest, law.yaw_limit_deg + 1e-12);
  // The paper's torso does not turn.
  parts::Torso still(scene.geometry, StillTorso{});
  EXPECT_FALSE(still.turns());
  still.Start(ViewerAtYaw(150.0), 0);
  still.Move(0.001, ViewerAtYaw(150.0), 0);
  EXPECT_EQ(still.yaw(), 0.0);
}

TEST(Head, IdleRollTiltsTheHeadAboutItsForwardWithinItsAmplitudeAndThePaperNeverRolls) {
  Scene scene;
  GradedHead law;
  law.idle_amplitude_deg = 0.3;
  law.idle_roll_deg = 0.5;
  parts::Head head(scene.geometry, scene.model.head, law, 9);
  head.Start(0.0, ViewerAtYaw(0.0), 0);
  std::vector<GazeEvent> events;
  FixationTarget nose;
  double squares = 0.0, widest = 0.0;
  const int steps = 60000;
  for (int k = 1; k <= steps; ++k) {
    const double t = 0.001 * k;
    (void)head.Trigger(t, ViewerAtYaw(0.0), nose);
    head.Move(t, 0.001, true, events);
    squares += head.roll() * head.roll();
    widest = std::max(widest, std::fabs(RadToDeg(head.roll())));
    // The pose's eye line tilts by the roll: the right eye is lower for a
    // positive roll (the head's top toward the character's right).
    const parts::HeadPose& pose = head.pose();
    const Vec3 across = pose.world.conjugate() * (pose.left_eye - pose.right_eye);
    ASSERT_NEAR(across.y(), 0.0, 1e-12);  // in the head's own frame, level
  }
  const double rms = RadToDeg(std::sqrt(squares / steps));
  EXPECT_NEAR(rms, 0.5, 0.15);
  EXPECT_LE(widest, 3.0 * 0.5 / std::sqrt(1.5) + 1e-9);  // three sinusoids at most
  // A positive roll lowers the right eye in the world.
  const parts::HeadPose tilted = scene.geometry.PoseFor({0.0, 0.0}, 0.0, DegToRad(10.0));
  EXPECT_GT(tilted.left_eye.y(), tilted.right_eye.y());
  parts::Head paper(scene.geometry, scene.model.head, TriggeredHead{}, 9);
  paper.Start(0.0, ViewerAtYaw(0.0), 0);
  paper.Move(0.001, 0.001, true, events);
  EXPECT_EQ(paper.roll(), 0.0);
}

TEST(Geometry, ATurnedTorsoCarriesTheHeadAboutItsPivotAndTheNeckLimitHoldsAboutIt) {
  Scene scene;
  const double torso = DegToRad(30.0);
  const YawPitch head = {DegToRad(50.0), DegToRad(10.0)};
  const parts::HeadPose turned = scene.geometry.PoseFor(head, torso);
  // The head's orientation relative to the body is the same however it is split.
  EXPECT_LT(turned.world.angularDistance(scene.geometry.PoseFor(head).world), 1e-12);
  // Its pivot is carried about the torso's pivot: same height and distance.
  const Vec3 arm = scene.character.head_pivot - scene.character.torso_pivot;
  const Vec3 carried = turned.pivot - scene.character.torso_pivot;
  EXPECT_NEAR(carried.y(), arm.y(), 1e-12);
  EXPECT_NEAR(carried.norm(), arm.norm(), 1e-12);
  EXPECT_NEAR((turned.cyclopean - turned.pivot).norm(),
              (scene.geometry.PoseFor(head).cyclopean - scene.geometry.PoseFor(head).pivot).norm(),
              1e-12);
  // The neck's yaw limit is about the torso: 76.4 + 30 degrees relative to the body.
  const YawPitch far = scene.geometry.WithinNeck({DegToRad(150.0), 0.0}, torso);
  EXPECT_NEAR(RadToDeg(far.yaw), scene.model.head.yaw_limit_deg + 30.0, 1e-9);
  EXPECT_NEAR(RadToDeg(scene.geometry.WithinNeck({DegToRad(-90.0), 0.0}, torso).yaw), -46.4, 1e-9);
}

TEST(Eyes, FixationsLastWhatTheAttentionAsksAndSaccadesEndByTheLaw) {
  Scene scene;
  const ViewerTrajectory trajectory(testing::StillViewer(30.0));
  parts::TargetsInBody viewer({&trajectory}, std::nullopt);
  gazebake::Scene one_viewer;
  one_viewer.targets.push_back({"viewer", TargetKind::kPerson, DefaultFaceLayout(), 1.0});
  Attention attention(scene.model, one_viewer, {}, 0.0, 5);
  FixationSequence same(scene.model.sequence, 5);
  parts::Eyes eyes(scene.geometry, scene.model, 5, attention, viewer);
  const parts::HeadPose head = scene.geometry.PoseFor({});
  eyes.Start(0.0, viewer[0].At(0.0), head);
  std::vector<GazeEvent> events;
  for (int k = 1; k <= 20000; ++k) eyes.Advance(k * 0.001, viewer[0].At(k * 0.001), head, events);
  std::vector<double> asked;
  for (int i = 0; i < 200; ++i) asked.push_back(same.Next().duration_s);
  size_t fixations = 0;
  for (const GazeEvent& event : events) {
    if (event.type != EventType::kFixation) continue;
    ASSERT_LT(fixations, asked.size());
    EXPECT_NEAR(event.t1 - event.t0, asked[fixations], 1e-9) << "fixation " << fixations;
    ++fixations;
  }
  EXPECT_GT(fixations, 20u);
  parts::ExponentialSaccade law(std::get<ExponentialSaccadeLaw>(scene.model.saccade));
  size_t saccades = 0;
  for (const GazeEvent& event : events) {
    if (event.type != EventType::kSaccade) continue;
    // Between regions of a still face, a saccade is a few tens of milliseconds.
    EXPECT_GT(event.t1 - event.t0, 0.0);
    EXPECT_LT(event.t1 - event.t0, law.Start(0.0, DegToRad(20.0)));
    ++saccades;
  }
  EXPECT_GT(saccades, 10u);
}

}  // namespace
}  // namespace gazebake
