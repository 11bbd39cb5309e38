#include "plugins/none/none.hpp"

#include <string>

namespace rave::plugins::none {

void NoRejection::reject(const sdk::RejectorCall& call, sdk::RejectorResult& result) {
  const sdk::DopplerProblem& p = call.problem;
  sdk::require_detections("none", call, static_cast<std::size_t>(call.dimensions),
                          "least-squares fit");
  sdk::NormalEquations ne;
  for (std::size_t i = 0; i < p.size(); ++i) ne.add(p, i);
  const std::optional<Eigen::Vector3d> v = sdk::solve_normal_equations(ne, call.dimensions);
  if (!v) {
    throw sdk::Error(RAVE_STATUS_DEGENERATE,
                     "none: the detection directions do not span the velocity space");
  }
  result.velocity = *v;
  double sum = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    result.inlier_mask[i] = 1;
    const double e = p.residual(i, *v);
    sum += e * e;
  }
  result.score = sum;
  result.termination = RAVE_TERMINATION_ALL_INLIERS;
}

}  // namespace rave::plugins::none
