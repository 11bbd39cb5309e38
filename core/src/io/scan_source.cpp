#include "rave/io/scan_source.hpp"

#include <functional>
#include <utility>

#include "rave/error.hpp"

namespace rave::io {

namespace {

using Opener = std::function<std::unique_ptr<ScanSource>(const std::filesystem::path&,
                                                         const SourceOptions&)>;

// File extension -> reader. A new format adds one line here.
const std::vector<std::pair<std::string, Opener>>& readers() {
  static const std::vector<std::pair<std::string, Opener>> table = {
      {".csv", &open_scans_csv},
  };
  return table;
}

std::string known_extensions() {
  std::string list;
  for (const auto& [extension, opener] : readers()) list += (list.empty() ? "" : ", ") + extension;
  return list;
}

}  // namespace

std::unique_ptr<ScanSource> open_source(const std::filesystem::path& path,
                                        const SourceOptions& options) {
  std::error_code error;
  if (std::filesystem::is_directory(path, error)) {
    if (std::filesystem::exists(path / "scans.csv")) return open_scans_csv(path / "scans.csv", options);
    throw InputError(path.string() + ": a folder of scans must hold scans.csv");
  }
  if (!std::filesystem::exists(path, error)) throw InputError(path.string() + ": no such file");
  const std::string extension = path.extension().string();
  for (const auto& [known, opener] : readers()) {
    if (extension == known) return opener(path, options);
  }
  throw InputError(path.string() + ": unknown scan format '" + extension + "', expected one of " +
                   known_extensions() + " or a folder holding scans.csv");
}

std::vector<Scan> read_all(ScanSource& source) {
  std::vector<Scan> scans;
  Scan scan;
  while (source.next(scan)) scans.push_back(std::move(scan));
  return scans;
}

}  // namespace rave::io
