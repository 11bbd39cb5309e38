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
//
// ABI 1.1 generalises the problem to a linear model (rave_linear_model): n unknowns x (1..6) and
// one row per detection, residual e_i = b_i + a_i . x. The single radar is the case n = dims,
// a_i = r_i, b_i = doppler_i; a rig of radars adds lever-arm columns for the body's rotation.
// The Doppler path above keeps its own 3-vector arithmetic (its results must not change by a
// bit); the model path (DopplerProblem::unknowns > 0) has its own n-dimensional functions below
// (solve_minimal, NormalEquations, solve_normal_equations, ... overloaded on `Solution`).
#pragma once

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <optional>
#include <span>
#include <type_traits>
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
// The unknowns of a linear model (n <= RAVE_MAX_UNKNOWNS values) and an n x n matrix of them:
// fixed capacity, so that the model path allocates nothing per hypothesis.
using Solution = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, RAVE_MAX_UNKNOWNS, 1>;
using SolutionMatrix =
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, RAVE_MAX_UNKNOWNS, RAVE_MAX_UNKNOWNS>;

struct DopplerProblem {
  int dimensions = 3;
  std::vector<double> rx, ry, rz, doppler;
  std::vector<double> snr;  // empty when the detections carry no SNR
  // ABI 1.1: with a linear model (fill_model_problem) `unknowns` is its n and `rows` its a_i
  // (size() x n, row-major); `doppler` then holds its measurements b_i, and rx, ry, rz still the
  // detections' directions. 0: no model, the Doppler model of the detections.
  int unknowns = 0;
  std::vector<double> rows;

  std::size_t size() const { return doppler.size(); }
  bool has_model() const { return unknowns > 0; }
  // The number of unknowns solved for: the model's n, else the velocity's dimensions.
  int columns() const { return has_model() ? unknowns : dimensions; }

  // a_i of the model (n values).
  Solution row(std::size_t i) const {
    return Eigen::Map<const Eigen::VectorXd>(rows.data() + i * static_cast<std::size_t>(unknowns),
                                             unknowns);
  }
  // e_i = b_i + a_i . x of the model.
  double residual(std::size_t i, const Solution& x) const {
    const double* a = rows.data() + i * static_cast<std::size_t>(unknowns);
    double e = doppler[i];
    for (int k = 0; k < unknowns; ++k) e += a[k] * x(k);
    return e;
  }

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
  // The indices i with |e_i| < threshold, ascending: the inlier set of a hypothesis, which
  // RANSAC's refits and mode search take many times per scan.
  std::vector<uint32_t> indices_within(const Eigen::Vector3d& v, double threshold) const;
  // The same test as a mask (`inside[i]` 1 or 0, resized to size()); returns the count. For
  // overlap tests between inlier sets, which need no indices.
  uint32_t mask_within(const Eigen::Vector3d& v, double threshold,
                       std::vector<uint8_t>& inside) const;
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

// The bodies of DopplerProblem::indices_within and mask_within, compiled twice like CountWithin
// and with the same IEEE operations per detection, so every version keeps the same detections as
// the scalar residual. Per block of 64, the test vectorises into flags formed as doubles (a byte
// store inside the compare loop makes GCC emit scalar inserts); the indices are then compacted
// branch-free (every index written, the end advanced only past inliers: the inlier pattern is
// random, a branch would mispredict about once per outlier), or the flags narrowed to bytes.
struct InlierTest {
  static constexpr std::size_t kBlock = 64;
  const double *d, *x, *y, *z;
  std::size_t n;
  double vx, vy, vz, threshold;

  // Flags 1 / 0 of detections [begin, begin + m), m <= kBlock; returns how many are 1.
  [[gnu::always_inline]] inline double flag_block(std::size_t begin, std::size_t m,
                                                  double* flag) const {
    const double *d0 = d + begin, *x0 = x + begin, *y0 = y + begin, *z0 = z + begin;
    const double ax = vx, ay = vy, az = vz, t = threshold;
    double count = 0.0;
    RAVE_SDK_OMP_SIMD(reduction(+ : count))
    for (std::size_t i = 0; i < m; ++i) {
      flag[i] = std::abs(d0[i] + x0[i] * ax + y0[i] * ay + z0[i] * az) < t ? 1.0 : 0.0;
      count += flag[i];
    }
    return count;
  }

  [[gnu::always_inline]] inline std::size_t indices(uint32_t* out) const {
    double flag[kBlock];
    std::size_t kept = 0;
    for (std::size_t begin = 0; begin < n; begin += kBlock) {
      const std::size_t m = std::min(kBlock, n - begin);
      flag_block(begin, m, flag);
      for (std::size_t i = 0; i < m; ++i) {
        out[kept] = static_cast<uint32_t>(begin + i);
        kept += flag[i] != 0.0 ? 1u : 0u;
      }
    }
    return kept;
  }

  [[gnu::always_inline]] inline uint32_t mask(uint8_t* inside) const {
    double flag[kBlock];
    double count = 0.0;
    for (std::size_t begin = 0; begin < n; begin += kBlock) {
      const std::size_t m = std::min(kBlock, n - begin);
      count += flag_block(begin, m, flag);
      uint8_t* out = inside + begin;
      for (std::size_t i = 0; i < m; ++i) out[i] = static_cast<uint8_t>(flag[i]);
    }
    return static_cast<uint32_t>(count);
  }
};

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
[[gnu::target("avx2")]] inline std::size_t indices_within_avx2(const InlierTest& c, uint32_t* out) {
  return c.indices(out);
}
[[gnu::target("avx2")]] inline uint32_t mask_within_avx2(const InlierTest& c, uint8_t* inside) {
  return c.mask(inside);
}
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

inline std::vector<uint32_t> DopplerProblem::indices_within(const Eigen::Vector3d& v,
                                                            double threshold) const {
  const detail::InlierTest c{doppler.data(), rx.data(), ry.data(), rz.data(), size(),
                             v.x(),          v.y(),     v.z(),     threshold};
  std::vector<uint32_t> out(size());
#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
  if (detail::cpu_has_avx2()) {
    out.resize(detail::indices_within_avx2(c, out.data()));
    return out;
  }
#endif
  out.resize(c.indices(out.data()));
  return out;
}

inline uint32_t DopplerProblem::mask_within(const Eigen::Vector3d& v, double threshold,
                                            std::vector<uint8_t>& inside) const {
  const detail::InlierTest c{doppler.data(), rx.data(), ry.data(), rz.data(), size(),
                             v.x(),          v.y(),     v.z(),     threshold};
  inside.resize(size());
#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
  if (detail::cpu_has_avx2()) return detail::mask_within_avx2(c, inside.data());
#endif
  return c.mask(inside.data());
}

// Builds the problem into `p`, reusing its storage (the SDK keeps one per plugin instance, so a
// scan costs no allocation once the largest scan has been seen); the caller (the SDK boundary)
// has already checked that every value is finite and no detection sits at the origin.
inline void fill_problem(DopplerProblem& p, const rave_detections& d, int dimensions) {
  p.dimensions = dimensions;
  p.unknowns = 0;
  p.rows.clear();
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
// A template so that the model's n x n systems (SolutionMatrix, Solution) share it; the 3x3
// instance does exactly the arithmetic it always did.
template <class Matrix, class Vector>
Vector solve_positive_definite(const Matrix& a, const Vector& b, int dims) {
  Matrix l = Matrix::Zero(a.rows(), a.cols());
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
  Vector y = Vector::Zero(b.size()), x = Vector::Zero(b.size());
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

// ---------------------------------------------------------------------------------------------
// The linear model (ABI 1.1): n unknowns, e_i = b_i + a_i . x
// ---------------------------------------------------------------------------------------------

// Builds the problem of a linear model into `p`: the detections as fill_problem does (their
// directions and SNR), then the model's rows a_i and its measurements b_i (in `doppler`). The
// caller (the SDK boundary) has checked the model: n in 1..RAVE_MAX_UNKNOWNS, every value finite.
inline void fill_model_problem(DopplerProblem& p, const rave_detections& d, int dimensions,
                               const rave_linear_model& model) {
  fill_problem(p, d, dimensions);
  p.unknowns = static_cast<int>(model.unknowns);
  p.rows.assign(model.rows, model.rows + std::size_t{d.count} * model.unknowns);
  p.doppler.assign(model.measurements, model.measurements + d.count);
}

// Eigenvalues of a symmetric n x n matrix (n <= RAVE_MAX_UNKNOWNS + 1) by cyclic Jacobi
// rotations (Golub & Van Loan, "Matrix Computations", 4th ed., Alg. 8.5.3), ascending, with the
// eigenvectors as the columns of *vectors when given. Written out rather than Eigen's iterative
// solver, which costs seconds of compile time in every unit that includes the SDK; Jacobi is
// accurate to a few eps of the largest eigenvalue, which is all the condition-number limits
// (1e4 to 1e12) and the TLS null vector need.
template <class Matrix>
Eigen::Matrix<double, Eigen::Dynamic, 1, 0, Matrix::MaxRowsAtCompileTime, 1> symmetric_eigenvalues(
    Matrix a, Matrix* vectors = nullptr) {
  const Eigen::Index n = a.rows();
  Matrix v = Matrix::Identity(n, n);
  for (int sweep = 0; sweep < 64; ++sweep) {
    double off = 0.0, scale = 0.0;
    for (Eigen::Index i = 0; i < n; ++i) {
      scale += a(i, i) * a(i, i);
      for (Eigen::Index j = i + 1; j < n; ++j) off += a(i, j) * a(i, j);
    }
    if (!(off > 1e-36 * scale)) break;  // also stops on NaN
    for (Eigen::Index p = 0; p < n; ++p) {
      for (Eigen::Index q = p + 1; q < n; ++q) {
        if (a(p, q) == 0.0) continue;
        const double theta = (a(q, q) - a(p, p)) / (2.0 * a(p, q));
        const double t = std::copysign(1.0, theta) / (std::abs(theta) + std::hypot(theta, 1.0));
        const double c = 1.0 / std::sqrt(t * t + 1.0), sn = t * c;
        for (Eigen::Index k = 0; k < n; ++k) {  // A <- A J, then A <- J^T A, V <- V J
          const double akp = a(k, p), akq = a(k, q);
          a(k, p) = c * akp - sn * akq;
          a(k, q) = sn * akp + c * akq;
        }
        for (Eigen::Index k = 0; k < n; ++k) {
          const double apk = a(p, k), aqk = a(q, k);
          a(p, k) = c * apk - sn * aqk;
          a(q, k) = sn * apk + c * aqk;
        }
        for (Eigen::Index k = 0; k < n; ++k) {
          const double vkp = v(k, p), vkq = v(k, q);
          v(k, p) = c * vkp - sn * vkq;
          v(k, q) = sn * vkp + c * vkq;
        }
        a(p, q) = a(q, p) = 0.0;  // what the rotation makes them, up to rounding
      }
    }
  }
  // Ascending order (selection sort: n <= 7), the vectors with them.
  Eigen::Matrix<double, Eigen::Dynamic, 1, 0, Matrix::MaxRowsAtCompileTime, 1> values =
      a.diagonal();
  for (Eigen::Index i = 0; i < n; ++i) {
    Eigen::Index smallest = i;
    for (Eigen::Index j = i + 1; j < n; ++j) {
      if (values(j) < values(smallest)) smallest = j;
    }
    std::swap(values(i), values(smallest));
    v.col(i).swap(v.col(smallest));
  }
  if (vectors != nullptr) *vectors = v;
  return values;
}

// x from exactly n rows of the model (n = p.unknowns), or nullopt when |det| of their n x n
// matrix is below `min_abs_determinant`. For a single radar's model (a_i = r_i) the matrix and
// the test are those of the Doppler solve_minimal; for a rig the lever-arm columns are in
// metres, so the determinant is in m^(number of rotation unknowns). Gaussian elimination with
// partial pivoting, written out for the same reason as symmetric_eigenvalues.
inline std::optional<Solution> solve_minimal_model(const DopplerProblem& p,
                                                   std::span<const uint32_t> sample,
                                                   double min_abs_determinant = 1e-3) {
  const int n = p.unknowns;
  SolutionMatrix a(n, n);
  Solution x(n);
  for (int k = 0; k < n; ++k) {
    const uint32_t i = sample[static_cast<std::size_t>(k)];
    a.row(k) = p.row(i).transpose();
    x(k) = -p.doppler[i];
  }
  double det = 1.0;
  for (int c = 0; c < n; ++c) {
    int pivot = c;
    for (int r = c + 1; r < n; ++r) {
      if (std::abs(a(r, c)) > std::abs(a(pivot, c))) pivot = r;
    }
    if (pivot != c) {
      a.row(c).swap(a.row(pivot));
      std::swap(x(c), x(pivot));
      det = -det;
    }
    det *= a(c, c);
    if (a(c, c) == 0.0) return std::nullopt;
    for (int r = c + 1; r < n; ++r) {
      const double f = a(r, c) / a(c, c);
      for (int k = c; k < n; ++k) a(r, k) -= f * a(c, k);
      x(r) -= f * x(c);
    }
  }
  if (!(std::abs(det) >= min_abs_determinant)) return std::nullopt;
  for (int r = n - 1; r >= 0; --r) {
    for (int k = r + 1; k < n; ++k) x(r) -= a(r, k) * x(k);
    x(r) /= a(r, r);
  }
  return x;
}

// Weighted normal equations of the model: sum w a_i a_i^T x = -sum w b_i a_i.
struct ModelNormalEquations {
  SolutionMatrix hth;
  Solution htb;
  double weight_sum = 0.0;
  std::size_t count = 0;

  explicit ModelNormalEquations(int unknowns)
      : hth(SolutionMatrix::Zero(unknowns, unknowns)), htb(Solution::Zero(unknowns)) {}

  void add(const DopplerProblem& p, std::size_t i, double weight = 1.0) {
    const Solution a = p.row(i);
    hth.noalias() += weight * a * a.transpose();
    htb.noalias() += weight * (-p.doppler[i]) * a;
    weight_sum += weight;
    ++count;
  }
};

// 2-norm condition number of the model's normal matrix (infinite when singular).
inline double condition_number(const ModelNormalEquations& ne) {
  const Solution values = symmetric_eigenvalues(ne.hth);
  if (!(values(0) > 0.0)) return INFINITY;
  return values(values.size() - 1) / values(0);
}

// The model's least-squares x; nullopt when singular or worse conditioned than the limit.
inline std::optional<Solution> solve_normal_equations(const ModelNormalEquations& ne,
                                                      double max_condition_number = 1e8) {
  const int n = static_cast<int>(ne.hth.rows());
  if (ne.count < static_cast<std::size_t>(n)) return std::nullopt;
  if (!(condition_number(ne) <= max_condition_number)) return std::nullopt;
  return solve_positive_definite(ne.hth, ne.htb, n);
}

// The inverse of a symmetric positive definite n x n matrix, column by column by Cholesky.
inline SolutionMatrix positive_definite_inverse(const SolutionMatrix& m) {
  const Eigen::Index n = m.rows();
  SolutionMatrix inverse(n, n);
  for (Eigen::Index k = 0; k < n; ++k) {
    inverse.col(k) =
        solve_positive_definite(m, Solution(Solution::Unit(n, k)), static_cast<int>(n));
  }
  return inverse;
}

// Covariance of the model's (weighted) least-squares x: sigma^2 (A^T W A)^-1 with sigma^2 =
// sum w e^2 / (count - n); all NaN without redundancy (count == n), as for the velocity.
inline SolutionMatrix least_squares_covariance(const ModelNormalEquations& ne,
                                               double weighted_squared_residual_sum) {
  const Eigen::Index n = ne.hth.rows();
  const double dof = static_cast<double>(ne.count) - static_cast<double>(n);
  if (dof <= 0) return SolutionMatrix::Constant(n, n, NAN);
  return weighted_squared_residual_sum / dof * positive_definite_inverse(ne.hth);
}

// Distance between two model solutions: every unknown counts (their units may differ, m/s and
// rad/s; the prior gate of a rig compares them as they are).
inline double solution_distance(const Solution& a, const Solution& b) { return (a - b).norm(); }

// For code written once over the estimate's type Model (Eigen::Vector3d for the Doppler model,
// Solution for a linear model): the normal equations of the problem's unknowns, their solution
// and the distance between two estimates, each the Doppler path's own function for Vector3d.
template <class Model>
auto make_normal_equations(const DopplerProblem& p) {
  if constexpr (std::is_same_v<Model, Solution>) {
    return ModelNormalEquations(p.unknowns);
  } else {
    return NormalEquations{};
  }
}
inline std::optional<Eigen::Vector3d> solve_normal_equations(const NormalEquations& ne,
                                                             const DopplerProblem& p,
                                                             double max_condition_number = 1e8) {
  return solve_normal_equations(ne, p.dimensions, max_condition_number);
}
inline std::optional<Solution> solve_normal_equations(const ModelNormalEquations& ne,
                                                      const DopplerProblem& /*p*/,
                                                      double max_condition_number = 1e8) {
  return solve_normal_equations(ne, max_condition_number);
}
inline double estimate_distance(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                const DopplerProblem& p) {
  return velocity_distance(a, b, p.dimensions);
}
inline double estimate_distance(const Solution& a, const Solution& b, const DopplerProblem&) {
  return solution_distance(a, b);
}

}  // namespace rave::sdk
