#include "rave/io/csv.hpp"

#include <cmath>
#include <fstream>
#include <sstream>

#include "rave/io/number_parse.hpp"

namespace rave::io {

namespace {

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r'))
    s.remove_suffix(1);
  return s;
}

std::string quoted(std::string_view s) {
  constexpr std::size_t kMax = 40;
  std::string out = "'" + std::string(s.substr(0, kMax)) + (s.size() > kMax ? "...'" : "'");
  return out;
}

}  // namespace

CsvReader::CsvReader(const std::filesystem::path& file) : name_(file.string()) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw InputError(name_ + ": cannot open file");
  std::ostringstream buffer;
  buffer << in.rdbuf();
  text_ = std::move(buffer).str();
  parse_header();
}

CsvReader::CsvReader(std::string text, std::string name)
    : name_(std::move(name)), text_(std::move(text)) {
  parse_header();
}

void CsvReader::parse_header() {
  while (position_ < text_.size()) {
    const std::size_t end = std::min(text_.find('\n', position_), text_.size());
    std::string_view line = trim(std::string_view(text_).substr(position_, end - position_));
    position_ = end + 1;
    ++line_;
    if (line.empty()) continue;
    if (line.size() >= 3 && line.substr(0, 3) == "\xEF\xBB\xBF") line.remove_prefix(3);  // BOM
    split(line);
    for (std::string_view f : fields_) header_.emplace_back(f);
    return;
  }
  throw InputError(name_ + ": empty file, expected a header line");
}

void CsvReader::split(std::string_view line) {
  fields_.clear();
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = line.find(',', start);
    fields_.push_back(
        trim(line.substr(start, comma == std::string_view::npos ? comma : comma - start)));
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
}

int CsvReader::column(std::string_view name) const {
  for (std::size_t i = 0; i < header_.size(); ++i) {
    if (header_[i] == name) return static_cast<int>(i);
  }
  return -1;
}

int CsvReader::require(std::string_view name) const {
  const int c = column(name);
  if (c >= 0) return c;
  std::string found;
  for (const std::string& h : header_) found += (found.empty() ? "" : ",") + h;
  throw InputError(name_ + ":1: missing column '" + std::string(name) + "'; the header is '" +
                   found + "'");
}

bool CsvReader::next_row() {
  while (position_ < text_.size()) {
    const std::size_t end = std::min(text_.find('\n', position_), text_.size());
    const std::string_view line = trim(std::string_view(text_).substr(position_, end - position_));
    position_ = end + 1;
    ++line_;
    if (line.empty()) continue;
    split(line);
    if (fields_.size() != header_.size()) {
      throw CsvRowError(where() + "expected " + std::to_string(header_.size()) +
                        " fields as in the header, found " + std::to_string(fields_.size()));
    }
    return true;
  }
  return false;
}

double CsvReader::finite_number(int column) const {
  const std::string_view f = field(column);
  // A leading '+' is allowed here: spreadsheets and some recorders write one.
  const std::optional<double> value =
      parse_number<double>(!f.empty() && f.front() == '+' ? f.substr(1) : f);
  if (!value) {
    throw CsvRowError(where() + "column '" + header_[static_cast<std::size_t>(column)] +
                      "': expected a number, found " + quoted(f));
  }
  if (!std::isfinite(*value)) {
    throw CsvRowError(where() + "column '" + header_[static_cast<std::size_t>(column)] +
                      "': expected a finite number, found " + quoted(f));
  }
  return *value;
}

long CsvReader::integer(int column) const {
  const std::string_view f = field(column);
  const std::optional<long> value = parse_number<long>(f);
  if (!value) {
    throw CsvRowError(where() + "column '" + header_[static_cast<std::size_t>(column)] +
                      "': expected an integer, found " + quoted(f));
  }
  return *value;
}

std::string CsvReader::where() const { return name_ + ":" + std::to_string(line_) + ": "; }

std::string csv_field(const std::string& text) {
  if (text.find_first_of(",\"\r\n") == std::string::npos) return text;
  std::string out = "\"";
  for (char c : text) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

}  // namespace rave::io
