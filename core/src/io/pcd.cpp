// The PCD v0.7 reader (rave/io/pcd.hpp).
#include "rave/io/pcd.hpp"

#include <bit>
#include <cstdint>
#include <cstring>

#include "rave/error.hpp"
#include "rave/io/number_parse.hpp"

namespace rave::io {

namespace {

static_assert(std::endian::native == std::endian::little, "PCD binary data is read in place");

struct FieldLayout {
  char type = 'F';
  std::size_t size = 4, count = 1, offset = 0;
};

std::vector<std::string_view> words(std::string_view line) {
  std::vector<std::string_view> out;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t' || line[i] == '\r')) ++i;
    const std::size_t start = i;
    while (i < line.size() && line[i] != ' ' && line[i] != '\t' && line[i] != '\r') ++i;
    if (i > start) out.push_back(line.substr(start, i - start));
  }
  return out;
}

std::size_t count_value(std::string_view word, const std::string& where) {
  const std::optional<std::size_t> value = parse_number<std::size_t>(word);
  if (!value || *value > (1u << 28)) {
    throw InputError(where + ": expected a count, found '" + std::string(word) + "'");
  }
  return *value;
}

double read_value(const char* at, const FieldLayout& f) {
  const auto load = [at](auto value) {
    std::memcpy(&value, at, sizeof value);
    return static_cast<double>(value);
  };
  switch (f.type) {
    case 'F':
      return f.size == 4 ? load(float{}) : load(double{});
    case 'I':
      return f.size == 1   ? load(int8_t{})
             : f.size == 2 ? load(int16_t{})
             : f.size == 4 ? load(int32_t{})
                           : load(int64_t{});
    default:
      return f.size == 1   ? load(uint8_t{})
             : f.size == 2 ? load(uint16_t{})
             : f.size == 4 ? load(uint32_t{})
                           : load(uint64_t{});
  }
}

struct Header {
  std::vector<std::string> fields;
  std::vector<FieldLayout> layout;
  std::size_t points = 0, row_bytes = 0, data_start = 0;
  bool binary = true;
};

// Checks one field's TYPE and SIZE pair.
void check_layout(const FieldLayout& f, const std::string& field, const std::string& file) {
  const bool ok = (f.type == 'F' && (f.size == 4 || f.size == 8)) ||
                  ((f.type == 'I' || f.type == 'U') &&
                   (f.size == 1 || f.size == 2 || f.size == 4 || f.size == 8));
  if (!ok) {
    throw InputError(file + ": field '" + field +
                     "': expected TYPE F with SIZE 4 or 8, or I/U with "
                     "SIZE 1, 2, 4 or 8, found TYPE " +
                     f.type + " SIZE " + std::to_string(f.size));
  }
}

Header parse_header(std::string_view bytes, const std::string& file) {
  Header h;
  std::size_t position = 0, line_number = 0, width = 0, height = 1;
  bool have_points = false, have_width = false;
  std::vector<std::string_view> sizes, types, counts;
  while (true) {
    if (position >= bytes.size())
      throw InputError(file +
                       ": expected a PCD header ending in a DATA line, found the end of the file");
    const std::size_t end = bytes.find('\n', position);
    const std::string_view line = bytes.substr(
        position, end == std::string_view::npos ? bytes.size() - position : end - position);
    position = end == std::string_view::npos ? bytes.size() : end + 1;
    ++line_number;
    const std::string where = file + ":" + std::to_string(line_number);
    const auto w = words(line);
    if (w.empty() || w[0].starts_with("#")) continue;
    const std::vector<std::string_view> values(w.begin() + 1, w.end());
    if (w[0] == "FIELDS") {
      for (auto v : values) h.fields.emplace_back(v);
    } else if (w[0] == "SIZE") {
      sizes = values;
    } else if (w[0] == "TYPE") {
      types = values;
    } else if (w[0] == "COUNT") {
      counts = values;
    } else if (w[0] == "WIDTH" && values.size() == 1) {
      width = count_value(values[0], where + ": WIDTH");
      have_width = true;
    } else if (w[0] == "HEIGHT" && values.size() == 1) {
      height = count_value(values[0], where + ": HEIGHT");
    } else if (w[0] == "POINTS" && values.size() == 1) {
      h.points = count_value(values[0], where + ": POINTS");
      have_points = true;
    } else if (w[0] == "DATA") {
      if (values.size() != 1 || (values[0] != "binary" && values[0] != "ascii")) {
        throw InputError(where + ": DATA: expected binary or ascii, found '" +
                         std::string(line.substr(std::min<std::size_t>(line.size(), 5))) + "'");
      }
      h.binary = values[0] == "binary";
      h.data_start = position;
      break;
    } else if (w[0] != "VERSION" && w[0] != "VIEWPOINT") {
      throw InputError(where +
                       ": expected a PCD header line (VERSION, FIELDS, SIZE, TYPE, COUNT, "
                       "WIDTH, HEIGHT, VIEWPOINT, POINTS, DATA), found '" +
                       std::string(w[0]) + "'");
    }
  }
  if (h.fields.empty() || sizes.size() != h.fields.size() || types.size() != h.fields.size() ||
      (!counts.empty() && counts.size() != h.fields.size())) {
    throw InputError(file +
                     ": header: expected FIELDS, SIZE, TYPE (and COUNT) with one entry per "
                     "field, found " +
                     std::to_string(h.fields.size()) + " fields, " + std::to_string(sizes.size()) +
                     " sizes, " + std::to_string(types.size()) + " types");
  }
  if (!have_points) h.points = width * height;
  if (have_width && width * height != h.points) {
    throw InputError(file + ": header: expected POINTS = WIDTH x HEIGHT, found " +
                     std::to_string(h.points) + " and " + std::to_string(width) + " x " +
                     std::to_string(height));
  }
  for (std::size_t k = 0; k < h.fields.size(); ++k) {
    FieldLayout f;
    f.type = types[k].size() == 1 ? types[k][0] : '?';
    f.size = count_value(sizes[k], file + ": SIZE of '" + h.fields[k] + "'");
    f.count =
        counts.empty() ? 1 : count_value(counts[k], file + ": COUNT of '" + h.fields[k] + "'");
    if (f.count == 0)
      throw InputError(file + ": field '" + h.fields[k] + "': expected COUNT >= 1, found 0");
    check_layout(f, h.fields[k], file);
    f.offset = h.row_bytes;
    h.row_bytes += f.size * f.count;
    h.layout.push_back(f);
  }
  return h;
}

void parse_ascii(std::string_view data, const Header& h, PcdCloud& cloud, const std::string& file) {
  std::size_t position = 0;
  for (std::size_t p = 0; p < h.points; ++p) {
    const std::size_t end = data.find('\n', position);
    const auto w = words(data.substr(
        position, end == std::string_view::npos ? data.size() - position : end - position));
    std::size_t expected = 0;
    for (const FieldLayout& f : h.layout) expected += f.count;
    if (position >= data.size() || w.size() != expected) {
      throw InputError(
          file + ": point " + std::to_string(p) + ": expected " + std::to_string(expected) +
          " values (POINTS " + std::to_string(h.points) + "), found " +
          (position >= data.size() ? "the end of the file" : std::to_string(w.size()) + " values"));
    }
    std::size_t word = 0;
    for (std::size_t k = 0; k < h.layout.size(); ++k) {
      const std::optional<double> value = parse_number<double>(w[word]);
      if (!value) {
        throw InputError(file + ": point " + std::to_string(p) + ": field '" + h.fields[k] +
                         "': expected a number, found '" + std::string(w[word]) + "'");
      }
      cloud.columns[k].push_back(*value);
      word += h.layout[k].count;
    }
    position = end == std::string_view::npos ? data.size() : end + 1;
  }
}

}  // namespace

const std::vector<double>& PcdCloud::column(std::string_view field, const std::string& file) const {
  for (std::size_t k = 0; k < fields.size(); ++k) {
    if (fields[k] == field) return columns[k];
  }
  std::string list;
  for (const std::string& f : fields) list += (list.empty() ? "" : " ") + f;
  throw InputError(file + ": expected a field '" + std::string(field) + "', found the fields " +
                   list);
}

PcdCloud parse_pcd(std::string_view bytes, const std::string& file) {
  const Header h = parse_header(bytes, file);
  PcdCloud cloud;
  cloud.points = h.points;
  cloud.fields = h.fields;
  cloud.columns.assign(h.fields.size(), {});
  const std::string_view data = bytes.substr(h.data_start);
  if (!h.binary) {
    parse_ascii(data, h, cloud, file);
    return cloud;
  }
  if (data.size() / h.row_bytes < h.points) {
    throw InputError(file + ": expected " + std::to_string(h.points) + " points of " +
                     std::to_string(h.row_bytes) + " bytes after the header, found " +
                     std::to_string(data.size()) + " bytes (a truncated file?)");
  }
  for (std::size_t k = 0; k < h.layout.size(); ++k) {
    cloud.columns[k].resize(h.points);
    for (std::size_t p = 0; p < h.points; ++p) {
      cloud.columns[k][p] =
          read_value(data.data() + p * h.row_bytes + h.layout[k].offset, h.layout[k]);
    }
  }
  return cloud;
}

}  // namespace rave::io
