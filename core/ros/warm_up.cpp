#include "warm_up.hpp"

#include <poll.h>
#include <ros/poll_manager.h>
#include <sys/timerfd.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <string>

namespace rave::ros_node {

std::shared_ptr<WarmUpTimer> WarmUpTimer::start(std::function<void()> callback) {
  const int fd = ::timerfd_create(CLOCK_MONOTONIC, TFD_NONBLOCK | TFD_CLOEXEC);
  if (fd < 0) {
    throw std::runtime_error(std::string("warm-up timer: timerfd_create failed: ") +
                             std::strerror(errno));
  }
  std::shared_ptr<WarmUpTimer> timer(new WarmUpTimer(fd, std::move(callback)));
  ros::PollSet& poll_set = ros::PollManager::instance()->getPollSet();
  // The poll set's copy of the shared_ptr keeps the timer alive while a callback runs.
  poll_set.addSocket(fd, [timer](int /*events*/) { timer->fired(); });
  poll_set.addEvents(fd, POLLIN);
  return timer;
}

WarmUpTimer::WarmUpTimer(int fd, std::function<void()> callback)
    : fd_(fd), callback_(std::move(callback)) {}

WarmUpTimer::~WarmUpTimer() { ::close(fd_); }

void WarmUpTimer::arm(ArrivalClock::Clock::time_point at) {
  // steady_clock is CLOCK_MONOTONIC on Linux (libstdc++), the timerfd's clock.
  const auto since_epoch = at.time_since_epoch();
  const auto seconds = std::chrono::duration_cast<std::chrono::seconds>(since_epoch);
  itimerspec when{};
  when.it_value.tv_sec = static_cast<time_t>(seconds.count());
  when.it_value.tv_nsec = static_cast<long>(
      std::chrono::duration_cast<std::chrono::nanoseconds>(since_epoch - seconds).count());
  if (when.it_value.tv_sec == 0 && when.it_value.tv_nsec == 0) when.it_value.tv_nsec = 1;
  ::timerfd_settime(fd_, TFD_TIMER_ABSTIME, &when, nullptr);
}

void WarmUpTimer::stop() {
  {
    std::lock_guard<std::mutex> lock(mutex_);  // waits for a callback under way
    callback_ = nullptr;
  }
  ros::PollManager::instance()->getPollSet().delSocket(fd_);
}

void WarmUpTimer::fired() {
  uint64_t expirations = 0;
  if (::read(fd_, &expirations, sizeof expirations) != sizeof expirations) return;  // EAGAIN
  std::lock_guard<std::mutex> lock(mutex_);
  if (callback_) callback_();
}

}  // namespace rave::ros_node
