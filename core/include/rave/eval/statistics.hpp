// rave/eval/statistics.hpp - how sure an experiment's table is: intervals and paired tests.
//
// Used by rave/experiment/reports.hpp for experiments with seeds, sweeps or a baseline; the
// method is documented in docs/experiments.md.
//
//   - mean_interval: the mean of a few repetitions (an RMSE per seed) with the Student-t 95 %
//     interval, mean +- t(0.975, n-1) s / sqrt(n) (s the sample standard deviation).
//   - moving_block_bootstrap: the percentile interval of a statistic of a time series of scans,
//     resampled in overlapping blocks of consecutive scans (Kuensch 1989, "The jackknife and the
//     bootstrap for general stationary observations", Ann. Statist. 17(3)), so that errors that
//     are correlated from one scan to the next are not taken for independent ones. Deterministic:
//     the resamples come from a fixed seed through rave's own SplitMix64.
//   - wilcoxon_signed_rank: the paired two-sided test on per-scan differences, with the normal
//     approximation, ties given their mean rank and the variance corrected for them, and zero
//     differences dropped (Wilcoxon 1945; the tie correction as in Lehmann, "Nonparametrics",
//     1975, eq. 3.13).
//   - scan_error_norms: the per-scan error norm |v_est - v_true| that these statistics work on,
//     with the same rule as rave/eval.hpp's evaluate() for which scans are scored.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <span>
#include <vector>

#include "rave/eval.hpp"

namespace rave {

// The q-quantile of Student's t distribution with `dof` > 0 degrees of freedom (Boost.Math).
double student_t_quantile(double q, double dof);
// The standard normal distribution function Phi(x).
double normal_cdf(double x);
// The element at index n / 2 of `values` in order (the upper of the two middle ones for an even
// count), by a partial sort that reorders `values`; NaN when empty. Robust estimates over
// detections or scans take it as their median (no interpolation: it is one of the values).
double upper_median(std::span<double> values);

struct MeanInterval {
  std::size_t n = 0;
  double mean = NAN;
  // The interval is mean +- half_width: 0 for one value (a deterministic run, shown as such),
  // NaN without values.
  double half_width = NAN;
  double low() const { return mean - half_width; }
  double high() const { return mean + half_width; }
};

// The mean of the finite values and their two-sided `confidence` t-interval; non-finite values
// (a seed that scored no scan) are left out.
MeanInterval mean_interval(std::span<const double> values, double confidence = 0.95);

struct BootstrapOptions {
  std::size_t resamples = 2000;
  std::size_t block_length = 0;  // 0: ceil(sqrt(n)) scans
  uint64_t seed = 1;
  double confidence = 0.95;
};

struct BootstrapInterval {
  double low = NAN, high = NAN;
  std::size_t block_length = 0;
};

// ceil(sqrt(n)), at least 1: the block length used when BootstrapOptions::block_length is 0.
std::size_t default_block_length(std::size_t n);

// One resample of a series of n scans: the indices of the scans drawn, n of them, in blocks.
using ResampledStatistic = std::function<double(std::span<const std::size_t> indices)>;

// The percentile interval of `statistic` over moving-block resamples of n scans: each resample
// is ceil(n / L) blocks of L consecutive indices whose starts are uniform in [0, n - L], cut to
// n indices. Resamples whose statistic is not finite are left out; NaN when n == 0.
BootstrapInterval moving_block_bootstrap(std::size_t n, const ResampledStatistic& statistic,
                                         const BootstrapOptions& options = {});

struct WilcoxonResult {
  std::size_t n = 0;     // non-zero differences
  double w_plus = NAN;   // sum of the ranks of the positive differences
  double z = NAN;        // (w_plus - n(n+1)/4) / sigma, sigma with the tie correction
  double p_value = NAN;  // two-sided, normal approximation; NaN when n == 0 or sigma == 0
};

// Wilcoxon's signed-rank test of "the differences are symmetric about 0"; non-finite
// differences are left out with the zeros.
WilcoxonResult wilcoxon_signed_rank(std::span<const double> differences);

// Per estimate, in order: |v_est - v_true| for the scans evaluate() scores (emitted, the truth
// defined at the stamp), NaN for the others. The norm is over vx, vy and vz when some estimate
// is 3-D, over vx, vy otherwise, as in rave/eval/oracle.hpp.
std::vector<double> scan_error_norms(std::span<const EstimateForEval> estimates,
                                     std::span<const TruthSample> truth);

}  // namespace rave
