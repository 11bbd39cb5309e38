// Intervals and paired tests of an experiment's tables (rave/eval/statistics.hpp).
#include "rave/eval/statistics.hpp"

#include <algorithm>
#include <boost/math/distributions/students_t.hpp>
#include <numeric>

#include "rave/experiment/run_sequence.hpp"  // quantile()
#include "rave/sdk/random.hpp"

namespace rave {

double upper_median(std::span<double> values) {
  if (values.empty()) return NAN;
  const auto middle = values.begin() + static_cast<std::ptrdiff_t>(values.size() / 2);
  std::nth_element(values.begin(), middle, values.end());
  return *middle;
}

double student_t_quantile(double q, double dof) {
  return boost::math::quantile(boost::math::students_t_distribution<double>(dof), q);
}

double normal_cdf(double x) { return 0.5 * std::erfc(-x / std::sqrt(2.0)); }

MeanInterval mean_interval(std::span<const double> values, double confidence) {
  std::vector<double> finite;
  for (double v : values) {
    if (std::isfinite(v)) finite.push_back(v);
  }
  MeanInterval m;
  m.n = finite.size();
  if (m.n == 0) return m;
  const double n = static_cast<double>(m.n);
  m.mean = std::accumulate(finite.begin(), finite.end(), 0.0) / n;
  if (m.n == 1) {
    m.half_width = 0.0;
    return m;
  }
  double squares = 0.0;
  for (double v : finite) squares += (v - m.mean) * (v - m.mean);
  const double sd = std::sqrt(squares / (n - 1.0));
  m.half_width = student_t_quantile(0.5 + confidence / 2.0, n - 1.0) * sd / std::sqrt(n);
  return m;
}

std::size_t default_block_length(std::size_t n) {
  return std::max<std::size_t>(1, static_cast<std::size_t>(std::ceil(std::sqrt(double(n)))));
}

BootstrapInterval moving_block_bootstrap(std::size_t n, const ResampledStatistic& statistic,
                                         const BootstrapOptions& options) {
  BootstrapInterval out;
  if (n == 0) return out;
  const std::size_t length =
      std::min(n, options.block_length > 0 ? options.block_length : default_block_length(n));
  out.block_length = length;
  const uint64_t starts = n - length + 1;
  sdk::SplitMix64 rng(options.seed);
  std::vector<std::size_t> indices(n);
  std::vector<double> values;
  values.reserve(options.resamples);
  for (std::size_t b = 0; b < options.resamples; ++b) {
    for (std::size_t at = 0; at < n;) {
      const std::size_t start = static_cast<std::size_t>(rng.next() % starts);
      for (std::size_t k = 0; k < length && at < n; ++k) indices[at++] = start + k;
    }
    const double v = statistic(indices);
    if (std::isfinite(v)) values.push_back(v);
  }
  if (values.empty()) return out;
  const double tail = (1.0 - options.confidence) / 2.0;
  out.low = quantile(values, tail);
  out.high = quantile(values, 1.0 - tail);
  return out;
}

WilcoxonResult wilcoxon_signed_rank(std::span<const double> differences) {
  std::vector<double> d;
  for (double v : differences) {
    if (std::isfinite(v) && v != 0.0) d.push_back(v);
  }
  WilcoxonResult w;
  w.n = d.size();
  if (w.n == 0) return w;
  std::sort(d.begin(), d.end(), [](double a, double b) { return std::abs(a) < std::abs(b); });
  double w_plus = 0.0, tie_term = 0.0;
  for (std::size_t i = 0; i < d.size();) {
    std::size_t j = i;
    while (j < d.size() && std::abs(d[j]) == std::abs(d[i])) ++j;
    const double tied = static_cast<double>(j - i);
    const double mean_rank = (static_cast<double>(i + 1) + static_cast<double>(j)) / 2.0;
    for (std::size_t k = i; k < j; ++k) {
      if (d[k] > 0.0) w_plus += mean_rank;
    }
    tie_term += tied * tied * tied - tied;
    i = j;
  }
  const double n = static_cast<double>(w.n);
  const double variance = n * (n + 1.0) * (2.0 * n + 1.0) / 24.0 - tie_term / 48.0;
  w.w_plus = w_plus;
  if (!(variance > 0.0)) return w;
  w.z = (w_plus - n * (n + 1.0) / 4.0) / std::sqrt(variance);
  w.p_value = std::min(1.0, 2.0 * normal_cdf(-std::abs(w.z)));
  return w;
}

std::vector<double> scan_error_norms(std::span<const EstimateForEval> estimates,
                                     std::span<const TruthSample> truth) {
  std::vector<double> norms(estimates.size(), NAN);
  std::vector<Eigen::Vector3d> errors(estimates.size(), Eigen::Vector3d::Zero());
  bool any_3d = false;  // over the scored estimates, as evaluate() decides vz_observable
  for (std::size_t i = 0; i < estimates.size(); ++i) {
    if (!estimates[i].emitted()) continue;
    const auto t = interpolate_truth(truth, estimates[i].stamp);
    if (!t) continue;
    errors[i] = estimates[i].velocity - *t;
    norms[i] = 0.0;  // scored; the norm follows once the dimension is known
    any_3d = any_3d || estimates[i].vz_observable;
  }
  for (std::size_t i = 0; i < estimates.size(); ++i) {
    if (std::isnan(norms[i])) continue;
    norms[i] = any_3d ? errors[i].norm() : errors[i].head<2>().norm();
  }
  return norms;
}

}  // namespace rave
