#include "isolation.hpp"

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <exception>
#include <string>

namespace rave::conformance {

namespace {

// A failed result without its name: run_isolated's caller names the check.
CheckResult unnamed_failure(std::string detail) { return {{}, false, std::move(detail)}; }

CheckResult guarded(const std::function<CheckResult()>& body) {
  try {
    return body();
  } catch (const std::exception& e) {
    return unnamed_failure(std::string("the check threw: ") + e.what());
  }
}

}  // namespace

CheckResult run_isolated(const std::function<CheckResult()>& body, const Options& options) {
  if (!options.isolate) return guarded(body);
  const unsigned timeout_s = options.timeout_s;
  std::fflush(stdout);
  std::fflush(stderr);
  int fds[2];
  if (pipe(fds) != 0) return unnamed_failure(std::string("pipe() failed: ") + std::strerror(errno));
  const pid_t pid = fork();
  if (pid < 0) {
    close(fds[0]);
    close(fds[1]);
    return unnamed_failure(std::string("fork() failed: ") + std::strerror(errno));
  }
  if (pid == 0) {
    close(fds[0]);
    alarm(timeout_s);
    const CheckResult r = guarded(body);
    const std::string message = (r.pass ? "P" : "F") + r.detail;
    std::size_t written = 0;
    while (written < message.size()) {
      const ssize_t n = write(fds[1], message.data() + written, message.size() - written);
      if (n <= 0) break;
      written += static_cast<std::size_t>(n);
    }
    close(fds[1]);
    std::fflush(stdout);
    _exit(0);
  }
  close(fds[1]);
  std::string message;
  char buffer[4096];
  for (;;) {
    const ssize_t n = read(fds[0], buffer, sizeof buffer);
    if (n > 0) {
      message.append(buffer, static_cast<std::size_t>(n));
    } else if (n == 0 || errno != EINTR) {
      break;
    }
  }
  close(fds[0]);
  int status = 0;
  while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  if (WIFSIGNALED(status)) {
    const int sig = WTERMSIG(status);
    if (sig == SIGALRM)
      return unnamed_failure("hung: no answer within " + std::to_string(timeout_s) + " s");
    return unnamed_failure("crashed with signal " + std::to_string(sig) + " (" + strsignal(sig) +
                           ")");
  }
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0 || message.empty()) {
    return unnamed_failure("the child process exited with status " +
                           std::to_string(WIFEXITED(status) ? WEXITSTATUS(status) : -1) +
                           " without a result (did the plugin call exit()?)");
  }
  return {{}, message[0] == 'P', message.substr(1)};
}

}  // namespace rave::conformance
