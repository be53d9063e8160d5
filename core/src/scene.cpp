#include "gazebake/scene.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>
#include <utility>

namespace gazebake {

FaceLayout PointLayout() { return FaceLayout{}; }

ConversationTimeline::ConversationTimeline(const std::vector<Utterance>& conversation,
                                           double latency_s) {
  // Changes in time order: the character starts or stops, a person becomes
  // heard (latency_s in) or stops. Ties: every change at a time is applied
  // before the state from that time is recorded.
  struct Change {
    double t;
    int utterance;
    bool begins;
  };
  std::vector<Change> changes;
  for (size_t i = 0; i < conversation.size(); ++i) {
    const Utterance& u = conversation[i];
    const double heard_from = u.speaker == kCharacterSpeaks ? u.t0 : u.t0 + latency_s;
    if (!(heard_from < u.t1)) continue;
    changes.push_back({heard_from, static_cast<int>(i), true});
    changes.push_back({u.t1, static_cast<int>(i), false});
  }
  std::sort(changes.begin(), changes.end(),
            [](const Change& a, const Change& b) { return a.t < b.t; });
  states_.push_back({-std::numeric_limits<double>::infinity(), false, -1});
  int speaking = 0;
  std::set<std::pair<double, int>> heard;  // by start, then order in the list: the last is heard
  for (size_t k = 0; k < changes.size();) {
    const double t = changes[k].t;
    for (; k < changes.size() && changes[k].t == t; ++k) {
      const Utterance& u = conversation[size_t(changes[k].utterance)];
      if (u.speaker == kCharacterSpeaks) {
        speaking += changes[k].begins ? 1 : -1;
      } else if (changes[k].begins) {
        heard.insert({u.t0, changes[k].utterance});
      } else {
        heard.erase({u.t0, changes[k].utterance});
      }
    }
    const int person = heard.empty() ? -1 : conversation[size_t(heard.rbegin()->second)].speaker;
    states_.push_back({t, speaking > 0, person});
  }
}

const ConversationTimeline::State& ConversationTimeline::At(double t) const {
  // The last state from at or before t.
  const auto after = std::upper_bound(states_.begin(), states_.end(), t,
                                      [](double time, const State& s) { return time < s.from; });
  return *(after - 1);
}

Status ValidateScene(const Scene& scene) {
  if (scene.targets.empty()) return Status::Error("targets: the scene has none");
  std::set<std::string> ids;
  for (size_t i = 0; i < scene.targets.size(); ++i) {
    const SceneTarget& target = scene.targets[i];
    const std::string field = "targets[" + std::to_string(i) + "]";
    if (target.id.empty()) return Status::Error(field + ".id: empty");
    if (target.id == "self") {
      return Status::Error(field + ".id: \"self\" names the character itself");
    }
    if (!ids.insert(target.id).second) {
      return Status::Error(field + ".id: \"" + target.id + "\" is used twice");
    }
    if (target.kind == TargetKind::kPerson) {
      if (Status s = ValidateFaceLayout(target.layout); !s.ok()) {
        return Status::Error(field + ".face_layout: " + s.message());
      }
    }
    if (!std::isfinite(target.salience) || target.salience < 0.0 || target.salience > 100.0) {
      return Status::Error(field + ".salience: outside [0, 100]");
    }
  }
  if (scene.targets.front().kind != TargetKind::kPerson) {
    return Status::Error(
        "targets[0]: the first target must be a person (the character looks "
        "at it first)");
  }
  for (size_t i = 0; i < scene.conversation.size(); ++i) {
    const Utterance& utterance = scene.conversation[i];
    const std::string field = "conversation[" + std::to_string(i) + "]";
    if (utterance.speaker != kCharacterSpeaks &&
        (utterance.speaker < 0 || static_cast<size_t>(utterance.speaker) >= scene.targets.size() ||
         scene.targets[static_cast<size_t>(utterance.speaker)].kind != TargetKind::kPerson)) {
      return Status::Error(field + ".speaker: not a person of the scene");
    }
    if (!std::isfinite(utterance.t0) || !std::isfinite(utterance.t1) ||
        !(utterance.t0 < utterance.t1)) {
      return Status::Error(field + ": t0 must be before t1, both finite");
    }
    if (i > 0 && utterance.t0 < scene.conversation[i - 1].t0) {
      return Status::Error(field + ".t0: before the previous utterance's; list them in order");
    }
  }
  return Status::Ok();
}

}  // namespace gazebake
