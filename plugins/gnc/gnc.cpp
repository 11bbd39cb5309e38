#include "plugins/gnc/gnc.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace rave::plugins::gnc {

void validate(const GncOptions& o) {
  auto fail = [](const char* key, const std::string& what, double found) {
    throw std::invalid_argument(std::string("key '") + key + "': expected " + what + ", found " +
                                std::to_string(found));
  };
  if (!(o.noise_bound > 0.0) || std::isinf(o.noise_bound)) {
    fail("noise_bound", "a finite value > 0", o.noise_bound);
  }
  if (!(o.mu_factor > 1.0) || std::isinf(o.mu_factor))
    fail("mu_factor", "a value > 1", o.mu_factor);
  if (o.max_iterations < 1) fail("max_iterations", "at least 1", o.max_iterations);
  if (!(o.cost_tolerance > 0.0)) fail("cost_tolerance", "a value > 0", o.cost_tolerance);
  sdk::validate(o.prior);
}

namespace {

template <class Model>
std::optional<Model> weighted_ls(const sdk::DopplerProblem& p, std::span<const double> weights) {
  auto ne = sdk::make_normal_equations<Model>(p);
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (weights[i] > 0.0) ne.add(p, i, weights[i]);
  }
  return sdk::solve_normal_equations(ne, p);
}

// The surrogate's weight and value for squared residual e2 at mu (Yang et al. 2020).
struct Surrogates {
  Surrogate kind;
  double c2;  // cbar^2

  double weight(double e2, double mu) const {
    if (kind == Surrogate::gm) {
      const double d = mu * c2 / (e2 + mu * c2);
      return d * d;
    }
    if (e2 <= mu / (mu + 1.0) * c2) return 1.0;
    if (e2 >= (mu + 1.0) / mu * c2) return 0.0;
    return std::sqrt(c2 / e2) * std::sqrt(mu * (mu + 1.0)) - mu;
  }

  double value(double e2, double mu) const {
    if (kind == Surrogate::gm) return mu * c2 * e2 / (mu * c2 + e2);
    if (e2 <= mu / (mu + 1.0) * c2) return e2;
    if (e2 >= (mu + 1.0) / mu * c2) return c2;
    return 2.0 * std::sqrt(c2 * e2) * std::sqrt(mu * (mu + 1.0)) - mu * (c2 + e2);
  }
};

template <class Model>
GncRunOf<Model> run_gnc_from(const sdk::DopplerProblem& p, const GncOptions& o, const Model& start,
                             double max_initial_residual) {
  const std::size_t n = p.size();
  const Surrogates rho{o.surrogate, o.noise_bound * o.noise_bound};
  GncRunOf<Model> run;
  run.velocity = start;
  run.weights.assign(n, 1.0);
  std::vector<double> e2(n);
  double e2_max = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double e = p.residual(i, start);
    e2[i] = e * e;
    e2_max = std::max(e2_max, e2[i]);
  }
  auto finish = [&](double mu, rave_termination why) {
    run.termination = why;
    run.surrogate_cost = 0.0;
    run.inliers = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const double e = p.residual(i, run.velocity);
      run.surrogate_cost += rho.value(e * e, mu);
      run.inliers += run.weights[i] > 0.5;
    }
    return run;
  };
  if (o.surrogate == Surrogate::tls && e2_max <= rho.c2) {
    // Every residual of the start is already inside the bound: TLS is plain LS there.
    return finish(1e12, RAVE_TERMINATION_CONVERGED);
  }
  e2_max = std::min(e2_max, max_initial_residual * max_initial_residual);
  double mu = o.surrogate == Surrogate::tls ? rho.c2 / (2.0 * e2_max - rho.c2)
                                            : std::max(1.0, 2.0 * e2_max / rho.c2);
  double previous_cost = std::numeric_limits<double>::infinity();
  for (uint32_t it = 0; it < o.max_iterations; ++it) {
    bool binary = true;
    double cost = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      const double w = rho.weight(e2[i], mu);
      run.weights[i] = w;
      binary = binary && (w == 0.0 || w == 1.0);
      cost += w * e2[i];
    }
    const std::optional<Model> v = weighted_ls<Model>(p, run.weights);
    if (!v) {
      // The weights left too few or degenerate detections; keep the last good velocity.
      if (it == 0) {
        throw sdk::Error(RAVE_STATUS_DEGENERATE, "gnc: the weighted normal equations are singular");
      }
      return finish(mu, RAVE_TERMINATION_NO_PROGRESS);
    }
    run.velocity = *v;
    ++run.iterations;
    for (std::size_t i = 0; i < n; ++i) {
      const double e = p.residual(i, run.velocity);
      e2[i] = e * e;
    }
    const bool settled = o.surrogate == Surrogate::tls || mu <= 1.0;
    const bool small_change =
        std::isfinite(previous_cost) &&
        std::abs(cost - previous_cost) <= o.cost_tolerance * std::max(previous_cost, 1e-300);
    if ((o.surrogate == Surrogate::tls && binary) || (settled && small_change)) {
      return finish(mu, RAVE_TERMINATION_CONVERGED);
    }
    previous_cost = cost;
    mu = o.surrogate == Surrogate::tls ? mu * o.mu_factor : std::max(1.0, mu / o.mu_factor);
  }
  return finish(mu, RAVE_TERMINATION_MAX_ITERATIONS);
}

}  // namespace

GncRun run_gnc(const sdk::DopplerProblem& p, const GncOptions& o, const Eigen::Vector3d& start,
               double max_initial_residual) {
  return run_gnc_from(p, o, start, max_initial_residual);
}

GncRunOf<sdk::Solution> run_gnc(const sdk::DopplerProblem& p, const GncOptions& o,
                                const sdk::Solution& start, double max_initial_residual) {
  return run_gnc_from(p, o, start, max_initial_residual);
}

Gnc::Gnc(const GncOptions& options) : options_(options) { validate(options_); }

void Gnc::reject(const sdk::RejectorCall& call, sdk::RejectorResult& result) {
  sdk::require_detections("gnc", call, static_cast<std::size_t>(call.unknowns()),
                          "least-squares start");
  if (call.has_model()) {
    reject_as<sdk::Solution>(call, call.prior_solution, result);
  } else {
    reject_as<Eigen::Vector3d>(call, call.prior, result);
  }
}

// The velocity (Model = Eigen::Vector3d) or a linear model's n values (sdk::Solution): one
// procedure, each with its own normal equations and distance.
template <class Model>
void Gnc::reject_as(const sdk::RejectorCall& call, const std::optional<Model>& prior,
                    sdk::RejectorResult& result) const {
  const sdk::DopplerProblem& p = call.problem;
  const std::vector<double> ones(p.size(), 1.0);
  const std::optional<Model> ls = weighted_ls<Model>(p, ones);
  if (!ls) {
    throw sdk::Error(RAVE_STATUS_DEGENERATE,
                     "gnc: the detection directions do not span the velocity space");
  }
  GncRunOf<Model> run = run_gnc(p, options_, *ls);
  uint32_t iterations = run.iterations;
  auto distance = [&p](const Model& a, const Model& b) { return sdk::estimate_distance(a, b, p); };
  if (options_.prior.enabled() && prior &&
      distance(run.velocity, *prior) > options_.prior.max_deviation) {
    // Started from the prior, residuals beyond 3 cbar already count as outliers (mu_0 from
    // e_max = 3 cbar): from the fully convex start GNC would forget the prior after one step.
    GncRunOf<Model> from_prior = run_gnc(p, options_, *prior, 3.0 * options_.noise_bound);
    iterations += from_prior.iterations;
    if (distance(from_prior.velocity, *prior) <= options_.prior.max_deviation &&
        from_prior.inliers >= options_.prior.min_support * run.inliers) {
      run = std::move(from_prior);
      result.prior_used = true;
    }
  }
  auto ne = sdk::make_normal_equations<Model>(p);
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (run.weights[i] > 0.5) {
      result.inlier_mask[i] = 1;
      ne.add(p, i);
    }
  }
  // With too few or degenerate inliers the weighted solution is the best answer there is.
  result.set_estimate(sdk::solve_normal_equations(ne, p).value_or(run.velocity));
  result.iterations = iterations;
  result.termination = run.termination;
  result.score = run.surrogate_cost;
}

}  // namespace rave::plugins::gnc
