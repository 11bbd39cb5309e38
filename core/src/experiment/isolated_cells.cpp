#include "rave/experiment/isolated_cells.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <deque>
#include <exception>
#include <vector>

#include "rave/error.hpp"
#include "rave/io/number_format.hpp"

namespace rave::experiment {

namespace {

using Clock = std::chrono::steady_clock;

// What a worker sends after each job: the job, whether it threw, when it ended (steady_clock is
// CLOCK_MONOTONIC, shared by every process), then `length` bytes of the exception's message.
struct Report {
  uint64_t job;
  uint64_t threw;
  int64_t ended_ns;
  uint64_t length;
};

// One worker process: jobs go in through `commands` (8-byte job numbers), reports come back
// through `reports`. `assigned` = its jobs not reported yet, in order: the first is running.
struct Worker {
  pid_t pid = -1;
  int commands = -1, reports = -1;
  std::deque<std::size_t> assigned;
  Clock::time_point running_since;
  std::string buffer;  // report bytes read so far
};

bool write_all(int fd, const void* data, std::size_t size) {
  const char* p = static_cast<const char*>(data);
  while (size > 0) {
    const ssize_t n = ::write(fd, p, size);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    p += n;
    size -= static_cast<std::size_t>(n);
  }
  return true;
}

bool read_all(int fd, void* data, std::size_t size) {
  char* p = static_cast<char*>(data);
  while (size > 0) {
    const ssize_t n = ::read(fd, p, size);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    p += n;
    size -= static_cast<std::size_t>(n);
  }
  return true;
}

// The worker's life: a job per command until the parent closes the pipe, then _exit (no atexit
// handlers, no static destructors of the parent's state).
[[noreturn]] void work(int commands, int reports, const std::function<void(std::size_t)>& job) {
  uint64_t next = 0;
  while (read_all(commands, &next, sizeof next)) {
    std::string message;
    try {
      job(static_cast<std::size_t>(next));
    } catch (const std::exception& e) {
      message = e.what();
      if (message.empty()) message = "an exception without a message";
    } catch (...) {
      message = "an exception that is not a std::exception";
    }
    const auto ended =
        std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now().time_since_epoch());
    const Report report{next, message.empty() ? 0u : 1u, ended.count(), message.size()};
    if (!write_all(reports, &report, sizeof report) ||
        !write_all(reports, message.data(), message.size())) {
      break;
    }
  }
  std::fflush(stdout);
  std::fflush(stderr);
  ::_exit(0);
}

// `others`: the running workers, whose pipe ends the new child must not keep open (without exec,
// O_CLOEXEC does not close them): a worker holding another's command pipe would keep that one
// from ever seeing its end.
Worker start_worker(const std::function<void(std::size_t)>& job,
                    const std::vector<Worker>& others) {
  int commands[2], reports[2];
  if (::pipe2(commands, O_CLOEXEC) != 0) {
    throw InputError(std::string("isolated cells: pipe() failed: ") + std::strerror(errno));
  }
  if (::pipe2(reports, O_CLOEXEC) != 0) {
    ::close(commands[0]);
    ::close(commands[1]);
    throw InputError(std::string("isolated cells: pipe() failed: ") + std::strerror(errno));
  }
  std::fflush(stdout);
  std::fflush(stderr);
  const pid_t pid = ::fork();
  if (pid < 0) {
    for (int fd : {commands[0], commands[1], reports[0], reports[1]}) ::close(fd);
    throw InputError(std::string("isolated cells: fork() failed: ") + std::strerror(errno));
  }
  if (pid == 0) {
    ::close(commands[1]);
    ::close(reports[0]);
    for (const Worker& other : others) {
      if (other.pid < 0) continue;
      ::close(other.commands);
      ::close(other.reports);
    }
    work(commands[0], reports[1], job);
  }
  ::close(commands[0]);
  ::close(reports[1]);
  ::fcntl(reports[0], F_SETFL, O_NONBLOCK);
  return {pid, commands[1], reports[0], {}, Clock::now(), {}};
}

int wait_for(pid_t pid) {
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  return status;
}

// Why a worker ended without reporting its running job.
ChildOutcome death_of(int status) {
  if (WIFSIGNALED(status)) return {CellOutcome::crashed, signal_name(WTERMSIG(status))};
  return {CellOutcome::failed, "the cell's process exited with status " +
                                   std::to_string(WIFEXITED(status) ? WEXITSTATUS(status) : -1) +
                                   " without a result (did the plugin call exit()?)"};
}

std::string seconds_text(double seconds) {
  return io::format_number(seconds, "%g", io::Medium::text) + " s";
}

}  // namespace

namespace {

// A pool of worker processes fed two jobs at a time each, so that a worker never waits for the
// parent between jobs: the cost of isolation is a fork per worker (and per crash), not per job.
class Pool {
 public:
  Pool(std::size_t n, const IsolationOptions& options, const std::function<void(std::size_t)>& job,
       const std::function<void(std::size_t, const ChildOutcome&)>& finished)
      : n_(n), options_(options), job_(job), finished_(finished) {
    for (std::size_t i = 0; i < n; ++i) pending_.push_back(i);
  }

  void run() {
    const std::size_t slots = std::min<std::size_t>(n_, std::max(1, options_.processes));
    for (std::size_t w = 0; w < slots; ++w) {
      workers_.push_back(start_worker(job_, workers_));
      fill(workers_.back());
    }
    while (reported_ < n_) step();
    for (Worker& w : workers_) {
      if (w.pid < 0) continue;
      ::close(w.commands);  // the worker reads the end and exits
      ::close(w.reports);
    }
    for (Worker& w : workers_) {
      if (w.pid >= 0) wait_for(w.pid);
    }
  }

 private:
  void fill(Worker& w) {
    while (w.assigned.size() < 2 && !pending_.empty()) {
      const uint64_t next = pending_.front();
      if (!write_all(w.commands, &next, sizeof next)) return;  // dead: its EOF will tell
      if (w.assigned.empty()) w.running_since = Clock::now();
      w.assigned.push_back(pending_.front());
      pending_.pop_front();
    }
  }

  void report(std::size_t job, const ChildOutcome& outcome) {
    ++reported_;
    finished_(job, outcome);
  }

  // Handles the complete reports in the worker's buffer; false once the worker has closed.
  bool read_reports(Worker& w) {
    char chunk[4096];
    bool open = true;
    for (;;) {
      const ssize_t got = ::read(w.reports, chunk, sizeof chunk);
      if (got > 0) {
        w.buffer.append(chunk, static_cast<std::size_t>(got));
        continue;
      }
      if (got < 0 && errno == EINTR) continue;
      open = got < 0 && (errno == EAGAIN || errno == EWOULDBLOCK);
      break;
    }
    Report r{};
    while (w.buffer.size() >= sizeof r) {
      std::memcpy(&r, w.buffer.data(), sizeof r);
      if (w.buffer.size() < sizeof r + r.length) break;
      std::string message = w.buffer.substr(sizeof r, r.length);
      w.buffer.erase(0, sizeof r + r.length);
      if (w.assigned.empty() || w.assigned.front() != r.job) continue;  // cannot happen
      w.assigned.pop_front();
      w.running_since = Clock::time_point(
          std::chrono::duration_cast<Clock::duration>(std::chrono::nanoseconds(r.ended_ns)));
      report(r.job,
             r.threw ? ChildOutcome{CellOutcome::failed, std::move(message)} : ChildOutcome{});
      fill(w);
    }
    return open;
  }

  // The worker has ended (`outcome` for its running job): the rest of its jobs go back to the
  // queue, and a new worker takes its place while jobs are left.
  void retire(Worker& w, const ChildOutcome& outcome) {
    ::close(w.commands);
    ::close(w.reports);
    w.pid = -1;
    if (!w.assigned.empty()) {
      const std::size_t running = w.assigned.front();
      w.assigned.pop_front();
      for (auto it = w.assigned.rbegin(); it != w.assigned.rend(); ++it) pending_.push_front(*it);
      w.assigned.clear();
      report(running, outcome);
    }
    if (!pending_.empty()) {
      w = start_worker(job_, workers_);
      fill(w);
    }
  }

  bool past_limit(const Worker& w) const {
    if (options_.timeout_s <= 0.0 || w.assigned.empty()) return false;
    return Clock::now() - w.running_since >= std::chrono::duration<double>(options_.timeout_s);
  }

  int poll_timeout_ms() const {
    if (options_.timeout_s <= 0.0) return -1;
    double wait_s = options_.timeout_s;
    for (const Worker& w : workers_) {
      if (w.pid < 0 || w.assigned.empty()) continue;
      const double ran = std::chrono::duration<double>(Clock::now() - w.running_since).count();
      wait_s = std::min(wait_s, options_.timeout_s - ran);
    }
    return static_cast<int>(std::clamp(wait_s * 1000.0 + 1.0, 0.0, 60'000.0));
  }

  void step() {
    std::vector<pollfd> fds;
    for (const Worker& w : workers_) fds.push_back({w.pid < 0 ? -1 : w.reports, POLLIN, 0});
    if (::poll(fds.data(), fds.size(), poll_timeout_ms()) < 0 && errno != EINTR) {
      throw InputError(std::string("isolated cells: poll() failed: ") + std::strerror(errno));
    }
    for (std::size_t i = 0; i < workers_.size(); ++i) {
      Worker& w = workers_[i];
      if (w.pid < 0) continue;
      if (fds[i].revents != 0 && !read_reports(w)) {
        retire(w, death_of(wait_for(w.pid)));
      } else if (past_limit(w)) {
        ::kill(w.pid, SIGKILL);
        wait_for(w.pid);
        retire(w, {CellOutcome::timeout, seconds_text(options_.timeout_s)});
      }
    }
  }

  std::size_t n_;
  IsolationOptions options_;
  const std::function<void(std::size_t)>& job_;
  const std::function<void(std::size_t, const ChildOutcome&)>& finished_;
  std::deque<std::size_t> pending_;
  std::vector<Worker> workers_;
  std::size_t reported_ = 0;
};

// SIGPIPE ignored while the pool runs: a write to a worker that has just died must fail with
// EPIPE, not end the parent.
class IgnoreSigpipe {
 public:
  IgnoreSigpipe() {
    struct sigaction ignore {};
    ignore.sa_handler = SIG_IGN;
    ::sigaction(SIGPIPE, &ignore, &saved_);
  }
  ~IgnoreSigpipe() { ::sigaction(SIGPIPE, &saved_, nullptr); }
  IgnoreSigpipe(const IgnoreSigpipe&) = delete;
  IgnoreSigpipe& operator=(const IgnoreSigpipe&) = delete;

 private:
  struct sigaction saved_ {};
};

}  // namespace

std::string signal_name(int signal) {
  const char* abbreviation = ::sigabbrev_np(signal);
  return abbreviation != nullptr ? std::string("SIG") + abbreviation
                                 : "signal " + std::to_string(signal);
}

void run_in_children(std::size_t n, const IsolationOptions& options,
                     const std::function<void(std::size_t)>& job,
                     const std::function<void(std::size_t, const ChildOutcome&)>& finished) {
  if (n == 0) return;
  const IgnoreSigpipe ignore;
  Pool(n, options, job, finished).run();
}

}  // namespace rave::experiment
