// Scenes: attention over several people and objects, conversation, aversion,
// personalities (docs/model.md, "Scenes and conversation").
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "gazebake/attention.h"
#include "gazebake/simulation.h"
#include "gazebake_io/track_stats.h"
#include "test_support.h"

namespace gazebake {
namespace {

RawTrajectory StandingAt(const Vec3& position, double duration_s) {
  RawTrajectory raw;
  raw.keyframes.push_back({0.0, position, Quat::Identity()});
  raw.keyframes.push_back({duration_s, position, Quat::Identity()});
  return raw;
}

// Two listeners before the character, taking turns with it for `duration_s`.
struct TwoListeners {
  explicit TwoListeners(double duration_s)
      : ann(StandingAt({-0.5, 1.65, 1.4}, duration_s)),
        ben(StandingAt({0.5, 1.65, 1.4}, duration_s)) {
    scene.targets.push_back({"ann", TargetKind::kPerson, DefaultFaceLayout(), 1.0});
    scene.targets.push_back({"ben", TargetKind::kPerson, DefaultFaceLayout(), 1.0});
    const int order[] = {0, kCharacterSpeaks, 1, kCharacterSpeaks, 1, 0};
    double t = 0.5;
    for (int k = 0; t < duration_s - 1.0; ++k) {
      const double length = 12.0 + std::fmod(7.3 * k, 16.0);  // 12-28 s
      scene.conversation.push_back({order[k % 6], t, std::min(t + length, duration_s)});
      t += length + 0.4;
    }
  }
  ViewerTrajectory ann, ben;
  Scene scene;
};

TEST(Scene, ProtoMeasures) {
  TwoListeners two(600.0);
  for (const char* name : {"attentive", "shy", "confident", "distracted", "tired"}) {
    BakeSpec spec;
    spec.model = PresetModel(name).value();
    spec.scene = two.scene;
    spec.settings.duration_s = 600.0;
    spec.settings.fps = 60.0;
    spec.settings.seed = 1;
    const TargetTrajectories targets = {&two.ann, &two.ben};
    ASSERT_TRUE(ValidateBake(spec, targets).ok()) << ValidateBake(spec, targets).message();
    const GazeTrack track = RunBake(spec, targets);
    const io::ConversationMeasures m = io::MeasureConversation(track, spec.scene.value());
    std::printf(
        "%s: speaker share %.3f (%zu), aversions/min speaking %.2f (%zu in %.2f min), start "
        "aversion %.2f of %zu, glance listening %.2f (%zu) speaking %.2f (%zu), averted %.3f\n",
        name, m.speaker_share, m.listening_frames, m.aversion_rate_per_min, m.speaking_aversions,
        m.speaking_min, m.start_aversion_share, m.utterances, m.listening_glance_s,
        m.listening_glances, m.speaking_glance_s, m.speaking_glances, m.averted_share);
  }
}

}  // namespace
}  // namespace gazebake
