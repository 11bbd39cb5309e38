// plugins/gnc/gnc.hpp - Graduated Non-Convexity outlier rejection for Doppler ego-velocity.
//
// Yang, Antonante, Tzoumas, Carlone, "Graduated Non-Convexity for Robust Spatial Perception:
// From Non-Minimal Solvers to Global Outlier Rejection", RA-L 5(2), 2020. Non-minimal and
// deterministic: alternate a weighted least-squares velocity (variable update) with the
// closed-form weights of a surrogate loss rho_mu (weight update, Black-Rangarajan duality),
// while mu moves the surrogate from convex to the target loss:
//  - TLS (truncated least squares, Prop. / eq. for GNC-TLS): mu_0 = cbar^2 / (2 e_max^2 - cbar^2),
//    mu <- 1.4 mu; w = 1 if e^2 <= mu/(mu+1) cbar^2, 0 if e^2 >= (mu+1)/mu cbar^2, else
//    cbar/|e| sqrt(mu(mu+1)) - mu;
//  - GM (Geman-McClure): mu_0 = 2 e_max^2 / cbar^2, mu <- max(1, mu / 1.4);
//    w = (mu cbar^2 / (e^2 + mu cbar^2))^2.
// e_max is the largest residual of the plain LS fit, e_i = doppler_i + r_i . v, and cbar the
// noise bound. It stops when the TLS weights are all binary, when the relative change of the
// weighted cost sum w e^2 falls below cost_tolerance (GM: only once mu has reached 1), or after
// max_iterations.
//
// Inliers: weight > 0.5. Result: the LS refit on the inliers (the rejector's "first estimate
// from the inliers"); stats.score: the surrogate cost sum_i rho_mu(e_i) at the last mu
// [m^2/s^2]; stats.iterations: weighted LS solves.
//
// Prior rescue (sdk::PriorOptions semantics): GNC has one answer per starting point, so when
// the answer from the LS start is farther than prior_max_deviation from the prior, GNC is run
// again from the prior (mu_0 from e_max = min(largest prior residual, 3 cbar)); that run is
// returned when it stays within prior_max_deviation and keeps at least prior_min_support of the
// first run's inliers.
#pragma once

#include <limits>

#include "rave/sdk/plugin.hpp"
#include "rave/sdk/sampling.hpp"

namespace rave::plugins::gnc {

enum class Surrogate { tls, gm };

struct GncOptions {
  Surrogate surrogate = Surrogate::tls;
  double noise_bound = 0.15;  // cbar [m/s]
  double mu_factor = 1.4;
  uint32_t max_iterations = 100;
  double cost_tolerance = 1e-6;  // relative
  sdk::PriorOptions prior;

  bool operator==(const GncOptions&) const = default;
};

// Throws std::invalid_argument naming the bad field by its config key.
void validate(const GncOptions& options);

// Every key of the plugin: its field in GncOptions (whose initializer is the default), type,
// range and help; read() ends with validate().
inline const sdk::OptionTable<GncOptions> kGncOptions{
    {
        sdk::choice("surrogate", &GncOptions::surrogate,
                    {{"tls", Surrogate::tls}, {"gm", Surrogate::gm}},
                    "Robust loss: \"tls\" (truncated least squares) or \"gm\" (Geman-McClure)."),
        sdk::option("noise_bound", &GncOptions::noise_bound, sdk::Range::greater_than(0.0),
                    "cbar: largest inlier residual |doppler + r.v| [m/s], > 0."),
        sdk::option("mu_factor", &GncOptions::mu_factor, sdk::Range::greater_than(1.0),
                    "Factor of the mu schedule per iteration, > 1."),
        sdk::option("max_iterations", &GncOptions::max_iterations, sdk::Range::between(1, 1e5),
                    "Most weighted least-squares iterations, in [1, 100000]."),
        sdk::option("cost_tolerance", &GncOptions::cost_tolerance, sdk::Range::greater_than(0.0),
                    "Stop when the relative change of the weighted cost is below this, > 0."),
        sdk::option("prior_max_deviation",
                    sdk::path(&GncOptions::prior, &sdk::PriorOptions::max_deviation),
                    sdk::Range::at_least(0.0),
                    "Prior rescue: largest distance [m/s] from the prior; 0 turns it off."),
        sdk::option("prior_min_support",
                    sdk::path(&GncOptions::prior, &sdk::PriorOptions::min_support),
                    sdk::Range::between(0.0, 1.0),
                    "Prior rescue: least inlier count as a fraction of the LS-started run's, in "
                    "[0, 1]."),
    },
    &validate};

// One GNC run from a starting estimate: a velocity (Model = Eigen::Vector3d) or, with a linear
// model (ABI 1.1), its n values (Model = sdk::Solution).
template <class Model>
struct GncRunOf {
  Model velocity;  // the last weighted LS solution
  std::vector<double> weights;
  uint32_t iterations = 0;
  uint32_t inliers = 0;  // weights > 0.5
  double surrogate_cost = 0.0;
  rave_termination termination = RAVE_TERMINATION_UNKNOWN;
};
using GncRun = GncRunOf<Eigen::Vector3d>;

// Throws sdk::Error(RAVE_STATUS_DEGENERATE) when a weighted LS system is singular before any
// answer exists. max_initial_residual caps e_max in mu_0 (a warm start is less convex).
GncRun run_gnc(const sdk::DopplerProblem& problem, const GncOptions& options,
               const Eigen::Vector3d& start,
               double max_initial_residual = std::numeric_limits<double>::infinity());
GncRunOf<sdk::Solution> run_gnc(
    const sdk::DopplerProblem& problem, const GncOptions& options, const sdk::Solution& start,
    double max_initial_residual = std::numeric_limits<double>::infinity());

class Gnc final : public sdk::OutlierRejector {
 public:
  static constexpr rave_capabilities capabilities = RAVE_CAPABILITY_LINEAR_MODEL;

  explicit Gnc(sdk::ConfigReader& config) : Gnc(kGncOptions.read(config)) {}
  explicit Gnc(const GncOptions& options);

  void reject(const sdk::RejectorCall& call, sdk::RejectorResult& result) override;

 private:
  template <class Model>
  void reject_as(const sdk::RejectorCall& call, const std::optional<Model>& prior,
                 sdk::RejectorResult& result) const;

  GncOptions options_;
};

}  // namespace rave::plugins::gnc
