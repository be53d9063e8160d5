#include "gazebake/blink.h"

#include <algorithm>

namespace gazebake {
namespace {
double SmoothStep(double u) {
  u = std::clamp(u, 0.0, 1.0);
  return u * u * (3.0 - 2.0 * u);
}
}  // namespace

double BlinkDuration(const BlinkModel& model) {
  return model.close_s + model.closed_s + model.open_s;
}

double BlinkClosure(double t, const BlinkModel& model) {
  if (t <= 0.0 || t >= BlinkDuration(model)) return 0.0;
  if (t < model.close_s) return SmoothStep(t / model.close_s);
  if (t <= model.close_s + model.closed_s) return 1.0;
  return 1.0 - SmoothStep((t - model.close_s - model.closed_s) / model.open_s);
}

double SampleBlinkInterval(Rng& rng, const BlinkModel& model) {
  if (model.interval_sd_s == 0.0) return model.interval_mean_s;
  return SampleLogNormal(rng, LogNormalFromMeanSd(model.interval_mean_s, model.interval_sd_s));
}

}  // namespace gazebake
