#include "rave/io/estimates_csv.hpp"

#include <cmath>
#include <cstdio>

#include "rave/io/csv.hpp"
#include "rave/io/number_format.hpp"

namespace rave::io {

namespace {

void append(std::string& line, const char* format, double value) {
  line += format_number(value, format, Medium::csv);
  line += ',';
}

const char* termination_name(rave_termination t) {
  switch (t) {
    case RAVE_TERMINATION_CLOSED_FORM:
      return "closed_form";
    case RAVE_TERMINATION_CONVERGED:
      return "converged";
    case RAVE_TERMINATION_CONFIDENCE_REACHED:
      return "confidence_reached";
    case RAVE_TERMINATION_MAX_ITERATIONS:
      return "max_iterations";
    case RAVE_TERMINATION_NO_PROGRESS:
      return "no_progress";
    case RAVE_TERMINATION_ALL_INLIERS:
      return "all_inliers";
    default:
      return "unknown";
  }
}

// The standard deviation of axis k, as the file writes it: NaN where the variance is not (a 2-D
// estimate's vz, a failed scan).
double sigma_of(const ScanEstimate& e, int k) {
  const double variance = e.covariance(k, k);
  return variance >= 0.0 ? std::sqrt(variance) : NAN;
}

}  // namespace

std::string estimates_header(const EstimateColumns& columns) {
  std::string header = "stamp,vx,vy,vz,status,points,inliers,sigma_vx,sigma_vy,sigma_vz,runtime_us";
  if (columns.stats) {
    header +=
        ",gated,rejector_iterations,rejector_score,rejector_termination,"
        "rejector_degenerate_samples,prior_used,solver_iterations,solver_cost,"
        "solver_termination,failure";
  }
  return header + "\n";
}

std::string format_estimate(const ScanEstimate& e, const EstimateColumns& columns) {
  std::string line;
  line.reserve(160);
  append(line, "%.6f", e.stamp);
  for (int k = 0; k < 3; ++k) append(line, "%.6f", e.velocity(k));
  line += status_name(e.status);
  line += ',' + std::to_string(e.points) + ',' + std::to_string(e.inliers) + ',';
  for (int k = 0; k < 3; ++k) append(line, "%.6g", sigma_of(e, k));
  char runtime[32];
  std::snprintf(runtime, sizeof runtime, "%.1f", e.runtime_us);
  line += runtime;
  if (columns.stats) {
    line += ',' + std::to_string(e.gated) + ',';
    if (e.has_rejector_stats) {
      line += std::to_string(e.rejector.iterations) + ',';
      append(line, "%.6g", e.rejector.score);
      line += std::string(termination_name(e.rejector.termination)) + ',' +
              std::to_string(e.rejector.degenerate_samples) + ',' +
              std::to_string(e.rejector.prior_used) + ',';
    } else {
      line += ",,,,,";  // the five rejector fields left empty
    }
    if (e.has_solver_stats) {
      line += std::to_string(e.solver.iterations) + ',';
      append(line, "%.9g", e.solver.final_cost);
      line += termination_name(e.solver.termination);
    } else {
      line += ",,";  // iterations, cost and termination left empty
    }
    // The failure reason is free text: keep the CSV parseable.
    std::string reason = e.failure;
    for (char& c : reason) {
      if (c == ',' || c == '\n' || c == '\r') c = ';';
    }
    line += ',' + reason;
  }
  return line + '\n';
}

std::optional<EstimateStatus> parse_status(std::string_view name) {
  for (const EstimateStatus status : {EstimateStatus::ok, EstimateStatus::zero_velocity,
                                      EstimateStatus::rejected, EstimateStatus::failed}) {
    if (name == status_name(status)) return status;
  }
  return std::nullopt;
}

EstimateRow estimate_row(const ScanEstimate& e) {
  EstimateRow row;
  row.stamp = e.stamp;
  row.status = e.status;
  row.velocity = e.velocity;
  for (int k = 0; k < 3; ++k) row.sigma(k) = sigma_of(e, k);
  row.vz_observable = !std::isnan(row.sigma(2));
  return row;
}

std::vector<EstimateRow> read_estimates_csv(const std::filesystem::path& file) {
  CsvReader csv(file);
  const int c_stamp = csv.require("stamp");
  const int c_vx = csv.require("vx");
  const int c_vy = csv.require("vy");
  const int c_vz = csv.require("vz");
  const int c_status = csv.require("status");
  const int c_sigma[3] = {csv.column("sigma_vx"), csv.column("sigma_vy"), csv.column("sigma_vz")};
  const int c_sigma_vz = c_sigma[2];
  std::vector<EstimateRow> rows;
  while (csv.next_row()) {
    EstimateRow row;
    row.stamp = csv.finite_number(c_stamp);
    const auto status = parse_status(csv.field(c_status));
    if (!status) {
      throw InputError(csv.where() +
                       "column 'status': expected ok, zero_velocity, rejected or "
                       "failed, found '" +
                       std::string(csv.field(c_status)) + "'");
    }
    row.status = *status;
    if (row.status == EstimateStatus::ok || row.status == EstimateStatus::zero_velocity) {
      row.velocity = {csv.finite_number(c_vx), csv.finite_number(c_vy), csv.finite_number(c_vz)};
      row.vz_observable = c_sigma_vz < 0 || !csv.field(c_sigma_vz).empty();
      for (int k = 0; k < 3; ++k) {
        if (c_sigma[k] >= 0 && !csv.field(c_sigma[k]).empty())
          row.sigma(k) = csv.finite_number(c_sigma[k]);
      }
    }
    rows.push_back(row);
  }
  return rows;
}

}  // namespace rave::io
