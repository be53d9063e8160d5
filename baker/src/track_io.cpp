#include "gazebake_io/track_io.h"

#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "gazebake_io/file_io.h"
#include "gazebake_io/json_fields.h"

namespace gazebake::io {
namespace {

constexpr int kTimeDecimals = 6;
constexpr int kAngleDecimals = 4;
constexpr int kBlinkDecimals = 4;
constexpr int kQuaternionDecimals = 7;
constexpr int kFaceDecimals = 5;  // 10 micrometres

std::string Quoted(std::string_view text) { return "\"" + std::string(text) + "\""; }

std::string EventTypeName(EventType type) {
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

std::string OptionalRegion(const std::optional<Region>& region) {
  return region ? Quoted(RegionCode(*region)) : "null";
}

void AppendEvent(std::string& out, const GazeEvent& event) {
  out += "    {\"type\": " + Quoted(EventTypeName(event.type));
  out += ", \"t0\": " + FormatFixed(event.t0, kTimeDecimals);
  out += ", \"t1\": " + FormatFixed(event.t1, kTimeDecimals);
  switch (event.type) {
    case EventType::kFixation:
      out += ", \"region\": " + OptionalRegion(event.region);
      if (!event.region) {
        out +=
            ", \"eye_yaw_deg\": " + FormatFixed(RadToDeg(event.eye_rotation.yaw), kAngleDecimals);
        out += ", \"eye_pitch_deg\": " +
               FormatFixed(RadToDeg(event.eye_rotation.pitch), kAngleDecimals);
      }
      break;
    case EventType::kSaccade:
      out += ", \"from\": " + OptionalRegion(event.from);
      out += ", \"to\": " + OptionalRegion(event.to);
      break;
    case EventType::kBlink:
      out += std::string(", \"cause\": ") +
             (event.cause == BlinkCause::kGazeShift ? "\"gaze_shift\"" : "\"spontaneous\"");
      break;
    case EventType::kHeadShift:
      break;
  }
  if (event.truncated) out += ", \"truncated\": true";
  out += "}";
}

void AppendNumbers(std::string& out, const char* name, const std::vector<double>& values,
                   int decimals, bool last = false) {
  out += "    \"";
  out += name;
  out += "\": [";
  for (size_t i = 0; i < values.size(); ++i) {
    if (i > 0) out += ",";
    out += FormatFixed(values[i], decimals);
  }
  out += last ? "]\n" : "],\n";
}

void AppendQuaternions(std::string& out, const char* name, const std::vector<Quat>& values,
                       bool last = false) {
  out += "    \"";
  out += name;
  out += "\": [";
  for (size_t i = 0; i < values.size(); ++i) {
    if (i > 0) out += ",";
    const Quat& q = values[i];
    out += "[" + FormatFixed(q.x(), kQuaternionDecimals) + "," +
           FormatFixed(q.y(), kQuaternionDecimals) + "," + FormatFixed(q.z(), kQuaternionDecimals) +
           "," + FormatFixed(q.w(), kQuaternionDecimals) + "]";
  }
  out += last ? "]\n" : "],\n";
}

}  // namespace

std::string FormatFixed(double value, int decimals) {
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "%.*f", decimals, value);
  std::string text(buffer);
  if (text.find('.') != std::string::npos) {
    while (text.back() == '0') text.pop_back();
    if (text.back() == '.') text.pop_back();
  }
  if (text == "-0") text = "0";
  return text;
}

std::string TrackToJson(const GazeTrack& track, const TrackHeader& header) {
  std::string out;
  out.reserve(256 + track.events.size() * 80 + track.frames.size() * 200);
  out += "{\n";
  out += "  \"format\": \"gazebake-track\",\n";
  out += "  \"version\": 1,\n";
  out += "  \"generator\": \"gazebake " GAZEBAKE_VERSION "\",\n";
  out += "  \"seed\": " + std::to_string(header.seed) + ",\n";
  out += "  \"model\": " + Quoted(header.model_name) + ",\n";
  out += "  \"model_hash\": " + Quoted(header.model_hash) + ",\n";
  out += "  \"viewer_hash\": " + Quoted(header.viewer_hash) + ",\n";
  out += "  \"fps\": " + FormatFixed(header.fps, 6) + ",\n";
  out += "  \"start_s\": " + FormatFixed(header.start_s, kTimeDecimals) + ",\n";
  out += "  \"duration_s\": " + FormatFixed(header.duration_s, kTimeDecimals) + ",\n";
  out += "  \"simulation_rate_hz\": " + FormatFixed(header.simulation_rate_hz, 6) + ",\n";
  out += "  \"events\": [\n";
  for (size_t i = 0; i < track.events.size(); ++i) {
    AppendEvent(out, track.events[i]);
    out += i + 1 < track.events.size() ? ",\n" : "\n";
  }
  out += "  ],\n";
  out += "  \"frames\": {\n";
  const TrackFrames& frames = track.frames;
  AppendNumbers(out, "t", frames.t, kTimeDecimals);
  AppendNumbers(out, "eye_yaw_deg", frames.eye_yaw_deg, kAngleDecimals);
  AppendNumbers(out, "eye_pitch_deg", frames.eye_pitch_deg, kAngleDecimals);
  AppendNumbers(out, "head_yaw_deg", frames.head_yaw_deg, kAngleDecimals);
  AppendNumbers(out, "head_pitch_deg", frames.head_pitch_deg, kAngleDecimals);
  AppendNumbers(out, "blink", frames.blink, kBlinkDecimals);
  AppendNumbers(out, "gaze_face_x", frames.gaze_face_x, kFaceDecimals);
  AppendNumbers(out, "gaze_face_y", frames.gaze_face_y, kFaceDecimals);
  AppendQuaternions(out, "left_eye_rotation", frames.left_eye_rotation);
  AppendQuaternions(out, "right_eye_rotation", frames.right_eye_rotation);
  AppendQuaternions(out, "head_rotation", frames.head_rotation, true);
  out += "  }\n";
  out += "}\n";
  return out;
}

Result<LoadedTrack> ParseTrackJson(const std::string& text, const std::string& source) {
  Result<nlohmann::json> parsed = ParseJsonText(text, source);
  if (!parsed.ok()) return parsed.status();
  const nlohmann::json& document = parsed.value();
  if (!document.is_object() || document.value("format", "") != "gazebake-track") {
    return Status::Error(source + ": format: expected \"gazebake-track\"");
  }
  if (document.value("version", 0) != 1) {
    return Status::Error(source + ": version: this gazebake reads tracks of version 1");
  }
  LoadedTrack loaded;
  try {
    TrackHeader& header = loaded.header;
    header.seed = document.at("seed").get<uint64_t>();
    header.model_name = document.at("model").get<std::string>();
    header.fps = document.at("fps").get<double>();
    header.start_s = document.at("start_s").get<double>();
    header.duration_s = document.at("duration_s").get<double>();
    for (size_t i = 0; i < document.at("events").size(); ++i) {
      const nlohmann::json& e = document["events"][i];
      GazeEvent event;
      const std::string type = e.at("type").get<std::string>();
      event.t0 = e.at("t0").get<double>();
      event.t1 = e.at("t1").get<double>();
      event.truncated = e.value("truncated", false);
      auto region = [&](const char* key) -> std::optional<Region> {
        if (!e.contains(key) || e[key].is_null()) return std::nullopt;
        const auto r = RegionFromCode(e[key].get<std::string>());
        if (!r) {
          throw std::runtime_error("events[" + std::to_string(i) + "]." + key +
                                   ": unknown region code");
        }
        return r;
      };
      if (type == "fixation") {
        event.type = EventType::kFixation;
        event.region = region("region");
      } else if (type == "saccade") {
        event.type = EventType::kSaccade;
        event.from = region("from");
        event.to = region("to");
      } else if (type == "blink") {
        event.type = EventType::kBlink;
        event.cause = e.value("cause", "") == "gaze_shift" ? BlinkCause::kGazeShift
                                                           : BlinkCause::kSpontaneous;
      } else if (type == "head_shift") {
        event.type = EventType::kHeadShift;
      } else {
        throw std::runtime_error("events[" + std::to_string(i) + "].type: unknown '" + type + "'");
      }
      loaded.track.events.push_back(event);
    }
    const nlohmann::json& frames = document.at("frames");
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
      *values = frames.at(name).get<std::vector<double>>();
      if (values->size() != f.t.size()) {
        throw std::runtime_error(std::string("frames.") + name + ": not as long as frames.t");
      }
    }
  } catch (const nlohmann::json::exception& error) {
    return Status::Error(source + ": " + error.what());
  } catch (const std::runtime_error& error) {
    return Status::Error(source + ": " + error.what());
  }
  return loaded;
}

Result<LoadedTrack> LoadTrack(const std::string& path) {
  Result<std::string> text = ReadTextFile(path);
  if (!text.ok()) return text.status();
  return ParseTrackJson(text.value(), path);
}

}  // namespace gazebake::io
