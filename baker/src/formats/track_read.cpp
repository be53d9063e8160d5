// Reading a track file back: ParseTrackJson and LoadTrack.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <map>
#include <nlohmann/json.hpp>
#include <tuple>

#include "formats/track_text.h"
#include "gazebake/limits.h"
#include "gazebake_io/file_io.h"
#include "gazebake_io/track_io.h"
#include "support/json_fields.h"

namespace gazebake::io {

namespace {

std::optional<Aversion> AversionFromName(const std::string& name) {
  for (Aversion aversion : {Aversion::kUp, Aversion::kSide, Aversion::kDown}) {
    if (name == AversionName(aversion)) return aversion;
  }
  return std::nullopt;
}

// `ids`: version 2's target ids by name (null for version 1).
Status ParseTrackEvent(const nlohmann::json& value, const std::string& source,
                       const std::string& path, const std::map<std::string, int>* ids,
                       GazeEvent& event) {
  if (Status s = ExpectObject(value, source, path); !s.ok()) return s;
  const JsonObject e(value, source, path);
  std::string type;
  if (Status s = e.String("type", type, true); !s.ok()) return s;
  if (Status s = e.NumberIn("t0", event.t0, -kMaxAbsoluteTimeS, kMaxAbsoluteTimeS, true); !s.ok())
    return s;
  if (Status s = e.NumberIn("t1", event.t1, -kMaxAbsoluteTimeS, kMaxAbsoluteTimeS, true); !s.ok())
    return s;
  if (event.t1 < event.t0) return e.Error("t1", "is before t0");
  if (Status s = e.Boolean("truncated", event.truncated, false); !s.ok()) return s;
  auto region = [&](const char* key, std::optional<Region>& out) -> Status {
    if (!e.Has(key) || value[key].is_null()) return Status::Ok();
    std::string code;
    if (Status s = e.String(key, code, true); !s.ok()) return s;
    out = RegionFromCode(code);
    if (!out) return e.Error(key, "unknown region code '" + code + "'");
    return Status::Ok();
  };
  auto target = [&](const char* key, int& out) -> Status {
    if (ids == nullptr) return Status::Ok();
    std::string id;
    if (Status s = e.String(key, id, true); !s.ok()) return s;
    const auto found = ids->find(id);
    if (found == ids->end()) return e.Error(key, "\"" + id + "\" is not one of the targets");
    out = found->second;
    return Status::Ok();
  };
  auto aversion = [&](const char* key, Aversion& out) -> Status {
    if (ids == nullptr || !e.Has(key)) return Status::Ok();
    std::string name;
    if (Status s = e.String(key, name, true); !s.ok()) return s;
    const std::optional<Aversion> found = AversionFromName(name);
    if (!found) return e.Error(key, "expected \"up\", \"side\" or \"down\"");
    out = *found;
    return Status::Ok();
  };
  if (type == "fixation") {
    event.type = EventType::kFixation;
    if (Status s = target("target", event.target); !s.ok()) return s;
    if (Status s = aversion("aversion", event.aversion); !s.ok()) return s;
    return region("region", event.region);
  }
  if (type == "saccade") {
    event.type = EventType::kSaccade;
    if (Status s = target("from_target", event.from_target); !s.ok()) return s;
    if (Status s = target("to_target", event.to_target); !s.ok()) return s;
    if (Status s = aversion("from_aversion", event.from_aversion); !s.ok()) return s;
    if (Status s = aversion("to_aversion", event.to_aversion); !s.ok()) return s;
    if (Status s = region("from", event.from); !s.ok()) return s;
    return region("to", event.to);
  }
  if (type == "blink") {
    event.type = EventType::kBlink;
    std::string cause = "spontaneous";
    if (Status s = e.String("cause", cause, false); !s.ok()) return s;
    if (cause != "spontaneous" && cause != "gaze_shift") {
      return e.Error("cause", "expected \"spontaneous\" or \"gaze_shift\"");
    }
    event.cause = cause == "gaze_shift" ? BlinkCause::kGazeShift : BlinkCause::kSpontaneous;
    if (Status s = e.NumberIn("length_scale", event.length_scale, 0.01, 100.0, false); !s.ok())
      return s;
    return e.NumberIn("closure", event.closure, 0.0, 1.0, false);
  }
  if (type == "head_shift") {
    event.type = EventType::kHeadShift;
    return Status::Ok();
  }
  return e.Error("type", "unknown event type '" + type + "'");
}

}  // namespace

namespace {

Status ParseQuaternionList(const nlohmann::json& list, const std::string& where,
                           std::vector<Quat>& values) {
  values.reserve(list.size());
  for (size_t i = 0; i < list.size(); ++i) {
    const nlohmann::json& q = list[i];
    const std::string at = where + "[" + std::to_string(i) + "]";
    if (!q.is_array() || q.size() != 4 ||
        !std::all_of(q.begin(), q.end(), [](const nlohmann::json& v) { return v.is_number(); })) {
      return Status::Error(at + ": expected [x, y, z, w]");
    }
    const Quat rotation(q[3].get<double>(), q[0].get<double>(), q[1].get<double>(),
                        q[2].get<double>());
    if (!std::isfinite(rotation.norm()) || std::fabs(rotation.norm() - 1.0) > 1e-3) {
      return Status::Error(at + ": not a unit quaternion");
    }
    values.push_back(rotation.normalized());
  }
  return Status::Ok();
}

// Version 2's targets and conversation.
Status ParseTrackScene(const JsonObject& root, TrackHeader& header,
                       std::map<std::string, int>& ids) {
  const nlohmann::json* targets = nullptr;
  if (Status s = root.Array("targets", targets, true); !s.ok()) return s;
  if (targets->empty() || targets->size() > 64) return root.Error("targets", "1 to 64 targets");
  Scene scene;
  for (size_t i = 0; i < targets->size(); ++i) {
    const std::string path = "targets[" + std::to_string(i) + "]";
    if (Status s = ExpectObject((*targets)[i], root.source(), path); !s.ok()) return s;
    const JsonObject entry((*targets)[i], root.source(), path);
    if (Status s = entry.OnlyFields({"id", "kind", "salience", "trajectory_hash"}); !s.ok()) {
      return s;
    }
    SceneTarget target;
    if (Status s = entry.String("id", target.id, true); !s.ok()) return s;
    std::string kind;
    if (Status s = entry.String("kind", kind, true); !s.ok()) return s;
    if (kind != "person" && kind != "object") {
      return entry.Error("kind", "expected \"person\" or \"object\"");
    }
    target.kind = kind == "person" ? TargetKind::kPerson : TargetKind::kObject;
    if (Status s = entry.NumberIn("salience", target.salience, 0.0, 100.0, false); !s.ok()) {
      return s;
    }
    std::string hash;
    if (Status s = entry.String("trajectory_hash", hash, false); !s.ok()) return s;
    header.target_hashes.push_back(hash);
    if (!ids.emplace(target.id, static_cast<int>(i)).second) {
      return entry.Error("id", "\"" + target.id + "\" is used twice");
    }
    scene.targets.push_back(target);
  }
  const nlohmann::json* conversation = nullptr;
  if (Status s = root.Array("conversation", conversation, true); !s.ok()) return s;
  if (conversation->size() > kMaxBakeFrames) return root.Error("conversation", "too long");
  for (size_t i = 0; i < conversation->size(); ++i) {
    const std::string path = "conversation[" + std::to_string(i) + "]";
    if (Status s = ExpectObject((*conversation)[i], root.source(), path); !s.ok()) return s;
    const JsonObject entry((*conversation)[i], root.source(), path);
    if (Status s = entry.OnlyFields({"speaker", "t0", "t1"}); !s.ok()) return s;
    Utterance utterance;
    std::string speaker;
    if (Status s = entry.String("speaker", speaker, true); !s.ok()) return s;
    if (speaker != "self") {
      const auto found = ids.find(speaker);
      if (found == ids.end()) return entry.Error("speaker", "not one of the targets");
      utterance.speaker = found->second;
    }
    if (Status s = entry.NumberIn("t0", utterance.t0, -kMaxAbsoluteTimeS, kMaxAbsoluteTimeS, true);
        !s.ok())
      return s;
    if (Status s = entry.NumberIn("t1", utterance.t1, -kMaxAbsoluteTimeS, kMaxAbsoluteTimeS, true);
        !s.ok())
      return s;
    scene.conversation.push_back(utterance);
  }
  if (Status s = ValidateScene(scene); !s.ok()) {
    return Status::Error(root.source() + ": " + s.message());
  }
  header.scene = std::move(scene);
  return Status::Ok();
}

// The optional "bones" list: per bone its name, part and rotations per frame.
Status ParseTrackBones(const JsonObject& root, size_t frame_count, std::vector<TrackBone>& bones) {
  const nlohmann::json* list = nullptr;
  if (Status s = root.Array("bones", list, false); !s.ok()) return s;
  if (list == nullptr) return Status::Ok();
  if (list->size() > 5) return root.Error("bones", "at most 5 bones");
  for (size_t i = 0; i < list->size(); ++i) {
    const std::string path = "bones[" + std::to_string(i) + "]";
    if (Status s = ExpectObject((*list)[i], root.source(), path); !s.ok()) return s;
    const JsonObject entry((*list)[i], root.source(), path);
    if (Status s = entry.OnlyFields({"name", "drives", "keys", "rotation", "world_rotation"});
        !s.ok())
      return s;
    TrackBone bone;
    if (Status s = entry.String("name", bone.name, true); !s.ok()) return s;
    std::string drives;
    if (Status s = entry.String("drives", drives, true); !s.ok()) return s;
    const std::optional<RigPart> part = RigPartNamed(drives);
    if (!part) return entry.Error("drives", "unknown part '" + drives + "'");
    bone.drives = *part;
    for (const auto& [key, values] :
         {std::pair<const char*, std::vector<Quat>*>{"rotation", &bone.rotation},
          {"world_rotation", &bone.world_rotation}}) {
      const nlohmann::json* rotations = nullptr;
      if (Status s = entry.Array(key, rotations, std::string(key) == "rotation"); !s.ok()) return s;
      if (rotations == nullptr) continue;
      if (rotations->size() != frame_count) return entry.Error(key, "not as long as frames.t");
      if (Status s =
              ParseQuaternionList(*rotations, root.source() + ": " + entry.FieldName(key), *values);
          !s.ok())
        return s;
    }
    const nlohmann::json* keys = nullptr;
    if (Status s = entry.Array("keys", keys, false); !s.ok()) return s;
    if (keys != nullptr) {
      // Ascending frame indices from the first frame to the last.
      for (size_t k = 0; k < keys->size(); ++k) {
        const nlohmann::json& key = (*keys)[k];
        if (!key.is_number_unsigned() || key.get<uint64_t>() >= frame_count ||
            (k > 0 && key.get<uint64_t>() <= bone.keys.back())) {
          return entry.Error("keys", "entry " + std::to_string(k) +
                                         " is not a frame index after the one before it");
        }
        bone.keys.push_back(key.get<size_t>());
      }
      if (bone.keys.empty() || bone.keys.front() != 0 || bone.keys.back() + 1 != frame_count) {
        return entry.Error("keys", "must start at the first frame and end at the last");
      }
    }
    bones.push_back(std::move(bone));
  }
  return Status::Ok();
}

}  // namespace

Result<LoadedTrack> ParseTrackJson(const std::string& text, const std::string& source) {
  Result<nlohmann::json> parsed = ParseJsonText(text, source);
  if (!parsed.ok()) return parsed.status();
  const nlohmann::json& document = parsed.value();
  if (Status s = ExpectObject(document, source, ""); !s.ok()) return s;
  const JsonObject root(document, source, "");
  std::string format;
  if (Status s = root.String("format", format, true); !s.ok()) return s;
  if (format != "gazebake-track") return root.Error("format", "expected \"gazebake-track\"");
  int64_t version = 0;
  if (Status s = root.Integer("version", version, 1, 2, true); !s.ok()) {
    return root.Error("version", "this gazebake reads tracks of versions 1 and 2");
  }
  LoadedTrack loaded;
  TrackHeader& header = loaded.header;
  std::map<std::string, int> ids;
  if (version == 2) {
    if (Status s = ParseTrackScene(root, header, ids); !s.ok()) return s;
  }
  if (Status s = root.Unsigned("seed", header.seed, true); !s.ok()) return s;
  if (Status s = root.String("model", header.model_name, true); !s.ok()) return s;
  if (Status s = root.String("model_hash", header.model_hash, false); !s.ok()) return s;
  if (Status s = root.String("viewer_hash", header.viewer_hash, false); !s.ok()) return s;
  if (Status s = root.NumberIn("fps", header.fps, 1.0, 1000.0, true); !s.ok()) return s;
  if (Status s = root.Boolean("head_carries_gaze", header.head_carries_gaze, false); !s.ok())
    return s;
  if (Status s =
          root.NumberIn("start_s", header.start_s, -kMaxAbsoluteTimeS, kMaxAbsoluteTimeS, true);
      !s.ok())
    return s;
  if (Status s = root.NumberIn("duration_s", header.duration_s, 0.0, kMaxBakeDurationS, true);
      !s.ok())
    return s;
  const double end_s = header.start_s + header.duration_s;
  const nlohmann::json* events = nullptr;
  if (Status s = root.Array("events", events, true); !s.ok()) return s;
  if (events->size() > kMaxBakeFrames) return root.Error("events", "too many events");
  for (size_t i = 0; i < events->size(); ++i) {
    const std::string path = "events[" + std::to_string(i) + "]";
    GazeEvent event;
    if (Status s =
            ParseTrackEvent((*events)[i], source, path, version == 2 ? &ids : nullptr, event);
        !s.ok())
      return s;
    // Events lie within the bake (a millisecond of slack for rounding).
    if (event.t0 < header.start_s - 1e-3 || event.t1 > end_s + 1e-3) {
      return Status::Error(source + ": " + path + ": outside the track's time span");
    }
    loaded.track.events.push_back(event);
  }
  const nlohmann::json* frames_json = nullptr;
  if (Status s = root.Object("frames", frames_json, true); !s.ok()) return s;
  const JsonObject frames(*frames_json, source, "frames");
  TrackFrames& f = loaded.track.frames;
  const std::pair<const char*, std::vector<double>*> arrays[] = {
      {"t", &f.t},
      {"eye_yaw_deg", &f.eye_yaw_deg},
      {"eye_pitch_deg", &f.eye_pitch_deg},
      {"head_yaw_deg", &f.head_yaw_deg},
      {"head_pitch_deg", &f.head_pitch_deg},
      {"blink", &f.blink},
      {"gaze_face_x", &f.gaze_face_x},
      {"gaze_face_y", &f.gaze_face_y}};
  for (const auto& [name, values] : arrays) {
    if (Status s = frames.NumberArray(name, *values, kMaxBakeFrames, true); !s.ok()) return s;
    if (values->size() != f.t.size()) {
      return frames.Error(name, "not as long as frames.t");
    }
  }
  // The channels of models that have them: absent, or one entry per frame.
  for (const auto& [name, values] :
       {std::pair<const char*, std::vector<double>*>{"torso_yaw_deg", &f.torso_yaw_deg},
        {"lid_pitch_deg", &f.lid_pitch_deg},
        {"head_roll_deg", &f.head_roll_deg}}) {
    if (!frames.Has(name)) continue;
    if (Status s = frames.NumberArray(name, *values, kMaxBakeFrames, true); !s.ok()) return s;
    if (values->size() != f.t.size()) return frames.Error(name, "not as long as frames.t");
    for (size_t i = 0; i < values->size(); ++i) {
      if (!(std::fabs((*values)[i]) <= 180.0)) {
        return Status::Error(source + ": frames." + name + "[" + std::to_string(i) +
                             "]: outside [-180, 180] degrees");
      }
    }
  }
  // The quaternions (optional: the angles above are the contract's core).
  for (const auto& [name, values] :
       {std::pair<const char*, std::vector<Quat>*>{"left_eye_rotation", &f.left_eye_rotation},
        {"right_eye_rotation", &f.right_eye_rotation},
        {"head_rotation", &f.head_rotation},
        {"torso_rotation", &f.torso_rotation}}) {
    const nlohmann::json* list = nullptr;
    if (Status s = frames.Array(name, list, false); !s.ok()) return s;
    if (list == nullptr) continue;
    if (list->size() != f.t.size()) return frames.Error(name, "not as long as frames.t");
    if (Status s = ParseQuaternionList(*list, source + ": frames." + name, *values); !s.ok())
      return s;
  }
  // A turning torso's rotation goes with its yaw (the rotation alone would be
  // a channel no reader of the angles sees, and no writer writes).
  if (!f.torso_rotation.empty() && f.torso_yaw_deg.empty()) {
    return frames.Error("torso_rotation", "given without frames.torso_yaw_deg");
  }
  if (version == 2) {
    // What the gaze is on, per frame.
    const size_t targets = header.scene->targets.size();
    for (const auto& [name, values, high] : {std::tuple<const char*, std::vector<int>*, size_t>{
                                                 "gaze_target", &f.gaze_target, targets - 1},
                                             {"gaze_averted", &f.gaze_averted, 1}}) {
      const nlohmann::json* list = nullptr;
      if (Status s = frames.Array(name, list, true); !s.ok()) return s;
      if (list->size() != f.t.size()) return frames.Error(name, "not as long as frames.t");
      values->reserve(list->size());
      for (size_t i = 0; i < list->size(); ++i) {
        const nlohmann::json& v = (*list)[i];
        if (!v.is_number_unsigned() || v.get<uint64_t>() > high) {
          return Status::Error(source + ": frames." + name + "[" + std::to_string(i) +
                               "]: not an integer in [0, " + std::to_string(high) + "]");
        }
        values->push_back(static_cast<int>(v.get<uint64_t>()));
      }
    }
  }
  if (Status s = ParseTrackBones(root, f.t.size(), loaded.bones); !s.ok()) return s;
  for (size_t i = 0; i < f.t.size(); ++i) {
    const std::string at = "frames.t[" + std::to_string(i) + "]";
    if (f.t[i] < header.start_s - 1e-3 || f.t[i] > end_s + 1e-3) {
      return Status::Error(source + ": " + at + ": outside the track's time span");
    }
    if (i > 0 && !(f.t[i] > f.t[i - 1])) {
      return Status::Error(source + ": " + at + ": times do not increase");
    }
    if (!(f.blink[i] >= 0.0 && f.blink[i] <= 1.0)) {
      return Status::Error(source + ": frames.blink[" + std::to_string(i) + "]: outside [0, 1]");
    }
    for (const auto& [name, values] : arrays) {
      if (std::fabs((*values)[i]) > kMaxAbsoluteTimeS) {
        return Status::Error(source + ": frames." + name + "[" + std::to_string(i) +
                             "]: out of range");
      }
    }
  }
  return loaded;
}

Result<LoadedTrack> LoadTrack(const std::string& path) {
  Result<std::string> text = ReadTextFile(path);
  if (!text.ok()) return text.status();
  return ParseTrackJson(text.value(), path);
}

}  // namespace gazebake::io
