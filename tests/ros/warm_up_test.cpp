// When the node warms its caches (core/ros/warm_up.hpp): the next receipt predicted from the
// median of the last intervals.
#include "warm_up.hpp"

#include <gtest/gtest.h>

namespace rave::ros_node {
namespace {

using Clock = ArrivalClock::Clock;
using std::chrono::microseconds;
using std::chrono::milliseconds;

TEST(ArrivalClock, PredictsNothingBeforeFourReceipts) {
  ArrivalClock clock;
  const Clock::time_point t0{};
  for (int k = 0; k < 3; ++k) {
    clock.arrived(t0 + milliseconds(100 * k));
    EXPECT_FALSE(clock.period());
    EXPECT_FALSE(clock.warm_up_at(milliseconds(1)));
  }
  clock.arrived(t0 + milliseconds(300));
  ASSERT_TRUE(clock.period());
  EXPECT_EQ(*clock.period(), milliseconds(100));
  ASSERT_TRUE(clock.warm_up_at(milliseconds(1)));
  EXPECT_EQ(*clock.warm_up_at(milliseconds(1)), t0 + milliseconds(399));
}

// A median: one cloud 40 ms late leaves the period at 100 ms (a mean of the last 7 intervals
// would say 106 ms, and the warm-up would come 6 ms late for every cloud after it).
TEST(ArrivalClock, OneLateCloudDoesNotMoveThePeriod) {
  ArrivalClock clock;
  const Clock::time_point t0{};
  for (int k = 0; k < 7; ++k) clock.arrived(t0 + milliseconds(100 * k));
  clock.arrived(t0 + milliseconds(740));  // due at 700
  EXPECT_EQ(*clock.period(), milliseconds(100));
  EXPECT_EQ(*clock.warm_up_at(milliseconds(1)), t0 + milliseconds(839));
}

// The rate changes (10 -> 20 Hz): the prediction follows once most of the window has.
TEST(ArrivalClock, FollowsARateChangeWithinTheWindow) {
  ArrivalClock clock;
  Clock::time_point t{};
  for (int k = 0; k < 8; ++k) clock.arrived(t += milliseconds(100));
  for (int k = 0; k < 3; ++k) clock.arrived(t += milliseconds(50));
  EXPECT_EQ(*clock.period(), milliseconds(100));  // 4 of 7 intervals still at 100 ms
  clock.arrived(t += milliseconds(50));
  EXPECT_EQ(*clock.period(), milliseconds(50));
}

// Clouds closer than twice the lead, or than 4 ms, find the caches warm anyway: no warm-up.
TEST(ArrivalClock, NoWarmUpWhenTheCloudsComeWithinTwiceTheLeadOrFourMilliseconds) {
  ArrivalClock clock;
  Clock::time_point t{};
  for (int k = 0; k < 8; ++k) clock.arrived(t += milliseconds(10));
  EXPECT_FALSE(clock.warm_up_at(milliseconds(5)));
  EXPECT_TRUE(clock.warm_up_at(microseconds(4999)));
  ArrivalClock fast;
  for (int k = 0; k < 8; ++k) fast.arrived(t += microseconds(3999));
  EXPECT_FALSE(fast.warm_up_at(microseconds(500)));
  for (int k = 0; k < 8; ++k) fast.arrived(t += microseconds(4000));
  EXPECT_TRUE(fast.warm_up_at(microseconds(500)));
}

}  // namespace
}  // namespace rave::ros_node
