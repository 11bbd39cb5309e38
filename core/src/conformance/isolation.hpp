// Runs one check in a forked child process, so that a plugin that crashes, aborts, calls exit()
// or hangs fails that check instead of the caller.
#pragma once

#include <functional>

#include "rave/conformance/suite.hpp"

namespace rave::conformance {

// The child's result (name left empty), or a failure naming the signal, the exit or the timeout.
// A body that throws fails with the exception's message. Without `isolate` the body runs here.
CheckResult run_isolated(const std::function<CheckResult()>& body, const Options& options);

}  // namespace rave::conformance
