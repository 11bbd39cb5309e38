// A deliberate, well-defined death by SIGSEGV for the crash-isolation tests.
#pragma once

#include <csignal>
#include <cstdlib>

namespace rave::test {

// Not a store through a null pointer: that is undefined behaviour, and the sanitized build
// (tests/sanitize.sh) reports it and aborts, so the child would die of SIGABRT instead. The
// sanitizers also install their own SIGSEGV handler, so the default disposition is restored
// first: the child then dies of SIGSEGV in every build, as a real segfault does in release.
[[noreturn]] inline void die_of_sigsegv() {
  std::signal(SIGSEGV, SIG_DFL);
  std::raise(SIGSEGV);
  std::abort();  // unreachable: SIGSEGV with the default disposition ends the process
}

}  // namespace rave::test
