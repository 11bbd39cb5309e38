// Fuzzes the CSV layer: rave::io::CsvReader from text (header, rows, numbers) and the canonical
// scans / truth readers over the same bytes. A user's bad file must end in rave::InputError
// (with a message), never a crash, a hang or another exception.
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <string>

#include "rave/error.hpp"
#include "rave/io/csv.hpp"
#include "rave/io/scan_source.hpp"

namespace {

void read_every_field(const std::string& text) {
  try {
    rave::io::CsvReader csv(text, "fuzz.csv");
    const int columns = static_cast<int>(csv.header().size());
    csv.column("stamp");
    while (csv.next_row()) {
      for (int c = 0; c < columns; ++c) {
        (void)csv.field(c);
        try {
          (void)csv.finite_number(c);
        } catch (const rave::io::CsvRowError&) {
        }
        try {
          (void)csv.integer(c);
        } catch (const rave::io::CsvRowError&) {
        }
      }
      (void)csv.where();
    }
  } catch (const rave::InputError&) {
  }
}

// The scans reader takes a file: the input goes through one per-process temporary file.
const std::filesystem::path& scratch_file() {
  static const std::filesystem::path path = std::filesystem::temp_directory_path() /
                                            ("rave_fuzz_csv_" + std::to_string(getpid()) + ".csv");
  return path;
}

void read_as_scans(const std::string& text) {
  {
    std::FILE* f = std::fopen(scratch_file().c_str(), "wb");
    if (f == nullptr) return;
    std::fwrite(text.data(), 1, text.size(), f);
    std::fclose(f);
  }
  for (bool skip : {false, true}) {
    try {
      rave::io::SourceOptions options;
      options.skip_bad_rows = skip;
      auto source = rave::io::open_scans_csv(scratch_file(), options);
      rave::Scan scan;
      std::size_t detections = 0;
      while (source->next(scan)) {
        if (scan.x.size() != scan.size() || scan.y.size() != scan.size() ||
            scan.z.size() != scan.size() || (scan.has_snr() && scan.snr.size() != scan.size())) {
          __builtin_trap();  // a scan's columns must have one length
        }
        detections += scan.size();
      }
      (void)source->notes();
      (void)detections;
    } catch (const rave::InputError&) {
    }
  }
  try {
    (void)rave::io::read_truth_csv(scratch_file());
  } catch (const rave::InputError&) {
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  read_every_field(text);
  read_as_scans(text);
  return 0;
}
