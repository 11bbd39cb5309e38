// Byte-level access to a bag file, for the tests and the fuzz seeds that damage bags on purpose
// (a length, an offset, a truncation) after BagWriter has written them.
#pragma once

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

namespace rave::test {

inline std::string read_bytes(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

inline void write_bytes(const std::filesystem::path& file, const std::string& bytes) {
  std::ofstream(file, std::ios::binary) << bytes;
}

// Little-endian, as in the bag format.
inline void put_u32(std::string& bytes, std::size_t at, uint32_t value) {
  std::memcpy(&bytes[at], &value, 4);
}

inline uint32_t get_u32(const std::string& bytes, std::size_t at) {
  uint32_t value;
  std::memcpy(&value, &bytes[at], 4);
  return value;
}

}  // namespace rave::test
