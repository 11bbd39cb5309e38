// Behaviour of the outlier rejectors (logic compiled in, driven through the SDK's C entry
// points): determinism, 2-D, degenerate geometry, statistics, config errors and the prior rescue.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <optional>
#include <string>

#include "plugins/gnc/gnc.hpp"
#include "plugins/mlesac/mlesac.hpp"
#include "plugins/none/none.hpp"
#include "plugins/ransac/ransac.hpp"
#include "rave/synthetic.hpp"
#include "tests/rejectors/rejector_harness.hpp"

namespace {

using rave::test::Config;
using rave::test::CreateFn;
namespace syn = rave::synthetic;

const CreateFn kRansac = &rave::sdk::detail::create_entry<rave::plugins::ransac::Ransac>;
const CreateFn kMlesac = &rave::sdk::detail::create_entry<rave::plugins::mlesac::Mlesac>;
const CreateFn kGnc = &rave::sdk::detail::create_entry<rave::plugins::gnc::Gnc>;
const CreateFn kNone = &rave::sdk::detail::create_entry<rave::plugins::none::NoRejection>;

syn::LabeledScan scan_with(double outlier_fraction, int dimensions, uint64_t seed,
                           syn::OutlierModel model = syn::OutlierModel::random_doppler) {
  syn::ScanSpec spec;
  spec.dimensions = dimensions;
  spec.outlier_fraction = outlier_fraction;
  spec.outlier_model = model;
  spec.seed = seed;
  return syn::make_scan(spec);
}

double error(const rave::test::Rejection& r, const syn::LabeledScan& s) {
  return (r.velocity - s.velocity).norm();
}

// Share of the true outliers that the mask flags as outliers, and of true inliers kept.
std::pair<double, double> mask_quality(const std::vector<uint8_t>& mask,
                                       const std::vector<uint8_t>& truth) {
  double kept = 0, inliers = 0, dropped = 0, outliers = 0;
  for (std::size_t i = 0; i < mask.size(); ++i) {
    if (truth[i] == 1) {
      ++inliers;
      kept += mask[i] == 1;
    } else {
      ++outliers;
      dropped += mask[i] == 0;
    }
  }
  return {outliers > 0 ? dropped / outliers : 1.0, inliers > 0 ? kept / inliers : 1.0};
}

struct Named {
  const char* name;
  CreateFn create;
};
const Named kAll[] = {{"ransac", kRansac}, {"mlesac", kMlesac}, {"gnc", kGnc}, {"none", kNone}};
const Named kRobust[] = {{"ransac", kRansac}, {"mlesac", kMlesac}, {"gnc", kGnc}};

TEST(Rejectors, CleanScanGivesTheTruthAndEveryFlagIsWritten) {
  const auto s = scan_with(0.0, 3, 11);
  for (const Named& r : kAll) {
    const auto out = rave::test::reject(r.create, s.scan, 3, 5);
    ASSERT_EQ(out.status, RAVE_STATUS_OK) << r.name << ": " << out.error;
    EXPECT_LT(error(out, s), 0.03) << r.name;
    for (uint8_t f : out.mask) ASSERT_TRUE(f == 0 || f == 1) << r.name;
    EXPECT_GT(out.stats.inliers, 290u) << r.name;
  }
}

TEST(Rejectors, RobustOnesSeparateRandomOutliers) {
  const auto s = scan_with(0.3, 3, 12);
  for (const Named& r : kRobust) {
    const auto out = rave::test::reject(r.create, s.scan, 3, 5);
    ASSERT_EQ(out.status, RAVE_STATUS_OK) << r.name << ": " << out.error;
    EXPECT_LT(error(out, s), 0.05) << r.name;
    const auto [dropped, kept] = mask_quality(out.mask, s.is_inlier);
    EXPECT_GT(dropped, 0.95) << r.name;
    EXPECT_GT(kept, 0.95) << r.name;
  }
}

TEST(Rejectors, TwoDimensionalScansWork) {
  const auto s = scan_with(0.3, 2, 13);
  for (const Named& r : kRobust) {
    const auto out = rave::test::reject(r.create, s.scan, 2, 5);
    ASSERT_EQ(out.status, RAVE_STATUS_OK) << r.name << ": " << out.error;
    EXPECT_LT(error(out, s), 0.05) << r.name;
    EXPECT_EQ(out.velocity.z(), 0.0) << r.name;
  }
}

TEST(Rejectors, AllDetectionsOnOneLineOfSightAreDegenerate) {
  rave::Scan scan;
  for (int i = 1; i <= 50; ++i) {
    scan.x.push_back(2.0 * i);
    scan.y.push_back(1.0 * i);
    scan.z.push_back(0.5 * i);
    scan.doppler.push_back(-1.0 + 0.001 * i);
  }
  for (int dims : {2, 3}) {
    for (const Named& r : kAll) {
      const auto out = rave::test::reject(r.create, scan, dims, 1);
      EXPECT_EQ(out.status, RAVE_STATUS_DEGENERATE) << r.name << " " << dims << "-D: " << out.error;
    }
  }
}

TEST(Rejectors, FewerDetectionsThanTheMinimalSampleAreRefused) {
  const auto s = scan_with(0.0, 3, 14);
  rave::Scan two = s.scan;
  for (auto* v : {&two.x, &two.y, &two.z, &two.doppler, &two.snr}) v->resize(2);
  for (const Named& r : kAll) {
    const auto out = rave::test::reject(r.create, two, 3, 1);
    EXPECT_EQ(out.status, RAVE_STATUS_TOO_FEW_DETECTIONS) << r.name << ": " << out.error;
  }
}

TEST(Ransac, SameSeedGivesIdenticalBits) {
  const auto s = scan_with(0.5, 3, 15);
  for (CreateFn create : {kRansac, kMlesac}) {
    const auto a = rave::test::reject(create, s.scan, 3, 42);
    const auto b = rave::test::reject(create, s.scan, 3, 42);
    ASSERT_EQ(a.status, RAVE_STATUS_OK);
    EXPECT_EQ(std::memcmp(a.velocity.data(), b.velocity.data(), sizeof(double) * 3), 0);
    EXPECT_EQ(a.mask, b.mask);
    EXPECT_EQ(a.stats.iterations, b.stats.iterations);
  }
}

TEST(Ransac, DifferentSeedsDrawDifferentSamples) {
  const auto s = scan_with(0.5, 3, 16);
  const auto first = rave::test::reject(kRansac, s.scan, 3, 1);
  bool any_differs = false;
  for (uint64_t seed = 2; seed < 10; ++seed) {
    const auto other = rave::test::reject(kRansac, s.scan, 3, seed);
    any_differs = any_differs || other.stats.iterations != first.stats.iterations ||
                  std::memcmp(other.velocity.data(), first.velocity.data(), 24) != 0;
  }
  EXPECT_TRUE(any_differs);
}

TEST(Ransac, FixedCountDraws87SamplesIn3DAnd41In2D) {
  Config fixed;
  fixed.set("adaptive", false);
  const auto s3 = scan_with(0.1, 3, 17);
  const auto s2 = scan_with(0.1, 2, 17);
  const auto r3 = rave::test::reject(kRansac, s3.scan, 3, 1, fixed);
  const auto r2 = rave::test::reject(kRansac, s2.scan, 2, 1, fixed);
  EXPECT_EQ(r3.stats.iterations, 87u);
  EXPECT_EQ(r2.stats.iterations, 41u);
  EXPECT_EQ(r3.stats.termination, RAVE_TERMINATION_CONFIDENCE_REACHED);
}

TEST(Ransac, AdaptiveStopsEarlyOnACleanScanAndHitsTheCapOnADirtyOne) {
  const auto clean = rave::test::reject(kRansac, scan_with(0.05, 3, 18).scan, 3, 1);
  EXPECT_LT(clean.stats.iterations, 20u);
  EXPECT_EQ(clean.stats.termination, RAVE_TERMINATION_CONFIDENCE_REACHED);
  Config capped;
  capped.set("max_iterations", 30);
  const auto dirty = rave::test::reject(kRansac, scan_with(0.7, 3, 18).scan, 3, 1, capped);
  EXPECT_EQ(dirty.stats.iterations, 30u);
  EXPECT_EQ(dirty.stats.termination, RAVE_TERMINATION_MAX_ITERATIONS);
}

TEST(Ransac, ScoreIsTheInlierCountOrTheMsacCost) {
  const auto s = scan_with(0.2, 3, 19);
  const auto count = rave::test::reject(kRansac, s.scan, 3, 1);
  EXPECT_EQ(count.stats.score, std::round(count.stats.score));
  EXPECT_NEAR(count.stats.score, 240.0, 10.0);
  Config msac;
  msac.set("score", "msac");
  const auto m = rave::test::reject(kRansac, s.scan, 3, 1, msac);
  ASSERT_EQ(m.status, RAVE_STATUS_OK) << m.error;
  // ~60 outliers at t^2 plus ~240 inliers at about sigma^2 = 0.0025 each.
  EXPECT_NEAR(m.stats.score, 60 * 0.0225 + 240 * 0.0025, 0.6);
  EXPECT_LT(error(m, s), 0.05);
}

TEST(Ransac, LocalOptimisationKeepsTheAnswer) {
  const auto s = scan_with(0.5, 3, 20);
  Config lo;
  lo.set("local_optimization", true);
  const auto out = rave::test::reject(kRansac, s.scan, 3, 1, lo);
  ASSERT_EQ(out.status, RAVE_STATUS_OK) << out.error;
  EXPECT_LT(error(out, s), 0.05);
}

TEST(Ransac, NearDegenerateSamplesAreSkippedAndCounted) {
  // Half of the detections share one line of sight: a sample of two of them is collinear.
  auto s = scan_with(0.0, 2, 21);
  for (std::size_t i = 0; i < s.scan.size(); i += 2) {
    s.scan.x[i] = 10.0 + i;
    s.scan.y[i] = 0.0;
    s.scan.doppler[i] = -s.velocity.x();
  }
  Config fixed;
  fixed.set("adaptive", false);
  const auto out = rave::test::reject(kRansac, s.scan, 2, 3, fixed);
  ASSERT_EQ(out.status, RAVE_STATUS_OK) << out.error;
  EXPECT_GT(out.stats.degenerate_samples, 0u);
  EXPECT_LT(out.stats.degenerate_samples, out.stats.iterations);
  EXPECT_LT(error(out, s), 0.05);
}

TEST(Mlesac, DrawsThePaperCountOf300AndScoresByLikelihood) {
  const auto s = scan_with(0.3, 3, 22);
  const auto out = rave::test::reject(kMlesac, s.scan, 3, 1);
  ASSERT_EQ(out.status, RAVE_STATUS_OK) << out.error;
  EXPECT_EQ(out.stats.iterations, 300u);
  // The mixture NLL of a good hypothesis: inliers near the Gaussian peak (log density ~ +1.5)
  // outweigh the outliers at log(1/w) ~ -3: clearly below the all-uniform value 300 log(w).
  EXPECT_LT(out.stats.score, 300 * std::log(20.0) * 0.5);
}

TEST(Gnc, IsDeterministicAndBothSurrogatesWork) {
  const auto s = scan_with(0.3, 3, 23);
  for (const char* surrogate : {"tls", "gm"}) {
    Config c;
    c.set("surrogate", surrogate);
    const auto a = rave::test::reject(kGnc, s.scan, 3, 1, c);
    const auto b = rave::test::reject(kGnc, s.scan, 3, 999, c);
    ASSERT_EQ(a.status, RAVE_STATUS_OK) << a.error;
    EXPECT_EQ(std::memcmp(a.velocity.data(), b.velocity.data(), 24), 0) << surrogate;
    EXPECT_LT(error(a, s), 0.05) << surrogate;
    EXPECT_EQ(a.stats.termination, RAVE_TERMINATION_CONVERGED) << surrogate;
    EXPECT_GT(a.stats.iterations, 1u) << surrogate;
  }
}

TEST(None, KeepsEveryDetectionAndSolvesLeastSquaresOnAll) {
  const auto s = scan_with(0.2, 3, 24);
  const auto out = rave::test::reject(kNone, s.scan, 3, 1);
  ASSERT_EQ(out.status, RAVE_STATUS_OK) << out.error;
  EXPECT_EQ(out.stats.inliers, 300u);
  EXPECT_EQ(out.stats.termination, RAVE_TERMINATION_ALL_INLIERS);
  const Eigen::Vector3d ls =
      rave::test::least_squares(s.scan, 3, std::vector<uint8_t>(s.scan.size(), 1));
  EXPECT_NEAR((out.velocity - ls).norm(), 0.0, 1e-9);
  EXPECT_GT(error(out, s), 0.1);  // the outliers pull plain LS away: that is why rejectors exist
}

// ---------------------------------------------------------------------------------------------
// Configuration
// ---------------------------------------------------------------------------------------------

struct Table {
  const char* name;
  CreateFn create;
  std::span<const rave_option_info> options;
};
const Table kTables[] = {{"ransac", kRansac, rave::plugins::ransac::kRansacOptions.info()},
                         {"mlesac", kMlesac, rave::plugins::mlesac::kMlesacOptions.info()},
                         {"gnc", kGnc, rave::plugins::gnc::kGncOptions.info()}};

// A config that sets every listed option to its listed default.
Config from_defaults(std::span<const rave_option_info> options) {
  Config c;
  for (const rave_option_info& o : options) {
    const std::string text = o.default_value;
    switch (o.type) {
      case RAVE_VALUE_BOOL:
        c.set(o.key, text == "true");
        break;
      case RAVE_VALUE_INT:
        c.set(o.key, std::stoi(text));
        break;
      case RAVE_VALUE_DOUBLE:
        c.set(o.key, std::stod(text));
        break;
      case RAVE_VALUE_STRING:
        c.set(o.key, text.substr(1, text.size() - 2).c_str());
        break;
      default:
        ADD_FAILURE() << o.key;
    }
  }
  return c;
}

TEST(RejectorConfig, ListedDefaultsAreTheDefaults) {
  using namespace rave::plugins;
  auto parse = [](const auto& table, const Config& c) {
    const rave_config v = c.view();
    rave::sdk::ConfigReader reader(&v);
    auto o = table.read(reader);
    reader.finish();
    return o;
  };
  const Config empty;
  EXPECT_EQ(parse(ransac::kRansacOptions, from_defaults(ransac::kRansacOptions.info())),
            parse(ransac::kRansacOptions, empty));
  EXPECT_EQ(parse(mlesac::kMlesacOptions, from_defaults(mlesac::kMlesacOptions.info())),
            parse(mlesac::kMlesacOptions, empty));
  EXPECT_EQ(parse(gnc::kGncOptions, from_defaults(gnc::kGncOptions.info())),
            parse(gnc::kGncOptions, empty));
  EXPECT_EQ(parse(ransac::kRansacOptions, empty), ransac::RansacOptions{});
  EXPECT_EQ(parse(mlesac::kMlesacOptions, empty), mlesac::MlesacOptions{});
  EXPECT_EQ(parse(gnc::kGncOptions, empty), gnc::GncOptions{});
}

TEST(RejectorConfig, UnknownKeyWrongTypeAndOutOfRangeNameTheKey) {
  for (const Table& t : kTables) {
    Config unknown;
    unknown.set("inlier_treshold", 0.2);
    auto out = rave::test::try_create(t.create, unknown);
    EXPECT_EQ(out.status, RAVE_STATUS_INVALID_CONFIG) << t.name;
    EXPECT_NE(out.message.find("inlier_treshold"), std::string::npos) << out.message;
    EXPECT_EQ(out.entry_index, 0) << t.name;
    for (const rave_option_info& o : t.options) {
      Config wrong_type;
      wrong_type.set("prior_min_support", 0.5);  // a valid entry first: the index must be 1
      if (o.type == RAVE_VALUE_STRING) {
        wrong_type.set(o.key, 1.0);
      } else {
        wrong_type.set(o.key, "text");
      }
      out = rave::test::try_create(t.create, wrong_type);
      EXPECT_EQ(out.status, RAVE_STATUS_INVALID_CONFIG) << t.name << " " << o.key;
      EXPECT_NE(out.message.find(o.key), std::string::npos) << out.message;
      if (std::string(o.key) != "prior_min_support") {
        EXPECT_EQ(out.entry_index, 1) << o.key;
      }
    }
  }
  auto out = rave::test::try_create(kRansac, Config().set("inlier_threshold", -0.1));
  EXPECT_NE(out.message.find("inlier_threshold"), std::string::npos) << out.message;
  out = rave::test::try_create(kRansac, Config().set("score", "median"));
  EXPECT_NE(out.message.find("score"), std::string::npos) << out.message;
  out = rave::test::try_create(kRansac, Config().set("success_probability", 1.0));
  EXPECT_NE(out.message.find("success_probability"), std::string::npos) << out.message;
  out =
      rave::test::try_create(kRansac, Config().set("min_iterations", 50).set("max_iterations", 10));
  EXPECT_EQ(out.status, RAVE_STATUS_INVALID_CONFIG);
  EXPECT_NE(out.message.find("min_iterations"), std::string::npos) << out.message;
  out = rave::test::try_create(kGnc, Config().set("surrogate", "huber"));
  EXPECT_NE(out.message.find("surrogate"), std::string::npos) << out.message;
  out = rave::test::try_create(kMlesac, Config().set("sigma", 0));
  EXPECT_NE(out.message.find("sigma"), std::string::npos) << out.message;
  out = rave::test::try_create(kNone, Config().set("anything", 1));
  EXPECT_NE(out.message.find("anything"), std::string::npos) << out.message;
}

// ---------------------------------------------------------------------------------------------
// The prior rescue: a side-looking radar on a car at 15 m/s, a truck overtaking at 12 m/s
// fills 65 % of the scan (the RadarScenes radar4 situation).
// ---------------------------------------------------------------------------------------------

// A truck at -12 m/s holding `share` of the detections while the radar moves at -15 m/s.
syn::LabeledScan truck_scan(uint64_t seed, double share = 0.65) {
  syn::ScanSpec spec;
  spec.velocity = {0.0, -15.0, 0.0};
  spec.mover_velocity = {0.0, -12.0, 0.0};
  spec.outlier_fraction = share;
  spec.outlier_model = syn::OutlierModel::coherent_mover;
  spec.seed = seed;
  return syn::make_scan(spec);
}

Config prior_on(Config c = {}) {
  c.set("prior_max_deviation", 1.0).set("prior_min_support", 0.5);
  return c;
}

TEST(PriorRescue, OffFollowsTheTruckOnReturnsTheTruth) {
  for (uint64_t seed : {31u, 32u, 33u}) {
    const auto s = truck_scan(seed);
    for (const Named& r : kRobust) {
      const auto off = rave::test::reject(r.create, s.scan, 3, 7, {}, s.velocity);
      ASSERT_EQ(off.status, RAVE_STATUS_OK) << r.name << ": " << off.error;
      EXPECT_GT(error(off, s), 1.0) << r.name << " seed " << seed;
      EXPECT_EQ(off.stats.prior_used, 0u) << r.name;
      const auto [dropped_off, kept_off] = mask_quality(off.mask, s.is_inlier);
      EXPECT_LT(dropped_off, 0.2) << r.name << ": the truck should be the inliers";

      const auto on = rave::test::reject(r.create, s.scan, 3, 7, prior_on(), s.velocity);
      ASSERT_EQ(on.status, RAVE_STATUS_OK) << r.name << ": " << on.error;
      EXPECT_LT(error(on, s), 0.1) << r.name << " seed " << seed;
      EXPECT_EQ(on.stats.prior_used, 1u) << r.name;
      const auto [dropped, kept] = mask_quality(on.mask, s.is_inlier);
      EXPECT_GT(dropped, 0.95) << r.name;
      EXPECT_GT(kept, 0.95) << r.name;
    }
  }
}

TEST(PriorRescue, NotUsedWhenTheBestAgreesWithThePrior) {
  const auto s = scan_with(0.3, 3, 34);
  for (const Named& r : kRobust) {
    const auto on = rave::test::reject(r.create, s.scan, 3, 7, prior_on(), s.velocity);
    ASSERT_EQ(on.status, RAVE_STATUS_OK) << r.name << ": " << on.error;
    EXPECT_EQ(on.stats.prior_used, 0u) << r.name;
    EXPECT_LT(error(on, s), 0.05) << r.name;
  }
}

TEST(PriorRescue, RefusedWhenThePriorNeighbourhoodHasTooLittleSupport) {
  const auto s = truck_scan(31);
  // 105 static detections against 195 on the truck: 0.6 x 195 = 117 > 105.
  Config strict;
  strict.set("prior_max_deviation", 1.0).set("prior_min_support", 0.6);
  for (const Named& r : kRobust) {
    const auto out = rave::test::reject(r.create, s.scan, 3, 7, strict, s.velocity);
    ASSERT_EQ(out.status, RAVE_STATUS_OK) << r.name << ": " << out.error;
    EXPECT_EQ(out.stats.prior_used, 0u) << r.name;
    EXPECT_GT(error(out, s), 1.0) << r.name;
  }
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// ABI 1.1: several hypotheses and per-detection noise scales (issue 10)
// ---------------------------------------------------------------------------------------------

namespace {

rave::RejectResult reject_modes(CreateFn create, const rave::Scan& scan, uint32_t modes,
                                const std::vector<double>& row_scale = {},
                                const std::optional<Eigen::Vector3d>& prior = std::nullopt) {
  const rave_plugin_descriptor descriptor = rave::test::rejector_descriptor(create);
  rave::CreateResult created = rave::try_create(descriptor, nullptr);
  rave::RejectResult out;
  if (!created.ok()) return out;
  rave::RejectRequest request;
  request.scan = &scan;
  request.dimensions = 3;
  request.seed = 5;
  request.prior = prior;
  request.max_hypotheses = modes;
  request.hypothesis_masks = true;
  request.row_scale = row_scale;
  created.instance->reject(request, out);
  return out;
}

}  // namespace

// A truck holding 65 % of the scan outvotes the static scene; asked for modes, ransac gives
// both (mlesac does not yet: its posterior inlier band of the static hypothesis leaves it too
// few inliers to be kept as a mode; see the report of issue 10), distinct (less than half of their
// inliers shared), the best first and equal to the 1.0 fields, each with a finite covariance and a
// log-likelihood that ranks them as the scores.
TEST(Modes, TheStaticSceneIsAModeBesideTheTruck) {
  for (uint64_t seed : {31u, 32u, 33u}) {
    const auto s = truck_scan(seed);
    for (const Named& r : {Named{"ransac", kRansac}}) {
      const auto out = reject_modes(r.create, s.scan, 4);
      ASSERT_EQ(out.status, RAVE_STATUS_OK) << r.name << ": " << out.error;
      ASSERT_GE(out.hypotheses.size(), 2u) << r.name << " seed " << seed;
      EXPECT_EQ(out.hypotheses[0].solution.head<3>(), out.velocity) << r.name;
      EXPECT_EQ(out.hypotheses[0].inliers, out.stats.inliers) << r.name;
      double best_static = 1e9;
      for (std::size_t k = 0; k < out.hypotheses.size(); ++k) {
        const rave::Hypothesis& h = out.hypotheses[k];
        const Eigen::Vector3d v = h.solution.head<3>();
        best_static = std::min(best_static, (v - s.velocity).norm());
        EXPECT_TRUE(h.covariance.allFinite()) << r.name << " mode " << k;
        EXPECT_TRUE(std::isfinite(h.log_likelihood)) << r.name << " mode " << k;
        if (k > 0) {
          EXPECT_LE(h.log_likelihood, out.hypotheses[0].log_likelihood + 1e-9) << r.name;
          uint32_t shared = 0, inliers = 0;
          for (std::size_t i = 0; i < h.mask.size(); ++i) {
            inliers += h.mask[i];
            shared += h.mask[i] & out.hypotheses[0].mask[i];
          }
          EXPECT_EQ(inliers, h.inliers);
          EXPECT_LT(shared, 0.5 * inliers) << r.name << " mode " << k;
        }
      }
      EXPECT_LT(best_static, 0.1) << r.name << " seed " << seed << ": no mode is the scene";
    }
  }
}

// A mover holding 92 % of the scan fills the pool of hypotheses with its own slightly different
// ones, so that without a prediction no mode is the static scene; given the motion model's
// prediction (here 0.05 m/s off the truth), ransac keeps the prediction's mode apart from the
// pool and returns it, refit on the static detections, for the temporal choice to see.
TEST(Modes, ThePredictionKeepsItsModeWhenAMoverFillsTheScan) {
  for (uint64_t seed : {51u, 52u, 53u}) {
    const auto s = truck_scan(seed, 0.92);
    auto closest_to_truth = [&](const rave::RejectResult& out) {
      double best = 1e9;
      for (const rave::Hypothesis& h : out.hypotheses)
        best = std::min(best, (h.solution.head<3>() - s.velocity).norm());
      return best;
    };
    const auto blind = reject_modes(kRansac, s.scan, 4);
    ASSERT_EQ(blind.status, RAVE_STATUS_OK) << blind.error;
    EXPECT_GT(closest_to_truth(blind), 1.0) << "seed " << seed;
    const Eigen::Vector3d prediction = s.velocity + Eigen::Vector3d(0.03, 0.04, 0.0);
    const auto guided = reject_modes(kRansac, s.scan, 4, {}, prediction);
    ASSERT_EQ(guided.status, RAVE_STATUS_OK) << guided.error;
    EXPECT_LT(closest_to_truth(guided), 0.1) << "seed " << seed;  // the truck is 3 m/s away
  }
}

// With row scales the inlier test is |e_i| < threshold_sigma s_i (3 by default): one scale s
// everywhere gives the mask and velocity of the absolute threshold 3 s, a tiny one keeps
// almost nothing.
TEST(Modes, RowScalesSetTheBandPerDetection) {
  const auto s = scan_with(0.3, 3, 41);
  const std::size_t n = s.scan.size();
  const auto absolute =
      rave::test::reject(kRansac, s.scan, 3, 5, Config().set("inlier_threshold", 0.1875));
  // 1/16: dividing by it is exact, so the two runs see the same numbers.
  const auto scaled = reject_modes(kRansac, s.scan, 0, std::vector<double>(n, 0.0625));
  ASSERT_EQ(absolute.status, RAVE_STATUS_OK) << absolute.error;
  ASSERT_EQ(scaled.status, RAVE_STATUS_OK) << scaled.error;
  EXPECT_EQ(absolute.mask, scaled.mask);
  EXPECT_LT((absolute.velocity - scaled.velocity).norm(), 1e-9);
  // A tiny scale everywhere leaves almost nothing inside the band.
  const auto tight = reject_modes(kRansac, s.scan, 0, std::vector<double>(n, 1e-5));
  ASSERT_EQ(tight.status, RAVE_STATUS_OK) << tight.error;
  EXPECT_LT(tight.stats.inliers, absolute.stats.inliers / 4);
}

TEST(Modes, ABadRowScaleIsRefusedNamingTheDetection) {
  const auto s = scan_with(0.1, 3, 42);
  std::vector<double> scale(s.scan.size(), 0.1);
  scale[7] = 0.0;
  const auto out = reject_modes(kRansac, s.scan, 0, scale);
  EXPECT_EQ(out.status, RAVE_STATUS_INVALID_DATA);
  EXPECT_NE(out.error.find("row_scale 7"), std::string::npos) << out.error;
}
