// Reading a track file back: ParseTrackJson and LoadTrack. The frames' arrays
// and the events are taken as the parser meets them, so that neither the text
// nor a document of the frames is ever held (memory follows what the caller
// keeps: TrackKeep); everything else is a small document checked field by field.
#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <tuple>
#include <utility>

#include "formats/track_text.h"
#include "gazebake/limits.h"
#include "gazebake_io/file_io.h"
#include "gazebake_io/track_io.h"
#include "support/json_fields.h"
#include "support/json_stream.h"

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

using Json = nlohmann::json;
using ParseEvent = Json::parse_event_t;
constexpr size_t kNone = std::numeric_limits<size_t>::max();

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
  const nlohmann::json* speech = nullptr;
  if (Status s = root.Array("speech", speech, false); !s.ok()) return s;
  if (speech != nullptr) {
    if (speech->size() > scene.targets.size() + 1) return root.Error("speech", "too many speakers");
    for (size_t i = 0; i < speech->size(); ++i) {
      const std::string path = "speech[" + std::to_string(i) + "]";
      if (Status s = ExpectObject((*speech)[i], root.source(), path); !s.ok()) return s;
      const JsonObject entry((*speech)[i], root.source(), path);
      if (Status s = entry.OnlyFields({"speaker", "hash"}); !s.ok()) return s;
      TrackHeader::SpeechRecording recording;
      if (Status s = entry.String("speaker", recording.speaker, true); !s.ok()) return s;
      if (Status s = entry.String("hash", recording.hash, true); !s.ok()) return s;
      header.speech.push_back(std::move(recording));
    }
  }
  header.scene = std::move(scene);
  return Status::Ok();
}

enum class ColumnKind { kNumber, kQuaternion, kInteger };
// What a number column's values must lie within (beyond being numbers).
enum class ValueRange { kAny, kCore, kBlink, kDegrees };

// One array of frames (or a bone's rotations) as it streamed past: how long
// it is, its first bad entry and what was wrong, and its values when kept.
struct StreamedColumn {
  const char* name = "";
  ColumnKind kind = ColumnKind::kNumber;
  ValueRange range = ValueRange::kAny;
  bool keep = true;
  bool given = false;  // an array under its name was met
  bool twice = false;  // ... and another one
  size_t count = 0;
  size_t first_bad = kNone;  // not a number / not [x, y, z, w] / not unit
  std::string bad_what;
  size_t first_out = kNone;  // a number outside `range`
  std::vector<double> numbers;
  std::vector<Quat> quaternions;
  std::vector<int> integers;  // clamped to 65: no target index is larger
  // Integers: the first entry of each (clamped) value, for a bound known at the end.
  std::array<size_t, 66> first_of_value = MakeNone();

  static std::array<size_t, 66> MakeNone() {
    std::array<size_t, 66> none;
    none.fill(kNone);
    return none;
  }
  // The first entry above `high`, or kNone.
  size_t FirstAbove(size_t high) const {
    size_t first = kNone;
    for (size_t v = high + 1; v < first_of_value.size(); ++v)
      first = std::min(first, first_of_value[v]);
    return first;
  }
};

// Whether the entry being read is kept: never beyond the most frames a track
// has (more is refused at the end, and must not be held on the way there).
bool Kept(const StreamedColumn& column) { return column.keep && column.count < kMaxBakeFrames; }

bool InRange(ValueRange range, double value) {
  switch (range) {
    case ValueRange::kAny:
      return true;
    case ValueRange::kCore:
      return std::fabs(value) <= kMaxAbsoluteTimeS;
    case ValueRange::kBlink:
      return value >= 0.0 && value <= 1.0;
    case ValueRange::kDegrees:
      return std::fabs(value) <= 180.0;
  }
  return true;
}

StreamedColumn MakeColumn(const char* name, ColumnKind kind, ValueRange range, bool keep) {
  StreamedColumn column;
  column.name = name;
  column.kind = kind;
  column.range = range;
  column.keep = keep;
  return column;
}

// A column's values of the channel's type (the channel argument picks it).
std::vector<double>& ColumnValues(StreamedColumn& column, const std::vector<double>&) {
  return column.numbers;
}
std::vector<Quat>& ColumnValues(StreamedColumn& column, const std::vector<Quat>&) {
  return column.quaternions;
}
std::vector<int>& ColumnValues(StreamedColumn& column, const std::vector<int>&) {
  return column.integers;
}

// (Whether a bone's rotations are kept is decided as each one starts.)
struct BoneColumns {
  StreamedColumn rotation = MakeColumn("rotation", ColumnKind::kQuaternion, ValueRange::kAny, true);
  StreamedColumn world_rotation =
      MakeColumn("world_rotation", ColumnKind::kQuaternion, ValueRange::kAny, true);
};

// The nlohmann parser's callback (Handle) and the checks after it (Finish):
// the messages and their order are those of a reader holding the document.
class TrackReader {
 public:
  TrackReader(std::string source, const TrackKeep& keep);
  bool Handle(int depth, ParseEvent event, Json& parsed);
  Result<LoadedTrack> Finish(const Json& document);

 private:
  StreamedColumn* FrameColumnNamed(const std::string& name);
  bool Element(ParseEvent event, Json& parsed);
  void Number(StreamedColumn& column, const Json& value);
  void Bad(StreamedColumn& column, const char* what);
  void FinishQuaternion(StreamedColumn& column);
  void Event(Json&& value);
  void Reserve(StreamedColumn& column) const;
  bool EventsReady() const { return version_ == 1 || (version_ == 2 && ids_ready_); }
  Status FramesAndBones(const JsonObject& root, int64_t version, const TrackHeader& header,
                        LoadedTrack& loaded);
  Status Bones(const JsonObject& root, size_t frame_count, std::vector<TrackBone>& bones);

  std::string source_;
  TrackKeep keep_;
  std::vector<std::string> keys_;  // keys_[d]: the key of the value at depth d
  int skip_depth_ = -1;            // a container here follows a key not read: skipped
  bool root_object_ = false;
  bool in_frames_ = false, in_events_ = false, in_bones_ = false;
  bool frames_twice_ = false, events_twice_ = false, bones_twice_ = false;
  bool frames_seen_ = false, events_seen_ = false, bones_seen_ = false;
  bool bone_object_ = false;  // the bones' entry being read is an object
  std::vector<StreamedColumn> frame_columns_;
  std::vector<BoneColumns> bone_columns_;
  StreamedColumn* column_ = nullptr;  // the array being streamed
  int column_depth_ = 0;              // its depth
  bool in_quaternion_ = false, quaternion_ok_ = true;
  int quaternion_count_ = 0;
  std::array<double, 4> quaternion_{};
  // Events are read as each one ends, once the version (and version 2's
  // target ids) are known; those before are kept as documents until the end.
  int64_t version_ = 0;
  double fps_ = 0.0, duration_s_ = -1.0;  // for the frame count to expect
  bool ids_ready_ = false;
  std::map<std::string, int> ids_;
  size_t event_count_ = 0;
  std::vector<std::pair<size_t, Json>> deferred_events_;
  std::vector<GazeEvent> events_;  // read as they came, up to the first bad one
  size_t first_bad_event_ = kNone;
  Status bad_event_ = Status::Ok();
};

TrackReader::TrackReader(std::string source, const TrackKeep& keep)
    : source_(std::move(source)), keep_(keep) {
  auto number = [](const char* name, ValueRange range, bool kept) {
    return MakeColumn(name, ColumnKind::kNumber, range, kept);
  };
  auto other = [](const char* name, ColumnKind kind, bool kept) {
    return MakeColumn(name, kind, ValueRange::kAny, kept);
  };
  frame_columns_ = {number("t", ValueRange::kAny, true),
                    number("eye_yaw_deg", ValueRange::kCore, keep.eye_angles),
                    number("eye_pitch_deg", ValueRange::kCore, keep.eye_angles),
                    number("head_yaw_deg", ValueRange::kCore, keep.head_angles),
                    number("head_pitch_deg", ValueRange::kCore, keep.head_angles),
                    number("blink", ValueRange::kBlink, keep.blink),
                    number("gaze_face_x", ValueRange::kCore, keep.gaze_face),
                    number("gaze_face_y", ValueRange::kCore, keep.gaze_face),
                    number("torso_yaw_deg", ValueRange::kDegrees, keep.torso_yaw),
                    number("lid_pitch_deg", ValueRange::kDegrees, keep.lids),
                    number("head_roll_deg", ValueRange::kDegrees, keep.head_angles),
                    other("left_eye_rotation", ColumnKind::kQuaternion, keep.rotations),
                    other("right_eye_rotation", ColumnKind::kQuaternion, keep.rotations),
                    other("head_rotation", ColumnKind::kQuaternion, keep.rotations),
                    other("torso_rotation", ColumnKind::kQuaternion, keep.rotations),
                    other("gaze_target", ColumnKind::kInteger, keep.scene),
                    other("gaze_averted", ColumnKind::kInteger, keep.scene)};
  keys_.resize(8);
#ifndef NDEBUG
  // The reader reads every channel there is, and no other (checked where
  // assertions run: it is the code's promise, not the input's).
  const TrackFrames none;
  size_t channels = 0, found = 0;
  ForEachTrackChannel(
      [&](const char* name, const auto&) {
        found += FrameColumnNamed(name) != nullptr ? 1 : 0;
        ++channels;
      },
      none);
  assert(found == channels && channels == frame_columns_.size());
#endif
}

StreamedColumn* TrackReader::FrameColumnNamed(const std::string& name) {
  for (StreamedColumn& column : frame_columns_) {
    if (name == column.name) return &column;
  }
  return nullptr;
}

bool IsRootKeyRead(const std::string& key) {
  static const char* const kRead[] = {
      "format",      "version",      "seed",    "model",      "model_hash",
      "viewer_hash", "fps",          "start_s", "duration_s", "head_carries_gaze",
      "targets",     "conversation", "speech",  "events",     "frames",
      "bones"};
  return std::any_of(std::begin(kRead), std::end(kRead),
                     [&](const char* name) { return key == name; });
}

void TrackReader::Bad(StreamedColumn& column, const char* what) {
  if (column.first_bad == kNone) {
    column.first_bad = column.count;
    column.bad_what = what;
  }
}

void TrackReader::Number(StreamedColumn& column, const Json& value) {
  if (column.kind == ColumnKind::kInteger) {
    // Checked against the target count at the end; anything above 64 is too large.
    if (!value.is_number_unsigned()) {
      Bad(column, "");
    } else {
      const int clamped = static_cast<int>(std::min<uint64_t>(value.get<uint64_t>(), 65));
      if (Kept(column)) column.integers.push_back(clamped);
      size_t& first = column.first_of_value[static_cast<size_t>(clamped)];
      if (first == kNone) first = column.count;
    }
  } else if (!value.is_number() || !std::isfinite(value.get<double>())) {
    Bad(column, "expected a finite number");
  } else {
    const double number = value.get<double>();
    if (column.first_out == kNone && !InRange(column.range, number)) {
      column.first_out = column.count;
    }
    if (Kept(column)) column.numbers.push_back(number);
  }
  ++column.count;
}

void TrackReader::FinishQuaternion(StreamedColumn& column) {
  if (!quaternion_ok_ || quaternion_count_ != 4) {
    Bad(column, "expected [x, y, z, w]");
  } else {
    const Quat rotation(quaternion_[3], quaternion_[0], quaternion_[1], quaternion_[2]);
    if (!std::isfinite(rotation.norm()) || std::fabs(rotation.norm() - 1.0) > 1e-3) {
      Bad(column, "not a unit quaternion");
    } else if (Kept(column)) {
      column.quaternions.push_back(rotation.normalized());
    }
  }
  ++column.count;
  in_quaternion_ = false;
}

// An entry of the array being streamed (depth column_depth_ + 1), or a part of
// a quaternion entry (+ 2). Nothing of it is kept in the document.
bool TrackReader::Element(ParseEvent event, Json& parsed) {
  StreamedColumn& column = *column_;
  const bool container = event == ParseEvent::array_start || event == ParseEvent::object_start;
  if (in_quaternion_) {
    // A part of [x, y, z, w]: a number, or something that makes it no quaternion.
    if (container || !parsed.is_number()) {
      quaternion_ok_ = false;
    } else if (quaternion_count_ < 4) {
      quaternion_[static_cast<size_t>(quaternion_count_)] = parsed.get<double>();
    }
    ++quaternion_count_;
    return false;
  }
  if (column.kind == ColumnKind::kQuaternion) {
    if (event == ParseEvent::array_start) {
      in_quaternion_ = true;
      quaternion_ok_ = true;
      quaternion_count_ = 0;
      return true;  // its end comes back here (Handle)
    }
    Bad(column, "expected [x, y, z, w]");
    ++column.count;
    return false;
  }
  if (container) {
    Bad(column, column.kind == ColumnKind::kInteger ? "" : "expected a finite number");
    ++column.count;
    return false;
  }
  Number(column, parsed);
  return false;
}

// A kept column's room for the frames the header promises (when it comes
// first, as gazebake writes it), so that growing never holds a column twice.
// Room promised and not used is never touched: it takes address space only.
void TrackReader::Reserve(StreamedColumn& column) const {
  if (!column.keep || !(fps_ >= 1.0 && fps_ <= 1000.0) ||
      !(duration_s_ >= 0.0 && duration_s_ <= kMaxBakeDurationS)) {
    return;
  }
  const size_t frames =
      std::min(kMaxBakeFrames, static_cast<size_t>(std::floor(duration_s_ * fps_ + 1e-6)) + 1);
  switch (column.kind) {
    case ColumnKind::kNumber:
      column.numbers.reserve(frames);
      break;
    case ColumnKind::kQuaternion:
      column.quaternions.reserve(frames);
      break;
    case ColumnKind::kInteger:
      column.integers.reserve(frames);
      break;
  }
}

void TrackReader::Event(Json&& value) {
  const size_t index = event_count_++;
  if (index >= kMaxBakeFrames) return;  // Finish says "too many events"
  if (!EventsReady()) {
    deferred_events_.emplace_back(index, std::move(value));
    return;
  }
  if (first_bad_event_ != kNone) return;
  GazeEvent event;
  const std::string path = "events[" + std::to_string(index) + "]";
  if (Status s = ParseTrackEvent(value, source_, path, version_ == 2 ? &ids_ : nullptr, event);
      !s.ok()) {
    first_bad_event_ = index;
    bad_event_ = s;
    return;
  }
  events_.push_back(event);
}

bool TrackReader::Handle(int depth, ParseEvent event, Json& parsed) {
  const size_t d = static_cast<size_t>(depth);
  // The arrays streamed, their entries first (the hot path). Inside an entry
  // already refused, nlohmann still reports the starts and keys of what it
  // holds: only the entries (one deeper) and a quaternion's parts (two) count.
  if (column_ != nullptr) {
    if (depth == column_depth_ + 1) {
      if (in_quaternion_ && event == ParseEvent::array_end) {
        FinishQuaternion(*column_);
        return false;
      }
      return Element(event, parsed);
    }
    if (depth == column_depth_ + 2 && in_quaternion_) return Element(event, parsed);
    if (depth > column_depth_) return false;
    if (depth == column_depth_ && event == ParseEvent::array_end) column_ = nullptr;
    return true;
  }
  if (event == ParseEvent::key) {
    if (d >= keys_.size()) keys_.resize(d + 1);
    keys_[d] = parsed.get_ref<const std::string&>();
    bool read = true;
    if (depth == 1 && root_object_) read = IsRootKeyRead(keys_[d]);
    if (depth == 2 && in_frames_) read = FrameColumnNamed(keys_[d]) != nullptr;
    if (!read) skip_depth_ = depth;  // not read: not kept
    return read;
  }
  const bool start = event == ParseEvent::array_start || event == ParseEvent::object_start;
  if (depth == skip_depth_ && (start || event == ParseEvent::value)) {
    skip_depth_ = -1;
    return false;
  }
  if (depth == 0) {
    if (event == ParseEvent::object_start) root_object_ = true;
    return true;
  }
  if (depth == 1 && root_object_) {
    const std::string& key = keys_[1];
    if (start) {
      auto once = [](bool& seen, bool& twice) {
        twice = twice || seen;
        seen = true;
        return !twice;
      };
      if (key == "frames" && event == ParseEvent::object_start) {
        in_frames_ = once(frames_seen_, frames_twice_);
        return in_frames_;
      }
      if (key == "events" && event == ParseEvent::array_start) {
        in_events_ = once(events_seen_, events_twice_);
        return in_events_;
      }
      if (key == "bones" && event == ParseEvent::array_start) {
        in_bones_ = once(bones_seen_, bones_twice_);
        return in_bones_;
      }
      return true;
    }
    if (event == ParseEvent::value && key == "version" && parsed.is_number_integer()) {
      version_ = parsed.get<int64_t>();
    }
    if (event == ParseEvent::value && parsed.is_number()) {
      if (key == "fps") fps_ = parsed.get<double>();
      if (key == "duration_s") duration_s_ = parsed.get<double>();
    }
    if (event == ParseEvent::array_end && key == "targets") {
      // The ids the events name (ParseTrackScene checks the targets at the end).
      for (size_t i = 0; i < parsed.size(); ++i) {
        const Json& target = parsed[i];
        if (target.is_object() && target.contains("id") && target["id"].is_string()) {
          ids_.emplace(target["id"].get<std::string>(), static_cast<int>(i));
        }
      }
      ids_ready_ = true;
    }
    if (event == ParseEvent::object_end || event == ParseEvent::array_end) {
      in_frames_ = in_events_ = in_bones_ = false;
    }
    return true;
  }
  if (in_events_ && depth == 2) {
    // Each event is read as it ends; the array keeps none of them.
    if (event == ParseEvent::object_start) return true;
    if (event == ParseEvent::array_start) {
      Event(Json::array());  // not an object: ParseTrackEvent says so
      return false;
    }
    if (event == ParseEvent::object_end || event == ParseEvent::value) {
      Event(std::move(parsed));
      return false;
    }
    return true;
  }
  if (in_frames_ && depth == 2 && event == ParseEvent::array_start) {
    StreamedColumn* column = FrameColumnNamed(keys_[2]);
    if (column->given) {
      column->twice = true;
      return false;
    }
    column->given = true;
    column_ = column;
    column_depth_ = 2;
    Reserve(*column);
    return true;  // kept empty, for the checks of its presence and type
  }
  if (in_bones_ && depth == 2 && (start || event == ParseEvent::value)) {
    bone_columns_.emplace_back();  // one per entry, in step with bones[i]
    bone_object_ = event == ParseEvent::object_start;
    return true;
  }
  if (in_bones_ && bone_object_ && depth == 3 && event == ParseEvent::array_start) {
    BoneColumns& bone = bone_columns_.back();
    StreamedColumn* column = keys_[3] == "rotation"         ? &bone.rotation
                             : keys_[3] == "world_rotation" ? &bone.world_rotation
                                                            : nullptr;
    if (column == nullptr) return true;
    if (column->given) {
      column->twice = true;
      return false;
    }
    column->given = true;
    column->keep = keep_.bones && bone_columns_.size() <= 5;  // more are refused
    column_ = column;
    column_depth_ = 3;
    Reserve(*column);
    return true;
  }
  return true;
}

// A column's checks, in the order a reader of the whole document made them:
// given (when required) and an array, not too long, each entry, as long as t.
Status CheckColumn(const JsonObject& frames, const StreamedColumn& column, size_t frame_count,
                   bool required) {
  // (A second array of the name is checked first: it leaves no value behind.)
  if (column.twice) return frames.Error(column.name, "given twice");
  const Json* array = nullptr;
  if (Status s = frames.Array(column.name, array, required); !s.ok()) return s;
  if (array == nullptr) return Status::Ok();
  if (column.kind == ColumnKind::kNumber) {
    if (column.count > kMaxBakeFrames) {
      return frames.Error(column.name, "more than " + std::to_string(kMaxBakeFrames) + " values");
    }
    if (column.first_bad != kNone) {
      return frames.Error(std::string(column.name) + "[" + std::to_string(column.first_bad) + "]",
                          column.bad_what);
    }
  }
  if (column.count != frame_count) return frames.Error(column.name, "not as long as frames.t");
  if (column.kind == ColumnKind::kQuaternion && column.first_bad != kNone) {
    return frames.Error(std::string(column.name) + "[" + std::to_string(column.first_bad) + "]",
                        column.bad_what);
  }
  return Status::Ok();
}

Status TrackReader::Bones(const JsonObject& root, size_t frame_count,
                          std::vector<TrackBone>& bones) {
  if (bones_twice_) return root.Error("bones", "given twice");
  const Json* list = nullptr;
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
    for (const auto& [column, values] :
         {std::pair<StreamedColumn*, std::vector<Quat>*>{&bone_columns_[i].rotation,
                                                         &bone.rotation},
          {&bone_columns_[i].world_rotation, &bone.world_rotation}}) {
      if (column->twice) return entry.Error(column->name, "given twice");
      const Json* rotations = nullptr;
      const bool required = std::string_view(column->name) == "rotation";
      if (Status s = entry.Array(column->name, rotations, required); !s.ok()) return s;
      if (rotations == nullptr) continue;
      if (column->count != frame_count) {
        return entry.Error(column->name, "not as long as frames.t");
      }
      if (column->first_bad != kNone) {
        return Status::Error(root.source() + ": " + entry.FieldName(column->name) + "[" +
                             std::to_string(column->first_bad) + "]: " + column->bad_what);
      }
      *values = std::move(column->quaternions);
    }
    const Json* keys = nullptr;
    if (Status s = entry.Array("keys", keys, false); !s.ok()) return s;
    if (keys != nullptr) {
      // Ascending frame indices from the first frame to the last.
      for (size_t k = 0; k < keys->size(); ++k) {
        const Json& key = (*keys)[k];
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

Status TrackReader::FramesAndBones(const JsonObject& root, int64_t version,
                                   const TrackHeader& header, LoadedTrack& loaded) {
  if (frames_twice_) return root.Error("frames", "given twice");
  const Json* frames_json = nullptr;
  if (Status s = root.Object("frames", frames_json, true); !s.ok()) return s;
  const JsonObject frames(*frames_json, source_, "frames");
  // frame_columns_: t, the seven other core arrays, the three optional angles,
  // the four quaternion arrays, the two scene arrays (the constructor's order).
  StreamedColumn* const columns = frame_columns_.data();
  const size_t frame_count = columns[0].count;
  for (size_t c = 0; c < 8; ++c) {
    if (Status s = CheckColumn(frames, columns[c], frame_count, true); !s.ok()) return s;
  }
  // The channels of models that have them: absent, or one entry per frame.
  for (size_t c = 8; c < 11; ++c) {
    const StreamedColumn& column = columns[c];
    if (!frames.Has(column.name)) continue;
    if (Status s = CheckColumn(frames, column, frame_count, true); !s.ok()) return s;
    if (column.first_out != kNone) {
      return Status::Error(source_ + ": frames." + column.name + "[" +
                           std::to_string(column.first_out) + "]: outside [-180, 180] degrees");
    }
  }
  // The quaternions (optional: the angles above are the contract's core).
  for (size_t c = 11; c < 15; ++c) {
    if (Status s = CheckColumn(frames, columns[c], frame_count, false); !s.ok()) return s;
  }
  // A turning torso's rotation goes with its yaw (the rotation alone would be
  // a channel no reader of the angles sees, and no writer writes).
  if (frames.Has("torso_rotation") && !frames.Has("torso_yaw_deg")) {
    return frames.Error("torso_rotation", "given without frames.torso_yaw_deg");
  }
  if (version == 2) {
    // What the gaze is on, per frame.
    const size_t targets = header.scene->targets.size();
    for (const auto& [column, high] :
         {std::pair<StreamedColumn*, size_t>{&columns[15], targets - 1}, {&columns[16], 1}}) {
      if (Status s = CheckColumn(frames, *column, frame_count, true); !s.ok()) return s;
      const size_t first = std::min(column->first_bad, column->FirstAbove(high));
      if (first != kNone) {
        return Status::Error(source_ + ": frames." + column->name + "[" + std::to_string(first) +
                             "]: not an integer in [0, " + std::to_string(high) + "]");
      }
    }
  }
  if (Status s = Bones(root, frame_count, loaded.bones); !s.ok()) return s;
  // Per frame: the times, then the values out of range.
  std::vector<double> t = std::move(columns[0].numbers);
  const double end_s = header.start_s + header.duration_s;
  size_t first_t = kNone;
  std::string t_what;
  for (size_t i = 0; i < t.size(); ++i) {
    if (t[i] < header.start_s - 1e-3 || t[i] > end_s + 1e-3) {
      first_t = i;
      t_what = "outside the track's time span";
      break;
    }
    if (i > 0 && !(t[i] > t[i - 1])) {
      first_t = i;
      t_what = "times do not increase";
      break;
    }
  }
  size_t first_out = first_t;
  for (size_t c = 1; c < 8; ++c) first_out = std::min(first_out, columns[c].first_out);
  if (first_out != kNone) {
    const std::string at = "[" + std::to_string(first_out) + "]";
    if (first_out == first_t) return Status::Error(source_ + ": frames.t" + at + ": " + t_what);
    if (columns[5].first_out == first_out) {
      return Status::Error(source_ + ": frames.blink" + at + ": outside [0, 1]");
    }
    for (size_t c = 1; c < 8; ++c) {
      if (columns[c].first_out == first_out) {
        return Status::Error(source_ + ": frames." + columns[c].name + at + ": out of range");
      }
    }
  }
  columns[0].numbers = std::move(t);
  // Each column into its channel (by name: the reader's list is its own, for
  // the order of its checks); version 1 has no scene channels.
  ForEachTrackChannel(
      [&](const char* name, auto& channel) {
        StreamedColumn* column = FrameColumnNamed(name);
        assert(column != nullptr);
        if (column->kind == ColumnKind::kInteger && version != 2) return;
        channel = std::move(ColumnValues(*column, channel));
      },
      loaded.track.frames);
  return Status::Ok();
}

Result<LoadedTrack> TrackReader::Finish(const Json& document) {
  if (Status s = ExpectObject(document, source_, ""); !s.ok()) return s;
  const JsonObject root(document, source_, "");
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
  if (events_twice_) return root.Error("events", "given twice");
  const Json* events = nullptr;
  if (Status s = root.Array("events", events, true); !s.ok()) return s;
  if (event_count_ > kMaxBakeFrames) return root.Error("events", "too many events");
  // Those read before the version and targets were known, then the others:
  // the first bad one, or the first outside the bake, in the file's order.
  std::vector<GazeEvent>& out = loaded.track.events;
  out.reserve(deferred_events_.size() + events_.size());
  auto within = [&](const GazeEvent& event, size_t index) -> Status {
    // Events lie within the bake (a millisecond of slack for rounding).
    if (event.t0 < header.start_s - 1e-3 || event.t1 > end_s + 1e-3) {
      return Status::Error(source_ + ": events[" + std::to_string(index) +
                           "]: outside the track's time span");
    }
    return Status::Ok();
  };
  for (const auto& [index, value] : deferred_events_) {
    GazeEvent event;
    const std::string path = "events[" + std::to_string(index) + "]";
    if (Status s = ParseTrackEvent(value, source_, path, version == 2 ? &ids : nullptr, event);
        !s.ok())
      return s;
    if (Status s = within(event, index); !s.ok()) return s;
    out.push_back(event);
  }
  const size_t first_streamed = deferred_events_.size();
  for (size_t k = 0; k < events_.size(); ++k) {
    if (Status s = within(events_[k], first_streamed + k); !s.ok()) return s;
    out.push_back(events_[k]);
  }
  if (first_bad_event_ != kNone) return bad_event_;
  if (Status s = FramesAndBones(root, version, header, loaded); !s.ok()) return s;
  return loaded;
}

}  // namespace

Result<LoadedTrack> ParseTrackJson(const std::string& text, const std::string& source,
                                   const TrackKeep& keep) {
  if (Status s = CheckJsonDepth(text, source); !s.ok()) return s;
  TrackReader reader(source, keep);
  Result<Json> document = ParseReportingPlace<Json>(
      source,
      [&] {
        return Json::parse(text.begin(), text.end(),
                           [&](int depth, ParseEvent event, Json& parsed) {
                             return reader.Handle(depth, event, parsed);
                           });
      },
      [&](size_t byte) { return LineColumn(text, byte); });
  if (!document.ok()) return document.status();
  return reader.Finish(document.value());
}

Result<LoadedTrack> LoadTrack(const std::string& path, const TrackKeep& keep) {
  Result<InputFile> file = InputFile::Open(path);
  if (!file.ok()) return file.status();
  JsonFileStream bytes(std::move(file).value());
  TrackReader reader(path, keep);
  Result<Json> document = ParseReportingPlace<Json>(
      path,
      [&] {
        return Json::parse(std::istreambuf_iterator<char>(&bytes), std::istreambuf_iterator<char>(),
                           [&](int depth, ParseEvent event, Json& parsed) {
                             return reader.Handle(depth, event, parsed);
                           });
      },
      [&](size_t byte) { return bytes.LineColumn(byte); });
  // Bytes that stopped early (read error, size, nesting) explain the parser's error.
  if (!bytes.status().ok()) return bytes.status();
  if (!document.ok()) return document.status();
  return reader.Finish(document.value());
}

}  // namespace gazebake::io
