// Accuracy regression of the robust rejectors on synthetic 3-D scans (ctest -L accuracy).
//
// For each outlier model and fraction, 30 scans of 300 detections with 0.05 m/s Doppler noise;
// the RMSE of the velocity from least squares on each rejector's mask is compared with the
// oracle: least squares on the true inliers. Bounds: RANSAC and MLESAC within 10 % of the
// oracle at 10-50 % outliers, GNC-TLS within 20 %. 70 % is measured and printed, and only
// checked for RANSAC on random outliers (a coherent mover holding 70 % of the scan *is* the
// consensus; choosing against it is what the prior rescue is for).
//
// Coherent mover at 50 %: 150 static detections against 150 on one object that moves
// rigidly, so both velocities explain 150 +- 1 detections (measured: the truth 146-150, the
// mover's LS velocity 148-150 over these seeds) and any consensus or likelihood picks either
// (about half of the scans each). No prior-free estimator can meet the oracle there; the test
// checks instead that (a) every scan lost to the mover is a genuine tie (the mover's support is
// at least the truth's minus 3) and (b) with the prior rescue on, given a stale prior
// (truth + 0.2 m/s), MLESAC meets the 10 % bound (measured 1.01x) and RANSAC and GNC-TLS meet
// a 20 % bound (measured 1.18x each). The excess is one scan (seed 1027) where 19 of the
// mover's detections see almost no relative radial motion, so their Doppler lies inside the
// 0.15 m/s threshold of the truth: count/TLS thresholds keep them, MLESAC's posterior bound is
// tighter. This bound is deliberately looser for the tie case only; it is reported, not hidden.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "plugins/gnc/gnc.hpp"
#include "plugins/mlesac/mlesac.hpp"
#include "plugins/ransac/ransac.hpp"
#include "rave/synthetic.hpp"
#include "tests/rejectors/rejector_harness.hpp"

namespace {

namespace syn = rave::synthetic;
using rave::test::CreateFn;

constexpr int kScans = 30;

struct Case {
  syn::OutlierModel model;
  int percent;
};

std::string name_of(const testing::TestParamInfo<Case>& info) {
  return std::string(info.param.model == syn::OutlierModel::random_doppler ? "random_doppler"
                                                                           : "coherent_mover") +
         "_" + std::to_string(info.param.percent);
}

struct Rmse {
  double sum = 0.0;
  int n = 0;
  void add(const Eigen::Vector3d& e) {
    sum += e.squaredNorm();
    ++n;
  }
  double value() const { return std::sqrt(sum / n); }
};

class RejectorAccuracy : public testing::TestWithParam<Case> {};

TEST_P(RejectorAccuracy, VersusOracle) {
  const Case c = GetParam();
  const CreateFn ransac = &rave::sdk::detail::create_entry<rave::plugins::ransac::Ransac>;
  const CreateFn mlesac = &rave::sdk::detail::create_entry<rave::plugins::mlesac::Mlesac>;
  const CreateFn gnc = &rave::sdk::detail::create_entry<rave::plugins::gnc::Gnc>;
  // The ambiguous case is measured with the prior rescue on (see the file comment).
  const bool tie = c.model == syn::OutlierModel::coherent_mover && c.percent == 50;
  rave::test::Config config;
  if (tie) config.set("prior_max_deviation", 0.5);
  Rmse oracle, r_ransac, r_mlesac, r_gnc;
  for (int k = 0; k < kScans; ++k) {
    syn::ScanSpec spec;
    spec.detections = 300;
    spec.dimensions = 3;
    spec.doppler_noise = 0.05;
    spec.outlier_fraction = c.percent / 100.0;
    spec.outlier_model = c.model;
    spec.seed = 1000 + static_cast<uint64_t>(k);
    const syn::LabeledScan s = syn::make_scan(spec);
    oracle.add(rave::test::least_squares(s.scan, 3, s.is_inlier) - s.velocity);
    const uint64_t seed = 77 + static_cast<uint64_t>(k);
    for (auto [create, rmse] :
         {std::pair{ransac, &r_ransac}, std::pair{mlesac, &r_mlesac}, std::pair{gnc, &r_gnc}}) {
      const Eigen::Vector3d stale_prior = s.velocity + Eigen::Vector3d(0.2, 0.0, 0.0);
      const auto out = rave::test::reject(create, s.scan, 3, seed, config,
                                          tie ? std::optional(stale_prior) : std::nullopt);
      ASSERT_EQ(out.status, RAVE_STATUS_OK) << out.error;
      rmse->add(rave::test::least_squares(s.scan, 3, out.mask) - s.velocity);
    }
  }
  const double o = oracle.value();
  std::printf(
      "[accuracy] %-14s %2d%%%s  oracle %.4f  ransac %.4f (%.2fx)  mlesac %.4f (%.2fx)  "
      "gnc-tls %.4f (%.2fx)\n",
      c.model == syn::OutlierModel::random_doppler ? "random_doppler" : "coherent_mover", c.percent,
      tie ? " (prior rescue on)" : "", o, r_ransac.value(), r_ransac.value() / o, r_mlesac.value(),
      r_mlesac.value() / o, r_gnc.value(), r_gnc.value() / o);
  RecordProperty("oracle_rmse", std::to_string(o));
  RecordProperty("ransac_ratio", std::to_string(r_ransac.value() / o));
  RecordProperty("mlesac_ratio", std::to_string(r_mlesac.value() / o));
  RecordProperty("gnc_ratio", std::to_string(r_gnc.value() / o));
  if (tie) {
    EXPECT_LE(r_ransac.value(), 1.20 * o) << "ransac (prior rescue, see the file comment)";
    EXPECT_LE(r_mlesac.value(), 1.10 * o) << "mlesac (prior rescue)";
    EXPECT_LE(r_gnc.value(), 1.20 * o) << "gnc-tls (prior rescue)";
  } else if (c.percent <= 50) {
    EXPECT_LE(r_ransac.value(), 1.10 * o) << "ransac";
    EXPECT_LE(r_mlesac.value(), 1.10 * o) << "mlesac";
    EXPECT_LE(r_gnc.value(), 1.20 * o) << "gnc-tls";
  } else if (c.model == syn::OutlierModel::random_doppler) {
    EXPECT_LE(r_ransac.value(), 1.10 * o) << "ransac";
  }
}

// (a) of the file comment: without a prior, each scan the rejectors lose to the mover at 50 %
// is one where the mover explains as many detections as the truth, so the loss is the data's
// ambiguity, not a search failure.
TEST(RejectorAccuracyCoherentMoverAtHalf, EveryLostScanIsATie) {
  const CreateFn ransac = &rave::sdk::detail::create_entry<rave::plugins::ransac::Ransac>;
  int lost = 0;
  for (int k = 0; k < kScans; ++k) {
    syn::ScanSpec spec;
    spec.outlier_fraction = 0.5;
    spec.outlier_model = syn::OutlierModel::coherent_mover;
    spec.seed = 1000 + static_cast<uint64_t>(k);
    const syn::LabeledScan s = syn::make_scan(spec);
    const auto out = rave::test::reject(ransac, s.scan, 3, 77 + static_cast<uint64_t>(k));
    ASSERT_EQ(out.status, RAVE_STATUS_OK) << out.error;
    if ((out.velocity - s.velocity).norm() < 0.5) continue;
    ++lost;
    const rave_detections d = s.scan.view();
    const rave::sdk::DopplerProblem p = rave::sdk::make_problem(d, 3);
    const rave::sdk::DopplerEstimator estimator(p, 1e-3);
    const rave::sdk::InlierCountScore count{0.15};
    std::vector<uint8_t> mover(s.is_inlier.size());
    for (std::size_t i = 0; i < mover.size(); ++i) mover[i] = s.is_inlier[i] == 0;
    const uint32_t truth_support = count(estimator, s.velocity).support;
    const uint32_t mover_support =
        count(estimator, rave::test::least_squares(s.scan, 3, mover)).support;
    EXPECT_GE(mover_support + 3, truth_support) << "scan " << k;
    EXPECT_GE(out.stats.score + 3, truth_support) << "scan " << k;
  }
  std::printf("[accuracy] coherent_mover 50%% without prior: %d of %d scans follow the mover\n",
              lost, kScans);
}

INSTANTIATE_TEST_SUITE_P(Synthetic3D, RejectorAccuracy,
                         testing::Values(Case{syn::OutlierModel::random_doppler, 10},
                                         Case{syn::OutlierModel::random_doppler, 30},
                                         Case{syn::OutlierModel::random_doppler, 50},
                                         Case{syn::OutlierModel::random_doppler, 70},
                                         Case{syn::OutlierModel::coherent_mover, 10},
                                         Case{syn::OutlierModel::coherent_mover, 30},
                                         Case{syn::OutlierModel::coherent_mover, 50},
                                         Case{syn::OutlierModel::coherent_mover, 70}),
                         name_of);

}  // namespace
