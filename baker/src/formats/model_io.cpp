#include "gazebake_io/model_io.h"

#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <utility>
#include <variant>
#include <vector>

#include "gazebake_io/file_io.h"
#include "support/json_fields.h"

namespace gazebake::io {
namespace {

using nlohmann::json;
using nlohmann::ordered_json;

constexpr int kModelVersion = 1;

std::string Code(Region region) { return std::string(RegionCode(region)); }

Status ParseRegion(const JsonObject& object, const std::string& key, Region& out, bool required) {
  if (!required && !object.Has(key)) return Status::Ok();
  std::string code;
  if (Status s = object.String(key, code, true); !s.ok()) return s;
  const auto region = RegionFromCode(code);
  if (!region) {
    return object.Error(
        key, "unknown region code '" + code + "' (codes: PUP PLE PRE PFL PFR PN PM PDN)");
  }
  out = *region;
  return Status::Ok();
}

Status ParseDuration(const json& value, const std::string& source, const std::string& path,
                     DurationModel& out) {
  if (Status s = ExpectObject(value, source, path); !s.ok()) return s;
  const JsonObject object(value, source, path);
  if (Status s = object.OnlyFields({"distribution", "mean_s", "sd_s", "floor_s"}); !s.ok()) {
    return s;
  }
  std::string distribution = "lognormal";
  if (Status s = object.String("distribution", distribution, false); !s.ok()) return s;
  if (distribution == "lognormal") {
    out.distribution = DurationDistribution::kLogNormal;
  } else if (distribution == "uniform") {
    out.distribution = DurationDistribution::kUniform;
  } else {
    return object.Error("distribution", "'" + distribution + "' is not lognormal or uniform");
  }
  if (Status s = object.Number("mean_s", out.mean_s, true); !s.ok()) return s;
  if (Status s = object.Number("sd_s", out.sd_s, true); !s.ok()) return s;
  if (out.sd_s < 0.0) return object.Error("sd_s", "a standard deviation cannot be negative");
  if (Status s = object.Number("floor_s", out.floor_s, false); !s.ok()) return s;
  return Status::Ok();
}

Status ParseMarkov(const JsonObject& object, const std::string& source, MarkovSequence& out) {
  if (Status s = object.OnlyFields({"type", "initial_region", "transitions", "durations"});
      !s.ok()) {
    return s;
  }
  if (Status s = ParseRegion(object, "initial_region", out.initial_region, false); !s.ok()) {
    return s;
  }
  const json* transitions = nullptr;
  if (Status s = object.Object("transitions", transitions, true); !s.ok()) return s;
  const std::string transitions_path = object.FieldName("transitions");
  out.transitions = {};
  for (const auto& row : transitions->items()) {
    const auto from = RegionFromCode(row.key());
    const std::string row_path = transitions_path + "." + row.key();
    if (!from) return Status::Error(source + ": " + row_path + ": unknown region code");
    if (!row.value().is_object()) {
      return Status::Error(source + ": " + row_path + ": expected an object of probabilities");
    }
    for (const auto& cell : row.value().items()) {
      const auto to = RegionFromCode(cell.key());
      const std::string cell_path = row_path + "." + cell.key();
      if (!to) return Status::Error(source + ": " + cell_path + ": unknown region code");
      if (!cell.value().is_number()) {
        return Status::Error(source + ": " + cell_path + ": expected a number");
      }
      out.transitions[RegionIndex(*from)][RegionIndex(*to)] = cell.value().get<double>();
    }
  }
  for (Region region : kAllRegions) {
    if (!transitions->contains(Code(region))) {
      return Status::Error(source + ": " + transitions_path + "." + Code(region) +
                           ": missing row (every region needs one)");
    }
  }
  const json* durations = nullptr;
  if (Status s = object.Object("durations", durations, true); !s.ok()) return s;
  const std::string durations_path = object.FieldName("durations");
  for (const auto& item : durations->items()) {
    if (!RegionFromCode(item.key())) {
      return Status::Error(source + ": " + durations_path + "." + item.key() +
                           ": unknown region code");
    }
  }
  for (Region region : kAllRegions) {
    const auto it = durations->find(Code(region));
    const std::string path = durations_path + "." + Code(region);
    if (it == durations->end()) return Status::Error(source + ": " + path + ": missing");
    if (Status s = ParseDuration(*it, source, path, out.durations[RegionIndex(region)]); !s.ok()) {
      return s;
    }
  }
  return Status::Ok();
}

Status ParseSequence(const json& value, const std::string& source, SequenceModel& out) {
  const JsonObject object(value, source, "sequence");
  std::string type;
  if (Status s = object.String("type", type, true); !s.ok()) return s;
  if (type == "markov") {
    MarkovSequence markov;
    if (Status s = ParseMarkov(object, source, markov); !s.ok()) return s;
    out = markov;
    return Status::Ok();
  }
  if (type == "cycle") {
    CycleSequence cycle;
    if (Status s = object.OnlyFields({"type", "steps"}); !s.ok()) return s;
    const json* steps = nullptr;
    if (Status s = object.Array("steps", steps, true); !s.ok()) return s;
    for (size_t i = 0; i < steps->size(); ++i) {
      const std::string path = "sequence.steps[" + std::to_string(i) + "]";
      if (Status s = ExpectObject((*steps)[i], source, path); !s.ok()) return s;
      const JsonObject step((*steps)[i], source, path);
      if (Status s = step.OnlyFields({"region", "duration_s"}); !s.ok()) return s;
      CycleStep cycle_step;
      if (Status s = ParseRegion(step, "region", cycle_step.region, true); !s.ok()) return s;
      if (Status s = step.Number("duration_s", cycle_step.duration_s, true); !s.ok()) return s;
      cycle.steps.push_back(cycle_step);
    }
    out = cycle;
    return Status::Ok();
  }
  if (type == "fixed") {
    FixedSequence fixed;
    if (Status s = object.OnlyFields({"type", "region"}); !s.ok()) return s;
    if (Status s = ParseRegion(object, "region", fixed.region, true); !s.ok()) return s;
    out = fixed;
    return Status::Ok();
  }
  if (type == "random_rotation") {
    RandomRotationSequence random;
    if (Status s = object.OnlyFields({"type", "range_deg", "interval_min_s", "interval_max_s"});
        !s.ok()) {
      return s;
    }
    if (Status s = object.Number("range_deg", random.range_deg, false); !s.ok()) return s;
    if (Status s = object.Number("interval_min_s", random.interval_min_s, false); !s.ok()) {
      return s;
    }
    if (Status s = object.Number("interval_max_s", random.interval_max_s, false); !s.ok()) {
      return s;
    }
    out = random;
    return Status::Ok();
  }
  return object.Error("type", "'" + type + "' is not markov, cycle, fixed or random_rotation");
}

// Optional section of plain numbers/booleans: each key maps onto a member.
struct NumberField {
  const char* key;
  double* value;
  // Fields added to a law after files had it are written only when set, so
  // that older models' text (and hash) stays what it was.
  bool written_when_zero = true;
};
struct BoolField {
  const char* key;
  bool* value;
};

Status ParseSection(const JsonObject& root, const std::string& key,
                    std::initializer_list<NumberField> numbers,
                    std::initializer_list<BoolField> booleans, std::string* mode = nullptr) {
  const json* section = nullptr;
  if (Status s = root.Object(key, section, false); !s.ok()) return s;
  if (section == nullptr) return Status::Ok();
  const JsonObject object(*section, root.source(), key);
  std::set<std::string> known;
  for (const NumberField& field : numbers) known.insert(field.key);
  for (const BoolField& field : booleans) known.insert(field.key);
  if (mode != nullptr) known.insert("mode");
  if (Status s = object.OnlyFields(known); !s.ok()) return s;
  for (const NumberField& field : numbers) {
    if (Status s = object.Number(field.key, *field.value, false); !s.ok()) return s;
  }
  for (const BoolField& field : booleans) {
    if (Status s = object.Boolean(field.key, *field.value, false); !s.ok()) return s;
  }
  if (mode != nullptr) return object.String("mode", *mode, false);
  return Status::Ok();
}

// The model's laws (docs/model-file.md): each alternative's name in model
// files and its number fields, one table that the reader and the writer share.
const char* LawName(const ExponentialSaccadeLaw&) { return "exponential"; }
const char* LawName(const MainSequenceSaccadeLaw&) { return "main_sequence"; }
const char* LawName(const StillFixation&) { return "still"; }
const char* LawName(const MicrosaccadeFixation&) { return "microsaccades"; }
const char* LawName(const LockedGaze&) { return "locked"; }
const char* LawName(const SmoothPursuit&) { return "smooth"; }
const char* LawName(const TriggeredHead&) { return "triggered"; }
const char* LawName(const GradedHead&) { return "graded"; }
const char* LawName(const TrackingHead&) { return "tracking"; }
const char* LawName(const FixedBlinks&) { return "fixed"; }
const char* LawName(const VariableBlinks&) { return "variable"; }
const char* LawName(const StillTorso&) { return "still"; }
const char* LawName(const TurningTorso&) { return "turning"; }
const char* LawName(const StillLids&) { return "still"; }
const char* LawName(const FollowingLids&) { return "follow_pitch"; }
const char* LawName(const SingleViewerAttention&) { return "viewer"; }
const char* LawName(const ConversationAttention&) { return "conversation"; }

std::vector<NumberField> LawFields(ExponentialSaccadeLaw& law) {
  return {{"fraction_per_step", &law.fraction_per_step},
          {"reference_rate_hz", &law.reference_rate_hz},
          {"finish_threshold_deg", &law.finish_threshold_deg}};
}
std::vector<NumberField> LawFields(MainSequenceSaccadeLaw& law) {
  return {{"duration_base_s", &law.duration_base_s},
          {"duration_per_deg_s", &law.duration_per_deg_s},
          {"peak_speed_max_deg_s", &law.peak_speed_max_deg_s},
          {"peak_speed_scale_deg", &law.peak_speed_scale_deg},
          {"peak_time_fraction", &law.peak_time_fraction},
          {"head_free_from_deg", &law.head_free_from_deg, false},
          {"head_free_per_deg_s", &law.head_free_per_deg_s, false},
          {"duration_cv", &law.duration_cv, false}};
}
std::vector<NumberField> LawFields(StillFixation&) { return {}; }
std::vector<NumberField> LawFields(MicrosaccadeFixation& law) {
  return {{"rate_hz", &law.rate_hz},           {"refractory_s", &law.refractory_s},
          {"size_min_deg", &law.size_min_deg}, {"size_max_deg", &law.size_max_deg},
          {"drift_deg_s", &law.drift_deg_s},   {"max_offset_deg", &law.max_offset_deg}};
}
std::vector<NumberField> LawFields(LockedGaze&) { return {}; }
std::vector<NumberField> LawFields(SmoothPursuit& law) {
  return {{"time_constant_s", &law.time_constant_s},
          {"catch_up_deg", &law.catch_up_deg},
          {"latency_s", &law.latency_s},
          {"velocity_gain", &law.velocity_gain},
          {"max_speed_deg_s", &law.max_speed_deg_s},
          {"saturation_deg_s", &law.saturation_deg_s, false}};
}
std::vector<NumberField> LawFields(TriggeredHead&) { return {}; }
std::vector<NumberField> LawFields(TrackingHead&) { return {}; }
std::vector<NumberField> LawFields(GradedHead& law) {
  return {{"share_onset_deg", &law.share_onset_deg},
          {"share_full_deg", &law.share_full_deg},
          {"share_max", &law.share_max},
          {"latency_s", &law.latency_s},
          {"speed_per_deg_s", &law.speed_per_deg_s},
          {"min_turn_deg", &law.min_turn_deg},
          {"idle_amplitude_deg", &law.idle_amplitude_deg},
          {"idle_period_s", &law.idle_period_s},
          {"idle_roll_deg", &law.idle_roll_deg},
          {"oculomotor_range_deg", &law.oculomotor_range_deg, false},
          {"eye_rest_max_deg", &law.eye_rest_max_deg, false},
          {"follow_deg", &law.follow_deg, false},
          {"latency_per_deg_s", &law.latency_per_deg_s, false},
          {"latency_cv", &law.latency_cv, false}};
}
std::vector<NumberField> LawFields(StillTorso&) { return {}; }
std::vector<NumberField> LawFields(TurningTorso& law) {
  return {{"onset_yaw_deg", &law.onset_yaw_deg},
          {"yaw_limit_deg", &law.yaw_limit_deg},
          {"max_speed_deg_s", &law.max_speed_deg_s},
          {"max_acceleration_deg_s2", &law.max_acceleration_deg_s2},
          {"gain_per_s", &law.gain_per_s},
          {"retarget_deg", &law.retarget_deg},
          {"settle_deg", &law.settle_deg}};
}
std::vector<NumberField> LawFields(StillLids&) { return {}; }
std::vector<NumberField> LawFields(FollowingLids& law) {
  return {{"gain", &law.gain}, {"droop_deg", &law.droop_deg, false}};
}
std::vector<NumberField> LawFields(SingleViewerAttention&) { return {}; }
std::vector<NumberField> LawFields(ConversationAttention& law) {
  return {{"glance_cv", &law.glance_cv},
          {"listening_glance_s", &law.listening_glance_s},
          {"listening_share", &law.listening_share},
          {"speaking_glance_s", &law.speaking_glance_s},
          {"speaking_share", &law.speaking_share},
          {"idle_glance_s", &law.idle_glance_s},
          {"idle_share", &law.idle_share},
          {"speaker_latency_s", &law.speaker_latency_s},
          {"start_aversion", &law.start_aversion},
          {"person_weight", &law.person_weight},
          {"object_weight", &law.object_weight},
          {"aversion_min_deg", &law.aversion_min_deg},
          {"aversion_max_deg", &law.aversion_max_deg},
          {"thinking_up", &law.thinking_up},
          {"thinking_side", &law.thinking_side},
          {"thinking_down", &law.thinking_down},
          {"social_up", &law.social_up},
          {"social_side", &law.social_side},
          {"social_down", &law.social_down},
          {"motion_probability", &law.motion_probability},
          {"motion_latency_s", &law.motion_latency_s},
          {"motion_glance_s", &law.motion_glance_s},
          {"motion_still_s", &law.motion_still_s},
          {"anticipation_share", &law.anticipation_share, false},
          {"anticipation_max_s", &law.anticipation_max_s, false},
          {"speaker_latency_cv", &law.speaker_latency_cv, false},
          {"end_look_share", &law.end_look_share, false},
          {"end_look_s", &law.end_look_s, false}};
}
std::vector<NumberField> LawFields(FixedBlinks&) { return {}; }
std::vector<NumberField> LawFields(VariableBlinks& law) {
  return {{"length_cv", &law.length_cv},
          {"incomplete_share", &law.incomplete_share},
          {"incomplete_closure_min", &law.incomplete_closure_min},
          {"shift_half_deg", &law.shift_half_deg},
          {"shift_width_deg", &law.shift_width_deg}};
}

// The alternative of `Variant` that `law` names, with its fields from `object`.
template <typename Variant, size_t... I>
Status ParseLawNamed(const JsonObject& object, const std::string& law, Variant& out,
                     std::index_sequence<I...>) {
  bool found = false;
  Status status = Status::Ok();
  auto try_alternative = [&](auto alternative) {
    if (found || law != LawName(alternative)) return;
    found = true;
    const std::vector<NumberField> fields = LawFields(alternative);
    std::set<std::string> known = {"law"};
    for (const NumberField& field : fields) known.insert(field.key);
    status = object.OnlyFields(known);
    for (const NumberField& field : fields) {
      if (status.ok()) status = object.Number(field.key, *field.value, false);
    }
    if (status.ok()) out = alternative;
  };
  (try_alternative(std::variant_alternative_t<I, Variant>{}), ...);
  if (found) return status;
  std::string names;
  ((names.append(I == 0 ? "\"" : " or \"")
        .append(LawName(std::variant_alternative_t<I, Variant>{}))
        .append("\"")),
   ...);
  return object.Error(
      "law", std::string("expected ").append(names).append(", got \"").append(law).append("\""));
}

// A law section: "law" names the alternative (where it may be absent, the
// first one, the paper's), and only that alternative's fields may follow.
template <typename Variant>
Status ParseLawSection(const JsonObject& root, const char* key, bool law_optional, Variant& out) {
  const json* section = nullptr;
  if (Status s = root.Object(key, section, false); !s.ok()) return s;
  if (section == nullptr) return Status::Ok();
  const JsonObject object(*section, root.source(), key);
  std::string law = LawName(std::variant_alternative_t<0, Variant>{});
  if (Status s = object.String("law", law, !law_optional); !s.ok()) return s;
  return ParseLawNamed(object, law, out, std::make_index_sequence<std::variant_size_v<Variant>>{});
}

// The paper's alternative (the first) is written as version-1 files always
// had it: without "law", and no section at all when it has no fields.
template <typename Variant>
void WriteLawSection(ordered_json& document, const char* key, const Variant& law) {
  std::visit(
      [&](auto alternative) {  // a copy: LawFields points into it
        ordered_json section = ordered_json::object();
        if (law.index() != 0) section["law"] = LawName(alternative);
        for (const NumberField& field : LawFields(alternative)) {
          if (field.written_when_zero || *field.value != 0.0) section[field.key] = *field.value;
        }
        if (!section.empty()) document[key] = section;
      },
      law);
}

ordered_json SequenceJson(const MarkovSequence& seq) {
  ordered_json sequence;
  sequence["type"] = "markov";
  sequence["initial_region"] = Code(seq.initial_region);
  ordered_json transitions;
  for (Region from : kAllRegions) {
    ordered_json row;
    for (Region to : kAllRegions)
      row[Code(to)] = seq.transitions[RegionIndex(from)][RegionIndex(to)];
    transitions[Code(from)] = row;
  }
  sequence["transitions"] = transitions;
  ordered_json durations;
  for (Region region : kAllRegions) {
    const DurationModel& d = seq.durations[RegionIndex(region)];
    ordered_json entry;
    entry["distribution"] =
        d.distribution == DurationDistribution::kUniform ? "uniform" : "lognormal";
    entry["mean_s"] = d.mean_s;
    entry["sd_s"] = d.sd_s;
    if (d.distribution == DurationDistribution::kUniform) entry["floor_s"] = d.floor_s;
    durations[Code(region)] = entry;
  }
  sequence["durations"] = durations;
  return sequence;
}

ordered_json SequenceJson(const CycleSequence& seq) {
  ordered_json sequence;
  sequence["type"] = "cycle";
  ordered_json steps = ordered_json::array();
  for (const CycleStep& step : seq.steps) {
    ordered_json entry;
    entry["region"] = Code(step.region);
    entry["duration_s"] = step.duration_s;
    steps.push_back(entry);
  }
  sequence["steps"] = steps;
  return sequence;
}

ordered_json SequenceJson(const FixedSequence& seq) {
  ordered_json sequence;
  sequence["type"] = "fixed";
  sequence["region"] = Code(seq.region);
  return sequence;
}

ordered_json SequenceJson(const RandomRotationSequence& seq) {
  ordered_json sequence;
  sequence["type"] = "random_rotation";
  sequence["range_deg"] = seq.range_deg;
  sequence["interval_min_s"] = seq.interval_min_s;
  sequence["interval_max_s"] = seq.interval_max_s;
  return sequence;
}

ordered_json SequenceJson(const SequenceModel& sequence) {
  return std::visit([](const auto& law) { return SequenceJson(law); }, sequence);
}

}  // namespace

Result<GazeModel> ParseModelJson(const std::string& text, const std::string& source) {
  Result<json> parsed = ParseJsonText(text, source);
  if (!parsed.ok()) return parsed.status();
  const json& document = parsed.value();
  if (Status s = ExpectObject(document, source, ""); !s.ok()) return s;
  const JsonObject root(document, source, "");
  if (Status s = root.OnlyFields({"format", "version", "name", "description", "sequence", "saccade",
                                  "fixational", "pursuit", "eyes", "head", "head_coordination",
                                  "blinks", "blink_variation", "torso", "lid_follow", "attention"});
      !s.ok()) {
    return s;
  }
  std::string format;
  if (Status s = root.String("format", format, true); !s.ok()) return s;
  if (format != "gazebake-model") return root.Error("format", "expected \"gazebake-model\"");
  double version = 0;
  if (Status s = root.Number("version", version, true); !s.ok()) return s;
  if (version != kModelVersion) {
    return root.Error("version", "this gazebake reads model files of version 1");
  }
  GazeModel model;  // every optional field defaults to the paper preset's value
  if (Status s = root.String("name", model.name, true); !s.ok()) return s;
  if (Status s = root.String("description", model.description, false); !s.ok()) return s;
  const json* sequence = nullptr;
  if (Status s = root.Object("sequence", sequence, true); !s.ok()) return s;
  if (Status s = ParseSequence(*sequence, source, model.sequence); !s.ok()) return s;

  if (Status s = ParseLawSection(root, "saccade", true, model.saccade); !s.ok()) return s;
  if (Status s = ParseLawSection(root, "fixational", false, model.fixational); !s.ok()) return s;
  if (Status s = ParseLawSection(root, "pursuit", false, model.pursuit); !s.ok()) return s;
  if (Status s = ParseLawSection(root, "blink_variation", false, model.blink_variation); !s.ok())
    return s;
  if (Status s = ParseLawSection(root, "torso", false, model.torso); !s.ok()) return s;
  if (Status s = ParseLawSection(root, "lid_follow", false, model.lid_follow); !s.ok()) return s;
  if (Status s = ParseLawSection(root, "attention", false, model.attention); !s.ok()) return s;
  if (Status s = ParseLawSection(root, "head_coordination", false, model.head_coordination);
      !s.ok())
    return s;
  if (Status s = ParseSection(root, "eyes", {{"range_deg", &model.eye_range_deg}}, {}); !s.ok()) {
    return s;
  }
  HeadModel& head = model.head;
  // The random comparison model's head tracks the face unless the file says otherwise.
  std::string head_mode = std::holds_alternative<RandomRotationSequence>(model.sequence) ||
                                  std::holds_alternative<TrackingHead>(model.head_coordination)
                              ? "always_track_face"
                              : "when_target_leaves_eye_range";
  if (Status s = ParseSection(root, "head",
                              {{"yaw_limit_deg", &head.yaw_limit_deg},
                               {"pitch_limit_deg", &head.pitch_limit_deg},
                               {"max_speed_deg_s", &head.max_speed_deg_s},
                               {"max_acceleration_deg_s2", &head.max_acceleration_deg_s2},
                               {"gain_per_s", &head.gain_per_s},
                               {"settle_deg", &head.settle_deg},
                               {"retarget_deg", &head.retarget_deg}},
                              {}, &head_mode);
      !s.ok()) {
    return s;
  }
  if (head_mode == "when_target_leaves_eye_range") {
    if (std::holds_alternative<TrackingHead>(model.head_coordination)) {
      return Status::Error(source +
                           ": head.mode: when_target_leaves_eye_range contradicts "
                           "head_coordination.law \"tracking\"");
    }
  } else if (head_mode == "always_track_face") {
    if (std::holds_alternative<GradedHead>(model.head_coordination)) {
      return Status::Error(source +
                           ": head.mode: always_track_face cannot be combined with "
                           "head_coordination.law \"graded\"");
    }
    model.head_coordination = TrackingHead{};
  } else {
    return Status::Error(source + ": head.mode: '" + head_mode +
                         "' is not when_target_leaves_eye_range or always_track_face");
  }
  BlinkModel& blinks = model.blinks;
  if (Status s = ParseSection(
          root, "blinks",
          {{"interval_mean_s", &blinks.interval_mean_s},
           {"interval_sd_s", &blinks.interval_sd_s},
           {"close_s", &blinks.close_s},
           {"closed_s", &blinks.closed_s},
           {"open_s", &blinks.open_s},
           {"refractory_s", &blinks.refractory_s},
           {"speaking_rate_factor", &blinks.speaking_rate_factor}},
          {{"spontaneous", &blinks.spontaneous}, {"on_gaze_shift", &blinks.on_gaze_shift}});
      !s.ok()) {
    return s;
  }
  if (Status s = ValidateModel(model); !s.ok()) return Status::Error(source + ": " + s.message());
  return model;
}

std::string ModelToJson(const GazeModel& model) {
  ordered_json document;
  document["format"] = "gazebake-model";
  document["version"] = kModelVersion;
  document["name"] = model.name;
  document["description"] = model.description;
  document["sequence"] = SequenceJson(model.sequence);
  WriteLawSection(document, "saccade", model.saccade);
  WriteLawSection(document, "fixational", model.fixational);
  document["eyes"] = {{"range_deg", model.eye_range_deg}};
  const HeadModel& head = model.head;
  document["head"] = {{"mode", std::holds_alternative<TrackingHead>(model.head_coordination)
                                   ? "always_track_face"
                                   : "when_target_leaves_eye_range"},
                      {"yaw_limit_deg", head.yaw_limit_deg},
                      {"pitch_limit_deg", head.pitch_limit_deg},
                      {"max_speed_deg_s", head.max_speed_deg_s},
                      {"max_acceleration_deg_s2", head.max_acceleration_deg_s2},
                      {"gain_per_s", head.gain_per_s},
                      {"settle_deg", head.settle_deg},
                      {"retarget_deg", head.retarget_deg}};
  const BlinkModel& blinks = model.blinks;
  document["blinks"] = {{"spontaneous", blinks.spontaneous},
                        {"interval_mean_s", blinks.interval_mean_s},
                        {"interval_sd_s", blinks.interval_sd_s},
                        {"on_gaze_shift", blinks.on_gaze_shift},
                        {"close_s", blinks.close_s},
                        {"closed_s", blinks.closed_s},
                        {"open_s", blinks.open_s},
                        {"refractory_s", blinks.refractory_s}};
  // Added after files had the section: written only when set (the older text and hash stay).
  if (blinks.speaking_rate_factor != 0.0) {
    document["blinks"]["speaking_rate_factor"] = blinks.speaking_rate_factor;
  }
  WriteLawSection(document, "pursuit", model.pursuit);
  // A tracking head is head.mode (as version-1 files always said it), not a section.
  if (!std::holds_alternative<TrackingHead>(model.head_coordination)) {
    WriteLawSection(document, "head_coordination", model.head_coordination);
  }
  WriteLawSection(document, "blink_variation", model.blink_variation);
  WriteLawSection(document, "torso", model.torso);
  WriteLawSection(document, "lid_follow", model.lid_follow);
  WriteLawSection(document, "attention", model.attention);
  return document.dump(2) + "\n";
}

bool IsModelFile(const std::string& name_or_path) {
  for (const std::string& preset : PresetNames()) {
    if (preset == name_or_path) return false;
  }
  return true;
}

Result<GazeModel> LoadModel(const std::string& name_or_path) {
  if (!IsModelFile(name_or_path)) return PresetModel(name_or_path);
  std::error_code error;
  if (!std::filesystem::exists(name_or_path, error)) {
    std::string presets;
    for (const std::string& preset : PresetNames()) {
      presets.append(presets.empty() ? "" : ", ").append(preset);
    }
    return Status::Error(std::string("unknown model '")
                             .append(name_or_path)
                             .append("': not a preset (")
                             .append(presets)
                             .append(") nor a file"));
  }
  Result<std::string> text = ReadTextFile(name_or_path);
  if (!text.ok()) return text.status();
  return ParseModelJson(text.value(), name_or_path);
}

uint64_t Fnv1a(std::string_view bytes, uint64_t hash) {
  for (unsigned char c : bytes) {
    hash ^= c;
    hash *= 0x100000001b3ull;
  }
  return hash;
}

std::string HashHex(uint64_t hash) {
  char text[17];
  std::snprintf(text, sizeof(text), "%016llx", static_cast<unsigned long long>(hash));
  return text;
}

std::string Fnv1aHex(const std::string& bytes) { return HashHex(Fnv1a(bytes)); }

std::string ModelHash(const GazeModel& model) { return Fnv1aHex(ModelToJson(model)); }

}  // namespace gazebake::io
