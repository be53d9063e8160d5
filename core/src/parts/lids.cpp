#include "parts/lids.h"

#include <algorithm>
#include <cmath>
#include <type_traits>

#include "gazebake/blink.h"

namespace gazebake::parts {

Lids::Lids(const BlinkModel& model, const BlinkVariation& variation, uint64_t seed,
           const std::vector<Utterance>& conversation)
    : model_(model), rng_(seed, RandomStream::kBlink) {
  if (model.speaking_rate_factor > 0.0 && model.speaking_rate_factor != 1.0 &&
      !conversation.empty()) {
    timeline_.emplace(conversation, 0.0);
  }
  std::visit(
      [&](const auto& law) {
        using Law = std::decay_t<decltype(law)>;
        if constexpr (std::is_same_v<Law, VariableBlinks>) {
          variable_ = law;
          shape_rng_.emplace(seed, RandomStream::kBlinkShape);
        } else {
          static_assert(std::is_same_v<Law, FixedBlinks>, "a blink variation without a part");
        }
      },
      variation);
}

double Lids::NextInterval(double t) {
  const double interval = SampleBlinkInterval(rng_, model_);
  return timeline_ && timeline_->CharacterSpeaks(t) ? interval / model_.speaking_rate_factor
                                                    : interval;
}

void Lids::Start(double t) {
  if (model_.spontaneous) next_spontaneous_ = t + NextInterval(t);
}

void Lids::Blink(double t, BlinkCause cause, std::vector<GazeEvent>& events) {
  if (t < last_blink_end_ + model_.refractory_s) return;
  GazeEvent event;
  event.type = EventType::kBlink;
  event.t0 = t;
  event.t1 = t + BlinkDuration(model_);
  event.cause = cause;
  if (variable_) {
    Rng& rng = *shape_rng_;
    if (variable_->length_cv > 0.0) {
      event.length_scale = SampleLogNormal(rng, LogNormalFromMeanSd(1.0, variable_->length_cv));
    }
    if (rng.Uniform01() < variable_->incomplete_share) {
      event.closure = rng.Uniform(variable_->incomplete_closure_min, 0.95);
    }
    event.t1 = t + BlinkDuration(model_) * event.length_scale;
  }
  events.push_back(event);
  blinks_.push_back({t, event.length_scale, event.closure});
  last_blink_end_ = event.t1;
  // Any blink restarts the spontaneous clock.
  if (model_.spontaneous) {
    next_spontaneous_ = std::max(t + NextInterval(t), last_blink_end_ + model_.refractory_s);
  }
}

void Lids::Advance(double t_end_of_step, std::vector<GazeEvent>& events) {
  if (!model_.spontaneous) return;
  while (next_spontaneous_ <= t_end_of_step)
    Blink(next_spontaneous_, BlinkCause::kSpontaneous, events);
}

void Lids::GazeShift(double t, double shift_deg, std::vector<GazeEvent>& events) {
  if (variable_) {
    const double p =
        1.0 /
        (1.0 + std::exp(-(shift_deg - variable_->shift_half_deg) / variable_->shift_width_deg));
    if (!(shape_rng_->Uniform01() < p)) return;
  }
  Blink(t, BlinkCause::kGazeShift, events);
}

double Lids::ClosureAt(double t) {
  // Blinks never overlap (the refractory time is >= 0), so the latest one started decides.
  while (blink_cursor_ + 1 < blinks_.size() && blinks_[blink_cursor_ + 1].t0 <= t) {
    ++blink_cursor_;
  }
  if (blinks_.empty() || blinks_[blink_cursor_].t0 > t) return 0.0;
  const BlinkStart& blink = blinks_[blink_cursor_];
  if (!variable_) return BlinkClosure(t - blink.t0, model_);
  return blink.closure * BlinkClosure((t - blink.t0) / blink.length_scale, model_);
}

}  // namespace gazebake::parts
