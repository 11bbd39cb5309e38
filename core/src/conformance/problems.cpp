#include "problems.hpp"

#include <cmath>
#include <cstdio>

#include "rave/synthetic.hpp"

namespace rave::conformance {

namespace {

void push(Scan& s, double x, double y, double z, double doppler) {
  s.x.push_back(x);
  s.y.push_back(y);
  s.z.push_back(z);
  s.doppler.push_back(doppler);
}

}  // namespace

Problem synthetic_problem(int dims, double outlier_fraction, uint64_t seed, bool true_mask,
                          uint32_t detections) {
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
    push(plane.scan, 10 * std::cos(a), 10 * std::sin(a), 0.0,
         -(1.5 * std::cos(a) - 0.4 * std::sin(a)));
  }
  plane.name = "3-D scan in one plane";
  out.push_back(plane);
  for (Problem& p : out) p.solver_mask.clear();
  return out;
}

}  // namespace rave::conformance
