// Typed access to the JSON files of the data sets (nlohmann::json), every failure an InputError
// naming the file, the record and the key, what was expected and what was found.
#pragma once

#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

namespace rave::io::json {

using Json = nlohmann::json;

// Parses `text`; InputError "file: not valid JSON (...)" otherwise.
Json parse(std::string_view text, const std::string& file);
// Reads and parses a file; InputError naming it when it is missing or not JSON.
Json load(const std::filesystem::path& file);
// The whole file as bytes; InputError naming it when it cannot be read.
std::string read_bytes(const std::filesystem::path& file);

// A reader for one record (object) of a file: `where` says which record in messages, e.g.
// "sample_data.json: record 12 (token 'ab12')".
class Record {
 public:
  Record(const Json& value, std::string where);

  const Json& member(std::string_view key) const;  // required, any type
  bool has(std::string_view key) const;
  std::string string(std::string_view key) const;
  double number(std::string_view key) const;    // finite
  int64_t integer(std::string_view key) const;  // integral, in range
  // A numeric array of exactly `size` entries (size 0: any length), finite.
  std::vector<double> numbers(std::string_view key, std::size_t size) const;
  const std::string& where() const { return where_; }

 private:
  [[noreturn]] void wrong(std::string_view key, const std::string& expected,
                          const Json& found) const;
  const Json& value_;
  std::string where_;
};

// The JSON type of a value in words ("a string", "an array", ...), for messages.
std::string describe(const Json& value);

}  // namespace rave::io::json
