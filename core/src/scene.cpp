#include "gazebake/scene.h"

#include <cmath>
#include <set>

namespace gazebake {

FaceLayout PointLayout() { return FaceLayout{}; }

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
