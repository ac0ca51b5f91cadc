// The retry budget: spent by retries, refilled only by progress, and bounded even with it.
#include "executor/mission/recovery/retry_budget.hpp"

#include <gtest/gtest.h>

#include <algorithm>

namespace swath::nav {
namespace {

TEST(RetryBudget, FailingInOnePlaceExhaustsIt) {
  RetryBudget b(3, "test loop");
  for (int k = 0; k < 3; ++k) {
    b.progress(40.0 - 0.5 * k, 5.0);  // backing off and creeping on: not progress
    EXPECT_TRUE(b.spend());
  }
  b.progress(39.0, 5.0);
  EXPECT_FALSE(b.spend());
  EXPECT_TRUE(b.exhausted());
}

TEST(RetryBudget, GettingNearerThanEverByAStepRefillsIt) {
  RetryBudget b(2, "test loop");
  b.progress(40.0, 5.0);
  EXPECT_TRUE(b.spend());
  EXPECT_TRUE(b.spend());
  b.progress(34.0, 5.0);  // 6 m nearer than the best so far
  EXPECT_EQ(b.used(), 0);
  EXPECT_TRUE(b.spend());
  // Falling back and returning to where it was is not progress again.
  b.progress(45.0, 5.0);
  b.progress(33.0, 5.0);
  EXPECT_TRUE(b.spend());
  EXPECT_FALSE(b.spend());
}

TEST(RetryBudget, ProgressRefillsAreBoundedByTheDistance) {
  // A robot that fails after every step of progress still runs out: at most 40 / 5 refills.
  RetryBudget b(1, "test loop");
  int retries = 0;
  for (double to_go = 40.0; to_go > -1000.0; to_go -= 0.5) {
    b.progress(std::max(to_go, 0.0), 5.0);
    if (!b.spend()) break;
    ++retries;
  }
  EXPECT_LE(retries, 1 + 40 / 5 + 1);
  EXPECT_TRUE(b.exhausted());
}

TEST(RetryBudget, ARefillStartsANewLeg) {
  RetryBudget b(1, "test loop");
  b.progress(10.0, 5.0);
  EXPECT_TRUE(b.spend());
  b.refill();  // the stage completed; the next leg's first distance is its own start
  b.progress(50.0, 5.0);
  EXPECT_TRUE(b.spend());
  b.progress(44.0, 5.0);
  EXPECT_TRUE(b.spend());
}

}  // namespace
}  // namespace swath::nav
