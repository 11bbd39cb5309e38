#include "json_fields.hpp"

#include <cmath>
#include <fstream>
#include <sstream>

#include "rave/error.hpp"

namespace rave::io::json {

Json parse(std::string_view text, const std::string& file) {
  try {
    return Json::parse(text.begin(), text.end());
  } catch (const Json::exception& e) {
    throw InputError(file + ": expected JSON, found a parse error (" + e.what() + ")");
  }
}

std::string read_bytes(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw InputError(file.string() + ": cannot open the file (missing or unreadable)");
  std::ostringstream bytes;
  bytes << in.rdbuf();
  return std::move(bytes).str();
}

Json load(const std::filesystem::path& file) { return parse(read_bytes(file), file.string()); }

std::string describe(const Json& value) {
  switch (value.type()) {
    case Json::value_t::null:
      return "null";
    case Json::value_t::object:
      return "an object";
    case Json::value_t::array:
      return "an array of " + std::to_string(value.size());
    case Json::value_t::string:
      return "the string \"" + value.get<std::string>().substr(0, 40) + "\"";
    case Json::value_t::boolean:
      return value.get<bool>() ? "true" : "false";
    case Json::value_t::number_float:
      return "the number " + value.dump();
    case Json::value_t::number_integer:
    case Json::value_t::number_unsigned:
      return "the integer " + value.dump();
    default:
      return "a value of another type";
  }
}

Record::Record(const Json& value, std::string where) : value_(value), where_(std::move(where)) {
  if (!value_.is_object()) {
    throw InputError(where_ + ": expected an object, found " + describe(value_));
  }
}

void Record::wrong(std::string_view key, const std::string& expected, const Json& found) const {
  throw InputError(where_ + ": key '" + std::string(key) + "': expected " + expected + ", found " +
                   describe(found));
}

bool Record::has(std::string_view key) const { return value_.contains(key); }

const Json& Record::member(std::string_view key) const {
  const auto it = value_.find(key);
  if (it == value_.end()) {
    throw InputError(where_ + ": expected a key '" + std::string(key) + "', found none");
  }
  return *it;
}

std::string Record::string(std::string_view key) const {
  const Json& v = member(key);
  if (!v.is_string()) wrong(key, "a string", v);
  return v.get<std::string>();
}

double Record::number(std::string_view key) const {
  const Json& v = member(key);
  if (!v.is_number() || !std::isfinite(v.get<double>())) wrong(key, "a finite number", v);
  return v.get<double>();
}

int64_t Record::integer(std::string_view key) const {
  const Json& v = member(key);
  if (v.is_number_integer() && (!v.is_number_unsigned() || v.get<uint64_t>() <= INT64_MAX)) {
    return v.get<int64_t>();
  }
  // Integral floats (1.5e15 written as 1500000000000000.0) are accepted.
  if (v.is_number_float()) {
    const double d = v.get<double>();
    if (std::isfinite(d) && d == std::floor(d) && std::fabs(d) < 9.0e15)
      return static_cast<int64_t>(d);
  }
  wrong(key, "an integer", v);
}

std::vector<double> Record::numbers(std::string_view key, std::size_t size) const {
  const Json& v = member(key);
  const std::string expected =
      size == 0 ? "an array of numbers" : "an array of " + std::to_string(size) + " numbers";
  if (!v.is_array() || (size != 0 && v.size() != size)) wrong(key, expected, v);
  std::vector<double> values;
  values.reserve(v.size());
  for (const Json& e : v) {
    if (!e.is_number() || !std::isfinite(e.get<double>())) wrong(key, expected, e);
    values.push_back(e.get<double>());
  }
  return values;
}

}  // namespace rave::io::json
