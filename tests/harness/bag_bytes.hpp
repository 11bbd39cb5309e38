// Byte-level access to a bag file, for the tests and the fuzz seeds that damage bags on purpose
// (a length, an offset, a truncation) after BagWriter has written them.
#pragma once

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "tests/harness/file_bytes.hpp"

namespace rave::test {

// Little-endian, as in the bag format.
inline void put_u32(std::string& bytes, std::size_t at, uint32_t value) {
  std::memcpy(&bytes[at], &value, 4);
}

inline uint32_t get_u32(const std::string& bytes, std::size_t at) {
  uint32_t value;
  std::memcpy(&value, &bytes[at], 4);
  return value;
}

// Where the first PointCloud2's layout fields sit in an uncompressed bag whose clouds have the
// frame_id "radar": the height follows the frame_id, then width, the PointFields (name, offset,
// datatype, count), is_bigendian, point_step, row_step.
struct CloudLayout {
  std::size_t height, first_field_offset, row_step;
};

inline CloudLayout first_cloud(const std::string& bag) {
  const std::string frame("\x05\0\0\0radar", 9);
  CloudLayout layout{};
  layout.height = bag.find(frame) + frame.size();
  std::size_t at = layout.height + 8;  // the number of PointFields
  const uint32_t fields = get_u32(bag, at);
  at += 4;
  for (uint32_t f = 0; f < fields; ++f) {
    const uint32_t name = get_u32(bag, at);
    if (f == 0) layout.first_field_offset = at + 4 + name;
    at += 4 + name + 4 + 1 + 4;  // name, offset, datatype, count
  }
  layout.row_step = at + 1 + 4;  // after is_bigendian and point_step
  return layout;
}

}  // namespace rave::test
