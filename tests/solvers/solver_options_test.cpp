// Every solver plugin's option table matches what its ConfigReader reads (same keys, same
// defaults), bad values name their key, and the error statuses of the contract are returned.
#include <gtest/gtest.h>

#include <cstdlib>
#include <string>

#include "rave/synthetic.hpp"
#include "solver_harness.hpp"

namespace {

using rave::test::Config;
using rave::test::ConfigValue;
using rave::test::SolverPlugin;

const char* const kSolvers[] = {"ls", "tls", "bfgs", "ceres", "nlopt"};

// The TOML text of a default as the host would pass it.
ConfigValue parse_default(const rave_option_info& o) {
  const std::string text = o.default_value;
  switch (o.type) {
    case RAVE_VALUE_STRING:
      return text.substr(1, text.size() - 2);
    case RAVE_VALUE_INT:
      return static_cast<int64_t>(std::stoll(text));
    case RAVE_VALUE_BOOL:
      return text == "true";
    default:
      return std::strtod(text.c_str(), nullptr);
  }
}

rave::synthetic::LabeledScan test_scan(int dims = 3) {
  rave::synthetic::ScanSpec spec;
  spec.detections = 120;
  spec.dimensions = dims;
  spec.outlier_fraction = 0.2;
  spec.seed = 51;
  return rave::synthetic::make_scan(spec);
}

// Giving every option its documented default changes nothing: the table's defaults are the
// reader's, and every listed key is one the plugin reads (an unread key would be refused).
TEST(SolverOptions, DocumentedDefaultsAreTheDefaults) {
  const auto data = test_scan();
  const Eigen::Vector3d start = data.velocity + Eigen::Vector3d(0.1, 0.1, 0.0);
  for (const char* id : kSolvers) {
    SolverPlugin plugin(id, id);
    const rave_plugin_descriptor& d = plugin.descriptor();
    ASSERT_GT(d.option_count, 0u) << id;
    Config all;
    for (uint32_t k = 0; k < d.option_count; ++k) {
      all.push_back({d.options[k].key, parse_default(d.options[k])});
    }
    const auto defaults = plugin.solve({}, data.scan, 3, start);
    const auto documented = plugin.solve(all, data.scan, 3, start);
    ASSERT_EQ(defaults.status, RAVE_STATUS_OK) << id << ": " << defaults.error;
    EXPECT_EQ(defaults.velocity, documented.velocity) << id;
    EXPECT_EQ(defaults.stats.final_cost, documented.stats.final_cost) << id;
  }
}

TEST(SolverOptions, UnknownKeysAndBadValuesNameTheKey) {
  for (const char* id : kSolvers) {
    SolverPlugin plugin(id, id);
    auto created = plugin.try_create({{"weights", std::string("none")}, {"tolerance", 1.0}});
    EXPECT_EQ(created.status, RAVE_STATUS_INVALID_CONFIG) << id;
    EXPECT_EQ(created.entry_index, 1) << id;
    EXPECT_NE(created.message.find("'tolerance'"), std::string::npos) << created.message;
    created = plugin.try_create({{"weights", int64_t{1}}});
    EXPECT_EQ(created.status, RAVE_STATUS_INVALID_CONFIG) << id;
    EXPECT_NE(created.message.find("'weights'"), std::string::npos) << created.message;
  }
  const std::pair<const char*, rave::test::ConfigItem> bad[] = {
      {"bfgs", {"max_iterations", int64_t{0}}}, {"bfgs", {"wolfe_curvature", 1.0}},
      {"bfgs", {"loss_scale", -0.1}},           {"ceres", {"minimizer", std::string("dogleg")}},
      {"ceres", {"function_tolerance", -1.0}},  {"nlopt", {"algorithm", std::string("GN_ISRES")}},
      {"nlopt", {"initial_step", 0.0}},         {"nlopt", {"barron_alpha", INFINITY}}};
  for (const auto& [id, item] : bad) {
    SolverPlugin plugin(id, id);
    const auto created = plugin.try_create({item});
    EXPECT_EQ(created.status, RAVE_STATUS_INVALID_CONFIG) << id << " " << item.key;
    EXPECT_NE(created.message.find("'" + item.key + "'"), std::string::npos) << created.message;
  }
}

TEST(SolverOptions, TooFewInliersAndDegenerateGeometryAreErrors) {
  const auto data = test_scan();
  std::vector<uint8_t> two(data.scan.size(), 0);
  two[3] = two[4] = 1;
  rave::Scan line;
  for (int i = 1; i <= 10; ++i) {
    line.x.push_back(i);
    line.y.push_back(-0.3 * i);
    line.z.push_back(0.2 * i);
    line.doppler.push_back(-1.0 + 0.01 * i);
  }
  for (const char* id : kSolvers) {
    SolverPlugin plugin(id, id);
    const auto few = plugin.solve({}, data.scan, 3, Eigen::Vector3d::Zero(), &two);
    EXPECT_EQ(few.status, RAVE_STATUS_TOO_FEW_DETECTIONS) << id << ": " << few.error;
    const auto degenerate = plugin.solve({}, line, 3, Eigen::Vector3d::Zero());
    EXPECT_EQ(degenerate.status, RAVE_STATUS_DEGENERATE) << id << ": " << degenerate.error;
  }
}

TEST(SolverOptions, SnrWeightsWithoutSnrAreRefused) {
  rave::synthetic::ScanSpec spec;
  spec.with_snr = false;
  const auto data = rave::synthetic::make_scan(spec);
  for (const char* id : kSolvers) {
    SolverPlugin plugin(id, id);
    const auto out =
        plugin.solve({{"weights", std::string("snr")}}, data.scan, 3, Eigen::Vector3d::Zero());
    EXPECT_EQ(out.status, RAVE_STATUS_INVALID_DATA) << id << ": " << out.error;
  }
}

// The other NLopt algorithms minimise the same objective; the derivative-free ones stop on
// their own tolerances, so they are held to 1e-4 m/s rather than the 1e-6 of the gradient-based.
TEST(SolverOptions, EveryNloptAlgorithmReachesTheSameMinimum) {
  const auto data = test_scan(2);
  const Eigen::Vector3d start = data.velocity + Eigen::Vector3d(0.1, -0.1, 0.0);
  SolverPlugin nlopt("nlopt", "nlopt");
  const Config common = {{"loss", std::string("huber")},
                         {"loss_scale", 0.15},
                         {"function_tolerance", 1e-15},
                         {"parameter_tolerance", 1e-12},
                         {"max_evaluations", int64_t{20000}}};
  const auto reference = nlopt.solve(common, data.scan, 2, start);
  ASSERT_EQ(reference.status, RAVE_STATUS_OK) << reference.error;
  const std::pair<const char*, double> algorithms[] = {
      {"LD_SLSQP", 1e-6}, {"LN_BOBYQA", 1e-4}, {"LN_NELDERMEAD", 1e-4}};
  for (const auto& [algorithm, tolerance] : algorithms) {
    Config config = common;
    config.push_back({"algorithm", std::string(algorithm)});
    const auto out = nlopt.solve(config, data.scan, 2, start);
    ASSERT_EQ(out.status, RAVE_STATUS_OK) << algorithm << ": " << out.error;
    EXPECT_LE((out.velocity - reference.velocity).norm(), tolerance) << algorithm;
    EXPECT_EQ(out.velocity.z(), 0.0);
  }
}

}  // namespace
