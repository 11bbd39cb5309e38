// rave/pipeline/noise_model.hpp - the per-detection noise scale of a Doppler residual.
//
// A static detection's residual e_i = doppler_i + r_i . v carries the Doppler noise and, through
// its direction r_i, the angular noise: an azimuth error d(az) moves it by (dr_i/d az) . v, about
// |v| d(az). Its variance, to first order (errors in the variables),
//
//   s_i^2 = sigma_d^2 + sigma_az^2 ((dr_i/d az) . v)^2 + sigma_el^2 ((dr_i/d el) . v)^2,
//
// with r = (cos el cos az, cos el sin az, sin el), so dr/d az = (-r_y, r_x, 0) and
// dr/d el = (-r_z r_x / c, -r_z r_y / c, c), c = cos el = hypot(r_x, r_y). This is
// s_i^2 = sigma_d^2 + v^T J_i Sigma_theta J_i^T v of issue 10, J_i = [dr/d az, dr/d el].
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <vector>

#include "rave/config.hpp"
#include "rave/plugins/client.hpp"
#include "rave/scan.hpp"

namespace rave {

// s_i for every detection of `scan`, at velocity `v`. Without a velocity (the first scan of a
// track) the speed is guessed as the median |doppler| and the angular term taken at its bound,
// (sigma_az^2 + sigma_el^2) |v|^2: a wider band for one scan, never a narrower one. 2-D scans
// (every z = 0) have no elevation term. No s_i is below options.min_scale.
void noise_scales(const Scan& scan, const NoiseOptions& options,
                  const std::optional<Eigen::Vector3d>& v, std::vector<double>& scale);

// The online estimate of the three sigmas ([noise] estimate = true). A static detection's
// squared residual at the scan's refined velocity has the expectation
//     E[e_i^2] = sigma_d^2 + sigma_az^2 a_i + sigma_el^2 b_i,
// a_i = ((dr_i/d az) . v)^2, b_i = ((dr_i/d el) . v)^2: a linear regression of e_i^2 on
// (1, a_i, b_i) over the chosen inliers, each weighted by 1 / s_i^4 (the variance of e_i^2 is
// 2 s_i^4), with e_i^2 / (1 - dims / n) for the degrees of freedom the fit took. Its normal
// equations are summed with a forgetting factor 1 - 1 / memory_scans per scan (smoothed over
// the sequence) and start from the configured sigmas with the weight of one memory's worth of
// scans at the first scan's size, which also keeps an axis the data cannot see (elevation in
// 2-D) at its configured value. Robust: only the chosen mode's inliers enter (residuals beyond
// the band are not statics), and each variance is clipped to [1/4, 16] x its start (each sigma
// to [1/2, 4] x): the three terms are nearly collinear on a radar that sees the scene from one
// side, and there the regression drove sigma_d to 1e-4 m/s while the angular term took its
// share (radarscenes radar4), which made the band of the detections near boresight vanish.
//
// level = "median": the regression's sigmas keep their ratios, but their common level comes from
// the median of the inliers' z_i^2 = e_i^2 / s_i^2 (s_i at the regression's sigmas) divided by
// 0.4549, the median of a chi-square with one degree of freedom, smoothed with the same memory
// (then clipped as above). For Gaussian residuals that factor is 1, and the two levels agree
// (hard_vehicle_3d: 1.03-1.12). The recorded radars' residuals are peaked with a heavy tail
// (radarscenes radar2 under the default config: 84 % of the inliers within 1 sigma where a Gaussian
// has 68 %, 1.4 % at 3-4 sigma against 0.27 %): the mean square, pulled up by the tail, gave a
// band too wide for the core, which let the tail into the fit; the median follows the core
// (factor 0.3-0.6 on radar2).
class NoiseEstimator {
 public:
  explicit NoiseEstimator(const NoiseOptions& start);
  const NoiseOptions& current() const { return current_; }
  // One scan: `scan` its detections, `inlier` the chosen mode's flags, `v` its velocity and
  // `scale` the scales it was fitted with.
  void update(const Scan& scan, BorrowedArray<uint8_t> inlier, const Eigen::Vector3d& v,
              const std::vector<double>& scale, int dims);

 private:
  NoiseOptions start_, current_;
  Eigen::Vector3d start_variances_;
  Eigen::Matrix3d information_ = Eigen::Matrix3d::Zero();
  Eigen::Vector3d moment_ = Eigen::Vector3d::Zero();
  bool seeded_ = false;
  double level_ = 1.0;                 // level = "median": the smoothed median factor
  std::vector<double> core_;           // scratch: the scan's z_i^2
  std::vector<Eigen::Vector3d> rows_;  // scratch: e_i^2 (dof-corrected), a_i, b_i
};

}  // namespace rave
