// Fuzzes the ROS 1 bag reader (rave/io/bag_source.hpp) through rave::io::open_source, the way
// `rave estimate --scans FILE.bag` reads a bag: any bytes must end in the scans of a valid bag or
// in a rave::InputError whose message names the file, never a crash, a sanitizer report, a hang
// or an exception of rosbag's own. Each input is read twice: with the topic and the field preset
// detected from the bag, and with the preset named (ti_mmwave), a truth topic and
// skip_bad_rows, as the seeds in corpus/bag/ (written by make_bag_seeds.cpp) expect.
//
// librosbag and its dependencies are Debian's, built without sanitizers: ASan still sees their
// heap through its malloc interceptors and any wild access that faults, but not an out-of-bounds
// read that stays inside mapped memory. The message deserialisers are header templates and are
// instrumented with the reader.
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <string>

#include "rave/error.hpp"
#include "rave/io/scan_source.hpp"

namespace {

// The reader takes a path: the input goes through one per-process temporary file, removed when
// the fuzzer exits.
struct ScratchFile {
  std::filesystem::path path = std::filesystem::temp_directory_path() /
                               ("rave_fuzz_bag_" + std::to_string(getpid()) + ".bag");
  ~ScratchFile() {
    std::error_code ignored;
    std::filesystem::remove(path, ignored);
  }
};

const std::filesystem::path& scratch_file() {
  static const ScratchFile file;
  return file.path;
}

bool write_scratch(const uint8_t* data, size_t size) {
  std::FILE* f = std::fopen(scratch_file().c_str(), "wb");
  if (f == nullptr) return false;
  const bool ok = std::fwrite(data, 1, size, f) == size;
  return std::fclose(f) == 0 && ok;
}

void read_bag(const rave::io::SourceOptions& options) {
  try {
    const auto source = rave::io::open_source(scratch_file(), options);
    rave::Scan scan;
    while (source->next(scan)) {
      const std::size_t n = scan.size();
      if (scan.x.size() != n || scan.y.size() != n || scan.z.size() != n || scan.snr.size() != n) {
        __builtin_trap();  // a scan's columns must have one length
      }
      for (std::size_t i = 0; i < n; ++i) {
        // Documented: points with a non-finite value or at the origin are dropped.
        if (!std::isfinite(scan.x[i]) || !std::isfinite(scan.y[i]) || !std::isfinite(scan.z[i]) ||
            !std::isfinite(scan.doppler[i]) || !std::isfinite(scan.snr[i]) ||
            (scan.x[i] == 0.0 && scan.y[i] == 0.0 && scan.z[i] == 0.0)) {
          __builtin_trap();
        }
      }
    }
    (void)source->truth();
    (void)source->notes();
  } catch (const rave::InputError& e) {
    // A bad bag is reported against its file.
    if (std::string(e.what()).find(scratch_file().string()) == std::string::npos) __builtin_trap();
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (!write_scratch(data, size)) return 0;
  rave::io::SourceOptions detected;
  read_bag(detected);
  rave::io::SourceOptions named;
  named.fields = "ti_mmwave";
  named.truth_topic = "/truth";
  named.skip_bad_rows = true;
  read_bag(named);
  return 0;
}
