// The checks of one plugin (see rave/conformance/suite.hpp for the list). Each returns its
// result without a name; run_plugin_check names it and runs it isolated.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <latch>
#include <optional>
#include <set>
#include <stdexcept>
#include <thread>

#include "answers.hpp"
#include "isolation.hpp"
#include "option_defaults.hpp"
#include "rave/conformance/suite.hpp"
#include "rave/loader.hpp"
#include "rave/seconds_since.hpp"

namespace rave::conformance {

namespace {

CheckResult pass(std::string detail = {}) { return {{}, true, std::move(detail)}; }
CheckResult fail(std::string detail) { return {{}, false, std::move(detail)}; }

bool non_empty(const char* s) { return s != nullptr && *s != '\0'; }

std::string status_text(rave_status status) { return plugin_status_name(status); }

// An instance with the defaults; throws (failing the check) when create refuses them.
PluginInstance default_instance(const rave_plugin_descriptor& d) {
  CreateResult created = try_create(d, nullptr);
  if (!created.ok()) {
    throw std::runtime_error("create() with the defaults failed: " + status_text(created.status) +
                             ": " + created.message);
  }
  return std::move(*created.instance);
}

std::string options_problem(const rave_plugin_descriptor& d) {
  if (d.option_count > 0 && d.options == nullptr) return "option_count > 0 but options is NULL";
  std::set<std::string> keys;
  for (uint32_t i = 0; i < d.option_count; ++i) {
    const rave_option_info& o = d.options[i];
    const std::string at = "option " + std::to_string(i);
    if (o.struct_size < sizeof(rave_option_info)) return at + ": struct_size too small";
    if (!non_empty(o.key)) return at + ": no key";
    if (!keys.insert(o.key).second) return at + ": duplicate key '" + o.key + "'";
    if (o.type < RAVE_VALUE_BOOL || o.type > RAVE_VALUE_STRING)
      return at + " '" + o.key + "': unknown type";
    if (o.default_value == nullptr) return at + " '" + o.key + "': no default_value";
    if (!non_empty(o.help)) return at + " '" + o.key + "': no help text";
    try {
      option_default(o);
    } catch (const std::runtime_error& e) {
      return e.what();
    }
  }
  return {};
}

CheckResult check_descriptor(const rave_plugin_descriptor& d) {
  if (std::string problem = descriptor_problem(d); !problem.empty()) return fail(problem);
  if (!non_empty(d.version)) return fail("no version");
  if (!non_empty(d.description)) return fail("no description");
  if (std::string problem = options_problem(d); !problem.empty()) return fail(problem);
  return pass(std::string(kind_name(d.kind)) + " " + d.version + ", " +
              std::to_string(d.option_count) + " options");
}

CheckResult check_create_destroy(const rave_plugin_descriptor& d) {
  constexpr int kRounds = 200;
  const PluginConfig empty;
  for (int i = 0; i < kRounds; ++i) {
    const CreateResult created = try_create(d, i % 2 == 0 ? nullptr : &empty.view());
    if (!created.ok()) {
      return fail("create() #" + std::to_string(i) +
                  " with the defaults: " + status_text(created.status) + ": " + created.message);
    }
  }
  return pass(std::to_string(kRounds) + " instances");
}

CheckResult check_unknown_key(const rave_plugin_descriptor& d) {
  const char* key = "plugin_check_no_such_key";
  const CreateResult c = try_create(d, &PluginConfig().set(key, 1).view());
  if (c.ok()) return fail("accepted the unknown key '" + std::string(key) + "'");
  if (c.refused_but_set_out) return fail("refused, but left *out non-NULL");
  if (c.status != RAVE_STATUS_INVALID_CONFIG) {
    return fail("status " + status_text(c.status) + ", expected invalid configuration");
  }
  if (c.message.find(key) == std::string::npos) {
    return fail("the message does not name the key: \"" + c.message + "\"");
  }
  if (c.entry_index != 0) {
    return fail("entry_index " + std::to_string(c.entry_index) +
                ", expected 0 (the entry to blame)");
  }
  return pass("\"" + c.message + "\"");
}

CheckResult check_option_defaults(const rave_plugin_descriptor& d) {
  PluginConfig all;
  for (uint32_t i = 0; i < d.option_count; ++i) {
    const PluginOption option = option_default(d.options[i]);
    const CreateResult c = try_create(d, &PluginConfig().add(option).view());
    if (!c.ok()) {
      return fail("option '" + option.key + "' = " + d.options[i].default_value +
                  " (its default) refused: " + status_text(c.status) + ": " + c.message);
    }
    all.add(option);
  }
  const CreateResult c = try_create(d, &all.view());
  if (!c.ok()) {
    return fail("every option at its default together refused: " + status_text(c.status) + ": " +
                c.message);
  }
  return pass(std::to_string(d.option_count) + " options, one by one and together");
}

// A call that must be answered (any status, never a crash); a failure needs a message and an
// OK answer valid outputs. `must_fail`: an OK answer is itself a failure.
std::string answered(const Problem& p, const Answer& a, bool must_fail) {
  if (a.status() < RAVE_STATUS_OK || a.status() > RAVE_STATUS_INTERNAL_ERROR) {
    return p.name + ": unknown status " + std::to_string(a.status());
  }
  if (a.status() != RAVE_STATUS_OK) {
    if (a.error().empty()) {
      return p.name + ": status " + status_text(a.status()) + " without a last_error message";
    }
    return {};
  }
  if (must_fail) return p.name + ": answered ok, expected a failure status";
  const std::string problem = output_problem(a, p.dimensions);
  return problem.empty() ? std::string() : p.name + ": answered ok but " + problem;
}

CheckResult check_answers(const rave_plugin_descriptor& d, const std::vector<Problem>& problems) {
  PluginInstance instance = default_instance(d);
  std::string statuses;
  for (const Problem& p : problems) {
    const Answer a = call(instance, p);
    if (std::string problem = answered(p, a, false); !problem.empty()) return fail(problem);
    statuses += (statuses.empty() ? "" : ", ") + std::to_string(p.dimensions) + "-D " +
                status_text(a.status());
  }
  return pass(statuses);
}

CheckResult check_bad_arguments(const rave_plugin_descriptor& d) {
  PluginInstance instance = default_instance(d);
  Problem p = synthetic_problem(3, 0.0, 5, false);
  p.name = "dimensions = 4";
  if (std::string problem = answered(p, call(instance, p, std::nullopt, 4), true);
      !problem.empty()) {
    return fail(problem);
  }
  if (d.kind == RAVE_PLUGIN_KIND_OUTLIER_REJECTOR) {
    p.name = "mask_capacity below the detection count";
    const Answer a = call(instance, p, static_cast<uint32_t>(p.scan.size() / 2));
    if (std::string problem = answered(p, a, true); !problem.empty()) return fail(problem);
  }
  return pass();
}

CheckResult check_finite_output(const rave_plugin_descriptor& d) {
  PluginInstance instance = default_instance(d);
  for (int dims : {2, 3}) {
    const Problem p = synthetic_problem(dims, 0.0, 6, true);
    const Answer a = call(instance, p);
    if (!(a.status() == RAVE_STATUS_OK)) {
      return fail(p.name + ": " + status_text(a.status()) + ": " + a.error());
    }
    if (std::string problem = output_problem(a, dims); !problem.empty()) {
      return fail(p.name + ": " + problem);
    }
  }
  return pass("2-D and 3-D clean scans");
}

CheckResult check_determinism(const rave_plugin_descriptor& d) {
  PluginInstance first = default_instance(d);
  for (int dims : {3, 2}) {
    PluginInstance second = default_instance(d);  // a fresh one, also after other calls
    const Problem p = synthetic_problem(dims, 0.2, 7, true);
    const Answer a = call(first, p);
    const Answer b = call(first, p);
    const Answer c = call(second, p);
    const std::string seed = std::to_string(p.seed);
    if (!a.same_bits(b)) {
      return fail(p.name + ": two calls on one instance with seed " + seed + " differ: velocity " +
                  vector_text(a.velocity()) + " then " + vector_text(b.velocity()));
    }
    if (!a.same_bits(c)) {
      return fail(p.name + ": two instances with seed " + seed + " differ: velocity " +
                  vector_text(a.velocity()) + " and " + vector_text(c.velocity()));
    }
  }
  return pass("same seed, same bits across calls and instances");
}

CheckResult check_thread_safety(const rave_plugin_descriptor& d) {
  // Each thread works through its own scans, so that state shared between instances mixes one
  // thread's data into the other's results.
  std::vector<Problem> lists[2];
  for (int t = 0; t < 2; ++t) {
    for (int k = 0; k < 4; ++k) {
      lists[t].push_back(synthetic_problem(k % 2 == 0 ? 3 : 2, 0.2, 100 + 10 * t + k, true, 1000));
    }
  }
  std::vector<Answer> reference[2];
  const auto begin = std::chrono::steady_clock::now();
  {
    PluginInstance one = default_instance(d);
    for (int t = 0; t < 2; ++t) {
      for (const Problem& p : lists[t]) reference[t].push_back(call(one, p));
    }
  }
  // About a second of calls per thread, at least 100 and at most 4000. The threads run free
  // (no lock step: waking from a barrier takes longer than a call) on scans large enough that
  // their calls overlap.
  const double per_call_s = seconds_since(begin) / 8.0;
  const int rounds = static_cast<int>(std::clamp(1.0 / std::max(per_call_s, 1e-7), 100.0, 4000.0));
  std::latch start(2);
  std::string mismatch[2];
  auto work = [&](int t) {
    PluginInstance mine = default_instance(d);
    start.arrive_and_wait();
    for (int i = 0; i < rounds; ++i) {
      const std::size_t k = static_cast<std::size_t>(i) % lists[t].size();
      const Answer a = call(mine, lists[t][k]);
      if (!a.same_bits(reference[t][k])) {
        mismatch[t] = "thread " + std::to_string(t) + ", call " + std::to_string(i) + " (" +
                      lists[t][k].name + "): velocity " + vector_text(a.velocity()) + " (" +
                      status_text(a.status()) + "), one thread gave " +
                      vector_text(reference[t][k].velocity());
        return;
      }
    }
  };
  std::thread a(work, 0), b(work, 1);
  a.join();
  b.join();
  for (const std::string& m : mismatch) {
    if (!m.empty()) return fail(m);
  }
  return pass("2 x " + std::to_string(rounds) + " concurrent calls match");
}

// The velocity error of one accuracy problem, or the reason it has none.
struct Accuracy {
  double error = NAN;
  std::string failure;
  bool kept_everything = false;
};

Accuracy accuracy_on(const rave_plugin_descriptor& d, PluginInstance& instance, int dims,
                     uint64_t seed, Problem& p) {
  p = synthetic_problem(dims, 0.2, 20 + seed, true);
  Answer a = call(instance, p);
  Accuracy result;
  // A rejector that keeps every detection by design (termination all_inliers) is not an
  // outlier rejector; it is held to the clean scan instead.
  if (a.status() == RAVE_STATUS_OK && d.kind == RAVE_PLUGIN_KIND_OUTLIER_REJECTOR &&
      a.rejection.stats.termination == RAVE_TERMINATION_ALL_INLIERS) {
    p = synthetic_problem(dims, 0.0, 20 + seed, true);
    a = call(instance, p);
    result.kept_everything = true;
  }
  if (a.status() != RAVE_STATUS_OK) {
    result.failure = p.name + ": " + status_text(a.status()) + ": " + a.error();
    return result;
  }
  const Eigen::Vector3d velocity = a.velocity();
  double squared = 0.0;
  for (int k = 0; k < dims; ++k) squared += (velocity(k) - p.truth(k)) * (velocity(k) - p.truth(k));
  result.error = std::sqrt(squared);
  return result;
}

CheckResult check_accuracy(const rave_plugin_descriptor& d, double tolerance) {
  PluginInstance instance = default_instance(d);
  double worst = 0.0;
  std::string note;
  for (int dims : {3, 2}) {
    for (uint64_t seed = 1; seed <= 5; ++seed) {
      Problem p;
      const Accuracy a = accuracy_on(d, instance, dims, seed, p);
      if (!a.failure.empty()) return fail(a.failure);
      if (a.kept_everything) note = " (keeps all detections: measured on outlier-free scans)";
      worst = std::isnan(a.error) ? a.error : std::max(worst, a.error);
      if (!(a.error <= tolerance)) {
        char text[160];
        std::snprintf(text, sizeof text, ": velocity error %.4g m/s > tolerance %.4g m/s", a.error,
                      tolerance);
        return fail(p.name + text + ", truth " + vector_text(p.truth));
      }
    }
  }
  char text[96];
  std::snprintf(text, sizeof text, "worst velocity error %.4g m/s <= %.4g m/s", worst, tolerance);
  return pass(text + note);
}

// ---------------------------------------------------------------------------------------------
// ABI 1.1: what a plugin announces in its descriptor's capabilities
// ---------------------------------------------------------------------------------------------

bool announces(const rave_plugin_descriptor& d, rave_capabilities bit) {
  return (descriptor_capabilities(d) & bit) != 0;
}

std::string max_error_text(double error) {
  char text[64];
  std::snprintf(text, sizeof text, "%.3g", error);
  return text;
}

// The answer to a model problem, checked: ok, valid, and its estimate. Empty failure: fine.
struct ModelAnswer {
  Answer answer;
  Solution estimate;
  std::string failure;
};

ModelAnswer answer_model(PluginInstance& instance, const ModelProblem& m) {
  ModelAnswer out;
  out.answer = call(instance, m.problem, CallExtras{&m.model, {}, 0});
  if (out.answer.status() != RAVE_STATUS_OK) {
    out.failure =
        m.problem.name + ": " + status_text(out.answer.status()) + ": " + out.answer.error();
  } else if (std::string problem = output_problem(out.answer, m.problem.dimensions);
             !problem.empty()) {
    out.failure = m.problem.name + ": " + problem;
  } else {
    out.estimate = estimate(out.answer, m.problem, true);
    if (out.estimate.size() != m.model.unknowns) {
      out.failure = m.problem.name + ": " + std::to_string(out.estimate.size()) +
                    " values in the solution for " + std::to_string(m.model.unknowns) + " unknowns";
    }
  }
  return out;
}

// A single radar's model is the Doppler model: the same answer as the plain call (rejectors:
// the same mask too), to 1e-9 of the velocity (different but equivalent arithmetic).
std::string single_radar_mismatch(const rave_plugin_descriptor& d, PluginInstance& instance) {
  for (int dims : {2, 3}) {
    const ModelProblem m = single_radar_model(synthetic_problem(dims, 0.2, 30 + dims, true));
    const Answer plain = call(instance, m.problem);
    const ModelAnswer modelled = answer_model(instance, m);
    if (!modelled.failure.empty()) return modelled.failure;
    if (plain.status() != RAVE_STATUS_OK) return m.problem.name + ": the plain call failed";
    const Solution velocity = estimate(plain, m.problem, false);
    const double difference = (modelled.estimate - velocity).cwiseAbs().maxCoeff();
    if (!(difference <= 1e-9 * std::max(1.0, velocity.norm()))) {
      return m.problem.name + ": solution differs from the plain call's velocity by " +
             max_error_text(difference) + " (expected the same answer)";
    }
    if (d.kind == RAVE_PLUGIN_KIND_OUTLIER_REJECTOR &&
        modelled.answer.rejection.mask != plain.rejection.mask) {
      return m.problem.name + ": a different inlier mask than the plain call's";
    }
  }
  return {};
}

CheckResult check_linear_model(const rave_plugin_descriptor& d, double tolerance) {
  PluginInstance instance = default_instance(d);
  if (!announces(d, RAVE_CAPABILITY_LINEAR_MODEL)) {
    // The host never hands a model to such a plugin: the client refuses it.
    const ModelProblem m = single_radar_model(synthetic_problem(3, 0.0, 30, true));
    try {
      call(instance, m.problem, CallExtras{&m.model, {}, 0});
    } catch (const PluginError&) {
      return pass("not announced (a 1.0 plugin): the host refuses it a model");
    }
    return fail("not announced, yet the client handed it a model");
  }
  if (std::string problem = single_radar_mismatch(d, instance); !problem.empty()) {
    return fail(problem);
  }
  double worst = 0.0;
  for (int unknowns : {3, 6}) {
    ModelProblem m = rig_problem(unknowns, 0.2, 1);
    ModelAnswer a = answer_model(instance, m);
    if (a.failure.empty() && d.kind == RAVE_PLUGIN_KIND_OUTLIER_REJECTOR &&
        a.answer.rejection.stats.termination == RAVE_TERMINATION_ALL_INLIERS) {
      m = rig_problem(unknowns, 0.0, 1);  // keeps every detection: held to the clean rig
      a = answer_model(instance, m);
    }
    if (!a.failure.empty()) return fail(a.failure);
    const double error = (a.estimate - m.truth).cwiseAbs().maxCoeff();
    worst = std::max(worst, error);
    if (!(error <= tolerance)) {
      return fail(m.problem.name + ": largest error " + max_error_text(error) +
                  " (m/s or rad/s) > tolerance " + max_error_text(tolerance));
    }
  }
  return pass("single-radar model = plain answer; rigs of 3 and 6 unknowns within " +
              max_error_text(worst));
}

CheckResult check_hypotheses(const rave_plugin_descriptor& d) {
  if (d.kind != RAVE_PLUGIN_KIND_OUTLIER_REJECTOR) return pass("a solver: not applicable");
  PluginInstance instance = default_instance(d);
  const Problem p = two_motion_problem(8);
  constexpr uint32_t kCapacity = 4;
  const Answer a = call(instance, p, CallExtras{nullptr, {}, kCapacity});
  if (a.status() != RAVE_STATUS_OK) {
    return fail(p.name + ": " + status_text(a.status()) + ": " + a.error());
  }
  // validate_rejector_output holds the rule: count <= capacity, mode 0 = the 1.0 fields, each
  // mode valid, masks of 0/1 flags holding the mode's inliers.
  if (std::string problem = output_problem(a, p.dimensions); !problem.empty()) {
    return fail(p.name + ": " + problem);
  }
  const std::size_t modes = a.rejection.hypotheses.size();
  if (modes == 0 || modes > kCapacity) {
    return fail(p.name + ": " + std::to_string(modes) + " hypotheses for a capacity of " +
                std::to_string(kCapacity) + " (expected 1 to " + std::to_string(kCapacity) + ")");
  }
  if (!announces(d, RAVE_CAPABILITY_HYPOTHESES)) {
    return pass("not announced: " + std::to_string(modes) + " hypothesis, the 1.0 answer");
  }
  if (modes < 2) {
    return fail(p.name +
                ": announces RAVE_CAPABILITY_HYPOTHESES but gave one mode for two "
                "motions");
  }
  return pass(std::to_string(modes) + " modes on two motions, masks consistent");
}

CheckResult check_row_scale(const rave_plugin_descriptor& d, double tolerance) {
  PluginInstance instance = default_instance(d);
  // A clean 3-D scan with one detection's Doppler off by 50 m/s: with the scale of that row
  // 1e6 times the others' it must not pull the answer (a plugin that uses scales weighs it by
  // 1/s^2 or tests it in units of s). A solver gets every detection (no mask).
  Problem p = synthetic_problem(3, 0.0, 9, false);
  p.name = "3-D clean scan with one 50 m/s outlier of scale 1e6 x the others'";
  p.scan.doppler[0] += 50.0;
  std::vector<double> scale(p.scan.size(), 0.05);
  scale[0] = 0.05e6;
  const Answer a = call(instance, p, CallExtras{nullptr, scale, 0});
  if (a.status() != RAVE_STATUS_OK) {
    return fail(p.name + ": " + status_text(a.status()) + ": " + a.error());
  }
  if (std::string problem = output_problem(a, p.dimensions); !problem.empty()) {
    return fail(p.name + ": " + problem);
  }
  if (!announces(d, RAVE_CAPABILITY_ROW_SCALE)) {
    return pass("not announced: row scales accepted and ignored");
  }
  const double error = (a.velocity() - p.truth).norm();
  if (!(error <= tolerance)) {
    return fail(p.name + ": velocity error " + max_error_text(error) + " m/s > tolerance " +
                max_error_text(tolerance) + ": the scaled row pulled the answer");
  }
  return pass("a row of scale 1e6 x the others' moves the answer by " + max_error_text(error) +
              " m/s");
}

CheckResult run_named(const rave_plugin_descriptor& d, const std::string& check,
                      const Options& options) {
  if (check == "descriptor") return check_descriptor(d);
  if (check == "create-destroy") return check_create_destroy(d);
  if (check == "unknown-key") return check_unknown_key(d);
  if (check == "option-defaults") return check_option_defaults(d);
  if (check == "bad-arguments") return check_bad_arguments(d);
  if (check == "empty-scan") return check_answers(d, empty_scans());
  if (check == "nan-detections") return check_answers(d, nan_scans());
  if (check == "too-few-detections") return check_answers(d, too_few_scans());
  if (check == "degenerate-geometry") return check_answers(d, degenerate_scans());
  if (check == "finite-output") return check_finite_output(d);
  if (check == "determinism") return check_determinism(d);
  if (check == "thread-safety") return check_thread_safety(d);
  if (check == "accuracy") return check_accuracy(d, options.tolerance);
  if (check == "linear-model") return check_linear_model(d, options.tolerance);
  if (check == "hypotheses") return check_hypotheses(d);
  if (check == "row-scale") return check_row_scale(d, options.tolerance);
  throw std::invalid_argument("unknown conformance check '" + check + "'");
}

}  // namespace

const std::vector<std::string>& plugin_check_names() {
  static const std::vector<std::string> names = {
      "descriptor",  "create-destroy", "unknown-key",        "option-defaults",     "bad-arguments",
      "empty-scan",  "nan-detections", "too-few-detections", "degenerate-geometry", "finite-output",
      "determinism", "thread-safety",  "accuracy",           "linear-model",        "hypotheses",
      "row-scale"};
  return names;
}

CheckResult run_plugin_check(const rave_plugin_descriptor& plugin, const std::string& check,
                             const Options& options) {
  const auto& names = plugin_check_names();
  if (std::find(names.begin(), names.end(), check) == names.end()) {
    throw std::invalid_argument("unknown conformance check '" + check + "'");
  }
  // The id is read here, outside the child: a descriptor whose id is not a string fails the
  // descriptor check, and its name still prints.
  const std::string id = is_valid_plugin_id(plugin.id) ? plugin.id : "plugin";
  CheckResult result = run_isolated([&] { return run_named(plugin, check, options); }, options);
  result.name = id + ": " + check;
  return result;
}

}  // namespace rave::conformance
