#include "rave/pipeline/scan_stream.hpp"

#include <cmath>

namespace rave {

const char* verdict_name(StreamVerdict verdict) {
  switch (verdict) {
    case StreamVerdict::estimated:
      return "estimated";
    case StreamVerdict::duplicate_stamp:
      return "duplicate_stamp";
    case StreamVerdict::out_of_order_stamp:
      return "out_of_order_stamp";
    case StreamVerdict::invalid_stamp:
      return "invalid_stamp";
  }
  return "invalid_stamp";
}

ScanStream::ScanStream(const Config& config, const PluginRegistry& registry)
    : owned_pipeline_(std::in_place, config, registry),
      pipeline_(&*owned_pipeline_),
      last_stamp_(NAN) {}

ScanStream::ScanStream(Pipeline& pipeline) : pipeline_(&pipeline), last_stamp_(NAN) {}

StreamVerdict ScanStream::admit(double stamp) const {
  if (!std::isfinite(stamp)) return StreamVerdict::invalid_stamp;
  if (std::isnan(last_stamp_) || stamp > last_stamp_) return StreamVerdict::estimated;
  return stamp == last_stamp_ ? StreamVerdict::duplicate_stamp : StreamVerdict::out_of_order_stamp;
}

const StreamResult& ScanStream::push(const Scan& scan) {
  const StreamVerdict verdict = admit(scan.stamp);
  ++statistics_.scans;
  ++statistics_.verdicts[static_cast<std::size_t>(verdict)];
  result_.verdict = verdict;
  if (verdict != StreamVerdict::estimated) {
    result_.estimate = ScanEstimate{};
    result_.estimate.stamp = scan.stamp;
    result_.estimate.points = static_cast<uint32_t>(scan.size());
    result_.estimate.failure = std::string("dropped: ") + verdict_name(verdict) + " (last stamp " +
                               std::to_string(last_stamp_) + ")";
    return result_;
  }
  result_.scan_index = statistics_.estimated() - 1;
  result_.estimate = pipeline_->process(scan, result_.scan_index);
  last_stamp_ = scan.stamp;
  ++statistics_.statuses[static_cast<std::size_t>(result_.estimate.status)];
  statistics_.detections += scan.size();
  statistics_.runtime_us += result_.estimate.runtime_us;
  return result_;
}

void ScanStream::reset() {
  pipeline_->reset();
  last_stamp_ = NAN;
  statistics_ = StreamStatistics{};
}

}  // namespace rave
