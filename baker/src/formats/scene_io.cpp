#include "gazebake_io/scene_io.h"

#include <filesystem>
#include <map>
#include <set>

#include "gazebake/limits.h"
#include "gazebake/simulation.h"
#include "gazebake_io/face_layout_io.h"
#include "gazebake_io/file_io.h"
#include "gazebake_io/model_io.h"
#include "gazebake_io/track_io.h"
#include "gazebake_io/viewer_io.h"
#include "support/json_fields.h"

namespace gazebake::io {
namespace {

constexpr size_t kMaxTargets = 64;
constexpr size_t kMaxUtterances = 100000;

// A fixed target: its pose at both ends of all the time a bake may cover.
RawTrajectory FixedPose(const Vec3& position, const Quat& rotation) {
  RawTrajectory raw;
  raw.keyframes.push_back({-kMaxAbsoluteTimeS, position, rotation});
  raw.keyframes.push_back({kMaxAbsoluteTimeS, position, rotation});
  return raw;
}

std::string Resolve(const std::string& folder, const std::string& path) {
  const std::filesystem::path p(path);
  if (p.is_absolute() || folder.empty()) return path;
  return (std::filesystem::path(folder) / p).string();
}

void AddTrajectory(LoadedScene& loaded, RawTrajectory raw, std::string hash, std::string path) {
  loaded.trajectories.push_back(std::move(raw));
  loaded.trajectory_hashes.push_back(std::move(hash));
  loaded.trajectory_paths.push_back(std::move(path));
}

// Another character's bake (a track) as a person: its eyes over time, the
// character standing at `position` facing along `rotation`'s +Z.
Status ParseBakedTarget(const JsonObject& object, const std::string& path, SceneTarget& target,
                        LoadedScene& loaded) {
  if (target.kind != TargetKind::kPerson) return object.Error("bake", "only a person has a bake");
  if (object.Has("trajectory") || object.Has("node") || object.Has("convention")) {
    return object.Error("bake", "a baked person has no trajectory, node or convention");
  }
  Vec3 position;
  Quat rotation = Quat::Identity();
  if (Status s = object.Vector3("position", position, true); !s.ok()) return s;
  if (Status s = object.UnitQuaternion("rotation", rotation, false); !s.ok()) return s;
  Result<std::string> bytes = ReadTextFile(path);
  if (!bytes.ok()) return bytes.status();
  // The person's head is posed from its angles and torso: nothing else is kept.
  TrackKeep keep = TrackKeep::TimesOnly();
  keep.head_angles = keep.torso_yaw = true;
  Result<LoadedTrack> track = ParseTrackJson(bytes.value(), path, keep);
  if (!track.ok()) return track.status();
  const TrackFrames& f = track.value().track.frames;
  if (f.size() == 0) return Status::Error(path + ": the track has no frames");
  const bool torso = f.torso_yaw_deg.size() == f.size();
  const bool roll = f.head_roll_deg.size() == f.size();
  RawTrajectory raw;
  raw.keyframes.reserve(f.size());
  for (size_t i = 0; i < f.size(); ++i) {
    const ViewerPose eyes = CharacterEyesAsViewer(
        DefaultCharacterHead(), {DegToRad(f.head_yaw_deg[i]), DegToRad(f.head_pitch_deg[i])},
        torso ? DegToRad(f.torso_yaw_deg[i]) : 0.0, roll ? DegToRad(f.head_roll_deg[i]) : 0.0);
    raw.keyframes.push_back(
        {f.t[i], position + rotation * eyes.position, (rotation * eyes.rotation).normalized()});
  }
  if (Status s = ValidateTrajectory(raw); !s.ok()) return Status::Error(path + ": " + s.message());
  // The pose is the point between the eyes: the face's origin.
  target.layout.tracked_to_origin = Vec3::Zero();
  AddTrajectory(loaded, std::move(raw), Fnv1aHex(bytes.value()), path);
  return Status::Ok();
}

Status ParseTarget(const JsonObject& object, const std::string& folder,
                   const FaceLayout& default_layout, OutsideUris outside, SceneTarget& target,
                   LoadedScene& loaded) {
  if (Status s = object.OnlyFields({"id", "kind", "trajectory", "node", "convention", "position",
                                    "rotation", "face_layout", "salience", "bake"});
      !s.ok()) {
    return s;
  }
  if (Status s = object.String("id", target.id, true); !s.ok()) return s;
  std::string kind;
  if (Status s = object.String("kind", kind, true); !s.ok()) return s;
  if (kind == "person") {
    target.kind = TargetKind::kPerson;
  } else if (kind == "object") {
    target.kind = TargetKind::kObject;
  } else {
    return object.Error("kind", "expected \"person\" or \"object\", got \"" + kind + "\"");
  }
  target.layout = default_layout;
  std::string layout_path;
  if (Status s = object.String("face_layout", layout_path, false); !s.ok()) return s;
  if (!layout_path.empty()) {
    if (target.kind != TargetKind::kPerson) {
      return object.Error("face_layout", "only a person has a face");
    }
    Result<FaceLayout> layout = LoadFaceLayout(Resolve(folder, layout_path));
    if (!layout.ok()) return layout.status();
    target.layout = layout.value();
  }
  if (object.Has("salience") && target.kind != TargetKind::kObject) {
    return object.Error("salience", "only an object has a salience");
  }
  if (Status s = object.NumberIn("salience", target.salience, 0.0, 100.0, false); !s.ok()) {
    return s;
  }
  std::string trajectory;
  if (Status s = object.String("trajectory", trajectory, false); !s.ok()) return s;
  std::string bake;
  if (Status s = object.String("bake", bake, false); !s.ok()) return s;
  if (!bake.empty()) return ParseBakedTarget(object, Resolve(folder, bake), target, loaded);
  const bool fixed = object.Has("position");
  if (fixed == !trajectory.empty()) {
    return object.Error("trajectory", "give a trajectory file or a fixed position (one of them)");
  }
  if (fixed) {
    if (object.Has("node") || object.Has("convention")) {
      return object.Error("position", "a fixed target has no node or convention");
    }
    Vec3 position;
    Quat rotation = Quat::Identity();
    if (Status s = object.Vector3("position", position, true); !s.ok()) return s;
    if (Status s = object.UnitQuaternion("rotation", rotation, false); !s.ok()) return s;
    AddTrajectory(loaded, FixedPose(position, rotation),
                  Fnv1aHex(FormatFixed(position.x(), 6) + "," + FormatFixed(position.y(), 6) + "," +
                           FormatFixed(position.z(), 6)),
                  "");
    return Status::Ok();
  }
  if (object.Has("rotation")) return object.Error("rotation", "only with a fixed position");
  ViewerSource source;
  source.path = Resolve(folder, trajectory);
  source.outside_uris = outside;
  if (Status s = object.String("node", source.node, false); !s.ok()) return s;
  std::string convention = "gazebake";
  if (Status s = object.String("convention", convention, false); !s.ok()) return s;
  if (convention == "unity") {
    source.convention = ViewerConvention::kUnity;
  } else if (convention != "gazebake") {
    return object.Error("convention", "expected \"gazebake\" or \"unity\"");
  }
  if (Status s = CheckViewerSource(source); !s.ok()) {
    return object.Error("trajectory", s.message());
  }
  Result<HashedViewer> viewer = ReadHashedViewer(source);
  if (!viewer.ok()) return viewer.status();
  std::string hash = viewer.value().hash;
  AddTrajectory(loaded, std::move(viewer).value().raw, std::move(hash), source.path);
  return Status::Ok();
}

// "speech": [{"speaker": ID or "self", "file": PATH}, ...], instead of a
// conversation.
Status ParseSpeech(const JsonObject& root, const std::string& folder,
                   const std::map<std::string, int>& index_of, LoadedScene& loaded) {
  const nlohmann::json* speech = nullptr;
  if (Status s = root.Array("speech", speech, false); !s.ok()) return s;
  if (speech == nullptr) return Status::Ok();
  if (!loaded.scene.conversation.empty()) {
    return root.Error("speech",
                      "the scene has a conversation already: give who speaks when, or the "
                      "recordings it is detected from, not both");
  }
  if (speech->size() > kMaxTargets + 1) {
    return root.Error("speech", "more recordings than the scene has persons and self");
  }
  std::set<std::string> speakers;
  for (size_t i = 0; i < speech->size(); ++i) {
    const std::string path = "speech[" + std::to_string(i) + "]";
    if (Status s = ExpectObject((*speech)[i], root.source(), path); !s.ok()) return s;
    const JsonObject object((*speech)[i], root.source(), path);
    if (Status s = object.OnlyFields({"speaker", "file"}); !s.ok()) return s;
    SpeechSource source;
    if (Status s = object.String("speaker", source.speaker, true); !s.ok()) return s;
    if (Status s = object.String("file", source.path, true); !s.ok()) return s;
    if (source.speaker != "self") {
      const auto found = index_of.find(source.speaker);
      if (found == index_of.end()) {
        return object.Error("speaker", "\"" + source.speaker + "\" is not a target of the scene");
      }
      if (loaded.scene.targets[size_t(found->second)].kind != TargetKind::kPerson) {
        return object.Error("speaker", "\"" + source.speaker + "\" is an object");
      }
    }
    if (!speakers.insert(source.speaker).second) {
      return object.Error("speaker", "\"" + source.speaker + "\" has a recording already");
    }
    if (source.path.empty()) return object.Error("file", "empty");
    source.path = (std::filesystem::path(folder) / source.path).string();
    loaded.speech.push_back(std::move(source));
  }
  return Status::Ok();
}

}  // namespace

Result<LoadedScene> ParseSceneJson(const std::string& text, const std::string& source,
                                   const std::string& folder, const FaceLayout& default_layout,
                                   OutsideUris outside) {
  Result<nlohmann::json> parsed = ParseJsonText(text, source);
  if (!parsed.ok()) return parsed.status();
  if (Status s = ExpectObject(parsed.value(), source, ""); !s.ok()) return s;
  const JsonObject root(parsed.value(), source, "");
  if (Status s = root.OnlyFields(
          {"format", "version", "description", "targets", "conversation", "speech"});
      !s.ok()) {
    return s;
  }
  std::string format;
  if (Status s = root.String("format", format, true); !s.ok()) return s;
  if (format != "gazebake-scene") return root.Error("format", "expected \"gazebake-scene\"");
  int64_t version = 0;
  if (Status s = root.Integer("version", version, 1, 1, true); !s.ok()) {
    return root.Error("version", "this gazebake reads scene files of version 1");
  }
  std::string description;
  if (Status s = root.String("description", description, false); !s.ok()) return s;
  LoadedScene loaded;
  const nlohmann::json* targets = nullptr;
  if (Status s = root.Array("targets", targets, true); !s.ok()) return s;
  if (targets->empty()) return root.Error("targets", "the scene has no targets");
  if (targets->size() > kMaxTargets) {
    return root.Error("targets", "more than " + std::to_string(kMaxTargets) + " targets");
  }
  std::map<std::string, int> index_of;
  for (size_t i = 0; i < targets->size(); ++i) {
    const std::string path = "targets[" + std::to_string(i) + "]";
    if (Status s = ExpectObject((*targets)[i], source, path); !s.ok()) return s;
    const JsonObject object((*targets)[i], source, path);
    SceneTarget target;
    if (Status s = ParseTarget(object, folder, default_layout, outside, target, loaded); !s.ok())
      return s;
    if (target.id == "self") return object.Error("id", "\"self\" names the character itself");
    if (!index_of.emplace(target.id, static_cast<int>(i)).second) {
      return object.Error("id", "\"" + target.id + "\" is used twice");
    }
    loaded.scene.targets.push_back(target);
  }
  const nlohmann::json* conversation = nullptr;
  if (Status s = root.Array("conversation", conversation, false); !s.ok()) return s;
  if (conversation != nullptr) {
    if (conversation->size() > kMaxUtterances) {
      return root.Error("conversation",
                        "more than " + std::to_string(kMaxUtterances) + " utterances");
    }
    for (size_t i = 0; i < conversation->size(); ++i) {
      const std::string path = "conversation[" + std::to_string(i) + "]";
      if (Status s = ExpectObject((*conversation)[i], source, path); !s.ok()) return s;
      const JsonObject object((*conversation)[i], source, path);
      if (Status s = object.OnlyFields({"speaker", "t0", "t1"}); !s.ok()) return s;
      std::string speaker;
      if (Status s = object.String("speaker", speaker, true); !s.ok()) return s;
      Utterance utterance;
      if (speaker != "self") {
        const auto found = index_of.find(speaker);
        if (found == index_of.end()) {
          return object.Error("speaker", "\"" + speaker + "\" is not a target of the scene");
        }
        if (loaded.scene.targets[size_t(found->second)].kind != TargetKind::kPerson) {
          return object.Error("speaker", "\"" + speaker + "\" is an object");
        }
        utterance.speaker = found->second;
      }
      if (Status s =
              object.NumberIn("t0", utterance.t0, -kMaxAbsoluteTimeS, kMaxAbsoluteTimeS, true);
          !s.ok()) {
        return s;
      }
      if (Status s =
              object.NumberIn("t1", utterance.t1, -kMaxAbsoluteTimeS, kMaxAbsoluteTimeS, true);
          !s.ok()) {
        return s;
      }
      if (!(utterance.t0 < utterance.t1)) return object.Error("t1", "must be after t0");
      if (!loaded.scene.conversation.empty() &&
          utterance.t0 < loaded.scene.conversation.back().t0) {
        return object.Error("t0", "before the previous utterance's; list utterances in order");
      }
      loaded.scene.conversation.push_back(utterance);
    }
  }
  if (Status s = ParseSpeech(root, folder, index_of, loaded); !s.ok()) return s;
  if (Status s = ValidateScene(loaded.scene); !s.ok()) {
    return Status::Error(source + ": " + s.message());
  }
  return loaded;
}

Result<LoadedScene> LoadScene(const std::string& path, const FaceLayout& default_layout,
                              OutsideUris outside) {
  Result<std::string> text = ReadTextFile(path);
  if (!text.ok()) return text.status();
  Result<LoadedScene> parsed =
      ParseSceneJson(text.value(), path, std::filesystem::path(path).parent_path().string(),
                     default_layout, outside);
  if (!parsed.ok()) return parsed.status();
  LoadedScene loaded = std::move(parsed).value();
  loaded.file_hash = Fnv1aHex(text.value());
  return loaded;
}

}  // namespace gazebake::io
