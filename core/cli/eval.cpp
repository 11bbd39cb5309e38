// rave eval: accuracy of an estimates file against ground truth.
#include "rave/eval.hpp"

#include <cstdio>

#include "args.hpp"
#include "rave/eval/clock_offset.hpp"
#include "rave/eval/oracle.hpp"
#include "rave/io/estimates_csv.hpp"
#include "rave/io/scan_source.hpp"

namespace rave::cli {

namespace {
constexpr const char* kEvalUsage =
    "usage: rave eval --estimates FILE --truth FILE [--oracle FILE] [--json]\n"
    "\n"
    "Per-axis RMSE and mean absolute error of the emitted estimates (status ok or\n"
    "zero_velocity), the truth linearly interpolated at each estimate's stamp, and\n"
    "coverage = emitted estimates / truth rows (n/a with more emitted estimates than\n"
    "truth rows: it counts one truth row per scan); and the clock offset: the shift of the\n"
    "truth that best matches it to the estimates (positive: the truth is stamped late).\n"
    "\n"
    "  --estimates FILE  the output of rave estimate\n"
    "  --truth FILE      stamp,vx,vy[,vz] (the data set's truth.csv)\n"
    "  --oracle FILE     the oracle's estimates (rave estimate --oracle-out): add the\n"
    "                    RMSE ratios to it per axis and of |v_est - v_true|, the\n"
    "                    catastrophic rate (|e| > 0.3 m/s and > 5x the oracle's) and mean NEES\n"
    "  --json            print JSON instead of a table\n"
    "\n"
    "usage: rave eval (--trajectory TRAJ.tum | --estimates BODY.csv) --truth-vehicle vehicle.csv\n"
    "Scores a trajectory (ATE, RPE over 10/20/50/100 m, drift) or a body-motion file (speed\n"
    "RMSE and scale against the truth's speed column and its poses, lateral-velocity and\n"
    "yaw-rate RMSE, coverage, and the clock offset: the shift of the stamps that best\n"
    "matches the speed to the truth's poses, a rig's time_offset) against the car's truth\n"
    "(docs/vehicle-motion.md).\n";
}

int run_eval(int argc, char** argv) {
  const Args args(argc, argv, 2,
                  {"--estimates", "--truth", "--oracle", "--trajectory", "--truth-vehicle"},
                  {"--json"});
  if (args.print_help(kEvalUsage)) return 0;
  args.refuse_positional();
  if (args.has("--truth-vehicle")) return run_vehicle_eval(args);
  const auto rows = io::read_estimates_csv(args.require("--estimates"));
  const auto truth = io::read_truth_csv(args.require("--truth"));
  std::vector<EstimateForEval> estimates;
  estimates.reserve(rows.size());
  for (const auto& r : rows) estimates.push_back({r.stamp, r.status, r.velocity, r.vz_observable});
  const EvalSummary summary = evaluate(estimates, truth);
  const ClockOffset clock = estimate_clock_offset(estimates, truth);
  std::string text =
      args.flag("--json")
          ? append_json_members(format_summary_json(summary), clock_offset_json_members(clock))
          : format_summary_table(summary) + format_clock_offset_table(clock);
  if (args.has("--oracle")) {
    const OracleComparison c =
        compare_to_oracle(rows, io::read_estimates_csv(args.value("--oracle")), truth);
    text = args.flag("--json") ? append_oracle_json(std::move(text), c)
                               : text + format_oracle_table(c);
  }
  std::fputs(text.c_str(), stdout);
  return 0;
}

}  // namespace rave::cli
