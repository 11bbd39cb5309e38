#include "rave/eval.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "rave/io/number_format.hpp"

namespace rave {

std::optional<Eigen::Vector3d> interpolate_truth(std::span<const TruthSample> truth, double stamp) {
  if (truth.empty() || stamp < truth.front().stamp || stamp > truth.back().stamp) {
    return std::nullopt;
  }
  const auto after = std::lower_bound(truth.begin(), truth.end(), stamp,
                                      [](const TruthSample& t, double s) { return t.stamp < s; });
  if (after->stamp == stamp || after == truth.begin()) return after->velocity;
  const auto before = after - 1;
  const double a = (stamp - before->stamp) / (after->stamp - before->stamp);
  return Eigen::Vector3d((1.0 - a) * before->velocity + a * after->velocity);
}

EvalSummary evaluate(std::span<const EstimateForEval> estimates,
                     std::span<const TruthSample> truth) {
  EvalSummary s;
  s.truth_rows = truth.size();
  s.estimates = estimates.size();
  Eigen::Vector3d sum_sq = Eigen::Vector3d::Zero(), sum_abs = Eigen::Vector3d::Zero();
  double speed_sq = 0.0;
  bool any_3d = false;
  for (const EstimateForEval& e : estimates) {
    switch (e.status) {
      case EstimateStatus::ok:
        ++s.ok;
        break;
      case EstimateStatus::zero_velocity:
        ++s.zero_velocity;
        break;
      case EstimateStatus::rejected:
        ++s.rejected;
        break;
      case EstimateStatus::failed:
        ++s.failed;
        break;
    }
    if (!e.emitted()) continue;
    ++s.emitted;
    const auto t = interpolate_truth(truth, e.stamp);
    if (!t) continue;
    ++s.scored;
    any_3d = any_3d || e.vz_observable;
    const Eigen::Vector3d err = e.velocity - *t;
    sum_sq += err.cwiseAbs2();
    sum_abs += err.cwiseAbs();
    const double speed_error = e.vz_observable ? e.velocity.norm() - t->norm()
                                               : e.velocity.head<2>().norm() - t->head<2>().norm();
    speed_sq += speed_error * speed_error;
  }
  // More emitted estimates than truth rows: the truth is not one row per scan (a sparser
  // stream, or another sequence's), so the ratio would be no coverage at all (it printed 4000 %).
  if (s.truth_rows == 0) {
    s.coverage = 0.0;
  } else if (s.emitted <= s.truth_rows) {
    s.coverage = static_cast<double>(s.emitted) / static_cast<double>(s.truth_rows);
  } else {
    s.coverage = NAN;
  }
  if (s.scored > 0) {
    const double n = static_cast<double>(s.scored);
    s.errors.rmse = (sum_sq / n).cwiseSqrt();
    s.errors.mae = sum_abs / n;
    s.speed_rmse = std::sqrt(speed_sq / n);
  }
  s.errors.vz_observable = any_3d;
  if (!any_3d) {
    s.errors.rmse.z() = NAN;
    s.errors.mae.z() = NAN;
  }
  return s;
}

EstimateForEval for_eval(const ScanEstimate& e) {
  return {e.stamp, e.status, e.velocity, e.dimensions == 3};
}

void InlierScore::add(const Scan& scan, std::span<const uint8_t> inlier_mask) {
  if (!scan.has_labels()) return;
  labelled = true;
  for (std::size_t i = 0; i < scan.size(); ++i) {
    if (scan.label[i] < 0) continue;
    const bool inlier = inlier_mask[i] != 0, is_static = scan.label[i] == 1;
    true_positives += inlier && is_static;
    false_positives += inlier && !is_static;
    false_negatives += !inlier && is_static;
  }
}

namespace {

double ratio(std::size_t part, std::size_t whole) {
  return whole > 0 ? static_cast<double>(part) / static_cast<double>(whole) : NAN;
}

using io::json_number;

// The summary table's numbers: four decimals.
std::string summary_number(double v) { return io::text_number(v, "%.4f"); }

}  // namespace

double InlierScore::precision() const {
  return labelled ? ratio(true_positives, true_positives + false_positives) : NAN;
}

double InlierScore::recall() const {
  return labelled ? ratio(true_positives, true_positives + false_negatives) : NAN;
}

std::string format_summary_table(const EvalSummary& s) {
  auto row = [](const char* name, const Eigen::Vector3d& v) {
    char line[128];
    std::snprintf(line, sizeof line, "%-6s %8s %8s %8s  m/s\n", name, summary_number(v.x()).c_str(),
                  summary_number(v.y()).c_str(), summary_number(v.z()).c_str());
    return std::string(line);
  };
  std::string out =
      "           vx       vy       vz\n" + row("RMSE", s.errors.rmse) + row("MAE", s.errors.mae);
  char line[256];
  std::snprintf(line, sizeof line,
                "speed RMSE %s m/s\ncoverage %s %% (%zu emitted of %zu truth rows; %zu scored)\n"
                "status: %zu ok, %zu zero_velocity, %zu rejected, %zu failed\n",
                summary_number(s.speed_rmse).c_str(),
                io::text_number(100.0 * s.coverage, "%.1f").c_str(), s.emitted, s.truth_rows,
                s.scored, s.ok, s.zero_velocity, s.rejected, s.failed);
  out += line;
  if (std::isnan(s.coverage)) {
    out +=
        "coverage: n/a, more emitted estimates than truth rows (coverage counts one truth row "
        "per scan)\n";
  }
  if (s.scored == 0 && s.emitted > 0) {
    out +=
        "no emitted estimate lies within the truth's time span: nothing is scored (are both "
        "of one sequence, on one clock?)\n";
  }
  if (!s.errors.vz_observable) out += "vz: not observable (2-D estimates), not scored\n";
  return out;
}

std::string format_summary_json(const EvalSummary& s) {
  auto vec = [](const Eigen::Vector3d& v) {
    return "{\"vx\": " + json_number(v.x()) + ", \"vy\": " + json_number(v.y()) +
           ", \"vz\": " + json_number(v.z()) + "}";
  };
  return "{\"rmse\": " + vec(s.errors.rmse) + ", \"mae\": " + vec(s.errors.mae) +
         ", \"speed_rmse\": " + json_number(s.speed_rmse) +
         ", \"coverage\": " + json_number(s.coverage) +
         ", \"truth_rows\": " + std::to_string(s.truth_rows) +
         ", \"estimates\": " + std::to_string(s.estimates) +
         ", \"emitted\": " + std::to_string(s.emitted) +
         ", \"scored\": " + std::to_string(s.scored) + ", \"ok\": " + std::to_string(s.ok) +
         ", \"zero_velocity\": " + std::to_string(s.zero_velocity) +
         ", \"rejected\": " + std::to_string(s.rejected) +
         ", \"failed\": " + std::to_string(s.failed) +
         ", \"vz_observable\": " + (s.errors.vz_observable ? "true" : "false") + "}\n";
}

std::string append_json_members(std::string object, const std::string& members) {
  const std::size_t close = object.rfind('}');
  if (close == std::string::npos) {
    throw std::invalid_argument("append_json_members: expected a JSON object, found '" + object +
                                "'");
  }
  object.insert(close, members);
  return object;
}

}  // namespace rave
