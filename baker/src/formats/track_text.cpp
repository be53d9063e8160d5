// The track's text: fixed-decimal numbers, event lines, the opening and the
// frames' columns, shared by TrackToJson and TrackStreamWriter.
#include "formats/track_text.h"

#include <cassert>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <string_view>

#include "gazebake_io/text_escape.h"

namespace gazebake::io {
namespace {

std::string OptionalRegion(const std::optional<Region>& region) {
  return region ? JsonQuoted(RegionCode(*region)) : "null";
}

}  // namespace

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

namespace {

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

}  // namespace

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
  if (header.speech.empty()) return;
  out += "  \"speech\": [\n";
  for (size_t i = 0; i < header.speech.size(); ++i) {
    out += "    {\"speaker\": " + JsonQuoted(header.speech[i].speaker) +
           ", \"hash\": " + JsonQuoted(header.speech[i].hash);
    out += i + 1 < header.speech.size() ? "},\n" : "}\n";
  }
  out += "  ],\n";
}

// The frames' arrays in the order they are written; those of models that
// have them (head roll, torso, lids) only when present.
namespace {

// Whether a track writes the channel `name`: the core ones always, those of
// models that have them (a torso, following lids, an idle roll, a scene) when
// the frames have them.
bool Written(std::string_view name, const TrackFrames& frames) {
  if (name == "head_roll_deg") return !frames.head_roll_deg.empty();
  if (name == "torso_yaw_deg" || name == "torso_rotation") return !frames.torso_yaw_deg.empty();
  if (name == "lid_pitch_deg") return !frames.lid_pitch_deg.empty();
  if (name == "gaze_target" || name == "gaze_averted") return !frames.gaze_target.empty();
  return true;
}

// The decimals a number channel is written with.
int DecimalsOf(std::string_view name) {
  if (name == "t") return kTimeDecimals;
  if (name == "blink") return kBlinkDecimals;
  if (name.starts_with("gaze_face_")) return kFaceDecimals;
  assert(name.ends_with("_deg"));
  return kAngleDecimals;
}

FrameColumn ColumnOf(const char* name, const std::vector<double>& numbers) {
  return {name, &numbers, DecimalsOf(name)};
}
FrameColumn ColumnOf(const char* name, const std::vector<Quat>& quaternions) {
  return {name, nullptr, 0, &quaternions};
}
FrameColumn ColumnOf(const char* name, const std::vector<int>& integers) {
  return {name, nullptr, 0, nullptr, &integers};
}

}  // namespace

std::vector<FrameColumn> FrameColumns(const TrackFrames& frames) {
  std::vector<FrameColumn> columns;
  ForEachTrackChannel(
      [&](const char* name, const auto& channel) {
        if (Written(name, frames)) columns.push_back(ColumnOf(name, channel));
      },
      frames);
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

}  // namespace gazebake::io
