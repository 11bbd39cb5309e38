// tls - closed-form total least squares on the inliers: both the unit directions r_i (azimuth
// and elevation noise) and the Doppler are taken as noisy. The Doppler model r_i . v = -d_i
// (Kellner et al., ITSC 2013, eq. 3) is written as [r_i, -d_i] [v; -1] = 0 and solved by the
// right singular vector of the smallest singular value of the data matrix A = [H, -doppler]
// restricted to the observable columns (Golub & Van Loan, "An analysis of the total least
// squares problem", SIAM J. Numer. Anal. 17(6), 1980, Thm. 4.1), as the paper's reference code
// does. With weights = "snr" every row is scaled by sqrt(w_i): the paper's weighted TLS (WTLS).
//
// final_cost is the common objective of every solver, sum w_i e_i^2 / 2 (L2 loss of
// losses.hpp) at the TLS velocity; TLS minimises the orthogonal distance instead, so its cost
// is never below that of `ls` with the same weights.
// Covariance: the first-order (Gauss-Newton) covariance sigma^2 (H^T W H)^-1 with sigma^2 from
// the residuals at the TLS solution (sdk::robust_covariance with the L2 loss). TLS and LS have
// the same first-order error when the direction noise is small against the Doppler noise.
#include <Eigen/SVD>
#include <string>
#include <vector>

#include "rave/sdk/doppler.hpp"
#include "rave/sdk/losses.hpp"
#include "rave/sdk/plugin.hpp"
#include "rave/sdk/robust.hpp"

namespace {

using rave::sdk::ConfigReader;

struct TotalLeastSquaresOptions {
  rave::sdk::WeightMode weights = rave::sdk::WeightMode::none;
  double max_condition_number = 1e8;  // of H^T W H, as for ls
};

TotalLeastSquaresOptions read_options(ConfigReader& config) {
  TotalLeastSquaresOptions o;
  static constexpr std::string_view kOnlyL2[] = {"l2"};
  try {
    config.get_string("loss", "l2", kOnlyL2);
  } catch (const rave::sdk::ConfigError& e) {
    throw rave::sdk::ConfigError(e.entry_index(),
                                 std::string(e.what()) +
                                     ": tls is a closed form of the L2 loss only; use the bfgs, "
                                     "ceres or nlopt solver for a robust loss");
  }
  o.weights = rave::sdk::read_weight_mode(config, o.weights);
  o.max_condition_number = config.get_double("max_condition_number", o.max_condition_number,
                                             rave::sdk::Range::at_least(1.0));
  return o;
}

class TotalLeastSquaresSolver final : public rave::sdk::Solver {
 public:
  explicit TotalLeastSquaresSolver(ConfigReader& config) : options_(read_options(config)) {}

  void solve(const rave::sdk::SolverCall& call, rave::sdk::SolverResult& result) override {
    const rave::sdk::DopplerProblem& p = call.problem;
    const int dims = call.dimensions;
    const std::vector<double> w = rave::sdk::detection_weights(call, options_.weights);
    rave::sdk::require_observable(p, dims, w, options_.max_condition_number);

    std::vector<std::size_t> rows;
    for (std::size_t i = 0; i < p.size(); ++i) {
      if (w[i] > 0.0) rows.push_back(i);
    }
    Eigen::MatrixXd a(static_cast<Eigen::Index>(rows.size()), dims + 1);
    for (Eigen::Index k = 0; k < a.rows(); ++k) {
      const std::size_t i = rows[static_cast<std::size_t>(k)];
      const double root_w = std::sqrt(w[i]);
      a(k, 0) = root_w * p.rx[i];
      a(k, 1) = root_w * p.ry[i];
      if (dims == 3) a(k, 2) = root_w * p.rz[i];
      a(k, dims) = root_w * -p.doppler[i];
    }
    const Eigen::JacobiSVD<Eigen::MatrixXd> svd(a, Eigen::ComputeThinV);
    const Eigen::VectorXd& sigma = svd.singularValues();
    const Eigen::VectorXd null_vector = svd.matrixV().col(dims);
    // The TLS solution exists and is unique when the smallest singular value is simple and the
    // last component of its singular vector is non-zero (Golub & Van Loan 1980, Thm. 4.1).
    if (!(sigma(dims - 1) > sigma(dims) * (1.0 + 1e-12)) ||
        !(std::abs(null_vector(dims)) > 1e-12 * null_vector.norm())) {
      throw rave::sdk::Error(RAVE_STATUS_DEGENERATE,
                             "tls: the smallest singular value of [H, -doppler] is not simple "
                             "or its singular vector has no Doppler component: no unique TLS "
                             "solution");
    }
    Eigen::Vector3d v = Eigen::Vector3d::Zero();
    v.head(dims) = -null_vector.head(dims) / null_vector(dims);

    const rave::sdk::LossSpec l2{rave::sdk::LossKind::l2};
    const rave::sdk::RobustObjective objective{p, w, l2, dims};
    result.velocity = v;
    result.covariance = rave::sdk::robust_covariance(p, dims, w, l2, v);
    result.final_cost = objective.value(v);
    result.iterations = 0;
    result.termination = RAVE_TERMINATION_CLOSED_FORM;
  }

 private:
  TotalLeastSquaresOptions options_;
};

inline constexpr rave_option_info kTotalLeastSquaresOptions[] = {
    rave::sdk::option(RAVE_VALUE_STRING, "loss", "\"l2\"",
                      "Loss; total least squares exists for \"l2\" only, the one value "
                      "accepted."),
    rave::sdk::option(RAVE_VALUE_STRING, "weights", "\"none\"",
                      "Per-detection weights: \"none\" (TLS) or \"snr\" (WTLS: rows scaled by "
                      "sqrt(SNR [dB] / its mean over the inliers))."),
    rave::sdk::option(RAVE_VALUE_DOUBLE, "max_condition_number", "1e8",
                      "Largest condition number of H^T W H accepted before the fit is refused "
                      "as degenerate; >= 1."),
};

}  // namespace

RAVE_PLUGIN_LIBRARY(rave::sdk::describe_solver<TotalLeastSquaresSolver>(
    "tls", "1.0.0", "Closed-form (weighted) total least squares on the inliers",
    kTotalLeastSquaresOptions))
