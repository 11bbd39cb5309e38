// rave/io/number_parse.hpp - how every reader of rave reads a number from text.
//
// The one rule: the number is the whole text, read by std::from_chars (exact, and independent of
// the locale: a decimal comma elsewhere in the process cannot change what a file says), with no
// space, no leading '+' and nothing after it; anything else is not a number. What is wrong with a
// number that is one (a count over its limit, an infinite value) and the error's wording (which
// file, line, key or column) are the caller's, since only it knows what the number is for
// (number_format.hpp is the writing side).
#pragma once

#include <charconv>
#include <optional>
#include <string_view>
#include <system_error>

namespace rave::io {

// The value `text` spells as a whole, or nothing (empty, not a number, out of T's range, or
// followed by anything).
template <class T>
std::optional<T> parse_number(std::string_view text) {
  T value{};
  const char* end = text.data() + text.size();
  const auto [stop, error] = std::from_chars(text.data(), end, value);
  if (error != std::errc() || stop != end) return std::nullopt;
  return value;
}

}  // namespace rave::io
