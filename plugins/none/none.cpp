#include "plugins/none/none.hpp"

#include <string>

namespace rave::plugins::none {

namespace {

// Least squares on every detection for the call's estimate type (the velocity, or a linear
// model's n values): the same code for both, each with its own normal equations.
template <class Model>
void fit_all(const sdk::DopplerProblem& p, sdk::RejectorResult& result) {
  auto ne = sdk::make_normal_equations<Model>(p);
  for (std::size_t i = 0; i < p.size(); ++i) ne.add(p, i);
  const std::optional<Model> v = sdk::solve_normal_equations(ne, p);
  if (!v) {
    throw sdk::Error(RAVE_STATUS_DEGENERATE,
                     "none: the detection directions do not span the velocity space");
  }
  result.set_estimate(*v);
  double sum = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    result.inlier_mask[i] = 1;
    const double e = p.residual(i, *v);
    sum += e * e;
  }
  result.score = sum;
  result.termination = RAVE_TERMINATION_ALL_INLIERS;
}

}  // namespace

void NoRejection::reject(const sdk::RejectorCall& call, sdk::RejectorResult& result) {
  sdk::require_detections("none", call, static_cast<std::size_t>(call.unknowns()),
                          "least-squares fit");
  if (call.has_model()) {
    fit_all<sdk::Solution>(call.problem, result);
  } else {
    fit_all<Eigen::Vector3d>(call.problem, result);
  }
}

}  // namespace rave::plugins::none
