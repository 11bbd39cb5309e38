#include "answers.hpp"

#include <cstring>

#include "rave/plugins/validate.hpp"

namespace rave::conformance {

namespace {

template <class T>
bool same_bytes(const T& a, const T& b) {
  return std::memcmp(&a, &b, sizeof(T)) == 0;
}

bool same_stats(const rave_rejector_stats& a, const rave_rejector_stats& b) {
  return a.iterations == b.iterations && a.inliers == b.inliers &&
         a.degenerate_samples == b.degenerate_samples && a.termination == b.termination &&
         a.prior_used == b.prior_used && same_bytes(a.score, b.score);
}

bool same_stats(const rave_solver_stats& a, const rave_solver_stats& b) {
  return a.iterations == b.iterations && a.termination == b.termination &&
         same_bytes(a.final_cost, b.final_cost);
}

}  // namespace

bool Answer::same_bits(const Answer& o) const {
  if (status() != o.status() || kind != o.kind) return false;
  if (is_rejector()) {
    return same_bytes(rejection.velocity, o.rejection.velocity) &&
           rejection.mask == o.rejection.mask && same_stats(rejection.stats, o.rejection.stats);
  }
  return same_bytes(solution.velocity, o.solution.velocity) &&
         same_bytes(solution.covariance, o.solution.covariance) &&
         same_stats(solution.stats, o.solution.stats);
}

Answer call(PluginInstance& instance, const Problem& p, std::optional<uint32_t> mask_capacity,
            int dimensions) {
  Answer answer;
  answer.kind = instance.kind();
  const int dims = dimensions != 0 ? dimensions : p.dimensions;
  if (answer.is_rejector()) {
    RejectRequest request;
    request.scan = &p.scan;
    request.dimensions = dims;
    request.seed = p.seed;
    request.mask_capacity = mask_capacity;
    instance.reject(request, answer.rejection);
  } else {
    SolveRequest request;
    request.scan = &p.scan;
    request.dimensions = dims;
    request.inlier_mask = p.solver_mask;
    instance.solve(request, answer.solution);
  }
  return answer;
}

Answer call(PluginInstance& instance, const Problem& p, const CallExtras& extras) {
  Answer answer;
  answer.kind = instance.kind();
  LinearModelView view;
  if (extras.model != nullptr) view = extras.model->view();
  const LinearModelView* model = extras.model != nullptr ? &view : nullptr;
  if (answer.is_rejector()) {
    RejectRequest request;
    request.scan = &p.scan;
    request.dimensions = p.dimensions;
    request.seed = p.seed;
    request.model = model;
    request.row_scale = extras.row_scale;
    request.max_hypotheses = extras.max_hypotheses;
    request.hypothesis_masks = extras.max_hypotheses > 0;
    instance.reject(request, answer.rejection);
  } else {
    SolveRequest request;
    request.scan = &p.scan;
    request.dimensions = p.dimensions;
    request.inlier_mask = p.solver_mask;
    request.model = model;
    request.row_scale = extras.row_scale;
    if (model != nullptr) request.initial_solution = Solution::Zero(model->unknowns);
    instance.solve(request, answer.solution);
  }
  return answer;
}

Solution estimate(const Answer& answer, const Problem& problem, bool model) {
  if (model) return answer.is_rejector() ? answer.rejection.solution : answer.solution.solution;
  return answer.velocity().head(problem.dimensions);
}

std::string output_problem(const Answer& answer, int dimensions) {
  return answer.is_rejector() ? validate_rejector_output(answer.rejection, dimensions)
                              : validate_solver_output(answer.solution, dimensions);
}

}  // namespace rave::conformance
