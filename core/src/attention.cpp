#include "gazebake/attention.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace gazebake {
namespace {

// A glance is never started for less than this: what is left of one that an
// interrupt or its end cuts shorter goes to the next.
constexpr double kShortestLookS = 0.15;

// The singleton law the attention holds when the model has one, else null.
const ConversationAttention* ConversationOf(const GazeModel& model) {
  return std::get_if<ConversationAttention>(&model.attention);
}

}  // namespace

std::vector<double> MotionOnsets(const ViewerTrajectory& trajectory, double still_s, double t_begin,
                                 double t_end) {
  std::vector<double> onsets;
  const std::vector<ViewerKeyframe>& keys = trajectory.keyframes();
  double still_since = -std::numeric_limits<double>::infinity();
  for (size_t k = 0; k + 1 < keys.size(); ++k) {
    if (SamePose(keys[k], keys[k + 1])) continue;
    if (keys[k].t - still_since >= still_s && keys[k].t >= t_begin && keys[k].t < t_end) {
      onsets.push_back(keys[k].t);
    }
    still_since = keys[k + 1].t;
  }
  return onsets;
}

Attention::Attention(const GazeModel& model, const Scene& scene,
                     const std::vector<std::vector<double>>& motion_onsets, double t_start,
                     uint64_t seed)
    : law_(ConversationOf(model)),
      scene_(&scene),
      regions_(model.sequence, seed),
      rng_(seed, RandomStream::kAttention) {
  episode_.end_s = std::numeric_limits<double>::infinity();
  if (law_ == nullptr) return;  // the paper's: the first target's face, for ever
  const ConversationAttention& law = *law_;
  timeline_.emplace(scene.conversation, law.speaker_latency_s);
  for (size_t i = 0; i < scene.targets.size(); ++i) {
    if (scene.targets[i].kind == TargetKind::kPerson) persons_.push_back(static_cast<int>(i));
  }
  // Every interrupt is known from the timeline and the trajectories, and only
  // those that change what the character attends to are kept.
  turn_taking_ =
      law.anticipation_share > 0.0 || law.speaker_latency_cv > 0.0 || law.end_look_share > 0.0;
  // Turn-taking's draws, one set per utterance in order, on their own stream.
  Rng turn_rng(seed, RandomStream::kTurnTaking);
  const std::vector<Utterance>& conversation = scene.conversation;
  for (size_t u = 0; u < conversation.size(); ++u) {
    const Utterance& utterance = conversation[u];
    if (utterance.speaker == kCharacterSpeaks) {
      if (utterance.t0 > t_start) interrupts_.push_back({utterance.t0, Cause::kOwnUtterance, 0});
      if (law.end_look_share > 0.0 && turn_rng.Uniform01() < law.end_look_share) {
        // The look at a listener as the utterance ends: at the next speaker
        // if a person starts within 2 s of its end, else at anyone.
        const double t = utterance.t1 - law.end_look_s;
        int next = -1;
        for (size_t v = u + 1; v < conversation.size(); ++v) {
          if (conversation[v].t0 > utterance.t1 + 2.0) break;
          if (conversation[v].speaker != kCharacterSpeaks && conversation[v].t0 > t) {
            next = conversation[v].speaker;
            break;
          }
        }
        if (t > t_start && t > utterance.t0 + law.end_look_s) {
          interrupts_.push_back({t, Cause::kUtteranceEnd, next});
        }
      }
      continue;
    }
    if (turn_taking_) {
      // Looked at before the turn starts (anticipation: while the character
      // does not speak and someone else is heard, or no one), or else after a
      // latency that varies, once this speaker is the one heard. Both draws
      // are made for every utterance, so each keeps its own.
      const bool anticipate =
          law.anticipation_share > 0.0 && turn_rng.Uniform01() < law.anticipation_share;
      const double lead = law.anticipation_max_s * (1.0 - turn_rng.Uniform01());
      const double factor =
          law.speaker_latency_cv > 0.0
              ? SampleLogNormal(turn_rng, LogNormalFromMeanSd(1.0, law.speaker_latency_cv))
              : 1.0;
      const double early = utterance.t0 - lead;
      const double heard_at = utterance.t0 + law.speaker_latency_s;
      const double late = utterance.t0 + law.speaker_latency_s * factor;
      const bool hears_them = heard_at < utterance.t1 && ModeAt(heard_at) == Mode::kListening &&
                              SpeakerAt(heard_at) == utterance.speaker;
      if (anticipate && early > t_start && !timeline_->CharacterSpeaks(early) &&
          SpeakerAt(early) != utterance.speaker && hears_them) {
        interrupts_.push_back({early, Cause::kNewSpeaker, utterance.speaker});
      } else if (late > t_start && late < utterance.t1 && !timeline_->CharacterSpeaks(late) &&
                 hears_them) {
        interrupts_.push_back({late, Cause::kNewSpeaker, utterance.speaker});
      }
      continue;
    }
    const double t = utterance.t0 + law.speaker_latency_s;
    if (t > t_start && t < utterance.t1 && ModeAt(t) == Mode::kListening &&
        SpeakerAt(t) == utterance.speaker) {
      interrupts_.push_back({t, Cause::kNewSpeaker, utterance.speaker});
    }
  }
  Rng motion_rng(seed, RandomStream::kMotionGlance);
  for (size_t i = 0; i < scene.targets.size() && i < motion_onsets.size(); ++i) {
    const SceneTarget& target = scene.targets[i];
    if (target.kind != TargetKind::kObject) continue;
    const double p = 1.0 - std::pow(1.0 - law.motion_probability, target.salience);
    for (double onset : motion_onsets[i]) {
      // One draw per onset, in a fixed order: whether it draws a glance.
      if (motion_rng.Uniform01() < p) {
        interrupts_.push_back(
            {onset + law.motion_latency_s, Cause::kObjectMotion, static_cast<int>(i)});
      }
    }
  }
  std::stable_sort(interrupts_.begin(), interrupts_.end(),
                   [](const Interrupt& a, const Interrupt& b) { return a.t < b.t; });
  // Start on the partner: the speaker, or the first person.
  partner_ = persons_.front();
  episode_.on_partner = false;  // so that the first episode is a glance at the partner
  StartEpisode(t_start, nullptr);
}

Attention::Mode Attention::ModeAt(double t) const {
  if (timeline_->CharacterSpeaks(t)) return Mode::kSpeaking;
  return timeline_->Heard(t) >= 0 ? Mode::kListening : Mode::kIdle;
}

int Attention::SpeakerAt(double t) const { return timeline_->Heard(t); }

double Attention::Length(double mean_s) {
  return SampleLogNormal(rng_, LogNormalFromMeanSd(mean_s, law_->glance_cv * mean_s));
}

double Attention::GlanceMean(Mode mode) const {
  switch (mode) {
    case Mode::kListening:
      return law_->listening_glance_s;
    case Mode::kSpeaking:
      return law_->speaking_glance_s;
    case Mode::kIdle:
      break;
  }
  return law_->idle_glance_s;
}

double Attention::OffMean(Mode mode) const {
  const double share = mode == Mode::kListening  ? law_->listening_share
                       : mode == Mode::kSpeaking ? law_->speaking_share
                                                 : law_->idle_share;
  return GlanceMean(mode) * (1.0 - share) / share;
}

int Attention::AnyPerson() {
  const double pick = rng_.Uniform01() * static_cast<double>(persons_.size());
  return persons_[std::min(persons_.size() - 1, static_cast<size_t>(pick))];
}

void Attention::Avert(Episode& episode, Mode mode) {
  const ConversationAttention& law = *law_;
  const bool thinking = mode == Mode::kSpeaking;
  const double weights[3] = {thinking ? law.thinking_up : law.social_up,
                             thinking ? law.thinking_side : law.social_side,
                             thinking ? law.thinking_down : law.social_down};
  const int direction = rng_.Categorical(weights);
  const double size = DegToRad(rng_.Uniform(law.aversion_min_deg, law.aversion_max_deg));
  const double side = rng_.Uniform01() < 0.5 ? -1.0 : 1.0;  // drawn always: a fixed order
  episode.look = Look::kAversion;
  episode.target = partner_;
  episode.aversion = direction == 0   ? Aversion::kUp
                     : direction == 1 ? Aversion::kSide
                                      : Aversion::kDown;
  episode.away = direction == 0   ? YawPitch{0.0, size}
                 : direction == 1 ? YawPitch{side * size, 0.0}
                                  : YawPitch{0.0, -size};
}

void Attention::StartEpisode(double t, const Interrupt* cause) {
  const ConversationAttention& law = *law_;
  // An episode an interrupt starts (a little early, at most kShortestLookS,
  // when too little of the last one was left) is decided as at the interrupt.
  const double decided_at = cause != nullptr ? std::max(t, cause->t) : t;
  const Mode mode = ModeAt(decided_at);
  Episode next;
  double length = 0.0;
  auto glance_at_partner = [&] {
    partner_ = mode == Mode::kListening                         ? SpeakerAt(decided_at)
               : mode == Mode::kSpeaking || persons_.size() > 1 ? AnyPerson()
                                                                : persons_.front();
    // With turn-taking, a new speaker's glance goes to them, heard yet or not.
    if (turn_taking_ && cause != nullptr && cause->cause == Cause::kNewSpeaker) {
      partner_ = cause->target;
    }
    next.look = Look::kFace;
    next.target = partner_;
    next.on_partner = true;
    length = Length(GlanceMean(mode));
  };
  if (cause != nullptr && cause->cause == Cause::kUtteranceEnd) {
    // The speaker looks up at a listener to end the utterance, and holds the
    // look into the turn that follows.
    partner_ = cause->target >= 0 ? cause->target : AnyPerson();
    next.look = Look::kFace;
    next.target = partner_;
    next.on_partner = true;
    length = law.end_look_s + Length(GlanceMean(mode));
  } else if (cause != nullptr && cause->cause == Cause::kObjectMotion) {
    next.look = Look::kObject;
    next.target = cause->target;
    next.on_partner = false;
    length = Length(law.motion_glance_s);
  } else if (cause != nullptr && cause->cause == Cause::kOwnUtterance) {
    // Speakers look away as they start an utterance (Kendon 1967).
    if (rng_.Uniform01() < law.start_aversion) {
      next.on_partner = false;
      Avert(next, mode);
      length = Length(OffMean(mode));
    } else {
      glance_at_partner();
    }
  } else if (cause != nullptr || !episode_.on_partner) {
    // A new speaker, or after a look away: a glance at the partner.
    glance_at_partner();
  } else {
    // After a glance at the partner: a look away, to an aversion, another
    // person (not while speaking: every listener is a partner) or an object.
    std::vector<double> weights = {1.0};
    std::vector<int> targets = {-1};
    for (size_t i = 0; i < scene_->targets.size(); ++i) {
      const SceneTarget& target = scene_->targets[i];
      const int index = static_cast<int>(i);
      if (target.kind == TargetKind::kObject) {
        weights.push_back(law.object_weight * target.salience);
      } else if (mode != Mode::kSpeaking && index != partner_) {
        weights.push_back(law.person_weight);
      } else {
        continue;
      }
      targets.push_back(index);
    }
    const int pick = targets[static_cast<size_t>(rng_.Categorical(weights))];
    next.on_partner = false;
    if (pick < 0) {
      Avert(next, mode);
    } else {
      next.look = scene_->targets[static_cast<size_t>(pick)].kind == TargetKind::kObject
                      ? Look::kObject
                      : Look::kFace;
      next.target = pick;
    }
    length = Length(OffMean(mode));
  }
  next.end_s = t + std::max(length, kShortestLookS);
  // Cut short by the first interrupt after it starts.
  while (next_interrupt_ < interrupts_.size() && interrupts_[next_interrupt_].t <= t) {
    ++next_interrupt_;
  }
  if (next_interrupt_ < interrupts_.size()) {
    next.end_s = std::min(next.end_s, interrupts_[next_interrupt_].t);
  }
  episode_ = next;
}

FixationTarget Attention::Next(double t) {
  if (law_ == nullptr) return regions_.Next();
  if (!(t < episode_.end_s - kShortestLookS)) {
    // The episode is over (or too little of it is left): the next one, for
    // the interrupt that ended it if one did.
    const Interrupt* cause = nullptr;
    while (next_interrupt_ < interrupts_.size() &&
           interrupts_[next_interrupt_].t <= t + kShortestLookS) {
      cause = &interrupts_[next_interrupt_];
      ++next_interrupt_;
    }
    StartEpisode(t, cause);
  }
  FixationTarget target;
  target.target = episode_.target;
  target.end_by_s = episode_.end_s;
  switch (episode_.look) {
    case Look::kFace: {
      const FixationTarget region = regions_.Next();
      target.region = region.region;
      // The glance's last region is held to its end, so that a glance lasts
      // the length drawn for it (not ending early for want of time).
      target.duration_s = t + region.duration_s > episode_.end_s - kShortestLookS
                              ? std::numeric_limits<double>::infinity()
                              : region.duration_s;
      break;
    }
    case Look::kObject:
      target.region = Region::kPN;  // an object is a point: PointLayout's offsets are zero
      break;
    case Look::kAversion:
      target.is_region = false;
      target.averted = true;
      target.aversion = episode_.aversion;
      target.away = episode_.away;
      break;
  }
  return target;
}

}  // namespace gazebake
