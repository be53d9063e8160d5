#pragma once
// A gaze model as data (MODEL.md §3-§8). Presets build one; model files load one.
#include <array>
#include <string>
#include <variant>
#include <vector>

#include "gazebake/regions.h"
#include "gazebake/status.h"

namespace gazebake {

using TransitionMatrix = std::array<std::array<double, kRegionCount>, kRegionCount>;

enum class DurationDistribution {
  kLogNormal,  // exactly the given mean and SD (the default reading of Table 1)
  kUniform,    // the literal reading: uniform on [mean - SD, mean + SD], clipped at a floor
};

struct DurationModel {
  DurationDistribution distribution = DurationDistribution::kLogNormal;
  double mean_s = 0.2;
  double sd_s = 0.2;
  double floor_s = 0.0;  // uniform only: shorter draws become this
};

// Which target comes next and how long the eyes rest on it (the attention):
// one law of four, each validating itself.

// The paper's model: a Markov chain over the regions, per-region durations.
struct MarkovSequence {
  Region initial_region = Region::kPFR;
  TransitionMatrix transitions{};  // rows: from, columns: to, in Region order
  std::array<DurationModel, kRegionCount> durations{};
};

struct CycleStep {
  Region region = Region::kPN;
  double duration_s = 0.0;
};

// "simple": a fixed cycle of regions with fixed durations.
struct CycleSequence {
  std::vector<CycleStep> steps;
};

// "face-tracking": one region, for ever.
struct FixedSequence {
  Region region = Region::kPN;
};

// "random": uniform eye rotations within a cone, at uniform intervals.
struct RandomRotationSequence {
  double range_deg = 20.0;
  double interval_min_s = 0.0;
  double interval_max_s = 3.0;
};

using SequenceModel =
    std::variant<MarkovSequence, CycleSequence, FixedSequence, RandomRotationSequence>;

// The paper's saccades, in continuous time:
// remaining(t) = remaining(0) * (1 - fraction)^(t * rate), ending below a threshold.
struct ExponentialSaccadeLaw {
  double fraction_per_step = 0.8;
  double reference_rate_hz = 90.0;
  double finish_threshold_deg = 0.1;
};

// Main-sequence saccades: an amplitude A (degrees) takes
// duration_base_s + duration_per_deg_s * A, peaks at
// peak_speed_max_deg_s * (1 - exp(-A / peak_speed_scale_deg)), with a
// skewed bell speed profile peaking at peak_time_fraction of the duration
// (docs/model.md, "Saccade laws").
//
// Two additions, off at 0 (docs/model.md, "Gaze shifts"): a saccade larger
// than head_free_from_deg (a gaze shift the head joins) takes
// head_free_per_deg_s more per degree beyond it (gaze saccades with the head
// free are slower than the eyes' alone: Freedman & Sparks 1997); and each
// saccade's duration is scaled by a log-normal factor of mean 1 and
// coefficient of variation duration_cv, its peak speed divided by it (the
// main sequence's scatter: Bahill et al. 1975).
struct MainSequenceSaccadeLaw {
  double duration_base_s = 0.021;
  double duration_per_deg_s = 0.0022;
  double peak_speed_max_deg_s = 473.0;
  double peak_speed_scale_deg = 7.8;
  double peak_time_fraction = 0.4;
  double head_free_from_deg = 0.0;
  double head_free_per_deg_s = 0.0;
  double duration_cv = 0.0;
};

// How a saccade moves the eyes; each law validates its own fields.
using SaccadeLaw = std::variant<ExponentialSaccadeLaw, MainSequenceSaccadeLaw>;

// Movement within a fixation. The paper's eyes hold the target exactly.
struct StillFixation {};

// Microsaccades and drift (docs/model.md, "Movement within fixations"): the
// gaze drifts slowly off the target and small saccades, at random times, jump
// back toward it, so it stays within max_offset_deg.
struct MicrosaccadeFixation {
  double rate_hz = 1.5;        // microsaccades per second, on average
  double refractory_s = 0.15;  // at least this between two
  double size_min_deg = 0.1;   // each jump's size, uniform
  double size_max_deg = 0.5;
  double drift_deg_s = 0.1;     // the drift's speed between jumps
  double max_offset_deg = 0.5;  // the gaze stays this close to the target
};

using FixationalMotion = std::variant<StillFixation, MicrosaccadeFixation>;

// The head turns with a bounded-speed, bounded-acceleration profile that
// brakes in time (see docs/model.md).
struct HeadModel {
  double yaw_limit_deg = 76.4;
  double pitch_limit_deg = 30.0;
  double max_speed_deg_s = 150.0;
  double max_acceleration_deg_s2 = 600.0;
  double gain_per_s = 8.0;    // speed near the goal: gain * remaining angle
  double settle_deg = 0.5;    // a head shift ends within this of its goal
  double retarget_deg = 5.0;  // a new shift starts only if the goal is this far
};

struct BlinkModel {
  bool spontaneous = true;
  double interval_mean_s = 3.5;  // about 17 blinks a minute
  double interval_sd_s = 1.0;    // log-normal intervals
  bool on_gaze_shift = true;     // blink when a head shift starts (|θhead − θeye| > eye range)
  double close_s = 0.06;
  double closed_s = 0.03;
  double open_s = 0.12;
  double refractory_s = 0.4;  // no blink starts this soon after another ended
  // In a scene, spontaneous blinks come this many times as often while the
  // character speaks (Bentivoglio et al. 1997: about 26 a minute talking, 17
  // at rest); 0 (or 1): the same rate throughout.
  double speaking_rate_factor = 0.0;
};

// How the eyes follow a target that moves during a fixation. The paper's
// stay locked on it, however fast it moves or jumps.
struct LockedGaze {};

// Smooth pursuit with catch-up saccades (docs/model.md, "Pursuit"): the gaze
// turns with the target at velocity_gain of its angular speed (up to
// max_speed_deg_s; a faster move, such as a jump, is not pursued), closes what
// remains with a first-order lag, and when it has been more than catch_up_deg
// behind for latency_s, a saccade catches up (a viewer who jumps is seen after
// that latency). With saturation_deg_s above 0 the pursuit's speed saturates
// instead: the eyes turn at g v / (1 + (g v / saturation)^4)^(1/4) for a
// target at v (g the velocity gain), so the gain falls smoothly with speed
// and catch-up saccades keep the gaze on a fast target (Lisberger et al. 1987).
struct SmoothPursuit {
  double time_constant_s = 0.08;
  double catch_up_deg = 1.0;
  double latency_s = 0.2;
  double velocity_gain = 0.9;
  double max_speed_deg_s = 40.0;
  double saturation_deg_s = 0.0;
};

using PursuitLaw = std::variant<LockedGaze, SmoothPursuit>;

// How the head joins gaze shifts. The paper's head turns only when the
// target leaves the eye range, then all the way to the face.
struct TriggeredHead {};

// The "random" comparison model's head: it always faces the viewer (the goal
// follows the viewer at every step). Model files say so with
// head.mode "always_track_face".
struct TrackingHead {};

// Graded eye-head coordination (docs/model.md, "Graded head"): at each
// saccade the head plans a turn toward the face of a share of the way that
// grows with the gaze shift's size, starts it latency_s after the eyes, and
// turns faster for larger turns; the eyes counter-rotate as it catches up (VOR).
struct GradedHead {
  double share_onset_deg = 15.0;  // gaze shifts below this move the head not at all
  double share_full_deg = 60.0;   // the share reaches share_max here
  double share_max = 0.85;
  double latency_s = 0.03;       // the head starts this long after the eyes
  double speed_per_deg_s = 4.0;  // peak head speed per degree of the turn (1/s)
  double min_turn_deg = 1.0;     // smaller planned turns are not made
  // Idle motion: a slow, smooth sway of the head in yaw and pitch, this large
  // (RMS per axis) with this main period; 0 for none.
  double idle_amplitude_deg = 0.0;
  double idle_period_s = 4.0;
  // The sway's roll about the head's forward (RMS, same periods); 0 for none.
  double idle_roll_deg = 0.0;
  // Combined eye-head gaze shifts (docs/model.md, "Gaze shifts"), each off at
  // 0. oculomotor_range_deg: the eyes may turn this far in the head during a
  // gaze shift and while the head catches up (one gaze saccade to a target
  // beyond the eye range; the vestibulo-ocular reflex then brings the eyes
  // back toward centre as the head arrives). eye_rest_max_deg: a planned turn
  // leaves the eyes at most this far off centre once the head has arrived.
  // follow_deg: a target this far off the head's forward (not the eye range)
  // starts a head turn to it, as a viewer walks away from the eyes' centre.
  // latency_per_deg_s: the head's latency grows this much per degree of the
  // gaze shift; latency_cv: each latency is log-normal about its mean with
  // this coefficient of variation.
  double oculomotor_range_deg = 0.0;
  double eye_rest_max_deg = 0.0;
  double follow_deg = 0.0;
  double latency_per_deg_s = 0.0;
  double latency_cv = 0.0;
};

using HeadCoordination = std::variant<TriggeredHead, GradedHead, TrackingHead>;

// How blinks vary. The paper's are all alike: the same length, fully
// closed, one at every gaze shift beyond the eye range.
struct FixedBlinks {};

// Variable blinks (docs/model.md, "Blinks"): each blink's length scaled by a
// log-normal factor of mean 1, some closing only partly, and gaze-shift blinks
// more likely the larger the shift (a logistic in the head's shift size).
struct VariableBlinks {
  double length_cv = 0.3;               // of the length factor
  double incomplete_share = 0.2;        // blinks that close only partly
  double incomplete_closure_min = 0.5;  // those close to uniform [min, 0.95]
  double shift_half_deg = 20.0;         // a shift this large brings a blink half the time
  double shift_width_deg = 4.0;         // the logistic's width
};

using BlinkVariation = std::variant<FixedBlinks, VariableBlinks>;

// The torso. The paper's character turns only its head and eyes: a viewer
// beyond the neck's reach leaves the eyes pinned at their limit.
struct StillTorso {};

// A torso that joins beyond the neck's reach (docs/model.md, "Torso"): when
// the viewer's face is more than onset_yaw_deg to the side of the body, the
// torso turns (about the body's up axis, at the character's torso pivot) by the
// excess, within yaw_limit_deg, slower than the head; the head's own yaw
// relative to the torso stays within the head's yaw limit. A new torso turn
// starts only when its goal is retarget_deg away, and ends within settle_deg.
struct TurningTorso {
  double onset_yaw_deg = 50.0;
  double yaw_limit_deg = 40.0;
  double max_speed_deg_s = 60.0;
  double max_acceleration_deg_s2 = 240.0;
  double gain_per_s = 4.0;
  double retarget_deg = 5.0;
  double settle_deg = 0.5;
};

using TorsoLaw = std::variant<StillTorso, TurningTorso>;

// The upper lids outside blinks. The paper's stay where they are.
struct StillLids {};

// Upper lids that follow the eyes' pitch (docs/model.md, "Lid follow"): the
// lid's offset from rest is gain times the eyes' pitch, in degrees (+ up),
// lowered by droop_deg (a tired character's heavy lids).
struct FollowingLids {
  double gain = 1.0;
  double droop_deg = 0.0;
};

using LidFollow = std::variant<StillLids, FollowingLids>;

// Who and what the eyes attend to. The paper's character looks at one
// viewer's face and nothing else.
struct SingleViewerAttention {};

// Attention over a scene of people and objects with a conversation timeline
// (docs/model.md, "Scenes and conversation"). Attention alternates between
// glances at a face (the character's partner: the speaker while it listens, a
// listener while it speaks, anyone when nobody speaks) and looks away from it
// (gaze aversion, another person, an object); each state's glances last
// *_glance_s on average and take *_share of the time, so a look away lasts
// glance_s * (1 - share) / share on average. Lengths are log-normal with a
// coefficient of variation glance_cv. Within a face, the eyes move over its
// regions by the model's sequence.
struct ConversationAttention {
  double glance_cv = 0.5;
  double listening_glance_s = 2.95;  // at the speaker, while the character listens
  double listening_share = 0.75;
  double speaking_glance_s = 1.8;  // at a listener, while the character speaks
  double speaking_share = 0.41;
  double idle_glance_s = 2.95;  // at anyone, while nobody speaks
  double idle_share = 0.61;
  // Attention reaches a new speaker this long after the utterance starts.
  double speaker_latency_s = 0.3;
  // The share of the character's utterances that start with it looking away.
  double start_aversion = 0.7;
  // What a look away goes to: gaze aversion has weight 1, each other person
  // (while listening or idle) person_weight, each object object_weight times
  // its salience.
  double person_weight = 0.5;
  double object_weight = 0.25;
  // An aversion's direction, away from the partner's face by a size uniform
  // in [aversion_min_deg, aversion_max_deg]: weights of up, sideways (either
  // side alike) and down, while the character speaks (thinking) and otherwise
  // (regulating intimacy).
  double aversion_min_deg = 8.0;
  double aversion_max_deg = 18.0;
  double thinking_up = 0.4;
  double thinking_side = 0.4;
  double thinking_down = 0.2;
  double social_up = 0.1;
  double social_side = 0.5;
  double social_down = 0.4;
  // An object that starts to move after holding still for motion_still_s draws
  // a glance motion_latency_s later with probability 1 - (1 - motion_probability)^salience,
  // lasting motion_glance_s on average.
  double motion_probability = 0.8;
  double motion_latency_s = 0.25;
  double motion_glance_s = 0.8;
  double motion_still_s = 0.5;
  // Turn-taking (docs/model.md, "Turn-taking"), each off at 0. A listener's
  // look to the next speaker starts, with probability anticipation_share,
  // before the turn does, by a lead uniform in (0, anticipation_max_s]
  // (Holler & Kendrick 2015); otherwise speaker_latency_s after it, log-normal
  // with coefficient of variation speaker_latency_cv. While the character
  // speaks, with probability end_look_share it looks at a listener (the next
  // speaker where one follows within 2 s) for the last end_look_s of the
  // utterance (Kendon 1967).
  double anticipation_share = 0.0;
  double anticipation_max_s = 0.0;
  double speaker_latency_cv = 0.0;
  double end_look_share = 0.0;
  double end_look_s = 0.0;
};

using AttentionLaw = std::variant<SingleViewerAttention, ConversationAttention>;

struct GazeModel {
  std::string name = "paper";
  std::string description;
  SequenceModel sequence;
  SaccadeLaw saccade;
  FixationalMotion fixational;
  PursuitLaw pursuit;
  double eye_range_deg = 20.0;
  HeadModel head;
  HeadCoordination head_coordination;
  BlinkModel blinks;
  BlinkVariation blink_variation;
  TorsoLaw torso;
  LidFollow lid_follow;
  AttentionLaw attention;
};

// Field names in messages are those of the model file format (docs/model-file.md).
Status ValidateModel(const GazeModel& model);

// Presets. The paper's transition matrix is illustrative, not measured (MODEL.md §3).
GazeModel PaperModel();
GazeModel NaturalModel();
GazeModel SimpleModel();
GazeModel FaceTrackingModel();
GazeModel RandomModel();
// Personalities for scenes (docs/model.md, "Personalities"): `natural` with
// conversational attention.
GazeModel AttentiveModel();
GazeModel ShyModel();
GazeModel ConfidentModel();
GazeModel DistractedModel();
GazeModel TiredModel();
std::vector<std::string> PresetNames();
// Empty name lists; an unknown name gives an error status.
Result<GazeModel> PresetModel(const std::string& name);

}  // namespace gazebake
