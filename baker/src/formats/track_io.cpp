#include "gazebake_io/track_io.h"

#include "gazebake/limits.h"

#include <algorithm>
#include <cassert>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <map>
#include <nlohmann/json.hpp>
#include <tuple>

#include "gazebake_io/file_io.h"
#include "gazebake_io/text_escape.h"
#include "support/json_fields.h"

namespace gazebake::io {
namespace {

constexpr int kTimeDecimals = 6;
constexpr int kAngleDecimals = 4;
constexpr int kBlinkDecimals = 4;
constexpr int kScaleDecimals = 6;
constexpr int kQuaternionDecimals = 7;
constexpr int kFaceDecimals = 5;  // 10 micrometres

std::string OptionalRegion(const std::optional<Region>& region) {
  return region ? JsonQuoted(RegionCode(*region)) : "null";
}

const char* AversionName(Aversion aversion) {
  switch (aversion) {
    case Aversion::kUp:
      return "up";
    case Aversion::kSide:
      return "side";
    case Aversion::kDown:
      return "down";
    case Aversion::kNone:
      break;
  }
  return "none";
}

std::string TargetId(const Scene& scene, int target) {
  return JsonQuoted(scene.targets[static_cast<size_t>(target)].id);
}

bool IsObject(const Scene* scene, int target) {
  return scene != nullptr &&
         scene->targets[static_cast<size_t>(target)].kind == TargetKind::kObject;
}

// `, "key": "up"` (side, down); nothing without an aversion.
void AppendAversion(std::string& out, const char* key, Aversion aversion) {
  if (aversion == Aversion::kNone) return;
  out.append(", \"").append(key).append("\": \"").append(AversionName(aversion)).append("\"");
}

// `scene`: version 2's, whose target ids the events name; null for version 1.
void AppendEvent(std::string& out, const GazeEvent& event, const Scene* scene) {
  out += "    {\"type\": " + JsonQuoted(EventTypeName(event.type));
  out += ", \"t0\": " + FormatFixed(event.t0, kTimeDecimals);
  out += ", \"t1\": " + FormatFixed(event.t1, kTimeDecimals);
  switch (event.type) {
    case EventType::kFixation:
      // An object is a point: no region.
      out += ", \"region\": " +
             OptionalRegion(IsObject(scene, event.target) ? std::nullopt : event.region);
      if (scene != nullptr) {
        out += ", \"target\": " + TargetId(*scene, event.target);
        AppendAversion(out, "aversion", event.aversion);
      }
      if (!event.region) {
        out +=
            ", \"eye_yaw_deg\": " + FormatFixed(RadToDeg(event.eye_rotation.yaw), kAngleDecimals);
        out += ", \"eye_pitch_deg\": " +
               FormatFixed(RadToDeg(event.eye_rotation.pitch), kAngleDecimals);
      }
      break;
    case EventType::kSaccade:
      out += ", \"from\": " +
             OptionalRegion(IsObject(scene, event.from_target) ? std::nullopt : event.from);
      out +=
          ", \"to\": " + OptionalRegion(IsObject(scene, event.to_target) ? std::nullopt : event.to);
      if (scene != nullptr) {
        out += ", \"from_target\": " + TargetId(*scene, event.from_target);
        out += ", \"to_target\": " + TargetId(*scene, event.to_target);
        AppendAversion(out, "from_aversion", event.from_aversion);
        AppendAversion(out, "to_aversion", event.to_aversion);
      }
      break;
    case EventType::kBlink:
      out += std::string(", \"cause\": ") +
             (event.cause == BlinkCause::kGazeShift ? "\"gaze_shift\"" : "\"spontaneous\"");
      // Variable blinks only: a fixed blink's shape is the model's.
      if (event.length_scale != 1.0) {
        out += ", \"length_scale\": " + FormatFixed(event.length_scale, kScaleDecimals);
      }
      if (event.closure != 1.0)
        out += ", \"closure\": " + FormatFixed(event.closure, kBlinkDecimals);
      break;
    case EventType::kHeadShift:
      break;
  }
  if (event.truncated) out += ", \"truncated\": true";
  out += "}";
}

}  // namespace

namespace {

constexpr double kPowersOfTen[] = {1e0,  1e1,  1e2,  1e3,  1e4,  1e5,  1e6,  1e7,  1e8,  1e9, 1e10,
                                   1e11, 1e12, 1e13, 1e14, 1e15, 1e16, 1e17, 1e18, 1e19, 1e20};

// |value| * 10^decimals rounded to the nearest integer, ties to even, as
// printf rounds the exact binary value; false where the scaled value is too
// large for this (then to_chars writes it). The product is exact as hi + lo
// (fma), and below 2^52 the halves are representable, so lo decides only an
// exact half.
bool RoundScaledMagnitude(double magnitude, int decimals, uint64_t& rounded) {
  const double scale = kPowersOfTen[decimals];
  const double hi = magnitude * scale;
  if (!(hi < 0x1p52)) return false;  // also NaN and infinity
  const double lo = std::fma(magnitude, scale, -hi);
  const double whole = std::floor(hi);
  const double fraction = hi - whole;  // exact (Sterbenz, or whole == 0)
  bool up = fraction > 0.5;
  if (fraction == 0.5) up = lo > 0.0 || (lo == 0.0 && std::fmod(whole, 2.0) != 0.0);
  rounded = static_cast<uint64_t>(whole) + (up ? 1 : 0);
  return true;
}

}  // namespace

void AppendFixed(std::string& out, double value, int decimals) {
  assert(decimals >= 0 && decimals <= 20);
  // The track's hot loop: the digits of the rounded integer where it fits in
  // 52 bits (every value a track holds), else std::to_chars, which writes what
  // printf's "%.*f" does (C++17 [charconv.to.chars]). Tested against printf.
  uint64_t rounded = 0;
  if (RoundScaledMagnitude(std::fabs(value), decimals, rounded)) {
    if (rounded == 0) {
      out.push_back('0');  // also for what rounds to -0
      return;
    }
    char digits[24];
    char* end = digits + sizeof digits;
    char* first = end;
    int places = decimals;
    // Trailing zeros of the decimals are not written.
    while (places > 0 && rounded % 10 == 0) rounded /= 10, --places;
    for (; places > 0; --places, rounded /= 10) *--first = static_cast<char>('0' + rounded % 10);
    if (first != end) *--first = '.';
    do {
      *--first = static_cast<char>('0' + rounded % 10);
      rounded /= 10;
    } while (rounded != 0);
    if (std::signbit(value)) *--first = '-';
    out.append(first, end);
    return;
  }
  char buffer[350];  // 309 integer digits at most, a sign, a point, the decimals
  const std::to_chars_result written =
      std::to_chars(buffer, buffer + sizeof buffer, value, std::chars_format::fixed, decimals);
  assert(written.ec == std::errc());
  size_t length = static_cast<size_t>(written.ptr - buffer);
  if (std::memchr(buffer, '.', length) != nullptr) {
    while (buffer[length - 1] == '0') --length;
    if (buffer[length - 1] == '.') --length;
  }
  if (length == 2 && buffer[0] == '-' && buffer[1] == '0') length = 1, buffer[0] = '0';
  out.append(buffer, length);
}

std::string FormatFixed(double value, int decimals) {
  std::string text;
  AppendFixed(text, value, decimals);
  return text;
}

const char* EventTypeName(EventType type) {
  switch (type) {
    case EventType::kFixation:
      return "fixation";
    case EventType::kSaccade:
      return "saccade";
    case EventType::kBlink:
      return "blink";
    case EventType::kHeadShift:
      return "head_shift";
  }
  return "unknown";
}

const char* RigPartName(RigPart part) {
  switch (part) {
    case RigPart::kTorso:
      return "torso";
    case RigPart::kNeck:
      return "neck";
    case RigPart::kHead:
      return "head";
    case RigPart::kLeftEye:
      return "left_eye";
    case RigPart::kRightEye:
      return "right_eye";
  }
  return "head";
}

std::optional<RigPart> RigPartNamed(std::string_view name) {
  for (RigPart part :
       {RigPart::kTorso, RigPart::kNeck, RigPart::kHead, RigPart::kLeftEye, RigPart::kRightEye}) {
    if (name == RigPartName(part)) return part;
  }
  return std::nullopt;
}

namespace {

// The track's opening: format, provenance and settings, up to its events.
void AppendTrackOpening(std::string& out, const TrackHeader& header) {
  out += "{\n";
  out += "  \"format\": \"gazebake-track\",\n";
  out += header.scene ? "  \"version\": 2,\n" : "  \"version\": 1,\n";
  out += "  \"generator\": \"gazebake " GAZEBAKE_VERSION "\",\n";
  out += "  \"seed\": " + std::to_string(header.seed) + ",\n";
  out += "  \"model\": " + JsonQuoted(header.model_name) + ",\n";
  out += "  \"model_hash\": " + JsonQuoted(header.model_hash) + ",\n";
  out += "  \"viewer_hash\": " + JsonQuoted(header.viewer_hash) + ",\n";
  out += "  \"fps\": " + FormatFixed(header.fps, 6) + ",\n";
  out += "  \"start_s\": " + FormatFixed(header.start_s, kTimeDecimals) + ",\n";
  out += "  \"duration_s\": " + FormatFixed(header.duration_s, kTimeDecimals) + ",\n";
  out += "  \"simulation_rate_hz\": " + FormatFixed(header.simulation_rate_hz, 6) + ",\n";
  if (header.head_carries_gaze) out += "  \"head_carries_gaze\": true,\n";
  if (!header.scene) return;
  const Scene& scene = *header.scene;
  out += "  \"targets\": [\n";
  for (size_t i = 0; i < scene.targets.size(); ++i) {
    const SceneTarget& target = scene.targets[i];
    out += "    {\"id\": " + JsonQuoted(target.id);
    out += target.kind == TargetKind::kPerson ? ", \"kind\": \"person\"" : ", \"kind\": \"object\"";
    if (target.kind == TargetKind::kObject) {
      out += ", \"salience\": " + FormatFixed(target.salience, kScaleDecimals);
    }
    if (i < header.target_hashes.size()) {
      out += ", \"trajectory_hash\": " + JsonQuoted(header.target_hashes[i]);
    }
    out += i + 1 < scene.targets.size() ? "},\n" : "}\n";
  }
  out += "  ],\n";
  out += "  \"conversation\": [";
  for (size_t i = 0; i < scene.conversation.size(); ++i) {
    const Utterance& u = scene.conversation[i];
    out += i == 0 ? "\n" : ",\n";
    out += "    {\"speaker\": ";
    out += u.speaker == kCharacterSpeaks ? "\"self\"" : TargetId(scene, u.speaker);
    out += ", \"t0\": " + FormatFixed(u.t0, kTimeDecimals);
    out += ", \"t1\": " + FormatFixed(u.t1, kTimeDecimals) + "}";
  }
  out += scene.conversation.empty() ? "],\n" : "\n  ],\n";
}

// One array of "frames": numbers at a precision, or quaternions.
struct FrameColumn {
  const char* name;
  const std::vector<double>* numbers = nullptr;
  int decimals = 0;
  const std::vector<Quat>* quaternions = nullptr;
  const std::vector<int>* integers = nullptr;
};

// The frames' arrays in the order they are written; those of models that
// have them (head roll, torso, lids) only when present.
std::vector<FrameColumn> FrameColumns(const TrackFrames& frames) {
  std::vector<FrameColumn> columns = {
      {"t", &frames.t, kTimeDecimals},
      {"eye_yaw_deg", &frames.eye_yaw_deg, kAngleDecimals},
      {"eye_pitch_deg", &frames.eye_pitch_deg, kAngleDecimals},
      {"head_yaw_deg", &frames.head_yaw_deg, kAngleDecimals},
      {"head_pitch_deg", &frames.head_pitch_deg, kAngleDecimals},
      {"blink", &frames.blink, kBlinkDecimals},
      {"gaze_face_x", &frames.gaze_face_x, kFaceDecimals},
      {"gaze_face_y", &frames.gaze_face_y, kFaceDecimals},
      {"left_eye_rotation", nullptr, 0, &frames.left_eye_rotation},
      {"right_eye_rotation", nullptr, 0, &frames.right_eye_rotation},
      {"head_rotation", nullptr, 0, &frames.head_rotation}};
  if (!frames.head_roll_deg.empty()) {
    columns.push_back({"head_roll_deg", &frames.head_roll_deg, kAngleDecimals});
  }
  if (!frames.torso_yaw_deg.empty()) {
    columns.push_back({"torso_yaw_deg", &frames.torso_yaw_deg, kAngleDecimals});
    columns.push_back({"torso_rotation", nullptr, 0, &frames.torso_rotation});
  }
  if (!frames.lid_pitch_deg.empty()) {
    columns.push_back({"lid_pitch_deg", &frames.lid_pitch_deg, kAngleDecimals});
  }
  if (!frames.gaze_target.empty()) {
    columns.push_back({"gaze_target", nullptr, 0, nullptr, &frames.gaze_target});
    columns.push_back({"gaze_averted", nullptr, 0, nullptr, &frames.gaze_averted});
  }
  return columns;
}

// A column's values, comma-separated; after earlier values (`continued`) a comma first.
void AppendColumnValues(std::string& out, const FrameColumn& column, bool continued) {
  if (column.integers != nullptr) {
    for (size_t i = 0; i < column.integers->size(); ++i) {
      if (i > 0 || continued) out += ',';
      out += std::to_string((*column.integers)[i]);
    }
    return;
  }
  if (column.numbers != nullptr) {
    for (size_t i = 0; i < column.numbers->size(); ++i) {
      if (i > 0 || continued) out += ',';
      AppendFixed(out, (*column.numbers)[i], column.decimals);
    }
    return;
  }
  for (size_t i = 0; i < column.quaternions->size(); ++i) {
    if (i > 0 || continued) out += ',';
    const Quat& q = (*column.quaternions)[i];
    out += '[';
    AppendFixed(out, q.x(), kQuaternionDecimals);
    out += ',';
    AppendFixed(out, q.y(), kQuaternionDecimals);
    out += ',';
    AppendFixed(out, q.z(), kQuaternionDecimals);
    out += ',';
    AppendFixed(out, q.w(), kQuaternionDecimals);
    out += ']';
  }
}

void AppendColumnStart(std::string& out, const FrameColumn& column) {
  out += "    \"";
  out += column.name;
  out += "\": [";
}

void AppendColumnEnd(std::string& out, bool last) { out += last ? "]\n" : "],\n"; }

}  // namespace

std::string TrackToJson(const GazeTrack& track, const TrackHeader& header,
                        const std::vector<TrackBone>& bones) {
  std::string out;
  out.reserve(256 + track.events.size() * 80 + track.frames.size() * 200);
  AppendTrackOpening(out, header);
  out += "  \"events\": [\n";
  const Scene* scene = header.scene ? &*header.scene : nullptr;
  for (size_t i = 0; i < track.events.size(); ++i) {
    AppendEvent(out, track.events[i], scene);
    out += i + 1 < track.events.size() ? ",\n" : "\n";
  }
  out += "  ],\n";
  out += "  \"frames\": {\n";
  const std::vector<FrameColumn> columns = FrameColumns(track.frames);
  for (size_t i = 0; i < columns.size(); ++i) {
    AppendColumnStart(out, columns[i]);
    AppendColumnValues(out, columns[i], false);
    AppendColumnEnd(out, i + 1 == columns.size());
  }
  out += bones.empty() ? "  }\n" : "  },\n";
  if (!bones.empty()) {
    out += "  \"bones\": [\n";
    for (size_t i = 0; i < bones.size(); ++i) {
      const TrackBone& bone = bones[i];
      out += "   {\n    \"name\": " + JsonQuoted(bone.name) + ",\n";
      out += "    \"drives\": \"";
      out += RigPartName(bone.drives);
      out += "\",\n";
      const bool world = !bone.world_rotation.empty();
      if (!bone.keys.empty()) {
        out += "    \"keys\": [";
        for (size_t k = 0; k < bone.keys.size(); ++k) {
          if (k > 0) out += ",";
          out += std::to_string(bone.keys[k]);
        }
        out += "],\n";
      }
      const FrameColumn rotation{"rotation", nullptr, 0, &bone.rotation};
      AppendColumnStart(out, rotation);
      AppendColumnValues(out, rotation, false);
      AppendColumnEnd(out, !world);
      if (world) {
        const FrameColumn world_rotation{"world_rotation", nullptr, 0, &bone.world_rotation};
        AppendColumnStart(out, world_rotation);
        AppendColumnValues(out, world_rotation, false);
        AppendColumnEnd(out, true);
      }
      out += i + 1 < bones.size() ? "   },\n" : "   }\n";
    }
    out += "  ]\n";
  }
  out += "}\n";
  return out;
}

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

Status TrackStreamWriter::Append(const TrackFrames& chunk) {
  if (chunk.size() == 0) return Status::Ok();
  const std::vector<FrameColumn> columns = FrameColumns(chunk);
  if (spills_.empty()) {
    for (size_t i = 0; i < columns.size(); ++i) {
      Result<SpillFile> spill = SpillFile::Create(out_path_);
      if (!spill.ok()) return spill.status();
      spills_.push_back(std::move(spill).value());
      column_names_.emplace_back(columns[i].name);
    }
  }
  // A model's channels are in every frame or in none.
  assert(columns.size() == spills_.size());
  for (size_t i = 0; i < columns.size(); ++i) {
    text_.clear();
    AppendColumnValues(text_, columns[i], frames_ > 0);
    if (Status s = spills_[i].Append(text_); !s.ok()) return s;
  }
  frames_ += chunk.size();
  return Status::Ok();
}

Status TrackStreamWriter::AppendEvents(const std::vector<GazeEvent>& events, const Scene* scene) {
  if (events.empty()) return Status::Ok();
  if (!events_spill_) {
    Result<SpillFile> spill = SpillFile::Create(out_path_);
    if (!spill.ok()) return spill.status();
    events_spill_.emplace(std::move(spill).value());
  }
  text_.clear();
  for (const GazeEvent& event : events) {
    if (events_++ > 0) text_ += ",\n";
    AppendEvent(text_, event, scene);
  }
  return events_spill_->Append(text_);
}

Status TrackStreamWriter::AppendBones(const std::vector<TrackBone>& bones) {
  auto spill = [&](std::optional<SpillFile>& file, const std::string& text) -> Status {
    if (!file) {
      Result<SpillFile> created = SpillFile::Create(out_path_);
      if (!created.ok()) return created.status();
      file.emplace(std::move(created).value());
    }
    return file->Append(text);
  };
  if (bones_.empty()) {
    for (const TrackBone& bone : bones) {
      BoneSpill& spilled = bones_.emplace_back();
      spilled.name = bone.name;
      spilled.drives = bone.drives;
      spilled.world = !bone.world_rotation.empty();
    }
  }
  assert(bones.size() == bones_.size());
  for (size_t i = 0; i < bones.size(); ++i) {
    BoneSpill& spilled = bones_[i];
    const TrackBone& bone = bones[i];
    text_.clear();
    AppendColumnValues(text_, FrameColumn{"rotation", nullptr, 0, &bone.rotation},
                       spilled.rows > 0);
    if (Status s = spill(spilled.rotation, text_); !s.ok()) return s;
    if (spilled.world) {
      text_.clear();
      AppendColumnValues(text_, FrameColumn{"world_rotation", nullptr, 0, &bone.world_rotation},
                         spilled.rows > 0);
      if (Status s = spill(spilled.world_rotation, text_); !s.ok()) return s;
    }
    spilled.rows += bone.rotation.size();
    text_.clear();
    for (size_t key : bone.keys) {
      if (spilled.keys++ > 0) text_ += ",";
      text_ += std::to_string(key);
    }
    if (Status s = spill(spilled.key_list, text_); !s.ok()) return s;
  }
  return Status::Ok();
}

Status TrackStreamWriter::Stage(const TrackHeader& header, StagedOutputs& staged) {
  assert(frames_ > 0);
  return staged.AddWritten(out_path_, [&](OutputFile& file) -> Status {
    std::string text;
    AppendTrackOpening(text, header);
    text += "  \"events\": [\n";
    if (events_spill_) {
      if (Status s = file.Write(text); !s.ok()) return s;
      if (Status s = events_spill_->CopyTo(file); !s.ok()) return s;
      text = "\n";
    }
    text += "  ],\n";
    text += "  \"frames\": {\n";
    for (size_t i = 0; i < spills_.size(); ++i) {
      AppendColumnStart(text, FrameColumn{column_names_[i].c_str()});
      if (Status s = file.Write(text); !s.ok()) return s;
      if (Status s = spills_[i].CopyTo(file); !s.ok()) return s;
      text.clear();
      AppendColumnEnd(text, i + 1 == spills_.size());
    }
    text += bones_.empty() ? "  }\n" : "  },\n";
    if (!bones_.empty()) {
      // As TrackToJson writes them.
      text += "  \"bones\": [\n";
      for (size_t i = 0; i < bones_.size(); ++i) {
        BoneSpill& bone = bones_[i];
        text += "   {\n    \"name\": " + JsonQuoted(bone.name) + ",\n";
        text += "    \"drives\": \"";
        text += RigPartName(bone.drives);
        text += "\",\n";
        if (bone.keys > 0) {
          text += "    \"keys\": [";
          if (Status s = file.Write(text); !s.ok()) return s;
          if (Status s = bone.key_list->CopyTo(file); !s.ok()) return s;
          text = "],\n";
        }
        const std::pair<const char*, SpillFile*> columns[] = {
            {"rotation", &*bone.rotation},
            {"world_rotation", bone.world ? &*bone.world_rotation : nullptr}};
        for (const auto& [name, spill] : columns) {
          if (spill == nullptr) continue;
          AppendColumnStart(text, FrameColumn{name});
          if (Status s = file.Write(text); !s.ok()) return s;
          if (Status s = spill->CopyTo(file); !s.ok()) return s;
          text.clear();
          AppendColumnEnd(text, !bone.world || std::string_view(name) == "world_rotation");
        }
        text += i + 1 < bones_.size() ? "   },\n" : "   }\n";
      }
      text += "  ]\n";
    }
    text += "}\n";
    return file.Write(text);
  });
}

}  // namespace gazebake::io
