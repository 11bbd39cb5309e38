#include "rave/io/number_format.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>

namespace rave::io {

std::string format_number(double value, const char* format, Medium medium) {
  if (!std::isfinite(value)) {
    switch (medium) {
      case Medium::csv:
        return "";
      case Medium::json:
        return "null";
      case Medium::text:
        return "n/a";
    }
  }
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, format, value);
  return buffer;
}

std::string json_number(double value) { return format_number(value, "%.6g", Medium::json); }

std::string text_number(double value, const char* format) {
  return format_number(value, format, Medium::text);
}

void append_shortest(std::string& text, double value) {
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
  text.append(buffer, result.ptr);
}

}  // namespace rave::io
