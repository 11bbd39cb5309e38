// rave/pipeline/scan_stream.hpp - the pipeline fed one scan at a time, as scans arrive.
//
// A ScanStream is the one loop body of every caller that runs a sequence: offline (a ScanSource
// read to its end) and live (rave_ros_node, one PointCloud2 at a time). It owns the two things
// that must not differ between them, so offline and live give the same bits for the same scans:
//
//   - the scan index: the k-th scan it estimates (k = 0, 1, ...) goes through
//     Pipeline::process(scan, k), which is what `rave estimate` does with the k-th scan of a file;
//   - the stamp policy: a scan is estimated only when its stamp is finite and later than the
//     stamp of the last scan estimated. Any other scan is dropped (no estimate, the pipeline's
//     state and the scan index unchanged) and counted by kind: `duplicate_stamp` (equal),
//     `out_of_order_stamp` (earlier), `invalid_stamp` (NaN or infinite). The filter and the warm
//     start assume time order; an equal stamp is a message sent twice (a driver, a bag played
//     twice), and an estimate for it would be a second vote for the same data.
//
// The readers of every recorded format already refuse (or, with skip_bad_rows, drop) a stamp
// going backwards, and none of the recorded sequences holds two scans with one stamp, so wrapping
// `rave estimate`'s loop in a ScanStream leaves its output unchanged.
//
//   ScanStream stream(config, registry);
//   while (source.next(scan)) {
//     const StreamResult& r = stream.push(scan);
//     if (r.estimated()) write(r.estimate);           // or count r.verdict
//   }
//
// Not thread-safe (a Pipeline is not): one ScanStream per thread.
#pragma once

#include <array>
#include <cstdint>
#include <optional>

#include "rave/pipeline/pipeline.hpp"

namespace rave {

// What the stream did with one scan.
enum class StreamVerdict : uint8_t {
  estimated,
  duplicate_stamp,
  out_of_order_stamp,
  invalid_stamp
};

const char* verdict_name(StreamVerdict verdict);

struct StreamResult {
  StreamVerdict verdict = StreamVerdict::estimated;
  // The index the pipeline got (when estimated): the number of scans estimated before this one.
  uint64_t scan_index = 0;
  // When estimated: Pipeline::process's result. When dropped: stamp and points of the scan,
  // status failed, `failure` says why; nothing else is filled.
  ScanEstimate estimate;

  bool estimated() const { return verdict == StreamVerdict::estimated; }
};

// Counts since construction (or reset()).
struct StreamStatistics {
  uint64_t scans = 0;                  // every scan pushed
  std::array<uint64_t, 4> verdicts{};  // by StreamVerdict
  std::array<uint64_t, 4> statuses{};  // estimated scans by EstimateStatus
  uint64_t detections = 0;             // in the estimated scans
  double runtime_us = 0.0;             // Pipeline::process, summed over the estimated scans

  uint64_t count(StreamVerdict v) const { return verdicts[static_cast<std::size_t>(v)]; }
  uint64_t count(EstimateStatus s) const { return statuses[static_cast<std::size_t>(s)]; }
  uint64_t estimated() const { return count(StreamVerdict::estimated); }
  uint64_t dropped() const { return scans - estimated(); }
};

class ScanStream {
 public:
  // Makes the pipeline named by the config (throws InputError as Pipeline does).
  ScanStream(const Config& config, const PluginRegistry& registry);
  // Streams through a pipeline the caller owns and keeps alive (run_sequence's offline loop,
  // whose callers hold their Pipeline).
  explicit ScanStream(Pipeline& pipeline);

  // Estimates `scan` or drops it by the stamp policy. The result is valid until the next push.
  const StreamResult& push(const Scan& scan);

  // A new sequence: forgets the pipeline's filter and warm start, the last stamp, the scan index
  // and the counts.
  void reset();

  const StreamStatistics& statistics() const { return statistics_; }
  // Stamp of the last scan estimated; NaN before the first.
  double last_stamp() const { return last_stamp_; }
  const Pipeline& pipeline() const { return *pipeline_; }

 private:
  StreamVerdict admit(double stamp) const;

  std::optional<Pipeline> owned_pipeline_;  // empty when the caller's pipeline is borrowed
  Pipeline* pipeline_;
  double last_stamp_;
  StreamResult result_;
  StreamStatistics statistics_;
};

}  // namespace rave
