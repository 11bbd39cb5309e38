// rave/sdk/doppler.hpp - the Doppler measurement model shared by every estimator.
//
// A static detection at p seen from a radar moving with v has doppler = -(p/|p|) . v
// (Kellner et al., "Instantaneous ego-motion estimation using Doppler radar", ITSC 2013, eq. 3).
// Writing r = p/|p|, each detection gives one linear equation r . v = -doppler, so
//  - a minimal sample is `dimensions` detections (a 2x2 or 3x3 linear system),
//  - least squares is the normal equations (H^T W H) v = H^T W (-doppler),
//  - the residual of a detection under v is e = doppler + r . v.
// In 2-D only (vx, vy) is observable; the direction keeps its 3-D normalisation (exact when the
// true vz is 0) and its z component is stored as 0.
#pragma once

#include <Eigen/Dense>
#include <cmath>
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "rave/plugin.h"

// `#pragma omp simd` on the SDK's hot loops, where the plugin's flags (rave_plugin_properties in
// cmake/RavePluginProperties.cmake: -fopenmp-simd -DRAVE_SDK_SIMD=1) turn it on. A host or a test
// that includes the SDK without those flags compiles the same loops without the pragma (and
// without an unknown-pragma warning).
#if defined(RAVE_SDK_SIMD) && RAVE_SDK_SIMD
#define RAVE_SDK_PRAGMA(...) _Pragma(#__VA_ARGS__)
#define RAVE_SDK_OMP_SIMD(...) RAVE_SDK_PRAGMA(omp simd __VA_ARGS__)
#else
#define RAVE_SDK_OMP_SIMD(...)
#endif

namespace rave::sdk {

// Unit directions and Doppler of a scan, precomputed once per call (struct-of-arrays so that
// scoring a hypothesis is a tight loop).
struct DopplerProblem {
  int dimensions = 3;
  std::vector<double> rx, ry, rz, doppler;
  std::vector<double> snr;  // empty when the detections carry no SNR

  std::size_t size() const { return doppler.size(); }

  Eigen::Vector3d direction(std::size_t i) const { return {rx[i], ry[i], rz[i]}; }

  // e_i = doppler_i + r_i . v. In 2-D rz is stored as 0 (see fill_problem), so z drops out
  // without a branch and scoring loops over residuals vectorise.
  double residual(std::size_t i, const Eigen::Vector3d& v) const {
    return doppler[i] + rx[i] * v.x() + ry[i] * v.y() + rz[i] * v.z();
  }

  // Number of detections with |e_i| < threshold: the inner loop of RANSAC scoring (hypotheses x
  // detections per scan). A caller that only needs counts above `must_exceed` (the support of
  // the best hypothesis so far) gets, as soon as the detections left cannot lift the count above
  // it, the partial count instead (<= must_exceed): most hypotheses of a dirty scan are dropped
  // after a third of the scan. The exact count is returned whenever it exceeds must_exceed.
  uint32_t count_within(const Eigen::Vector3d& v, double threshold, uint32_t must_exceed = 0) const;
};

namespace detail {

// The body of DopplerProblem::count_within, compiled twice (baseline x86-64 and AVX2, chosen at
// run time): blocks of 64 detections, each a SIMD reduction, with the early-exit test between
// blocks. The count is kept in doubles because GCC will not vectorise an integer count of
// double comparisons (plugins compile with -fopenmp-simd). Each block is summed as two
// halves in independent chains (one chain is bound by the latency of its adds), addressed
// through two base pointers: an index expression such as `begin + half + i` makes GCC emit
// gathers for AVX2, which are several times slower than the contiguous loads. Both versions do
// the same IEEE operations per detection (no FMA), so they return the same count.
struct CountWithin {
  const double *d, *x, *y, *z;
  std::size_t n;
  double vx, vy, vz, threshold;

  // Detections [begin, begin + half) and [begin + half, begin + 2 half).
  [[gnu::always_inline]] inline double count_halves(std::size_t begin, std::size_t half) const {
    const double *d0 = d + begin, *x0 = x + begin, *y0 = y + begin, *z0 = z + begin;
    const double *d1 = d0 + half, *x1 = x0 + half, *y1 = y0 + half, *z1 = z0 + half;
    const double ax = vx, ay = vy, az = vz, t = threshold;
    double low = 0.0, high = 0.0;
    RAVE_SDK_OMP_SIMD(reduction(+ : low, high))
    for (std::size_t i = 0; i < half; ++i) {
      low += std::abs(d0[i] + x0[i] * ax + y0[i] * ay + z0[i] * az) < t ? 1.0 : 0.0;
      high += std::abs(d1[i] + x1[i] * ax + y1[i] * ay + z1[i] * az) < t ? 1.0 : 0.0;
    }
    return low + high;
  }

  [[gnu::always_inline]] inline uint32_t run(uint32_t must_exceed) const {
    constexpr std::size_t kBlock = 64;
    double count = 0.0;
    std::size_t begin = 0;
    for (; begin + kBlock <= n; begin += kBlock) {
      count += count_halves(begin, kBlock / 2);
      if (count + static_cast<double>(n - begin - kBlock) <= must_exceed) {
        return static_cast<uint32_t>(count);
      }
    }
    const std::size_t rest = n - begin;
    count += count_halves(begin, rest / 2);
    if (rest % 2 != 0) {
      const std::size_t i = n - 1;
      count += std::abs(d[i] + x[i] * vx + y[i] * vy + z[i] * vz) < threshold ? 1.0 : 0.0;
    }
    return static_cast<uint32_t>(count);
  }
};

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
[[gnu::target("avx2")]] inline uint32_t count_within_avx2(const CountWithin& c,
                                                          uint32_t must_exceed) {
  return c.run(must_exceed);
}
inline bool cpu_has_avx2() {
  static const bool has = [] {
    __builtin_cpu_init();  // needed before the first query from a dlopen()ed library
    return __builtin_cpu_supports("avx2") != 0;
  }();
  return has;
}
#endif

}  // namespace detail

inline uint32_t DopplerProblem::count_within(const Eigen::Vector3d& v, double threshold,
                                             uint32_t must_exceed) const {
  const detail::CountWithin c{doppler.data(), rx.data(), ry.data(), rz.data(), size(),
                              v.x(),          v.y(),     v.z(),     threshold};
#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
  if (detail::cpu_has_avx2()) return detail::count_within_avx2(c, must_exceed);
#endif
  return c.run(must_exceed);
}

// Builds the problem into `p`, reusing its storage (the SDK keeps one per plugin instance, so a
// scan costs no allocation once the largest scan has been seen); the caller (the SDK boundary)
// has already checked that every value is finite and no detection sits at the origin.
inline void fill_problem(DopplerProblem& p, const rave_detections& d, int dimensions) {
  p.dimensions = dimensions;
  const std::size_t n = d.count;
  p.rx.resize(n);
  p.ry.resize(n);
  p.rz.resize(n);
  p.doppler.assign(d.doppler, d.doppler + n);
  // Local pointers (the caller's arrays never overlap the problem's own) so that the loop
  // vectorises; 2-D: z is not observable, a zero rz removes it from every residual and normal
  // matrix, but |p| still includes z, as the range does.
  const double* __restrict x = d.x, * __restrict y = d.y, * __restrict z = d.z;
  double* __restrict rx = p.rx.data(), * __restrict ry = p.ry.data(), * __restrict rz = p.rz.data();
  RAVE_SDK_OMP_SIMD()
  for (std::size_t i = 0; i < n; ++i) {
    const double inv = 1.0 / std::sqrt(x[i] * x[i] + y[i] * y[i] + z[i] * z[i]);
    rx[i] = x[i] * inv;
    ry[i] = y[i] * inv;
    rz[i] = z[i] * inv;
  }
  if (dimensions != 3) std::fill(p.rz.begin(), p.rz.end(), 0.0);
  if (d.snr != nullptr) {
    p.snr.assign(d.snr, d.snr + n);
  } else {
    p.snr.clear();
  }
}

inline DopplerProblem make_problem(const rave_detections& d, int dimensions) {
  DopplerProblem p;
  fill_problem(p, d, dimensions);
  return p;
}

// Velocity from exactly `dimensions` detections, or nullopt when their directions are
// degenerate: |det| of the unit-direction matrix below `min_abs_determinant` (the volume, or
// area in 2-D, spanned by the directions; collinear or coplanar samples give ~0).
inline std::optional<Eigen::Vector3d> solve_minimal(const DopplerProblem& p,
                                                    std::span<const uint32_t> sample,
                                                    double min_abs_determinant = 1e-3) {
  if (p.dimensions == 2) {
    const uint32_t a = sample[0], b = sample[1];
    const double det = p.rx[a] * p.ry[b] - p.ry[a] * p.rx[b];
    if (!(std::abs(det) >= min_abs_determinant)) return std::nullopt;
    const double da = -p.doppler[a], db = -p.doppler[b];
    return Eigen::Vector3d((da * p.ry[b] - db * p.ry[a]) / det, (p.rx[a] * db - p.rx[b] * da) / det,
                           0.0);
  }
  Eigen::Matrix3d h;
  Eigen::Vector3d rhs;
  for (int k = 0; k < 3; ++k) {
    const uint32_t i = sample[static_cast<std::size_t>(k)];
    h.row(k) << p.rx[i], p.ry[i], p.rz[i];
    rhs(k) = -p.doppler[i];
  }
  const double det = h.determinant();
  if (!(std::abs(det) >= min_abs_determinant)) return std::nullopt;
  return Eigen::Vector3d(h.inverse() * rhs);
}

// Accumulates weighted normal equations of the first `dimensions` unknowns.
struct NormalEquations {
  Eigen::Matrix3d hth = Eigen::Matrix3d::Zero();
  Eigen::Vector3d htb = Eigen::Vector3d::Zero();
  double weight_sum = 0.0;
  std::size_t count = 0;

  void add(const DopplerProblem& p, std::size_t i, double weight = 1.0) {
    const Eigen::Vector3d r = p.direction(i);
    hth.noalias() += weight * r * r.transpose();
    htb.noalias() += weight * (-p.doppler[i]) * r;
    weight_sum += weight;
    ++count;
  }
};

// Smallest and largest eigenvalue of the leading dims x dims block of a symmetric matrix.
// Closed form (Eigen's computeDirect, a cubic in 3-D, a quadratic in 2-D) rather than the
// iterative SelfAdjointEigenSolver: no heap allocation (this runs in every refit), and it is
// what every translation unit that includes the SDK compiles, so it must compile fast (the
// iterative solver added ~6 s to each). Its absolute error is a few eps times the largest
// eigenvalue, far inside the condition-number limits it is compared with (1e4 to 1e12).
struct EigenvalueRange {
  double min = 0.0, max = 0.0;
};

inline EigenvalueRange eigenvalue_range(const Eigen::Matrix3d& m, int dims) {
  if (dims == 2) {
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig;
    eig.computeDirect(m.topLeftCorner<2, 2>(), Eigen::EigenvaluesOnly);
    return {eig.eigenvalues().minCoeff(), eig.eigenvalues().maxCoeff()};
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig;
  eig.computeDirect(m, Eigen::EigenvaluesOnly);
  return {eig.eigenvalues().minCoeff(), eig.eigenvalues().maxCoeff()};
}

// 2-norm condition number of the observable block of H^T W H (infinite when singular).
inline double condition_number(const NormalEquations& ne, int dims) {
  const EigenvalueRange range = eigenvalue_range(ne.hth, dims);
  if (!(range.min > 0.0)) return INFINITY;
  return range.max / range.min;
}

// x with A x = b over the leading dims x dims block (x.z() = 0 in 2-D) for a symmetric positive
// definite A, by Cholesky A = L L^T written out: Eigen's LLT/LDLT cost ~2 s of compile time in
// every translation unit of the SDK, for a 3x3 system.
inline Eigen::Vector3d solve_positive_definite(const Eigen::Matrix3d& a, const Eigen::Vector3d& b,
                                               int dims) {
  Eigen::Matrix3d l = Eigen::Matrix3d::Zero();
  for (int j = 0; j < dims; ++j) {
    double diagonal = a(j, j);
    for (int k = 0; k < j; ++k) diagonal -= l(j, k) * l(j, k);
    l(j, j) = std::sqrt(diagonal);
    for (int i = j + 1; i < dims; ++i) {
      double sum = a(i, j);
      for (int k = 0; k < j; ++k) sum -= l(i, k) * l(j, k);
      l(i, j) = sum / l(j, j);
    }
  }
  Eigen::Vector3d y = Eigen::Vector3d::Zero(), x = Eigen::Vector3d::Zero();
  for (int i = 0; i < dims; ++i) {  // L y = b
    double sum = b(i);
    for (int k = 0; k < i; ++k) sum -= l(i, k) * y(k);
    y(i) = sum / l(i, i);
  }
  for (int i = dims - 1; i >= 0; --i) {  // L^T x = y
    double sum = y(i);
    for (int k = i + 1; k < dims; ++k) sum -= l(k, i) * x(k);
    x(i) = sum / l(i, i);
  }
  return x;
}

// Solves the normal equations for the observable unknowns; vz = 0 in 2-D. nullopt when the
// system is singular or its condition number exceeds `max_condition_number`.
inline std::optional<Eigen::Vector3d> solve_normal_equations(const NormalEquations& ne, int dims,
                                                             double max_condition_number = 1e8) {
  if (ne.count < static_cast<std::size_t>(dims)) return std::nullopt;
  if (!(condition_number(ne, dims) <= max_condition_number)) return std::nullopt;
  return solve_positive_definite(ne.hth, ne.htb, dims);
}

// The inverse of the leading dims x dims block of m (the observable velocity components), NaN
// in the rows and columns of z in 2-D: the shape of every covariance a solver reports.
inline Eigen::Matrix3d observable_inverse(const Eigen::Matrix3d& m, int dims) {
  if (dims == 3) return m.inverse();
  Eigen::Matrix3d inverse = Eigen::Matrix3d::Constant(NAN);
  inverse.topLeftCorner<2, 2>() = m.topLeftCorner<2, 2>().inverse();
  return inverse;
}

// Distance between two velocities over the observable components (written out: a dynamic-size
// head() here trips a false -Warray-bounds in GCC 12).
inline double velocity_distance(const Eigen::Vector3d& a, const Eigen::Vector3d& b, int dims) {
  const Eigen::Vector3d d = a - b;
  const double z = dims == 3 ? d.z() : 0.0;
  return std::sqrt(d.x() * d.x() + d.y() * d.y() + z * z);
}

// Covariance of a (weighted) least-squares velocity: sigma^2 (H^T W H)^-1 over the observable
// block, NaN in the rows and columns of z in 2-D. sigma^2 = sum w e^2 / (n - dims), the usual
// unbiased residual variance; with n == dims there is no redundancy and the covariance is NaN.
inline Eigen::Matrix3d least_squares_covariance(const NormalEquations& ne, int dims,
                                                double weighted_squared_residual_sum) {
  Eigen::Matrix3d cov = Eigen::Matrix3d::Constant(NAN);
  const double dof = static_cast<double>(ne.count) - dims;
  if (dof <= 0) return cov;
  const double sigma2 = weighted_squared_residual_sum / dof;
  return sigma2 * observable_inverse(ne.hth, dims);
}

}  // namespace rave::sdk
