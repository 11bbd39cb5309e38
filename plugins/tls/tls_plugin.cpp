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
// With a linear model (ABI 1.1) the same on its rows: the null vector of [A, -b], (n+1) columns
// (for a rig the lever-arm columns are in metres, so "equal noise in every column" is then a
// choice of units, not a property of the data).
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <string>
#include <vector>

#include "rave/sdk/doppler.hpp"
#include "rave/sdk/losses.hpp"
#include "rave/sdk/model_robust.hpp"
#include "rave/sdk/plugin.hpp"
#include "rave/sdk/robust.hpp"

namespace {

using rave::sdk::ConfigReader;

struct TotalLeastSquaresOptions {
  rave::sdk::WeightMode weights = rave::sdk::WeightMode::none;
  double max_condition_number = 1e8;  // of H^T W H, as for ls
};

const rave::sdk::OptionTable<TotalLeastSquaresOptions> kTotalLeastSquaresOptions{{
    rave::sdk::closed_form_loss_option<TotalLeastSquaresOptions>(
        "tls", "Loss; total least squares exists for \"l2\" only, the one value accepted."),
    rave::sdk::weights_option(&TotalLeastSquaresOptions::weights,
                              "Per-detection weights: \"none\" (TLS) or \"snr\" (WTLS: rows "
                              "scaled by sqrt(SNR [dB] / its mean over the inliers))."),
    rave::sdk::max_condition_number_option(&TotalLeastSquaresOptions::max_condition_number),
}};

// The eigenvector of the smallest eigenvalue of A^T A, A = W^(1/2) [H, -doppler] with K - 1
// observable columns of H (K = dims + 1), padded to 4 entries with 0 (the Doppler component
// is entry K - 1). Throws DEGENERATE when no unique TLS solution exists: the smallest
// eigenvalue is not simple, or its vector has no Doppler component (Golub & Van Loan 1980,
// Thm. 4.1).
template <int K>
Eigen::Vector4d null_vector_of(const rave::sdk::DopplerProblem& p, const std::vector<double>& w) {
  Eigen::Matrix<double, K, K> gram = Eigen::Matrix<double, K, K>::Zero();
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (!(w[i] > 0.0)) continue;
    Eigen::Matrix<double, K, 1> row;
    row(0) = p.rx[i];
    row(1) = p.ry[i];
    if constexpr (K == 4) row(2) = p.rz[i];
    row(K - 1) = -p.doppler[i];
    gram.noalias() += w[i] * row * row.transpose();
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, K, K>> eigen(gram);
  // Ascending eigenvalues; sigma_i = sqrt(lambda_i), rounding can leave the smallest < 0.
  const double smallest = std::max(eigen.eigenvalues()(0), 0.0), next = eigen.eigenvalues()(1);
  const Eigen::Matrix<double, K, 1> v = eigen.eigenvectors().col(0);
  if (eigen.info() != Eigen::Success || !(next > smallest * (1.0 + 2e-12)) ||
      !(std::abs(v(K - 1)) > 1e-12 * v.norm())) {
    throw rave::sdk::Error(RAVE_STATUS_DEGENERATE,
                           "tls: the smallest singular value of [H, -doppler] is not simple or "
                           "its singular vector has no Doppler component: no unique TLS "
                           "solution");
  }
  Eigen::Vector4d out = Eigen::Vector4d::Zero();
  out.head<K - 1>() = v.template head<K - 1>();
  out(3) = v(K - 1);
  return out;
}

// The unknowns x of a linear model by TLS: the eigenvector of the smallest eigenvalue of
// A^T A, A = W^(1/2) [rows, -b] (n + 1 columns), as null_vector_of; DEGENERATE as there.
rave::sdk::Solution model_tls(const rave::sdk::DopplerProblem& p, const std::vector<double>& w) {
  using Gram = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, RAVE_MAX_UNKNOWNS + 1,
                             RAVE_MAX_UNKNOWNS + 1>;
  const int n = p.unknowns;
  Gram gram = Gram::Zero(n + 1, n + 1);
  Eigen::Matrix<double, Eigen::Dynamic, 1, 0, RAVE_MAX_UNKNOWNS + 1, 1> row(n + 1);
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (!(w[i] > 0.0)) continue;
    row.head(n) = p.row(i);
    row(n) = -p.doppler[i];
    gram.noalias() += w[i] * row * row.transpose();
  }
  Gram vectors;
  const auto values = rave::sdk::symmetric_eigenvalues(gram, &vectors);
  const double smallest = std::max(values(0), 0.0), next = values(1);
  const auto v = vectors.col(0);
  if (!(next > smallest * (1.0 + 2e-12)) || !(std::abs(v(n)) > 1e-12 * v.norm())) {
    throw rave::sdk::Error(RAVE_STATUS_DEGENERATE,
                           "tls: the smallest singular value of [A, -b] is not simple or its "
                           "singular vector has no measurement component: no unique TLS "
                           "solution");
  }
  return -v.head(n) / v(n);
}

class TotalLeastSquaresSolver final : public rave::sdk::Solver {
 public:
  static constexpr rave_capabilities capabilities = RAVE_CAPABILITY_LINEAR_MODEL;

  explicit TotalLeastSquaresSolver(ConfigReader& config)
      : options_(kTotalLeastSquaresOptions.read(config)) {}

  void solve(const rave::sdk::SolverCall& call, rave::sdk::SolverResult& result) override {
    const rave::sdk::DopplerProblem& p = call.problem;
    const int dims = call.dimensions;
    const std::vector<double> w = rave::sdk::detection_weights(call, options_.weights);
    const rave::sdk::LossSpec l2{rave::sdk::LossKind::l2};
    result.iterations = 0;
    result.termination = RAVE_TERMINATION_CLOSED_FORM;
    if (call.has_model()) {
      rave::sdk::require_observable_model(p, w, options_.max_condition_number);
      result.solution = model_tls(p, w);
      result.solution_covariance = rave::sdk::robust_covariance(p, w, l2, result.solution);
      result.final_cost = rave::sdk::robust_cost(p, w, l2, result.solution);
      return;
    }
    rave::sdk::require_observable(p, dims, w, options_.max_condition_number);

    // The right singular vectors of A = W^(1/2) [H, -doppler] are the eigenvectors of the
    // (dims+1) x (dims+1) matrix A^T A, accumulated in one pass: no n x (dims+1) copy and no
    // n-row SVD (whose O(n) allocations cost ~1 ms per 3000-detection scan). Forming A^T A
    // squares the singular values, so the null vector's error grows from eps * sigma_max /
    // (sigma_d-1 - sigma_d) to eps * sigma_max^2 / (sigma_d-1^2 - sigma_d^2): for unit
    // directions and speeds of tens of m/s about 1e-12 of the velocity, far below the noise.
    const Eigen::Vector4d null_vector =
        dims == 3 ? null_vector_of<4>(p, w) : null_vector_of<3>(p, w);
    Eigen::Vector3d v = Eigen::Vector3d::Zero();
    v.head(dims) = -null_vector.head(dims) / null_vector(3);

    result.velocity = v;
    result.covariance = rave::sdk::robust_covariance(p, dims, w, l2, v);
    result.final_cost = rave::sdk::robust_cost(p, w, l2, v);
  }

 private:
  TotalLeastSquaresOptions options_;
};

}  // namespace

RAVE_PLUGIN_LIBRARY(rave::sdk::describe_solver<TotalLeastSquaresSolver>(
    "tls", "1.0.0", "Closed-form (weighted) total least squares on the inliers",
    kTotalLeastSquaresOptions))
