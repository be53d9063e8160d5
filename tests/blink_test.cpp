#include "gazebake/blink.h"

#include <gtest/gtest.h>

namespace gazebake {
namespace {

TEST(BlinkClosure, ClosesHoldsAndOpens) {
  const BlinkModel model;
  EXPECT_EQ(BlinkClosure(-0.01, model), 0.0);
  EXPECT_EQ(BlinkClosure(0.0, model), 0.0);
  EXPECT_NEAR(BlinkClosure(model.close_s / 2, model), 0.5, 1e-12);
  EXPECT_EQ(BlinkClosure(model.close_s + model.closed_s / 2, model), 1.0);
  EXPECT_NEAR(BlinkClosure(model.close_s + model.closed_s + model.open_s / 2, model), 0.5, 1e-12);
  EXPECT_EQ(BlinkClosure(BlinkDuration(model), model), 0.0);
}

TEST(BlinkClosure, DefaultsAreWithinPhysiology) {
  const BlinkModel model;
  // A blink lasts 100-300 ms and closes faster than it opens; 15-20 a minute.
  EXPECT_GE(BlinkDuration(model), 0.1);
  EXPECT_LE(BlinkDuration(model), 0.3);
  EXPECT_LT(model.close_s, model.open_s);
  EXPECT_GE(60.0 / model.interval_mean_s, 15.0);
  EXPECT_LE(60.0 / model.interval_mean_s, 20.0);
}

TEST(BlinkClosure, IsMonotonicInEachPhase) {
  const BlinkModel model;
  double previous = 0.0;
  for (double t = 0.0; t <= model.close_s + model.closed_s; t += 1e-4) {
    const double closure = BlinkClosure(t, model);
    ASSERT_GE(closure, previous - 1e-15) << t;
    previous = closure;
  }
  for (double t = model.close_s + model.closed_s; t <= BlinkDuration(model); t += 1e-4) {
    const double closure = BlinkClosure(t, model);
    ASSERT_LE(closure, previous + 1e-15) << t;
    previous = closure;
  }
}

}  // namespace
}  // namespace gazebake
