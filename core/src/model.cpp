#include "gazebake/model.h"

#include <algorithm>
#include <cmath>
#include <string>

namespace gazebake {
namespace {

constexpr double kRowSumTolerance = 1e-6;
constexpr double kMinMeanFixationS = 0.01;

std::string Code(Region region) { return std::string(RegionCode(region)); }

// One check: `value` must be finite and within [low, high].
Status CheckRange(const std::string& field, double value, double low, double high) {
  if (!std::isfinite(value)) return Status::Error(field + ": must be a finite number");
  if (value < low || value > high) {
    return Status::Error(field + ": " + std::to_string(value) + " is outside [" +
                         std::to_string(low) + ", " + std::to_string(high) + "]");
  }
  return Status::Ok();
}

Status ValidateDuration(const std::string& field, const DurationModel& duration) {
  // Fixations shorter than 10 ms on average are not eye movements, and would make
  // a bake's work grow without bound.
  if (Status s = CheckRange(field + ".mean_s", duration.mean_s, kMinMeanFixationS, 60.0); !s.ok())
    return s;
  if (Status s = CheckRange(field + ".sd_s", duration.sd_s, 0.0, 60.0); !s.ok()) return s;
  if (Status s = CheckRange(field + ".floor_s", duration.floor_s, 0.0, 60.0); !s.ok()) return s;
  if (duration.distribution == DurationDistribution::kUniform &&
      duration.mean_s + duration.sd_s <= 0.0) {
    return Status::Error(field + ": uniform range [mean - sd, mean + sd] is empty");
  }
  return Status::Ok();
}

Status ValidateSequence(const MarkovSequence& sequence) {
  for (Region from : kAllRegions) {
    const std::string row = "sequence.transitions." + Code(from);
    double sum = 0.0;
    for (Region to : kAllRegions) {
      const double p = sequence.transitions[RegionIndex(from)][RegionIndex(to)];
      const std::string field = row + "." + Code(to);
      if (std::isnan(p)) return Status::Error(field + ": is NaN");
      if (!std::isfinite(p) || p < 0.0 || p > 1.0) {
        return Status::Error(field + ": " + std::to_string(p) + " is not a probability in [0, 1]");
      }
      sum += p;
    }
    if (std::fabs(sum - 1.0) > kRowSumTolerance) {
      return Status::Error(row + ": row sums to " + std::to_string(sum) +
                           ", not 1 (within 1e-6); rows are never renormalised");
    }
  }
  for (Region region : kAllRegions) {
    const std::string field = "sequence.durations." + Code(region);
    if (Status s = ValidateDuration(field, sequence.durations[RegionIndex(region)]); !s.ok()) {
      return s;
    }
  }
  return Status::Ok();
}

Status ValidateSequence(const CycleSequence& sequence) {
  if (sequence.steps.empty()) return Status::Error("sequence.steps: the cycle is empty");
  for (size_t i = 0; i < sequence.steps.size(); ++i) {
    const std::string field = "sequence.steps[" + std::to_string(i) + "].duration_s";
    if (Status s = CheckRange(field, sequence.steps[i].duration_s, kMinMeanFixationS, 3600.0);
        !s.ok()) {
      return s;
    }
  }
  return Status::Ok();
}

Status ValidateSequence(const FixedSequence&) { return Status::Ok(); }

Status ValidateSequence(const RandomRotationSequence& sequence) {
  if (Status s = CheckRange("sequence.range_deg", sequence.range_deg, 0.0, 90.0); !s.ok()) {
    return s;
  }
  if (Status s = CheckRange("sequence.interval_min_s", sequence.interval_min_s, 0.0, 3600.0);
      !s.ok()) {
    return s;
  }
  return CheckRange("sequence.interval_max_s", sequence.interval_max_s,
                    std::max(sequence.interval_min_s, kMinMeanFixationS), 3600.0);
}

Status ValidatePursuit(const LockedGaze&) { return Status::Ok(); }

Status ValidatePursuit(const SmoothPursuit& law) {
  if (Status s = CheckRange("pursuit.time_constant_s", law.time_constant_s, 0.001, 2.0); !s.ok())
    return s;
  if (Status s = CheckRange("pursuit.catch_up_deg", law.catch_up_deg, 0.05, 20.0); !s.ok())
    return s;
  if (Status s = CheckRange("pursuit.velocity_gain", law.velocity_gain, 0.0, 1.0); !s.ok())
    return s;
  if (Status s = CheckRange("pursuit.max_speed_deg_s", law.max_speed_deg_s, 0.0, 1000.0); !s.ok())
    return s;
  if (Status s = CheckRange("pursuit.saturation_deg_s", law.saturation_deg_s, 0.0, 1000.0); !s.ok())
    return s;
  return CheckRange("pursuit.latency_s", law.latency_s, 0.0, 1.0);
}

Status ValidateHeadCoordination(const TriggeredHead&) { return Status::Ok(); }
Status ValidateHeadCoordination(const TrackingHead&) { return Status::Ok(); }

Status ValidateHeadCoordination(const GradedHead& law) {
  if (Status s = CheckRange("head_coordination.share_onset_deg", law.share_onset_deg, 0.0, 170.0);
      !s.ok())
    return s;
  if (Status s = CheckRange("head_coordination.share_full_deg", law.share_full_deg,
                            law.share_onset_deg + 1.0, 180.0);
      !s.ok())
    return s;
  if (Status s = CheckRange("head_coordination.share_max", law.share_max, 0.0, 1.0); !s.ok())
    return s;
  if (Status s = CheckRange("head_coordination.latency_s", law.latency_s, 0.0, 1.0); !s.ok())
    return s;
  if (Status s = CheckRange("head_coordination.speed_per_deg_s", law.speed_per_deg_s, 0.1, 100.0);
      !s.ok())
    return s;
  if (Status s = CheckRange("head_coordination.min_turn_deg", law.min_turn_deg, 0.0, 45.0); !s.ok())
    return s;
  if (Status s =
          CheckRange("head_coordination.idle_amplitude_deg", law.idle_amplitude_deg, 0.0, 5.0);
      !s.ok())
    return s;
  if (Status s = CheckRange("head_coordination.idle_roll_deg", law.idle_roll_deg, 0.0, 5.0);
      !s.ok())
    return s;
  if (Status s =
          CheckRange("head_coordination.oculomotor_range_deg", law.oculomotor_range_deg, 0.0, 80.0);
      !s.ok())
    return s;
  if (Status s = CheckRange("head_coordination.eye_rest_max_deg", law.eye_rest_max_deg, 0.0, 60.0);
      !s.ok())
    return s;
  if (Status s = CheckRange("head_coordination.follow_deg", law.follow_deg, 0.0, 80.0); !s.ok())
    return s;
  if (Status s =
          CheckRange("head_coordination.latency_per_deg_s", law.latency_per_deg_s, 0.0, 0.02);
      !s.ok())
    return s;
  if (Status s = CheckRange("head_coordination.latency_cv", law.latency_cv, 0.0, 2.0); !s.ok())
    return s;
  return CheckRange("head_coordination.idle_period_s", law.idle_period_s, 0.5, 60.0);
}

Status ValidateBlinkVariation(const FixedBlinks&) { return Status::Ok(); }

Status ValidateBlinkVariation(const VariableBlinks& law) {
  if (Status s = CheckRange("blink_variation.length_cv", law.length_cv, 0.0, 1.0); !s.ok())
    return s;
  if (Status s = CheckRange("blink_variation.incomplete_share", law.incomplete_share, 0.0, 1.0);
      !s.ok())
    return s;
  if (Status s = CheckRange("blink_variation.incomplete_closure_min", law.incomplete_closure_min,
                            0.05, 0.95);
      !s.ok())
    return s;
  if (Status s = CheckRange("blink_variation.shift_half_deg", law.shift_half_deg, 0.0, 180.0);
      !s.ok())
    return s;
  return CheckRange("blink_variation.shift_width_deg", law.shift_width_deg, 0.01, 90.0);
}

Status ValidateTorso(const StillTorso&) { return Status::Ok(); }

Status ValidateTorso(const TurningTorso& law) {
  if (Status s = CheckRange("torso.onset_yaw_deg", law.onset_yaw_deg, 0.0, 180.0); !s.ok())
    return s;
  if (Status s = CheckRange("torso.yaw_limit_deg", law.yaw_limit_deg, 0.0, 90.0); !s.ok()) return s;
  if (Status s = CheckRange("torso.max_speed_deg_s", law.max_speed_deg_s, 1.0, 1000.0); !s.ok())
    return s;
  if (Status s =
          CheckRange("torso.max_acceleration_deg_s2", law.max_acceleration_deg_s2, 1.0, 100000.0);
      !s.ok())
    return s;
  if (Status s = CheckRange("torso.gain_per_s", law.gain_per_s, 0.1, 1000.0); !s.ok()) return s;
  if (Status s = CheckRange("torso.settle_deg", law.settle_deg, 0.01, 10.0); !s.ok()) return s;
  return CheckRange("torso.retarget_deg", law.retarget_deg, law.settle_deg, 90.0);
}

Status ValidateLidFollow(const StillLids&) { return Status::Ok(); }

Status ValidateLidFollow(const FollowingLids& law) {
  if (Status s = CheckRange("lid_follow.gain", law.gain, 0.0, 2.0); !s.ok()) return s;
  return CheckRange("lid_follow.droop_deg", law.droop_deg, 0.0, 30.0);
}

Status ValidateAttention(const SingleViewerAttention&) { return Status::Ok(); }

Status ValidateAttention(const ConversationAttention& law) {
  struct Check {
    const char* field;
    double value, low, high;
  };
  const Check checks[] = {
      {"glance_cv", law.glance_cv, 0.0, 2.0},
      {"listening_glance_s", law.listening_glance_s, 0.1, 60.0},
      {"listening_share", law.listening_share, 0.01, 0.99},
      {"speaking_glance_s", law.speaking_glance_s, 0.1, 60.0},
      {"speaking_share", law.speaking_share, 0.01, 0.99},
      {"idle_glance_s", law.idle_glance_s, 0.1, 60.0},
      {"idle_share", law.idle_share, 0.01, 0.99},
      {"speaker_latency_s", law.speaker_latency_s, 0.0, 5.0},
      {"start_aversion", law.start_aversion, 0.0, 1.0},
      {"person_weight", law.person_weight, 0.0, 100.0},
      {"object_weight", law.object_weight, 0.0, 100.0},
      {"aversion_min_deg", law.aversion_min_deg, 1.0, 60.0},
      {"aversion_max_deg", law.aversion_max_deg, law.aversion_min_deg, 60.0},
      {"thinking_up", law.thinking_up, 0.0, 1.0},
      {"thinking_side", law.thinking_side, 0.0, 1.0},
      {"thinking_down", law.thinking_down, 0.0, 1.0},
      {"social_up", law.social_up, 0.0, 1.0},
      {"social_side", law.social_side, 0.0, 1.0},
      {"social_down", law.social_down, 0.0, 1.0},
      {"motion_probability", law.motion_probability, 0.0, 1.0},
      {"motion_latency_s", law.motion_latency_s, 0.0, 5.0},
      {"motion_glance_s", law.motion_glance_s, 0.1, 60.0},
      {"motion_still_s", law.motion_still_s, 0.05, 60.0},
      {"anticipation_share", law.anticipation_share, 0.0, 1.0},
      {"anticipation_max_s", law.anticipation_max_s, 0.0, 5.0},
      {"speaker_latency_cv", law.speaker_latency_cv, 0.0, 2.0},
      {"end_look_share", law.end_look_share, 0.0, 1.0},
      {"end_look_s", law.end_look_s, 0.0, 10.0},
  };
  for (const Check& check : checks) {
    if (Status s =
            CheckRange(std::string("attention.") + check.field, check.value, check.low, check.high);
        !s.ok()) {
      return s;
    }
  }
  if (!(law.thinking_up + law.thinking_side + law.thinking_down > 0.0)) {
    return Status::Error(
        "attention.thinking_up/side/down: all zero; an aversion needs a direction");
  }
  if (!(law.social_up + law.social_side + law.social_down > 0.0)) {
    return Status::Error("attention.social_up/side/down: all zero; an aversion needs a direction");
  }
  return Status::Ok();
}

Status ValidateFixational(const StillFixation&) { return Status::Ok(); }

Status ValidateFixational(const MicrosaccadeFixation& law) {
  if (Status s = CheckRange("fixational.rate_hz", law.rate_hz, 0.01, 10.0); !s.ok()) return s;
  if (Status s = CheckRange("fixational.refractory_s", law.refractory_s, 0.0, 2.0); !s.ok())
    return s;
  if (law.refractory_s * law.rate_hz >= 0.9) {
    return Status::Error(
        "fixational.refractory_s: leaves no room for rate_hz microsaccades a second");
  }
  if (Status s = CheckRange("fixational.size_min_deg", law.size_min_deg, 0.01, 2.0); !s.ok())
    return s;
  if (Status s = CheckRange("fixational.size_max_deg", law.size_max_deg, law.size_min_deg, 2.0);
      !s.ok())
    return s;
  if (Status s = CheckRange("fixational.drift_deg_s", law.drift_deg_s, 0.0, 5.0); !s.ok()) return s;
  return CheckRange("fixational.max_offset_deg", law.max_offset_deg, law.size_min_deg, 5.0);
}

Status ValidateSaccadeLaw(const ExponentialSaccadeLaw& law) {
  if (Status s = CheckRange("saccade.fraction_per_step", law.fraction_per_step, 1e-6, 1.0 - 1e-9);
      !s.ok()) {
    return s;
  }
  if (Status s = CheckRange("saccade.reference_rate_hz", law.reference_rate_hz, 1.0, 10000.0);
      !s.ok()) {
    return s;
  }
  return CheckRange("saccade.finish_threshold_deg", law.finish_threshold_deg, 1e-4, 10.0);
}

Status ValidateSaccadeLaw(const MainSequenceSaccadeLaw& law) {
  if (Status s = CheckRange("saccade.duration_base_s", law.duration_base_s, 0.001, 0.5); !s.ok())
    return s;
  if (Status s = CheckRange("saccade.duration_per_deg_s", law.duration_per_deg_s, 0.0, 0.05);
      !s.ok())
    return s;
  if (Status s = CheckRange("saccade.peak_speed_max_deg_s", law.peak_speed_max_deg_s, 1.0, 5000.0);
      !s.ok())
    return s;
  if (Status s = CheckRange("saccade.peak_speed_scale_deg", law.peak_speed_scale_deg, 0.01, 180.0);
      !s.ok())
    return s;
  if (Status s = CheckRange("saccade.peak_time_fraction", law.peak_time_fraction, 0.05, 0.95);
      !s.ok())
    return s;
  if (Status s = CheckRange("saccade.head_free_from_deg", law.head_free_from_deg, 0.0, 180.0);
      !s.ok())
    return s;
  if (Status s = CheckRange("saccade.head_free_per_deg_s", law.head_free_per_deg_s, 0.0, 0.05);
      !s.ok())
    return s;
  if (Status s = CheckRange("saccade.duration_cv", law.duration_cv, 0.0, 0.5); !s.ok()) return s;
  // A bell peaks above its mean speed: at every amplitude the peak speed must
  // exceed amplitude / duration, or no profile has that duration and peak.
  for (int k = 1; k <= 1800; ++k) {
    const double amplitude = 0.1 * k;
    const double duration = law.duration_base_s + law.duration_per_deg_s * amplitude;
    const double peak =
        law.peak_speed_max_deg_s * -std::expm1(-amplitude / law.peak_speed_scale_deg);
    if (peak * duration < 1.01 * amplitude) {
      return Status::Error("saccade: at " + std::to_string(amplitude) +
                           " deg the peak speed is not above the mean speed (amplitude / "
                           "duration); raise peak_speed_max_deg_s or the durations");
    }
  }
  return Status::Ok();
}

}  // namespace

Status ValidateModel(const GazeModel& model) {
  if (model.name.empty()) return Status::Error("name: must not be empty");
  if (Status s = std::visit([](const auto& law) { return ValidateSequence(law); }, model.sequence);
      !s.ok()) {
    return s;
  }
  if (Status s = std::visit([](const auto& law) { return ValidateSaccadeLaw(law); }, model.saccade);
      !s.ok()) {
    return s;
  }
  if (Status s =
          std::visit([](const auto& law) { return ValidateFixational(law); }, model.fixational);
      !s.ok()) {
    return s;
  }
  if (Status s = std::visit([](const auto& law) { return ValidateBlinkVariation(law); },
                            model.blink_variation);
      !s.ok()) {
    return s;
  }
  if (Status s = std::visit([](const auto& law) { return ValidatePursuit(law); }, model.pursuit);
      !s.ok()) {
    return s;
  }
  if (Status s = std::visit([](const auto& law) { return ValidateHeadCoordination(law); },
                            model.head_coordination);
      !s.ok()) {
    return s;
  }
  if (Status s = std::visit([](const auto& law) { return ValidateTorso(law); }, model.torso);
      !s.ok()) {
    return s;
  }
  if (Status s =
          std::visit([](const auto& law) { return ValidateLidFollow(law); }, model.lid_follow);
      !s.ok()) {
    return s;
  }
  if (Status s =
          std::visit([](const auto& law) { return ValidateAttention(law); }, model.attention);
      !s.ok()) {
    return s;
  }
  if (std::holds_alternative<ConversationAttention>(model.attention) &&
      !std::holds_alternative<MarkovSequence>(model.sequence) &&
      !std::holds_alternative<FixedSequence>(model.sequence)) {
    return Status::Error(
        "attention.law: \"conversation\" moves the eyes over faces by a region sequence "
        "(\"markov\" or \"fixed\"), not by this sequence type");
  }
  if (Status s = CheckRange("eyes.range_deg", model.eye_range_deg, 1.0, 60.0); !s.ok()) return s;
  if (const auto* graded = std::get_if<GradedHead>(&model.head_coordination);
      graded != nullptr && graded->oculomotor_range_deg != 0.0 &&
      graded->oculomotor_range_deg < model.eye_range_deg) {
    return Status::Error(
        "head_coordination.oculomotor_range_deg: smaller than eyes.range_deg (0 for none)");
  }
  if (const auto* random = std::get_if<RandomRotationSequence>(&model.sequence);
      random != nullptr && random->range_deg > model.eye_range_deg) {
    return Status::Error("sequence.range_deg: larger than eyes.range_deg");
  }
  const HeadModel& head = model.head;
  if (Status s = CheckRange("head.yaw_limit_deg", head.yaw_limit_deg, 0.0, 180.0); !s.ok()) {
    return s;
  }
  if (Status s = CheckRange("head.pitch_limit_deg", head.pitch_limit_deg, 0.0, 89.0); !s.ok()) {
    return s;
  }
  if (Status s = CheckRange("head.max_speed_deg_s", head.max_speed_deg_s, 1.0, 2000.0); !s.ok()) {
    return s;
  }
  if (Status s =
          CheckRange("head.max_acceleration_deg_s2", head.max_acceleration_deg_s2, 1.0, 100000.0);
      !s.ok()) {
    return s;
  }
  if (Status s = CheckRange("head.gain_per_s", head.gain_per_s, 0.1, 1000.0); !s.ok()) return s;
  if (Status s = CheckRange("head.settle_deg", head.settle_deg, 0.01, 10.0); !s.ok()) return s;
  if (Status s = CheckRange("head.retarget_deg", head.retarget_deg, 0.0, 90.0); !s.ok()) return s;
  const BlinkModel& blinks = model.blinks;
  if (Status s = CheckRange("blinks.interval_mean_s", blinks.interval_mean_s, 0.05, 3600.0);
      !s.ok()) {
    return s;
  }
  if (Status s = CheckRange("blinks.interval_sd_s", blinks.interval_sd_s, 0.0, 3600.0); !s.ok()) {
    return s;
  }
  if (Status s = CheckRange("blinks.close_s", blinks.close_s, 0.001, 2.0); !s.ok()) return s;
  if (Status s = CheckRange("blinks.closed_s", blinks.closed_s, 0.0, 2.0); !s.ok()) return s;
  if (Status s = CheckRange("blinks.open_s", blinks.open_s, 0.001, 2.0); !s.ok()) return s;
  if (Status s = CheckRange("blinks.refractory_s", blinks.refractory_s, 0.0, 60.0); !s.ok()) {
    return s;
  }
  if (Status s = CheckRange("blinks.speaking_rate_factor", blinks.speaking_rate_factor, 0.0, 10.0);
      !s.ok()) {
    return s;
  }
  return Status::Ok();
}

GazeModel PaperModel() {
  GazeModel model;
  model.name = "paper";
  model.description =
      "Nakamoto & Tsuruno: Markov chain over 8 face regions with Table 1 fixation durations. "
      "The transition matrix is illustrative, not measured: the paper's fitted numbers are "
      "not published.";
  MarkovSequence sequence;
  sequence.initial_region = Region::kPFR;
  // Rows and columns: PUP PLE PRE PFL PFR PN PM PDN (MODEL.md §3).
  sequence.transitions = {{
      {.10, .30, .30, .05, .05, .15, .03, .02},
      {.08, .15, .35, .10, .02, .20, .07, .03},
      {.08, .35, .15, .02, .10, .20, .07, .03},
      {.03, .30, .08, .10, .05, .25, .15, .04},
      {.03, .08, .30, .05, .10, .25, .15, .04},
      {.05, .25, .25, .05, .05, .12, .18, .05},
      {.03, .15, .15, .06, .06, .30, .13, .12},
      {.02, .10, .10, .05, .05, .25, .35, .08},
  }};
  // Table 1 (seconds).
  auto set = [&](Region region, double mean, double sd) {
    sequence.durations[RegionIndex(region)] = {DurationDistribution::kLogNormal, mean, sd, 0.0};
  };
  set(Region::kPDN, 0.19, 0.35);
  set(Region::kPFL, 0.24, 0.25);
  set(Region::kPLE, 0.11, 0.14);
  set(Region::kPM, 0.19, 0.22);
  set(Region::kPN, 0.16, 0.30);
  set(Region::kPFR, 0.20, 0.30);
  set(Region::kPRE, 0.20, 0.38);
  set(Region::kPUP, 0.11, 0.15);
  model.sequence = sequence;
  return model;
}

GazeModel NaturalModel() {
  GazeModel model = PaperModel();
  model.name = "natural";
  model.description =
      "docs/model.md, 'The natural preset': the paper's regions and transitions with "
      "conversational fixation durations, main-sequence saccades, microsaccades and drift, "
      "smooth pursuit with catch-up saccades, variable blinks, graded eye-head coordination "
      "with an idle sway and roll of the head, a torso that joins beyond the neck's reach, and "
      "upper lids that follow the eyes' pitch.";
  // Table 1's means scaled by 2.5 (the paper's relative weights kept), log-normal
  // with a coefficient of variation of 0.45: under 2% of fixations below 100 ms.
  for (DurationModel& duration : std::get<MarkovSequence>(model.sequence).durations) {
    duration.mean_s *= 2.5;
    duration.sd_s = 0.45 * duration.mean_s;
  }
  // Gaze shifts as people make them (docs/model.md, "Gaze shifts").
  MainSequenceSaccadeLaw saccade;
  saccade.head_free_from_deg = 25.0;  // shifts the head joins: slower beyond this
  saccade.head_free_per_deg_s = 0.0025;
  saccade.duration_cv = 0.1;
  model.saccade = saccade;
  model.fixational = MicrosaccadeFixation{};
  SmoothPursuit pursuit;
  pursuit.velocity_gain = 0.95;
  pursuit.max_speed_deg_s = 400.0;  // faster is a jump, not a move
  pursuit.saturation_deg_s = 150.0;
  model.pursuit = pursuit;
  // 17 a minute at rest, 26 while the character speaks (Bentivoglio et al.
  // 1997); gaze-evoked blinks come on top. Irregular: CV about 0.66.
  model.blinks.interval_mean_s = 3.5;
  model.blinks.interval_sd_s = 2.3;
  model.blinks.speaking_rate_factor = 1.5;
  model.blink_variation = VariableBlinks{};
  model.head.max_speed_deg_s = 300.0;
  model.head.max_acceleration_deg_s2 = 2500.0;
  model.head.gain_per_s = 10.0;
  GradedHead head;
  head.idle_amplitude_deg = 0.3;  // a living head is never quite still
  head.idle_roll_deg = 0.5;       // and tilts a little
  // The head's share grows past 10 deg and carries most of a large shift
  // (Freedman & Sparks 1997; Stahl 1999).
  head.share_onset_deg = 10.0;
  head.share_full_deg = 50.0;
  head.share_max = 0.9;
  head.speed_per_deg_s = 5.0;
  head.latency_s = 0.025;
  head.latency_per_deg_s = 0.0005;
  head.latency_cv = 0.5;
  head.oculomotor_range_deg = 45.0;
  head.eye_rest_max_deg = 12.0;
  head.follow_deg = 15.0;
  model.head_coordination = head;
  model.torso = TurningTorso{};
  model.lid_follow = FollowingLids{};
  return model;
}

GazeModel SimpleModel() {
  GazeModel model;
  model.name = "simple";
  model.description =
      "The paper's simple comparison model (§4.4): face centre 459.42 ms, right eye 408.21 ms, "
      "left eye 408.21 ms, repeated.";
  model.sequence =
      CycleSequence{{{Region::kPN, 0.45942}, {Region::kPRE, 0.40821}, {Region::kPLE, 0.40821}}};
  return model;
}

GazeModel FaceTrackingModel() {
  GazeModel model;
  model.name = "face-tracking";
  model.description =
      "The paper's face-tracking comparison model (§4.4): the eyes follow the "
      "centre of the face (PN), always.";
  model.sequence = FixedSequence{Region::kPN};
  return model;
}

GazeModel RandomModel() {
  GazeModel model;
  model.name = "random";
  model.description =
      "The paper's random comparison model (§4.4): the head always faces the viewer; after "
      "resting 0-3.0 s (uniform) the eyes jump to a uniformly random rotation within 20 degrees.";
  model.sequence = RandomRotationSequence{};
  model.head_coordination = TrackingHead{};
  return model;
}

GazeModel AttentiveModel() {
  GazeModel model = NaturalModel();
  model.name = "attentive";
  model.description =
      "docs/model.md, 'Personalities': the natural preset in a scene, with conversational "
      "attention at the figures of Argyle & Cook (1976): listeners look at the speaker 75% of "
      "the time, speakers at the listeners 41%, looking away at the start of an utterance.";
  ConversationAttention attention;
  attention.anticipation_share = 0.4;
  attention.anticipation_max_s = 0.6;
  attention.speaker_latency_cv = 0.4;
  attention.end_look_share = 0.7;
  attention.end_look_s = 1.0;
  model.attention = attention;
  return model;
}

GazeModel ShyModel() {
  GazeModel model = AttentiveModel();
  model.name = "shy";
  model.description =
      "docs/model.md, 'Personalities': short glances at faces, half the time or less, and "
      "many looks away, mostly down.";
  ConversationAttention& attention = std::get<ConversationAttention>(model.attention);
  attention.listening_glance_s = 1.5;
  attention.listening_share = 0.5;
  attention.speaking_glance_s = 1.0;
  attention.speaking_share = 0.25;
  attention.idle_glance_s = 1.5;
  attention.idle_share = 0.4;
  attention.start_aversion = 0.9;
  attention.person_weight = 0.25;
  attention.aversion_min_deg = 10.0;
  attention.aversion_max_deg = 22.0;
  attention.thinking_up = 0.2;
  attention.thinking_side = 0.3;
  attention.thinking_down = 0.5;
  attention.social_up = 0.05;
  attention.social_side = 0.3;
  attention.social_down = 0.65;
  return model;
}

GazeModel ConfidentModel() {
  GazeModel model = AttentiveModel();
  model.name = "confident";
  model.description =
      "docs/model.md, 'Personalities': long glances at faces, most of the time, speaking "
      "included; few looks away at the start of an utterance.";
  ConversationAttention& attention = std::get<ConversationAttention>(model.attention);
  attention.listening_glance_s = 4.0;
  attention.listening_share = 0.8;
  attention.speaking_glance_s = 2.5;
  attention.speaking_share = 0.6;
  attention.idle_glance_s = 4.0;
  attention.idle_share = 0.7;
  attention.start_aversion = 0.4;
  return model;
}

GazeModel DistractedModel() {
  GazeModel model = AttentiveModel();
  model.name = "distracted";
  model.description =
      "docs/model.md, 'Personalities': short glances at faces and frequent glances at "
      "objects, quick to look at anything that moves.";
  ConversationAttention& attention = std::get<ConversationAttention>(model.attention);
  attention.listening_glance_s = 1.8;
  attention.listening_share = 0.55;
  attention.speaking_glance_s = 1.5;
  attention.speaking_share = 0.35;
  attention.idle_glance_s = 1.5;
  attention.idle_share = 0.45;
  attention.object_weight = 1.5;
  attention.motion_probability = 0.95;
  attention.motion_latency_s = 0.2;
  return model;
}

GazeModel TiredModel() {
  GazeModel model = AttentiveModel();
  model.name = "tired";
  model.description =
      "docs/model.md, 'Personalities': slower saccades and head, more frequent and longer "
      "blinks, heavy lids, and more looks away.";
  MainSequenceSaccadeLaw& saccade = std::get<MainSequenceSaccadeLaw>(model.saccade);
  saccade.peak_speed_max_deg_s = 380.0;  // about 80% of the rested main sequence
  saccade.duration_per_deg_s = 0.0027;
  model.head.max_speed_deg_s = 150.0;  // about half the rested head's
  model.head.max_acceleration_deg_s2 = 1200.0;
  model.blinks.interval_mean_s = 2.0;  // 30 a minute
  model.blinks.interval_sd_s = 1.2;
  model.blinks.close_s = 0.08;
  model.blinks.closed_s = 0.06;
  model.blinks.open_s = 0.18;
  std::get<FollowingLids>(model.lid_follow).droop_deg = 8.0;
  ConversationAttention& attention = std::get<ConversationAttention>(model.attention);
  attention.listening_share = 0.65;
  attention.speaking_share = 0.35;
  attention.idle_share = 0.5;
  attention.speaker_latency_s = 0.5;
  attention.social_down = 0.6;
  attention.social_side = 0.35;
  attention.social_up = 0.05;
  return model;
}

std::vector<std::string> PresetNames() {
  return {"paper",     "natural", "simple",    "face-tracking", "random",
          "attentive", "shy",     "confident", "distracted",    "tired"};
}

Result<GazeModel> PresetModel(const std::string& name) {
  if (name == "paper") return PaperModel();
  if (name == "natural") return NaturalModel();
  if (name == "simple") return SimpleModel();
  if (name == "face-tracking") return FaceTrackingModel();
  if (name == "random") return RandomModel();
  if (name == "attentive") return AttentiveModel();
  if (name == "shy") return ShyModel();
  if (name == "confident") return ConfidentModel();
  if (name == "distracted") return DistractedModel();
  if (name == "tired") return TiredModel();
  std::string names;
  for (const std::string& preset : PresetNames())
    names.append(names.empty() ? "" : ", ").append(preset);
  return Status::Error("unknown model preset '" + name + "' (presets: " + names + ")");
}

}  // namespace gazebake
