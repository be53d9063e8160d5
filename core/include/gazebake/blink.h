#pragma once
// Blink shape and spontaneous intervals (MODEL.md §6).
#include "gazebake/model.h"
#include "gazebake/random.h"

namespace gazebake {

// Eyelid closure (0 open, 1 closed) at `t` seconds after the blink started:
// smoothstep closing over close_s, closed for closed_s, smoothstep opening over open_s.
double BlinkClosure(double t, const BlinkModel& model);
double BlinkDuration(const BlinkModel& model);
// Time from one blink's start to the next spontaneous one's (log-normal).
double SampleBlinkInterval(Rng& rng, const BlinkModel& model);

}  // namespace gazebake
