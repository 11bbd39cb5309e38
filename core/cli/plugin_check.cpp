// rave plugin-check: the conformance suite of the plugin ABI (rave/plugin.h), run over every
// plugin of one library.
//
// Each check runs in a forked child process, so that a plugin that crashes, aborts or hangs
// fails that check (with the signal named) instead of taking the checker down; the parent
// prints one PASS or FAIL line per check and exits 1 when any failed. The library checks come
// first (load, entry symbol, ABI major, library table); when one of them fails the plugins
// cannot be trusted and the run stops there.
#include <dlfcn.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <algorithm>
#include <latch>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <functional>
#include <optional>
#include <set>
#include <string>
#include <thread>
#include <toml++/toml.h>
#include <vector>

#include "args.hpp"
#include "rave/plugin.h"
#include "rave/scan.hpp"
#include "rave/synthetic.hpp"

namespace rave::cli {

namespace {

constexpr const char* kUsage =
    "usage: rave plugin-check LIBRARY.so [--tolerance M/S] [--timeout SECONDS]\n"
    "\n"
    "Runs the plugin ABI conformance suite over every plugin of one library and prints a\n"
    "PASS or FAIL line per check; exits 1 when any check fails. Each check runs in a child\n"
    "process, so a crash or a hang fails the check instead of the checker.\n"
    "\n"
    "library:  load, entry-symbol, abi-version (same major as this rave), library-table\n"
    "plugin:   descriptor      id, kind, version, description, options well formed\n"
    "          create-destroy  many instances made and freed, instance table complete\n"
    "          unknown-key     a config with an unknown key refused with a message\n"
    "          option-defaults each listed option, at its default, accepted\n"
    "          bad-arguments   dimensions 4 and a short mask refused with a status\n"
    "          empty-scan, nan-detections, too-few-detections, degenerate-geometry\n"
    "                          answered with a status (and a message), never a crash\n"
    "          finite-output   a clean scan gives finite results (SPD covariance, mask\n"
    "                          consistent with the inlier count)\n"
    "          determinism     same input and seed give the same bits, on any instance\n"
    "          thread-safety   two instances on two threads give the one-thread results\n"
    "          accuracy        synthetic 2-D and 3-D scans, 200 detections, 20% outliers\n"
    "                          (rejectors; solvers get the true inlier mask): velocity error\n"
    "                          below --tolerance\n"
    "\n"
    "  --tolerance M/S   largest accepted velocity error [m/s] (default 0.1)\n"
    "  --timeout S       seconds a check may take before it fails as hung (default 120)\n";

struct CheckResult {
  bool pass = true;
  std::string detail;
};

CheckResult pass(std::string detail = {}) { return {true, std::move(detail)}; }
CheckResult fail(std::string detail) { return {false, std::move(detail)}; }

std::string version_string(const rave_version& v) {
  return std::to_string(v.major) + "." + std::to_string(v.minor) + "." + std::to_string(v.patch);
}

std::string status_name(rave_status s) {
  switch (s) {
    case RAVE_STATUS_OK: return "ok";
    case RAVE_STATUS_INVALID_ARGUMENT: return "invalid_argument";
    case RAVE_STATUS_INVALID_CONFIG: return "invalid_config";
    case RAVE_STATUS_TOO_FEW_DETECTIONS: return "too_few_detections";
    case RAVE_STATUS_DEGENERATE: return "degenerate";
    case RAVE_STATUS_INVALID_DATA: return "invalid_data";
    case RAVE_STATUS_NOT_CONVERGED: return "not_converged";
    case RAVE_STATUS_INTERNAL_ERROR: return "internal_error";
    default: return "unknown status " + std::to_string(s);
  }
}

bool valid_id(const char* id) {
  if (id == nullptr || *id == '\0') return false;
  for (const char* c = id; *c != '\0'; ++c) {
    if (!((*c >= 'a' && *c <= 'z') || (*c >= '0' && *c <= '9') || *c == '_')) return false;
  }
  return true;
}

bool non_empty(const char* s) { return s != nullptr && *s != '\0'; }

// Runs `body` in a forked child and returns its result; a child that dies by a signal, exits
// without a result or outlives `timeout_s` is a failure naming what happened.
CheckResult isolated(const std::function<CheckResult()>& body, unsigned timeout_s) {
  std::fflush(stdout);
  std::fflush(stderr);
  int fds[2];
  if (pipe(fds) != 0) return fail(std::string("pipe() failed: ") + std::strerror(errno));
  const pid_t pid = fork();
  if (pid < 0) {
    close(fds[0]);
    close(fds[1]);
    return fail(std::string("fork() failed: ") + std::strerror(errno));
  }
  if (pid == 0) {
    close(fds[0]);
    alarm(timeout_s);
    CheckResult r;
    try {
      r = body();
    } catch (const std::exception& e) {
      r = fail(std::string("the check threw: ") + e.what());
    }
    const std::string message = (r.pass ? "P" : "F") + r.detail;
    std::size_t written = 0;
    while (written < message.size()) {
      const ssize_t n = write(fds[1], message.data() + written, message.size() - written);
      if (n <= 0) break;
      written += static_cast<std::size_t>(n);
    }
    close(fds[1]);
    std::fflush(stdout);
    _exit(0);
  }
  close(fds[1]);
  std::string message;
  char buffer[4096];
  for (;;) {
    const ssize_t n = read(fds[0], buffer, sizeof buffer);
    if (n > 0) {
      message.append(buffer, static_cast<std::size_t>(n));
    } else if (n == 0 || errno != EINTR) {
      break;
    }
  }
  close(fds[0]);
  int status = 0;
  while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  if (WIFSIGNALED(status)) {
    const int sig = WTERMSIG(status);
    if (sig == SIGALRM) return fail("hung: no answer within " + std::to_string(timeout_s) + " s");
    return fail("crashed with signal " + std::to_string(sig) + " (" + strsignal(sig) + ")");
  }
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0 || message.empty()) {
    return fail("the child process exited with status " +
                std::to_string(WIFEXITED(status) ? WEXITSTATUS(status) : -1) +
                " without a result (did the plugin call exit()?)");
  }
  return {message[0] == 'P', message.substr(1)};
}

// ---------------------------------------------------------------------------------------------
// Calling a plugin
// ---------------------------------------------------------------------------------------------

struct Created {
  rave_status status = RAVE_STATUS_INTERNAL_ERROR;
  rave_plugin_instance* instance = nullptr;
  std::string message;
  int32_t entry_index = -1;
};

Created create(const rave_plugin_descriptor& d, const rave_config* config) {
  Created c;
  char message[1024] = {0};
  rave_create_error error{sizeof(rave_create_error), sizeof message, message, -1};
  c.status = d.create(config, &c.instance, &error);
  message[sizeof message - 1] = '\0';
  c.message = message;
  c.entry_index = error.entry_index;
  return c;
}

// An instance made with the defaults, destroyed by its own destroy.
class Instance {
 public:
  explicit Instance(const rave_plugin_descriptor& d) {
    Created c = create(d, nullptr);
    if (c.status != RAVE_STATUS_OK || c.instance == nullptr) {
      throw std::runtime_error("create() with the defaults failed: " + status_name(c.status) +
                               ": " + c.message);
    }
    p_ = c.instance;
  }
  ~Instance() { p_->destroy(p_); }
  Instance(const Instance&) = delete;
  Instance& operator=(const Instance&) = delete;
  rave_plugin_instance* get() const { return p_; }
  std::string last_error() const {
    const char* m = p_->last_error(p_);
    return m != nullptr ? m : "";
  }

 private:
  rave_plugin_instance* p_;
};

// One call's status and every output, comparable bit for bit.
struct Outcome {
  rave_status status = RAVE_STATUS_INTERNAL_ERROR;
  std::string error;
  double velocity[3] = {0, 0, 0};
  double covariance[9] = {0, 0, 0, 0, 0, 0, 0, 0, 0};
  std::vector<uint8_t> mask;
  rave_rejector_stats rejector{};
  rave_solver_stats solver{};

  bool same_bits(const Outcome& o) const {
    return status == o.status && std::memcmp(velocity, o.velocity, sizeof velocity) == 0 &&
           std::memcmp(covariance, o.covariance, sizeof covariance) == 0 && mask == o.mask &&
           rejector.iterations == o.rejector.iterations && rejector.inliers == o.rejector.inliers &&
           rejector.degenerate_samples == o.rejector.degenerate_samples &&
           rejector.termination == o.rejector.termination &&
           std::memcmp(&rejector.score, &o.rejector.score, sizeof(double)) == 0 &&
           solver.iterations == o.solver.iterations && solver.termination == o.solver.termination &&
           std::memcmp(&solver.final_cost, &o.solver.final_cost, sizeof(double)) == 0;
  }
};

struct Problem {
  Scan scan;
  int dimensions = 3;
  uint64_t seed = 1;
  std::vector<uint8_t> solver_mask;  // for solvers; empty = NULL (all detections)
  Eigen::Vector3d truth = Eigen::Vector3d::Constant(NAN);
  std::string name;
};

// Calls reject or solve. `mask_capacity` below the count tests the plugin's argument check.
Outcome call(const rave_plugin_descriptor& d, rave_plugin_instance* instance, const Problem& p,
             std::optional<uint32_t> mask_capacity = std::nullopt, uint32_t dimensions = 0) {
  Outcome o;
  const rave_detections detections = p.scan.view();
  const uint32_t dims = dimensions != 0 ? dimensions : static_cast<uint32_t>(p.dimensions);
  if (d.kind == RAVE_PLUGIN_KIND_OUTLIER_REJECTOR) {
    rave_rejector_input in{};
    in.struct_size = sizeof in;
    in.dimensions = dims;
    in.detections = detections;
    in.seed = p.seed;
    // One spare flag so that a plugin writing past the count is seen (it must stay 0xAB).
    o.mask.assign(p.scan.size() + 1, 0xAB);
    rave_rejector_output out{};
    out.struct_size = sizeof out;
    out.mask_capacity = mask_capacity.value_or(static_cast<uint32_t>(p.scan.size()));
    out.inlier_mask = o.mask.data();
    o.rejector.struct_size = sizeof o.rejector;
    o.status = instance->reject(instance, &in, &out, &o.rejector);
    std::memcpy(o.velocity, out.velocity, sizeof o.velocity);
  } else {
    rave_solver_input in{};
    in.struct_size = sizeof in;
    in.dimensions = dims;
    in.detections = detections;
    in.inlier_mask = p.solver_mask.empty() ? nullptr : p.solver_mask.data();
    rave_solver_output out{};
    out.struct_size = sizeof out;
    o.solver.struct_size = sizeof o.solver;
    o.status = instance->solve(instance, &in, &out, &o.solver);
    std::memcpy(o.velocity, out.velocity, sizeof o.velocity);
    std::memcpy(o.covariance, out.covariance, sizeof o.covariance);
  }
  if (o.status != RAVE_STATUS_OK) {
    const char* m = instance->last_error(instance);
    o.error = m != nullptr ? m : "";
  }
  return o;
}

std::string vector_text(const double* v) {
  char buffer[96];
  std::snprintf(buffer, sizeof buffer, "(%.6g, %.6g, %.6g)", v[0], v[1], v[2]);
  return buffer;
}

// What the host's pipeline checks of an OK answer: finite velocity (vz = 0 in 2-D), a mask of
// 0/1 flags matching stats.inliers and nothing written past the count; for solvers a finite,
// symmetric, positive definite covariance over the observable block, NaN where z is involved in
// 2-D. Empty when all hold, else what is wrong.
std::string output_problem(const rave_plugin_descriptor& d, const Problem& p, const Outcome& o) {
  const int dims = p.dimensions;
  for (int k = 0; k < dims; ++k) {
    if (!std::isfinite(o.velocity[k])) return "velocity " + vector_text(o.velocity) + " is not finite";
  }
  if (dims == 2 && o.velocity[2] != 0.0) return "2-D velocity has vz = " + std::to_string(o.velocity[2]) + ", expected 0";
  if (d.kind == RAVE_PLUGIN_KIND_OUTLIER_REJECTOR) {
    const std::size_t n = p.scan.size();
    uint32_t ones = 0;
    for (std::size_t i = 0; i < n; ++i) {
      if (o.mask[i] > 1) return "mask flag " + std::to_string(i) + " is " + std::to_string(o.mask[i]) + ", expected 0 or 1";
      ones += o.mask[i];
    }
    if (o.mask[n] != 0xAB) return "the plugin wrote past the mask's capacity";
    if (ones != o.rejector.inliers) {
      return "stats.inliers is " + std::to_string(o.rejector.inliers) + " but the mask holds " +
             std::to_string(ones) + " inliers";
    }
    return {};
  }
  Eigen::MatrixXd cov(dims, dims);
  for (int r = 0; r < dims; ++r) {
    for (int c = 0; c < dims; ++c) cov(r, c) = o.covariance[3 * r + c];
  }
  if (!cov.allFinite()) return "covariance has a NaN or infinite entry in the observable block";
  const double scale = cov.cwiseAbs().maxCoeff();
  if (!((cov - cov.transpose()).cwiseAbs().maxCoeff() <= 1e-9 * scale)) return "covariance is not symmetric";
  if (Eigen::LLT<Eigen::MatrixXd>(cov).info() != Eigen::Success) return "covariance is not positive definite";
  if (dims == 2) {
    for (int k : {2, 5, 6, 7, 8}) {
      if (!std::isnan(o.covariance[k])) return "2-D covariance entry " + std::to_string(k) + " involves z but is not NaN";
    }
  }
  return {};
}

// ---------------------------------------------------------------------------------------------
// Test scans
// ---------------------------------------------------------------------------------------------

Problem synthetic_problem(int dims, double outlier_fraction, uint64_t seed, bool true_mask,
                          uint32_t detections = 200) {
  synthetic::ScanSpec spec;
  spec.detections = detections;
  spec.dimensions = dims;
  spec.outlier_fraction = outlier_fraction;
  spec.seed = seed;
  const synthetic::LabeledScan labeled = synthetic::make_scan(spec);
  Problem p;
  p.scan = labeled.scan;
  p.scan.label.clear();  // never lent to a plugin, and a plugin never sees it anyway
  p.dimensions = dims;
  p.seed = 1000 + seed;
  p.truth = labeled.velocity;
  if (true_mask) p.solver_mask = labeled.is_inlier;
  char name[96];
  std::snprintf(name, sizeof name, "%d-D scan (%u detections, %.0f%% outliers, seed %llu)", dims,
                detections, 100 * outlier_fraction, static_cast<unsigned long long>(seed));
  p.name = name;
  return p;
}

void push(Scan& s, double x, double y, double z, double doppler) {
  s.x.push_back(x);
  s.y.push_back(y);
  s.z.push_back(z);
  s.doppler.push_back(doppler);
}

// ---------------------------------------------------------------------------------------------
// The checks
// ---------------------------------------------------------------------------------------------

struct Settings {
  double tolerance = 0.1;
  unsigned timeout_s = 120;
};

// Parses an option's TOML default into a config entry of the declared type (an integer literal
// for a double option is passed as an integer, as the host does). Throws std::runtime_error.
struct OwnedEntry {
  rave_config_entry entry{};
  std::string key, text;
};

OwnedEntry default_entry(const rave_option_info& o) {
  OwnedEntry e;
  e.key = o.key;
  toml::table t;
  try {
    t = toml::parse(std::string("value = ") + o.default_value);
  } catch (const toml::parse_error& error) {
    throw std::runtime_error("option '" + e.key + "': default " + o.default_value +
                             " is not a TOML value: " + std::string(error.description()));
  }
  const toml::node& n = *t.get("value");
  rave_config_entry& c = e.entry;
  c.struct_size = sizeof c;
  if (n.is_boolean()) {
    c.type = RAVE_VALUE_BOOL;
    c.int_value = n.as_boolean()->get() ? 1 : 0;
  } else if (n.is_integer()) {
    c.type = RAVE_VALUE_INT;
    c.int_value = n.as_integer()->get();
  } else if (n.is_floating_point()) {
    c.type = RAVE_VALUE_DOUBLE;
    c.double_value = n.as_floating_point()->get();
  } else if (n.is_string()) {
    c.type = RAVE_VALUE_STRING;
    e.text = n.as_string()->get();
  } else {
    throw std::runtime_error("option '" + e.key + "': default " + o.default_value +
                             " is not a boolean, number or string");
  }
  const bool matches = c.type == o.type || (o.type == RAVE_VALUE_DOUBLE && c.type == RAVE_VALUE_INT);
  if (!matches) {
    throw std::runtime_error("option '" + e.key + "': default " + o.default_value +
                             " does not have the declared type " + std::to_string(o.type));
  }
  return e;
}

// Pointers into `entries` are fixed up after the vector stops moving.
rave_config make_config(std::vector<OwnedEntry>& entries, std::vector<rave_config_entry>& table) {
  table.clear();
  for (OwnedEntry& e : entries) {
    e.entry.key = e.key.c_str();
    e.entry.string_value = e.entry.type == RAVE_VALUE_STRING ? e.text.c_str() : nullptr;
    table.push_back(e.entry);
  }
  return {sizeof(rave_config), static_cast<uint32_t>(table.size()), table.empty() ? nullptr : table.data()};
}

CheckResult check_descriptor(const rave_plugin_descriptor& d) {
  if (d.struct_size < sizeof(rave_plugin_descriptor)) {
    return fail("struct_size " + std::to_string(d.struct_size) + " < " + std::to_string(sizeof(rave_plugin_descriptor)));
  }
  if (!valid_id(d.id)) return fail("id is not [a-z0-9_]+");
  if (d.kind != RAVE_PLUGIN_KIND_OUTLIER_REJECTOR && d.kind != RAVE_PLUGIN_KIND_SOLVER) {
    return fail("unknown kind " + std::to_string(d.kind));
  }
  if (!non_empty(d.version)) return fail("no version");
  if (!non_empty(d.description)) return fail("no description");
  if (d.create == nullptr) return fail("no create function");
  if (d.option_count > 0 && d.options == nullptr) return fail("option_count > 0 but options is NULL");
  std::set<std::string> keys;
  for (uint32_t i = 0; i < d.option_count; ++i) {
    const rave_option_info& o = d.options[i];
    const std::string at = "option " + std::to_string(i);
    if (o.struct_size < sizeof(rave_option_info)) return fail(at + ": struct_size too small");
    if (!non_empty(o.key)) return fail(at + ": no key");
    if (!keys.insert(o.key).second) return fail(at + ": duplicate key '" + o.key + "'");
    if (o.type < RAVE_VALUE_BOOL || o.type > RAVE_VALUE_STRING) return fail(at + " '" + o.key + "': unknown type");
    if (o.default_value == nullptr) return fail(at + " '" + o.key + "': no default_value");
    if (!non_empty(o.help)) return fail(at + " '" + o.key + "': no help text");
    try {
      default_entry(o);
    } catch (const std::runtime_error& e) {
      return fail(e.what());
    }
  }
  return pass(std::string(d.kind == RAVE_PLUGIN_KIND_SOLVER ? "solver" : "rejector") + " " +
              d.version + ", " + std::to_string(d.option_count) + " options");
}

CheckResult check_create_destroy(const rave_plugin_descriptor& d) {
  constexpr int kRounds = 200;
  const rave_config empty{sizeof(rave_config), 0, nullptr};
  for (int i = 0; i < kRounds; ++i) {
    Created c = create(d, i % 2 == 0 ? nullptr : &empty);
    if (c.status != RAVE_STATUS_OK || c.instance == nullptr) {
      return fail("create() #" + std::to_string(i) + " with the defaults: " + status_name(c.status) + ": " + c.message);
    }
    rave_plugin_instance* p = c.instance;
    std::string bad;
    if (p->struct_size < sizeof(rave_plugin_instance)) bad = "instance struct_size too small";
    else if (p->destroy == nullptr) bad = "no destroy";
    else if (p->last_error == nullptr) bad = "no last_error";
    else if (d.kind == RAVE_PLUGIN_KIND_OUTLIER_REJECTOR && (p->reject == nullptr || p->solve != nullptr))
      bad = "a rejector must set reject and leave solve NULL";
    else if (d.kind == RAVE_PLUGIN_KIND_SOLVER && (p->solve == nullptr || p->reject != nullptr))
      bad = "a solver must set solve and leave reject NULL";
    else if (p->last_error(p) == nullptr) bad = "last_error() returned NULL (expected \"\")";
    if (!bad.empty()) {
      if (p->destroy != nullptr) p->destroy(p);
      return fail(bad);
    }
    p->destroy(p);
  }
  return pass(std::to_string(kRounds) + " instances");
}

CheckResult check_unknown_key(const rave_plugin_descriptor& d) {
  const char* key = "plugin_check_no_such_key";
  rave_config_entry entry{sizeof(rave_config_entry), RAVE_VALUE_INT, key, 1, 0.0, nullptr};
  const rave_config config{sizeof(rave_config), 1, &entry};
  Created c = create(d, &config);
  if (c.status == RAVE_STATUS_OK) {
    if (c.instance != nullptr) c.instance->destroy(c.instance);
    return fail("accepted the unknown key '" + std::string(key) + "'");
  }
  if (c.instance != nullptr) return fail("refused, but left *out non-NULL");
  if (c.status != RAVE_STATUS_INVALID_CONFIG) return fail("status " + status_name(c.status) + ", expected invalid_config");
  if (c.message.find(key) == std::string::npos) return fail("the message does not name the key: \"" + c.message + "\"");
  if (c.entry_index != 0) return fail("entry_index " + std::to_string(c.entry_index) + ", expected 0 (the entry to blame)");
  return pass("\"" + c.message + "\"");
}

CheckResult check_option_defaults(const rave_plugin_descriptor& d) {
  std::vector<OwnedEntry> all;
  std::vector<rave_config_entry> table;
  for (uint32_t i = 0; i < d.option_count; ++i) {
    std::vector<OwnedEntry> one{default_entry(d.options[i])};
    const rave_config config = make_config(one, table);
    Created c = create(d, &config);
    if (c.status != RAVE_STATUS_OK || c.instance == nullptr) {
      return fail("option '" + std::string(d.options[i].key) + "' = " + d.options[i].default_value +
                  " (its default) refused: " + status_name(c.status) + ": " + c.message);
    }
    c.instance->destroy(c.instance);
    all.push_back(default_entry(d.options[i]));
  }
  const rave_config config = make_config(all, table);
  Created c = create(d, &config);
  if (c.status != RAVE_STATUS_OK || c.instance == nullptr) {
    return fail("every option at its default together refused: " + status_name(c.status) + ": " + c.message);
  }
  c.instance->destroy(c.instance);
  return pass(std::to_string(d.option_count) + " options, one by one and together");
}

// A call that must be answered (any status, never a crash); a failure needs a message and an
// OK answer sane outputs. `must_fail`: an OK answer is itself a failure.
std::string answered(const rave_plugin_descriptor& d, const Problem& p, const Outcome& o, bool must_fail) {
  if (o.status < RAVE_STATUS_OK || o.status > RAVE_STATUS_INTERNAL_ERROR) {
    return p.name + ": unknown status " + std::to_string(o.status);
  }
  if (o.status != RAVE_STATUS_OK) {
    if (o.error.empty()) return p.name + ": status " + status_name(o.status) + " without a last_error message";
    return {};
  }
  if (must_fail) return p.name + ": answered ok, expected a failure status";
  const std::string problem = output_problem(d, p, o);
  return problem.empty() ? std::string() : p.name + ": answered ok but " + problem;
}

CheckResult check_answers(const rave_plugin_descriptor& d, const std::vector<Problem>& problems, bool must_fail) {
  Instance instance(d);
  std::string statuses;
  for (const Problem& p : problems) {
    const Outcome o = call(d, instance.get(), p);
    const std::string problem = answered(d, p, o, must_fail);
    if (!problem.empty()) return fail(problem);
    statuses += (statuses.empty() ? "" : ", ") + std::to_string(p.dimensions) + "-D " + status_name(o.status);
  }
  return pass(statuses);
}

std::vector<Problem> empty_scans() {
  std::vector<Problem> out;
  for (int dims : {2, 3}) {
    Problem p;
    p.dimensions = dims;
    p.name = std::to_string(dims) + "-D empty scan";
    out.push_back(p);
  }
  return out;
}

std::vector<Problem> nan_scans() {
  std::vector<Problem> out;
  for (int dims : {2, 3}) {
    Problem p = synthetic_problem(dims, 0.0, 3, true);
    p.scan.x[5] = NAN;
    p.scan.doppler[17] = NAN;
    p.scan.y[40] = INFINITY;
    p.name = std::to_string(dims) + "-D scan with NaN and infinite values";
    out.push_back(p);
  }
  return out;
}

std::vector<Problem> too_few_scans() {
  std::vector<Problem> out;
  for (int dims : {2, 3}) {
    Problem p = synthetic_problem(dims, 0.0, 4, false);
    const std::size_t keep = static_cast<std::size_t>(dims - 1);
    for (auto* v : {&p.scan.x, &p.scan.y, &p.scan.z, &p.scan.doppler, &p.scan.snr}) v->resize(keep);
    p.name = std::to_string(dims) + "-D scan of " + std::to_string(keep) + " detection(s)";
    out.push_back(p);
  }
  return out;
}

// 2-D: every detection on one line of sight (rank 1). 3-D: every detection in the z = 0 plane,
// so vz is unobservable (rank 2).
std::vector<Problem> degenerate_scans() {
  std::vector<Problem> out;
  Problem line;
  line.dimensions = 2;
  for (int i = 0; i < 60; ++i) push(line.scan, 1.0 + i, 0.0, 0.0, -1.5 + 0.01 * (i % 3));
  line.name = "2-D scan on one line of sight";
  out.push_back(line);
  Problem plane;
  plane.dimensions = 3;
  for (int i = 0; i < 60; ++i) {
    const double a = -1.0 + 2.0 * i / 59.0;
    push(plane.scan, 10 * std::cos(a), 10 * std::sin(a), 0.0, -(1.5 * std::cos(a) - 0.4 * std::sin(a)));
  }
  plane.name = "3-D scan in one plane";
  out.push_back(plane);
  for (Problem& p : out) p.solver_mask.clear();
  return out;
}

CheckResult check_bad_arguments(const rave_plugin_descriptor& d) {
  Instance instance(d);
  Problem p = synthetic_problem(3, 0.0, 5, false);
  p.name = "dimensions = 4";
  Outcome o = call(d, instance.get(), p, std::nullopt, 4);
  if (o.status == RAVE_STATUS_OK) return fail("dimensions = 4 answered ok, expected invalid_argument");
  std::string problem = answered(d, p, o, true);
  if (!problem.empty()) return fail(problem);
  if (d.kind == RAVE_PLUGIN_KIND_OUTLIER_REJECTOR) {
    p.name = "mask_capacity below the detection count";
    o = call(d, instance.get(), p, static_cast<uint32_t>(p.scan.size() / 2));
    problem = answered(d, p, o, true);
    if (!problem.empty()) return fail(problem);
  }
  return pass();
}

CheckResult check_finite_output(const rave_plugin_descriptor& d) {
  Instance instance(d);
  for (int dims : {2, 3}) {
    const Problem p = synthetic_problem(dims, 0.0, 6, true);
    const Outcome o = call(d, instance.get(), p);
    if (o.status != RAVE_STATUS_OK) return fail(p.name + ": " + status_name(o.status) + ": " + o.error);
    const std::string problem = output_problem(d, p, o);
    if (!problem.empty()) return fail(p.name + ": " + problem);
  }
  return pass("2-D and 3-D clean scans");
}

CheckResult check_determinism(const rave_plugin_descriptor& d) {
  Instance first(d);
  std::optional<Instance> second;
  second.emplace(d);
  for (int dims : {3, 2}) {
    const Problem p = synthetic_problem(dims, 0.2, 7, true);
    const Outcome a = call(d, first.get(), p);
    const Outcome b = call(d, first.get(), p);
    const Outcome c = call(d, second->get(), p);
    if (!a.same_bits(b)) return fail(p.name + ": two calls on one instance with seed " + std::to_string(p.seed) + " differ: velocity " + vector_text(a.velocity) + " then " + vector_text(b.velocity));
    if (!a.same_bits(c)) return fail(p.name + ": two instances with seed " + std::to_string(p.seed) + " differ: velocity " + vector_text(a.velocity) + " and " + vector_text(c.velocity));
    second.emplace(d);  // and a fresh one after other calls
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
  std::vector<Outcome> reference[2];
  const auto begin = std::chrono::steady_clock::now();
  {
    Instance one(d);
    for (int t = 0; t < 2; ++t) {
      for (const Problem& p : lists[t]) reference[t].push_back(call(d, one.get(), p));
    }
  }
  // About a second of calls per thread, at least 100 and at most 4000. The threads run free
  // (no lock step: waking from a barrier takes longer than a call) on scans large enough that
  // their calls overlap.
  const double per_call_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count() / 8.0;
  const int rounds = static_cast<int>(std::clamp(1.0 / std::max(per_call_s, 1e-7), 100.0, 4000.0));
  std::latch start(2);
  std::string mismatch[2];
  auto work = [&](int t) {
    Instance mine(d);
    start.arrive_and_wait();
    for (int i = 0; i < rounds; ++i) {
      const std::size_t k = static_cast<std::size_t>(i) % lists[t].size();
      const Outcome o = call(d, mine.get(), lists[t][k]);
      if (!o.same_bits(reference[t][k])) {
        mismatch[t] = "thread " + std::to_string(t) + ", call " + std::to_string(i) + " (" + lists[t][k].name +
                      "): velocity " + vector_text(o.velocity) + " (" + status_name(o.status) +
                      "), one thread gave " + vector_text(reference[t][k].velocity);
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

CheckResult check_accuracy(const rave_plugin_descriptor& d, double tolerance) {
  Instance instance(d);
  double worst = 0.0;
  std::string worst_name, note;
  for (int dims : {3, 2}) {
    for (uint64_t seed = 1; seed <= 5; ++seed) {
      Problem p = synthetic_problem(dims, 0.2, 20 + seed, true);
      Outcome o = call(d, instance.get(), p);
      // A rejector that keeps every detection by design (termination all_inliers) is not an
      // outlier rejector; it is held to the clean scan instead.
      if (o.status == RAVE_STATUS_OK && d.kind == RAVE_PLUGIN_KIND_OUTLIER_REJECTOR &&
          o.rejector.termination == RAVE_TERMINATION_ALL_INLIERS) {
        p = synthetic_problem(dims, 0.0, 20 + seed, true);
        o = call(d, instance.get(), p);
        note = " (keeps all detections: measured on outlier-free scans)";
      }
      if (o.status != RAVE_STATUS_OK) return fail(p.name + ": " + status_name(o.status) + ": " + o.error);
      double e2 = 0.0;
      for (int k = 0; k < dims; ++k) e2 += (o.velocity[k] - p.truth(k)) * (o.velocity[k] - p.truth(k));
      const double error = std::sqrt(e2);
      if (!(error <= worst)) {
        worst = error;
        worst_name = p.name;
      }
      if (!(error <= tolerance)) {
        char text[160];
        std::snprintf(text, sizeof text, ": velocity error %.4g m/s > tolerance %.4g m/s, estimate ", error, tolerance);
        return fail(p.name + text + vector_text(o.velocity) + ", truth " + vector_text(p.truth.data()));
      }
    }
  }
  char text[96];
  std::snprintf(text, sizeof text, "worst velocity error %.4g m/s <= %.4g m/s", worst, tolerance);
  return pass(text + note);
}

class Report {
 public:
  void line(const std::string& name, const CheckResult& r) {
    ++checks_;
    if (!r.pass) ++failures_;
    std::printf("%s %s%s%s\n", r.pass ? "PASS" : "FAIL", name.c_str(), r.detail.empty() ? "" : ": ",
                r.detail.c_str());
    std::fflush(stdout);
  }
  int finish(const std::string& library) const {
    std::printf("plugin-check %s: %d checks, %d failed\n", library.c_str(), checks_, failures_);
    return failures_ == 0 ? 0 : 1;
  }

 private:
  int checks_ = 0;
  int failures_ = 0;
};

}  // namespace

int run_plugin_check(int argc, char** argv) {
  const Args args(argc, argv, 2, {"--tolerance", "--timeout"}, {});
  if (args.help()) {
    std::fputs(kUsage, stdout);
    return 0;
  }
  if (args.positional().size() != 1) throw UsageError("expected one plugin library");
  Settings settings;
  try {
    settings.tolerance = std::stod(args.value("--tolerance", "0.1"));
    settings.timeout_s = static_cast<unsigned>(std::stoul(args.value("--timeout", "120")));
  } catch (const std::exception&) {
    throw UsageError("--tolerance and --timeout take a number");
  }
  if (!(settings.tolerance > 0.0) || settings.timeout_s == 0) {
    throw UsageError("--tolerance and --timeout must be > 0");
  }
  const std::string library = args.positional()[0];
  Report report;

  void* handle = dlopen(library.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (handle == nullptr) {
    const char* why = dlerror();
    report.line("load", fail(std::string("dlopen: ") + (why ? why : "unknown reason")));
    return report.finish(library);
  }
  report.line("load", pass());
  dlerror();
  void* symbol = dlsym(handle, RAVE_PLUGIN_ENTRY_SYMBOL);
  if (symbol == nullptr) {
    report.line("entry-symbol", fail("no exported symbol '" RAVE_PLUGIN_ENTRY_SYMBOL "'"));
    return report.finish(library);
  }
  report.line("entry-symbol", pass());
  const auto entry = reinterpret_cast<rave_plugin_entry_fn>(symbol);

  const CheckResult abi = isolated([&] {
    const rave_library* table = entry();
    if (table == nullptr) return fail(RAVE_PLUGIN_ENTRY_SYMBOL "() returned NULL");
    const rave_version host{RAVE_ABI_VERSION_MAJOR, RAVE_ABI_VERSION_MINOR, RAVE_ABI_VERSION_PATCH};
    if (table->abi_version.major != host.major) {
      return fail("library built for ABI " + version_string(table->abi_version) + ", host uses ABI " +
                  version_string(host) + " (the major versions must match)");
    }
    if (entry() != table) return fail("a second call returned another table (expected one static table)");
    return pass("ABI " + version_string(table->abi_version) + ", host " + version_string(host));
  }, settings.timeout_s);
  report.line("abi-version", abi);
  if (!abi.pass) return report.finish(library);

  const CheckResult table_check = isolated([&] {
    const rave_library* table = entry();
    if (table->struct_size < sizeof(rave_library)) return fail("struct_size " + std::to_string(table->struct_size) + " too small");
    if (table->plugin_count == 0) return fail("the library lists no plugins");
    if (table->plugins == nullptr) return fail("plugins is NULL");
    std::set<std::string> ids;
    for (uint32_t i = 0; i < table->plugin_count; ++i) {
      const char* id = table->plugins[i].id;
      if (!valid_id(id)) return fail("plugin " + std::to_string(i) + " has no valid id");
      if (!ids.insert(id).second) return fail("duplicate plugin id '" + std::string(id) + "'");
    }
    return pass(std::to_string(table->plugin_count) + " plugin(s)");
  }, settings.timeout_s);
  report.line("library-table", table_check);
  if (!table_check.pass) return report.finish(library);

  const rave_library* table = entry();
  for (uint32_t i = 0; i < table->plugin_count; ++i) {
    const rave_plugin_descriptor& d = table->plugins[i];
    const std::string id = d.id;
    auto run = [&](const char* name, const std::function<CheckResult()>& body) {
      const CheckResult r = isolated(body, settings.timeout_s);
      report.line(id + ": " + name, r);
      return r.pass;
    };
    if (!run("descriptor", [&] { return check_descriptor(d); })) continue;
    if (!run("create-destroy", [&] { return check_create_destroy(d); })) continue;
    run("unknown-key", [&] { return check_unknown_key(d); });
    run("option-defaults", [&] { return check_option_defaults(d); });
    run("bad-arguments", [&] { return check_bad_arguments(d); });
    run("empty-scan", [&] { return check_answers(d, empty_scans(), false); });
    run("nan-detections", [&] { return check_answers(d, nan_scans(), false); });
    run("too-few-detections", [&] { return check_answers(d, too_few_scans(), false); });
    run("degenerate-geometry", [&] { return check_answers(d, degenerate_scans(), false); });
    run("finite-output", [&] { return check_finite_output(d); });
    run("determinism", [&] { return check_determinism(d); });
    run("thread-safety", [&] { return check_thread_safety(d); });
    run("accuracy", [&] { return check_accuracy(d, settings.tolerance); });
  }
  // The library stays loaded until exit: a plugin's static destructors run after ours.
  return report.finish(library);
}

}  // namespace rave::cli
