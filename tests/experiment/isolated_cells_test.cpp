// Jobs in child processes: a result, an exception, a signal, a hang, each reported as such.
#include "rave/experiment/isolated_cells.hpp"

#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <fstream>
#include <map>
#include <stdexcept>
#include <thread>

#include "broken/crash.hpp"
#include "rave/seconds_since.hpp"

namespace ex = rave::experiment;

namespace {

std::map<std::size_t, ex::ChildOutcome> run(std::size_t n, ex::IsolationOptions options,
                                            const std::function<void(std::size_t)>& job) {
  std::map<std::size_t, ex::ChildOutcome> outcomes;
  ex::run_in_children(n, options, job, [&](std::size_t i, const ex::ChildOutcome& o) {
    EXPECT_EQ(outcomes.count(i), 0u) << "job " << i << " reported twice";
    outcomes[i] = o;
  });
  return outcomes;
}

}  // namespace

TEST(IsolatedCells, EachWayAChildEndsHasItsOutcome) {
  const auto outcomes = run(5, {2, 2.0}, [](std::size_t i) {
    switch (i) {
      case 1:
        throw std::runtime_error("bad option 'x'");
      case 2:
        rave::test::die_of_sigsegv();
      case 3:
        std::abort();
      case 4:
        for (;;) std::this_thread::sleep_for(std::chrono::milliseconds(20));
      default:
        break;
    }
  });
  ASSERT_EQ(outcomes.size(), 5u);
  EXPECT_EQ(outcomes.at(0).outcome, ex::CellOutcome::ok);
  EXPECT_EQ(outcomes.at(1).outcome, ex::CellOutcome::failed);
  EXPECT_EQ(outcomes.at(1).detail, "bad option 'x'");
  EXPECT_EQ(outcomes.at(2).outcome, ex::CellOutcome::crashed);
  EXPECT_EQ(outcomes.at(2).detail, "SIGSEGV");
  EXPECT_EQ(outcomes.at(3).outcome, ex::CellOutcome::crashed);
  EXPECT_EQ(outcomes.at(3).detail, "SIGABRT");
  EXPECT_EQ(outcomes.at(4).outcome, ex::CellOutcome::timeout);
  EXPECT_EQ(outcomes.at(4).detail, "2 s");
}

TEST(IsolatedCells, ExitWithoutResultIsFailedWithTheStatus) {
  const auto outcomes = run(1, {1, 0.0}, [](std::size_t) { std::exit(7); });
  EXPECT_EQ(outcomes.at(0).outcome, ex::CellOutcome::failed);
  EXPECT_NE(outcomes.at(0).detail.find("status 7"), std::string::npos) << outcomes.at(0).detail;
}

TEST(IsolatedCells, RunsAtMostProcessesAtOnceAndEveryJobOnce) {
  // Each job holds a slot for 100 ms; 6 jobs in 3 processes take 2 rounds, not 1 and not 6.
  const auto start = std::chrono::steady_clock::now();
  const auto outcomes = run(6, {3, 0.0}, [](std::size_t) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  });
  const double seconds = rave::seconds_since(start);
  EXPECT_EQ(outcomes.size(), 6u);
  for (const auto& [i, o] : outcomes) EXPECT_EQ(o.outcome, ex::CellOutcome::ok) << i;
  EXPECT_GE(seconds, 0.19);
  EXPECT_LT(seconds, 0.55);  // 6 rounds would be >= 0.6 s
}

TEST(IsolatedCells, SignalNames) {
  EXPECT_EQ(ex::signal_name(SIGSEGV), "SIGSEGV");
  EXPECT_EQ(ex::signal_name(SIGKILL), "SIGKILL");
}
