#include "rave/eval/clock_offset.hpp"

#include <algorithm>
#include <vector>

#include "rave/io/number_format.hpp"

namespace rave {

ClockOffset minimise_over_shifts(std::size_t rows,
                                 const std::function<double(double)>& mean_square) {
  ClockOffset found;
  found.rows = rows;
  if (rows < kClockOffsetMinRows) return found;
  const int steps = static_cast<int>(std::lround(kClockOffsetRange / kClockOffsetStep));
  std::vector<double> curve;
  for (int k = -steps; k <= steps; ++k) curve.push_back(mean_square(k * kClockOffsetStep));
  found.rmse_as_stamped = std::sqrt(curve[static_cast<std::size_t>(steps)]);
  const auto best =
      static_cast<std::size_t>(std::min_element(curve.begin(), curve.end()) - curve.begin());
  if (best == 0 || best + 1 == curve.size()) return found;  // no minimum inside the range
  // The vertex of the parabola through the best step and its two neighbours.
  const double left = curve[best - 1], middle = curve[best], right = curve[best + 1];
  const double curvature = left - 2.0 * middle + right;
  const double vertex = curvature > 0.0 ? 0.5 * (left - right) / curvature : 0.0;
  found.offset = (static_cast<double>(best) - steps + vertex) * kClockOffsetStep;
  found.rmse = std::sqrt(mean_square(found.offset));
  return found;
}

ClockOffset estimate_clock_offset(std::span<const EstimateForEval> estimates,
                                  std::span<const TruthSample> truth) {
  if (truth.empty()) return {};
  std::vector<const EstimateForEval*> rows;
  bool any_3d = false;  // vz counts for every row when any is 3-D, as evaluate() decides it
  for (const EstimateForEval& e : estimates) {
    if (e.emitted() && e.stamp - kClockOffsetRange >= truth.front().stamp &&
        e.stamp + kClockOffsetRange <= truth.back().stamp) {
      rows.push_back(&e);
      any_3d = any_3d || e.vz_observable;
    }
  }
  return minimise_over_shifts(rows.size(), [&](double shift) {
    double sum = 0.0;
    for (const EstimateForEval* e : rows) {
      const Eigen::Vector3d error = e->velocity - *interpolate_truth(truth, e->stamp + shift);
      sum += any_3d ? error.squaredNorm() : error.head<2>().squaredNorm();
    }
    return sum / static_cast<double>(rows.size());
  });
}

std::string format_clock_offset_table(const ClockOffset& c) {
  return "clock offset " + io::text_number(c.offset, "%+.3f") +
         " s (the truth at stamp + offset; velocity error RMSE " + io::text_number(c.rmse, "%.4f") +
         " m/s there, " + io::text_number(c.rmse_as_stamped, "%.4f") + " as stamped, " +
         std::to_string(c.rows) + " rows)\n";
}

std::string clock_offset_json_members(const ClockOffset& c) {
  return ", \"clock_offset\": {\"offset_s\": " + io::json_number(c.offset) +
         ", \"rmse\": " + io::json_number(c.rmse) +
         ", \"rmse_as_stamped\": " + io::json_number(c.rmse_as_stamped) +
         ", \"rows\": " + std::to_string(c.rows) + "}";
}

}  // namespace rave
