// rave/io/csv.hpp - a small, fast reader for the comma-separated files rave exchanges.
//
// The whole file is read at once (the largest recorded sequence is a few MB) and split in place;
// numbers are parsed with std::from_chars, which is exact and locale-independent. Every error
// names the file, the line, the column, what was expected and what was found.
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "rave/error.hpp"

namespace rave::io {

// A problem with one row; the caller may skip the row (--skip-bad-rows) or stop.
class CsvRowError : public InputError {
 public:
  using InputError::InputError;
};

class CsvReader {
 public:
  explicit CsvReader(const std::filesystem::path& file);
  // Reads from text already in memory (tests, fuzzing); `name` stands in for the file name.
  CsvReader(std::string text, std::string name);

  // Index of a header column, or -1 when absent.
  int column(std::string_view name) const;
  // Index of a header column; throws InputError naming the file and the header when absent.
  int require(std::string_view name) const;

  // Moves to the next non-empty row; false at the end. Throws CsvRowError when the row has a
  // different number of fields from the header.
  bool next_row();

  std::string_view field(int column) const { return fields_[static_cast<std::size_t>(column)]; }
  // The field as a finite double; throws CsvRowError ("NaN" and "inf" are errors too).
  double finite_number(int column) const;
  // The field as an integer; throws CsvRowError.
  long integer(int column) const;

  std::size_t line() const { return line_; }
  const std::string& name() const { return name_; }
  const std::vector<std::string>& header() const { return header_; }
  // "file:line: " for messages about the current row.
  std::string where() const;

 private:
  void parse_header();
  void split(std::string_view line);

  std::string name_;
  std::string text_;
  std::size_t position_ = 0;
  std::size_t line_ = 0;
  std::vector<std::string> header_;
  std::vector<std::string_view> fields_;
};

// A text field of a CSV row as rave writes one: quoted (RFC 4180) where it holds a comma, a quote
// or a line break (a swept pipeline's name has commas: "ransac[inlier_threshold=0.1,...]").
std::string csv_field(const std::string& text);

}  // namespace rave::io
