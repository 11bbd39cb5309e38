// rave/io/number_format.hpp - how every table and file of rave writes a number.
//
// The one rule: a value that is not finite (NaN: not measured, not observable, no data) is
// missing, and a missing value is written as the missing marker of the medium it goes to:
//   Medium::csv   the empty field      (estimates, results.csv; what CsvReader reads as absent)
//   Medium::json  null                 (results.json, rave eval --json)
//   Medium::text  n/a                  (tables for people: results.md, rave eval's table)
// A finite value is printed with the printf `format` given (e.g. "%.6f"), or, in the canonical
// files rave converts data sets to, in the shortest form that reads back to the same double.
#pragma once

#include <string>

namespace rave::io {

enum class Medium { csv, json, text };

std::string format_number(double value, const char* format, Medium medium);

// The two uses every report shares: a number of a JSON file with six significant digits, null
// when missing; a number of a table for people with `format`, n/a when missing.
std::string json_number(double value);
std::string text_number(double value, const char* format);

// Appends the shortest text that reads back to the same double (std::to_chars): converting
// loses nothing.
void append_shortest(std::string& text, double value);

}  // namespace rave::io
