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

ModelProblem single_radar_model(const Problem& p) {
  ModelProblem out;
  out.problem = p;
  out.problem.name = p.name + " as a single-radar linear model";
  out.model = doppler_model(p.scan, p.dimensions);
  out.truth = p.truth.head(p.dimensions);
  return out;
}

namespace {

std::vector<Mounting> rig_mountings(int unknowns) {
  if (unknowns == 3) {
    return {Mounting::planar(3.6, 0.0, 0.0), Mounting::planar(-0.8, 0.9, 1.9),
            Mounting::planar(-0.8, -0.9, -1.9)};
  }
  std::vector<Mounting> m = {
      Mounting::planar(3.6, 0.0, 0.0, 0.5), Mounting::planar(-0.8, 0.9, 1.6, 0.8),
      Mounting::planar(-0.8, -0.9, -1.6, 0.8), Mounting::planar(1.0, 0.0, 3.1, 1.8)};
  const double pitch = 0.3;  // the fourth radar looks down a little: w is observable in full
  Eigen::Matrix3d turn;
  turn << std::cos(pitch), 0.0, std::sin(pitch), 0.0, 1.0, 0.0, -std::sin(pitch), 0.0,
      std::cos(pitch);
  m[3].rotation = m[3].rotation * turn;
  return m;
}

void append_scan(Scan& to, const Scan& from) {
  for (auto [a, b] : {std::pair{&to.x, &from.x},
                      {&to.y, &from.y},
                      {&to.z, &from.z},
                      {&to.doppler, &from.doppler},
                      {&to.snr, &from.snr}}) {
    a->insert(a->end(), b->begin(), b->end());
  }
}

}  // namespace

ModelProblem rig_problem(int unknowns, double outlier_fraction, uint64_t seed) {
  ModelProblem out;
  const int dims = unknowns == 3 ? 2 : 3;
  out.truth = unknowns == 3 ? (Solution(3) << 8.0, 0.3, 0.25).finished()
                            : (Solution(6) << 5.0, 0.5, 0.1, 0.05, -0.04, 0.2).finished();
  out.model.unknowns = unknowns;
  const std::vector<Mounting> mountings = rig_mountings(unknowns);
  for (std::size_t k = 0; k < mountings.size(); ++k) {
    synthetic::ScanSpec spec;
    spec.detections = 150;
    spec.dimensions = dims;
    spec.velocity = radar_velocity(mountings[k], out.truth);
    spec.doppler_noise = 0.03;
    spec.outlier_fraction = outlier_fraction;
    spec.seed = seed + 7 * k;
    const synthetic::LabeledScan labeled = synthetic::make_scan(spec);
    append_scan(out.problem.scan, labeled.scan);
    append_rig_rows(out.model, labeled.scan, mountings[k]);
    out.problem.solver_mask.insert(out.problem.solver_mask.end(), labeled.is_inlier.begin(),
                                   labeled.is_inlier.end());
  }
  out.problem.dimensions = dims;
  out.problem.seed = 2000 + seed;
  char name[128];
  std::snprintf(name, sizeof name, "rig of %zu %d-D radars, %d unknowns (%.0f%% outliers)",
                mountings.size(), dims, unknowns, 100 * outlier_fraction);
  out.problem.name = name;
  return out;
}

Problem two_motion_problem(uint64_t seed) {
  synthetic::ScanSpec spec;
  spec.detections = 300;
  spec.dimensions = 2;
  spec.outlier_fraction = 0.4;
  spec.outlier_model = synthetic::OutlierModel::coherent_mover;
  spec.seed = seed;
  const synthetic::LabeledScan labeled = synthetic::make_scan(spec);
  Problem p;
  p.scan = labeled.scan;
  p.scan.label.clear();
  p.dimensions = 2;
  p.seed = 3000 + seed;
  p.truth = labeled.velocity;
  p.name = "2-D scan of two motions (60% static, 40% one coherent mover)";
  return p;
}

}  // namespace rave::conformance
