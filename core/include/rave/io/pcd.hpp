// rave/io/pcd.hpp - Point Cloud Data files (PCL's PCD v0.7), as nuScenes stores its radar sweeps.
//
// Header lines VERSION, FIELDS, SIZE, TYPE, COUNT, WIDTH, HEIGHT, VIEWPOINT, POINTS, DATA; data
// `binary` (packed little-endian rows) or `ascii`. Field types F (size 4, 8), I and U (1, 2, 4, 8).
// Each field is read into doubles (the first element when COUNT > 1). `binary_compressed`, a
// header that disagrees with itself or data shorter than POINTS rows are InputErrors naming the
// file, the header line or the point.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

namespace rave::io {

struct PcdCloud {
  std::size_t points = 0;
  std::vector<std::string> fields;
  std::vector<std::vector<double>> columns;  // one per field, `points` values each

  // The column of a field; InputError naming `file` and the field when the cloud has none.
  const std::vector<double>& column(std::string_view field, const std::string& file) const;
};

PcdCloud parse_pcd(std::string_view bytes, const std::string& file);

}  // namespace rave::io
