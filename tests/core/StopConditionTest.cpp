#include "latnav/core/StopCondition.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdint>
#include <thread>

using latnav::core::StopCondition;
using latnav::core::StopReason;

TEST(StopCondition, NeverStopsWithoutConditions) {
  StopCondition s = StopCondition::never();
  for (std::uint64_t i = 0; i < 10000; ++i) ASSERT_FALSE(s.shouldStop(i));
  EXPECT_EQ(s.reason(), StopReason::None);
  EXPECT_FALSE(s.hasDeadline());
  EXPECT_TRUE(std::isinf(s.secondsLeft()));
}

TEST(StopCondition, StopsAtTheIterationLimitAndStaysStopped) {
  StopCondition s = StopCondition::never().withMaxIterations(5);
  for (std::uint64_t i = 0; i < 5; ++i) EXPECT_FALSE(s.shouldStop(i)) << i;
  EXPECT_TRUE(s.shouldStop(5));
  EXPECT_EQ(s.reason(), StopReason::MaxIterations);
  EXPECT_TRUE(s.shouldStop(0));  // the reason sticks
}

TEST(StopCondition, AnExpiredDeadlineStopsOnTheFirstCall) {
  StopCondition s = StopCondition::afterSeconds(0.0);
  EXPECT_TRUE(s.hasDeadline());
  EXPECT_TRUE(s.shouldStop(0));
  EXPECT_EQ(s.reason(), StopReason::Deadline);
  EXPECT_LE(s.secondsLeft(), 0.0);
}

TEST(StopCondition, ADistantDeadlineDoesNotStop) {
  StopCondition s = StopCondition::afterSeconds(3600.0);
  EXPECT_FALSE(s.shouldStop(0));
  EXPECT_FALSE(s.checkNow());
  EXPECT_GT(s.secondsLeft(), 3000.0);
  // Negative, NaN or absurd deadlines are ignored.
  EXPECT_FALSE(StopCondition::afterSeconds(-1.0).hasDeadline());
  EXPECT_FALSE(StopCondition::afterSeconds(std::nan("")).hasDeadline());
  EXPECT_FALSE(StopCondition::afterSeconds(1e12).hasDeadline());
}

TEST(StopCondition, TheClockAndFlagAreReadEveryCheckInterval) {
  std::atomic<bool> cancel{false};
  StopCondition s = StopCondition::never().withCancel(&cancel).withCheckInterval(4);
  EXPECT_FALSE(s.shouldStop(0));  // checks at once
  cancel = true;
  // The next three calls do not look; the fourth does.
  EXPECT_FALSE(s.shouldStop(1));
  EXPECT_FALSE(s.shouldStop(2));
  EXPECT_FALSE(s.shouldStop(3));
  EXPECT_TRUE(s.shouldStop(4));
  EXPECT_EQ(s.reason(), StopReason::Cancelled);
}

TEST(StopCondition, CheckNowSeesACancelFromAnotherThread) {
  std::atomic<bool> cancel{false};
  StopCondition s = StopCondition::afterSeconds(3600.0).withCancel(&cancel);
  std::thread t([&] { cancel = true; });
  t.join();
  EXPECT_TRUE(s.checkNow());
  EXPECT_EQ(s.reason(), StopReason::Cancelled);
  // An interval of 0 means every call.
  std::atomic<bool> flag{true};
  StopCondition every = StopCondition::never().withCancel(&flag).withCheckInterval(0);
  EXPECT_TRUE(every.shouldStop(0));
}

TEST(StopCondition, WithinKeepsTheTighterLimits) {
  // Iterations: the smaller limit wins; 0 adds none.
  StopCondition loose = StopCondition::never().withMaxIterations(100).within(0.0, 10);
  EXPECT_FALSE(loose.shouldStop(9));
  EXPECT_TRUE(loose.shouldStop(10));
  EXPECT_EQ(loose.reason(), StopReason::MaxIterations);
  StopCondition tight = StopCondition::never().withMaxIterations(5).within(0.0, 10);
  EXPECT_TRUE(tight.shouldStop(5));
  StopCondition none = StopCondition::never().within(0.0, 0);
  EXPECT_FALSE(none.hasDeadline());
  EXPECT_FALSE(none.shouldStop(1'000'000'000));
  // Deadlines: the earlier one wins; a non-positive or huge budget adds none.
  EXPECT_FALSE(StopCondition::never().within(-1.0, 0).hasDeadline());
  EXPECT_FALSE(StopCondition::never().within(1e12, 0).hasDeadline());
  const StopCondition hour = StopCondition::afterSeconds(3600.0).within(60.0, 0);
  EXPECT_LE(hour.secondsLeft(), 60.0);
  EXPECT_GT(hour.secondsLeft(), 0.0);
  const StopCondition minute = StopCondition::afterSeconds(60.0).within(3600.0, 0);
  EXPECT_LE(minute.secondsLeft(), 60.0);
  // An expired deadline stays expired under a longer budget; the cancel flag is kept.
  std::atomic<bool> cancel{true};
  StopCondition past = StopCondition::afterSeconds(0.0).withCancel(&cancel).within(3600.0, 0);
  EXPECT_TRUE(past.checkNow());
  EXPECT_EQ(past.reason(), StopReason::Cancelled);
  cancel = false;
  StopCondition expired = StopCondition::afterSeconds(0.0).within(3600.0, 0);
  EXPECT_TRUE(expired.checkNow());
  EXPECT_EQ(expired.reason(), StopReason::Deadline);
}
