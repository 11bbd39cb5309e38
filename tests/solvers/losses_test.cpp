// Tests of the loss family in rave/sdk/losses.hpp and the shared covariance in robust.hpp.
#include "rave/sdk/losses.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "rave/sdk/robust.hpp"
#include "rave/synthetic.hpp"

namespace {

using rave::sdk::LossKind;
using rave::sdk::LossSpec;

constexpr double kInf = std::numeric_limits<double>::infinity();
const double kResiduals[] = {0.0, 1e-4, 0.03, -0.07, 0.1, 0.15, -0.3, 0.8, -2.5, 12.0};

LossSpec spec(LossKind kind, double scale = 0.2, double alpha = 1.0) {
  return {kind, scale, alpha};
}

// rho(e) in closed form, written independently of losses.hpp's implementation.
double closed_form_rho(const LossSpec& l, double e) {
  const double c = l.scale, c2 = c * c, x2 = e * e / c2;
  switch (l.kind) {
    case LossKind::l2:
      return 0.5 * e * e;
    case LossKind::truncated_l2:
      return 0.5 * std::min(e * e, c2);
    case LossKind::cauchy:
      return 0.5 * c2 * std::log(1.0 + x2);
    case LossKind::huber:
      return std::abs(e) <= c ? 0.5 * e * e : c * std::abs(e) - 0.5 * c2;
    case LossKind::geman_mcclure:
      return c2 * 2.0 * x2 / (x2 + 4.0);
    case LossKind::welsch:
      return c2 * (1.0 - std::exp(-0.5 * x2));
    case LossKind::l1_l2:
    case LossKind::charbonnier:
      return c2 * (std::sqrt(x2 + 1.0) - 1.0);
    case LossKind::barron: {
      const double a = l.alpha, b = std::abs(a - 2.0);
      return c2 * b / a * (std::pow(x2 / b + 1.0, a / 2.0) - 1.0);  // Barron eq. 1, times c^2
    }
  }
  return NAN;
}

// d rho / d e in closed form.
double closed_form_psi(const LossSpec& l, double e) {
  const double c = l.scale, c2 = c * c, x2 = e * e / c2;
  switch (l.kind) {
    case LossKind::l2:
      return e;
    case LossKind::truncated_l2:
      return std::abs(e) < c ? e : 0.0;
    case LossKind::cauchy:
      return e / (1.0 + x2);
    case LossKind::huber:
      return std::abs(e) <= c ? e : c * std::copysign(1.0, e);
    case LossKind::geman_mcclure:
      return 16.0 * e / ((x2 + 4.0) * (x2 + 4.0));
    case LossKind::welsch:
      return e * std::exp(-0.5 * x2);
    case LossKind::l1_l2:
    case LossKind::charbonnier:
      return e / std::sqrt(x2 + 1.0);
    case LossKind::barron: {  // Barron eq. 13 (derivative), times c^2
      const double a = l.alpha, b = std::abs(a - 2.0);
      return e * std::pow(x2 / b + 1.0, a / 2.0 - 1.0);
    }
  }
  return NAN;
}

std::vector<LossSpec> every_loss() {
  return {spec(LossKind::l2),
          spec(LossKind::truncated_l2),
          spec(LossKind::cauchy),
          spec(LossKind::huber),
          spec(LossKind::geman_mcclure),
          spec(LossKind::welsch),
          spec(LossKind::l1_l2),
          spec(LossKind::charbonnier),
          spec(LossKind::barron, 0.2, 1.5),
          spec(LossKind::barron, 0.2, 0.5),
          spec(LossKind::barron, 0.2, -0.7),
          spec(LossKind::barron, 0.2, -6.0),
          spec(LossKind::barron, 0.2, 3.0),
          spec(LossKind::barron, 0.3, 1.0)};
}

TEST(Losses, ValueDerivativeAndWeightMatchTheClosedForms) {
  for (const LossSpec& l : every_loss()) {
    for (double e : kResiduals) {
      const double rho = closed_form_rho(l, e), psi = closed_form_psi(l, e);
      EXPECT_NEAR(l.rho(e), rho, 1e-12 * std::max(1.0, std::abs(rho)))
          << loss_name(l.kind) << " e=" << e;
      EXPECT_NEAR(l.psi(e), psi, 1e-12 * std::max(1.0, std::abs(psi)))
          << loss_name(l.kind) << " e=" << e;
      if (e != 0.0) {
        EXPECT_NEAR(l.irls_weight(e), psi / e, 1e-10 * std::max(1.0, std::abs(psi / e)))
            << loss_name(l.kind) << " e=" << e;
      }
    }
    // Every loss is e^2/2 near zero, so its IRLS weight is 1 there.
    EXPECT_DOUBLE_EQ(l.irls_weight(0.0), 1.0) << loss_name(l.kind);
  }
}

TEST(Losses, DerivativesMatchFiniteDifferences) {
  for (const LossSpec& l : every_loss()) {
    for (double e : kResiduals) {
      const double s = e * e;
      // Skip the kinks of huber and truncated L2, where no derivative exists.
      if (std::abs(std::abs(e) - l.scale) < 1e-3) continue;
      const double h = 1e-6 * std::max(1.0, std::abs(e));
      const double psi_fd = (l.rho(e + h) - l.rho(e - h)) / (2 * h);
      EXPECT_NEAR(l.psi(e), psi_fd, 1e-6 * std::max(1.0, std::abs(psi_fd)))
          << loss_name(l.kind) << " e=" << e;
      // Steps relative to the loss's own scale c^2 keep the rounding noise (eps / step) small;
      // below 2 steps from 0 the difference is one-sided.
      const double hs = 1e-6 * l.scale * l.scale;
      const double lo = s >= 2 * hs ? s - hs : s, hi = s + hs;
      const double first_fd =
          (l.evaluate_squared(hi).value - l.evaluate_squared(lo).value) / (hi - lo);
      const double second_fd =
          (l.evaluate_squared(hi).first - l.evaluate_squared(lo).first) / (hi - lo);
      const auto d = l.evaluate_squared(s);
      EXPECT_NEAR(d.first, first_fd, 1e-6 * std::max(1.0, std::abs(first_fd)))
          << loss_name(l.kind) << " s=" << s;
      EXPECT_NEAR(d.second, second_fd, 1e-5 * std::max(1.0, std::abs(second_fd)))
          << loss_name(l.kind) << " s=" << s;
    }
  }
}

// The exact cases alpha = 2, 0 and -inf are continuous with the general formula around them.
TEST(Losses, BarronLimitsAreContinuousWithTheExactCases) {
  struct Limit {
    double exact, near_below, near_above;
  };
  const Limit limits[] = {{2.0, 2.0 - 1e-7, 2.0 + 1e-7}, {0.0, -1e-7, 1e-7}};
  for (const Limit& lim : limits) {
    const LossSpec exact = spec(LossKind::barron, 0.2, lim.exact);
    for (double near : {lim.near_below, lim.near_above}) {
      const LossSpec general = spec(LossKind::barron, 0.2, near);
      for (double e : kResiduals) {
        const auto a = exact.evaluate_squared(e * e), b = general.evaluate_squared(e * e);
        // |alpha - limit| = 1e-7 moves the value by ~1e-7 log((e/c)^2 / 1e-7): 1e-5 relative.
        EXPECT_NEAR(a.value, b.value, 1e-5 * std::max(1e-3, a.value))
            << "alpha " << near << " e=" << e;
        EXPECT_NEAR(a.first, b.first, 1e-5) << "alpha " << near << " e=" << e;
        // f'' converges only pointwise at alpha -> 2: f''(0) = sign(alpha - 2) / (4 c^2) for
        // every alpha != 2 (the curvature sits in a band s < |alpha - 2| c^2), so compare it
        // away from 0. No solver depends on f''(0) (ceres uses it only for s > 0 corrections).
        if (e * e >= 0.04) {
          EXPECT_NEAR(a.second, b.second, 1e-5 * std::max(1.0, std::abs(a.second)))
              << "alpha " << near;
        }
      }
    }
  }
  const LossSpec welsch = spec(LossKind::barron, 0.2, -kInf);
  const LossSpec very_negative = spec(LossKind::barron, 0.2, -1e7);
  for (double e : kResiduals) {
    const auto a = welsch.evaluate_squared(e * e), b = very_negative.evaluate_squared(e * e);
    EXPECT_NEAR(a.value, b.value, 1e-5 * std::max(1e-3, a.value)) << e;
    EXPECT_NEAR(a.first, b.first, 1e-5) << e;
  }
  // The exact limits are the named closed forms of Barron's eq. 2.
  for (double e : kResiduals) {
    const double x2 = e * e / 0.04;
    EXPECT_NEAR(spec(LossKind::barron, 0.2, 0.0).rho(e), 0.04 * std::log(0.5 * x2 + 1.0),
                1e-14 * std::max(1.0, x2));
    EXPECT_DOUBLE_EQ(spec(LossKind::barron, 0.2, 2.0).rho(e), 0.5 * e * e);
  }
}

TEST(Losses, SpecialCasesEqualTheNamedLosses) {
  const std::pair<LossKind, double> cases[] = {{LossKind::geman_mcclure, -2.0},
                                               {LossKind::welsch, -kInf},
                                               {LossKind::l1_l2, 1.0},
                                               {LossKind::charbonnier, 1.0},
                                               {LossKind::l2, 2.0}};
  for (const auto& [kind, alpha] : cases) {
    const LossSpec named = spec(kind), barron = spec(LossKind::barron, 0.2, alpha);
    for (double e : kResiduals) {
      const auto a = named.evaluate_squared(e * e), b = barron.evaluate_squared(e * e);
      EXPECT_DOUBLE_EQ(a.value, b.value) << loss_name(kind) << " e=" << e;
      EXPECT_DOUBLE_EQ(a.first, b.first) << loss_name(kind) << " e=" << e;
      EXPECT_DOUBLE_EQ(a.second, b.second) << loss_name(kind) << " e=" << e;
    }
  }
  // Barron alpha = 0 is Cauchy at scale sqrt(2) c (what the ceres mapping relies on).
  for (double e : kResiduals) {
    EXPECT_NEAR(spec(LossKind::barron, 0.2, 0.0).rho(e),
                spec(LossKind::cauchy, 0.2 * std::sqrt(2.0)).rho(e), 1e-15 * std::max(1.0, e * e));
  }
}

rave_config_entry string_entry(const char* key, const char* value) {
  rave_config_entry e{};
  e.struct_size = sizeof e;
  e.type = RAVE_VALUE_STRING;
  e.key = key;
  e.string_value = value;
  return e;
}

rave_config_entry double_entry(const char* key, double value) {
  rave_config_entry e{};
  e.struct_size = sizeof e;
  e.type = RAVE_VALUE_DOUBLE;
  e.key = key;
  e.double_value = value;
  return e;
}

// The options struct of a solver that reads the shared loss options.
struct LossOptions {
  LossSpec loss{LossKind::cauchy, 0.1, 1.0};
  rave::sdk::WeightMode weights = rave::sdk::WeightMode::none;
};
const rave::sdk::OptionTable<LossOptions> kLossTable{
    rave::sdk::loss_options(&LossOptions::loss, &LossOptions::weights)};

TEST(Losses, ConfigIsParsedAndBadValuesNameTheirKey) {
  const rave_config_entry good[] = {string_entry("loss", "barron"), double_entry("loss_scale", 0.3),
                                    double_entry("barron_alpha", -kInf),
                                    string_entry("weights", "snr")};
  rave_config config{sizeof(rave_config), 4, good};
  rave::sdk::ConfigReader reader(&config);
  const LossOptions parsed = kLossTable.read(reader);
  EXPECT_EQ(parsed.loss.kind, LossKind::barron);
  EXPECT_EQ(parsed.loss.scale, 0.3);
  EXPECT_EQ(parsed.loss.alpha, -kInf);
  EXPECT_EQ(parsed.weights, rave::sdk::WeightMode::snr);
  EXPECT_NO_THROW(reader.finish());

  const std::pair<rave_config_entry, const char*> bad[] = {
      {string_entry("loss", "tukey"), "'loss'"},
      {double_entry("loss_scale", 0.0), "'loss_scale'"},
      {double_entry("barron_alpha", kInf), "'barron_alpha'"},
      {double_entry("barron_alpha", NAN), "'barron_alpha'"},
      {string_entry("weights", "rcs"), "'weights'"}};
  for (const auto& [entry, key] : bad) {
    rave_config one{sizeof(rave_config), 1, &entry};
    rave::sdk::ConfigReader r(&one);
    try {
      (void)kLossTable.read(r);
      ADD_FAILURE() << key << " accepted";
    } catch (const rave::sdk::ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << e.what();
      EXPECT_EQ(e.entry_index(), 0);
    }
  }
}

// The option table lists what the struct's initializers say, as TOML text that reads back to the
// same value: the struct is the one place a default is written.
TEST(Losses, OptionTableListsTheStructDefaultsAsToml) {
  const auto info = kLossTable.info();
  ASSERT_EQ(info.size(), 4u);
  EXPECT_STREQ(info[0].key, "loss");
  EXPECT_EQ(info[0].type, RAVE_VALUE_STRING);
  EXPECT_STREQ(info[0].default_value, "\"cauchy\"");
  EXPECT_STREQ(info[1].default_value, "0.1");
  EXPECT_EQ(info[1].type, RAVE_VALUE_DOUBLE);
  EXPECT_STREQ(info[2].default_value, "1.0");  // a float in TOML, not the integer 1
  EXPECT_STREQ(info[3].default_value, "\"none\"");
  for (const rave_option_info& o : info) {
    EXPECT_EQ(o.struct_size, sizeof(rave_option_info));
    EXPECT_GT(std::string(o.help).size(), 10u) << o.key;
  }
  EXPECT_EQ(rave::sdk::toml_double(1e-4), "1e-04");
  EXPECT_EQ(rave::sdk::toml_double(0.0), "0.0");
  EXPECT_EQ(rave::sdk::toml_double(-kInf), "-inf");
  EXPECT_EQ(std::stod(rave::sdk::toml_double(0.1 + 0.2)), 0.1 + 0.2);
}

// With the L2 loss and unit weights the shared robust covariance is the least-squares one.
TEST(RobustCovariance, ReducesToLeastSquaresForL2) {
  rave::synthetic::ScanSpec s;
  s.detections = 80;
  const auto data = rave::synthetic::make_scan(s);
  const rave_detections view = data.scan.view();
  const auto p = rave::sdk::make_problem(view, 3);
  const std::vector<double> w(p.size(), 1.0);
  rave::sdk::NormalEquations ne;
  for (std::size_t i = 0; i < p.size(); ++i) ne.add(p, i);
  const Eigen::Vector3d v = *rave::sdk::solve_normal_equations(ne, 3);
  double sum = 0;
  for (std::size_t i = 0; i < p.size(); ++i) sum += p.residual(i, v) * p.residual(i, v);
  const Eigen::Matrix3d expected = rave::sdk::least_squares_covariance(ne, 3, sum);
  const Eigen::Matrix3d robust = rave::sdk::robust_covariance(p, 3, w, spec(LossKind::l2), v);
  EXPECT_LE((robust - expected).norm(), 1e-12 * expected.norm());
  // A robust loss down-weights the big residuals of outliers; with none, Huber at a scale far
  // above the noise is L2 again.
  const Eigen::Matrix3d huber =
      rave::sdk::robust_covariance(p, 3, w, spec(LossKind::huber, 10.0), v);
  EXPECT_LE((huber - expected).norm(), 1e-12 * expected.norm());
}

}  // namespace
