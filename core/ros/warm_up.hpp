// core/ros/warm_up.hpp - when to warm the pipeline's caches before the next cloud arrives.
//
// Why: at 10 Hz the machine's caches are not the node's between two clouds. Within 10 ms other
// work takes them, and the pipeline then runs from memory. On the development machine,
// `pipeline_cold/default` costs 120-150 us per scan against 45-75 us warm (docs/benchmarking.md,
// "Cold scans"). Most of that is code: one run of a second pipeline over another copy of the scan
// just before the timed one gives back three quarters of the difference. A radar sends its clouds
// at a steady rate, so the node can do that run shortly before the next cloud is due. It uses a
// second pipeline (its own plugin instances and state, fed the scans already estimated), so the
// published twists do not change by a bit.
//
// ArrivalClock predicts the next receipt from the last ones: the last receipt plus the median of
// the last kIntervals intervals (a median, so one late or early cloud does not move it).
#pragma once

#include <algorithm>
#include <array>
#include <chrono>
#include <cstddef>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>

namespace rave::ros_node {

class ArrivalClock {
 public:
  using Clock = std::chrono::steady_clock;
  static constexpr std::size_t kIntervals = 7;
  static constexpr std::size_t kMinIntervals = 3;  // no prediction before 4 receipts
  // Clouds closer than this find the caches warm enough: measured, the warm-up changed nothing at
  // 500 Hz and more (319 against 325 us median, bench/ros_latency.cpp) but cost a pipeline run.
  static constexpr std::chrono::milliseconds kMinPeriod{4};

  void arrived(Clock::time_point t) {
    if (last_) {
      intervals_[next_] = t - *last_;
      next_ = (next_ + 1) % kIntervals;
      count_ = std::min(count_ + 1, kIntervals);
    }
    last_ = t;
  }

  // The median interval, once kMinIntervals are known.
  std::optional<Clock::duration> period() const {
    if (count_ < kMinIntervals) return std::nullopt;
    std::array<Clock::duration, kIntervals> sorted = intervals_;
    const auto end = sorted.begin() + static_cast<std::ptrdiff_t>(count_);
    const auto middle = sorted.begin() + static_cast<std::ptrdiff_t>(count_ / 2);
    std::nth_element(sorted.begin(), middle, end);
    return *middle;
  }

  // When to warm up: `lead` before the predicted next receipt. None before a period is known, or
  // when the period is under kMinPeriod or at most 2 x lead: clouds that close together find the
  // caches warm anyway, and a warm-up would only double the pipeline's CPU time.
  std::optional<Clock::time_point> warm_up_at(Clock::duration lead) const {
    const std::optional<Clock::duration> p = period();
    if (!p || !last_ || *p < kMinPeriod || *p <= 2 * lead) return std::nullopt;
    return *last_ + *p - lead;
  }

 private:
  std::optional<Clock::time_point> last_;
  std::array<Clock::duration, kIntervals> intervals_{};
  std::size_t next_ = 0, count_ = 0;
};

// A one-shot timer whose callback runs on roscpp's network thread: a timerfd in roscpp's poll
// set (ros::PollManager), the thread that reads the clouds and estimates them. Owned through a
// shared_ptr that the poll set's callback holds too, so a callback under way when the owner
// stops() still finds the timer; stop() waits for it and no callback runs afterwards.
class WarmUpTimer {
 public:
  // Throws std::runtime_error when the timerfd cannot be made.
  static std::shared_ptr<WarmUpTimer> start(std::function<void()> callback);
  ~WarmUpTimer();
  WarmUpTimer(const WarmUpTimer&) = delete;
  WarmUpTimer& operator=(const WarmUpTimer&) = delete;

  // Fires once at `at` (replacing any time set before). Any thread.
  void arm(ArrivalClock::Clock::time_point at);
  void stop();

 private:
  explicit WarmUpTimer(int fd, std::function<void()> callback);
  void fired();

  const int fd_;
  std::mutex mutex_;  // held while the callback runs
  std::function<void()> callback_;
};

}  // namespace rave::ros_node
