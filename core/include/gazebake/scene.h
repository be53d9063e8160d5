#pragma once
// A scene: the people and things the character may look at, and who speaks
// when (docs/scene-format.md). A bake with one viewer is a scene of one person.
#include <string>
#include <vector>

#include "gazebake/face_layout.h"
#include "gazebake/status.h"

namespace gazebake {

enum class TargetKind { kPerson, kObject };

struct SceneTarget {
  std::string id;
  TargetKind kind = TargetKind::kPerson;
  // A person's face (an object is a point: its trajectory's position).
  FaceLayout layout = DefaultFaceLayout();
  double salience = 1.0;  // objects: how strongly they draw glances
};

// An utterance: who speaks (a person's index in the targets, or kCharacterSpeaks).
inline constexpr int kCharacterSpeaks = -1;
struct Utterance {
  int speaker = kCharacterSpeaks;
  double t0 = 0.0;  // seconds, trajectory time
  double t1 = 0.0;
};

struct Scene {
  std::vector<SceneTarget> targets;
  std::vector<Utterance> conversation;  // ordered by t0; may overlap
};

// Who speaks at any time, answered in O(log n) (a timeline of n utterances is
// swept once). The character speaks while any of its utterances is under
// way; it hears another person from `latency_s` into their utterance to its
// end, and of several it hears the one that started last.
class ConversationTimeline {
 public:
  ConversationTimeline(const std::vector<Utterance>& conversation, double latency_s);
  bool CharacterSpeaks(double t) const { return At(t).character_speaks; }
  // The person heard at t (their index), or -1.
  int Heard(double t) const { return At(t).heard; }

 private:
  struct State {
    double from = 0.0;  // the state holds from this time to the next's
    bool character_speaks = false;
    int heard = -1;
  };
  const State& At(double t) const;
  std::vector<State> states_;  // ordered by `from`; the first from -infinity
};

// The layout an object is seen with: a point at its tracked position.
FaceLayout PointLayout();

// Ids unique and non-empty, at least one person, the first target a person
// (the character starts looking at it), utterances of known speakers with
// t0 < t1, ordered by t0. Messages name the target or utterance.
Status ValidateScene(const Scene& scene);

}  // namespace gazebake
