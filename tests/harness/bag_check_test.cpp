// The bag reader on damaged bags (core/src/io/bag_check.cpp and the layout checks of
// bag_source.cpp): each must end in an InputError naming the file and the place, before librosbag
// or the reader reads outside their buffers. The damage is done to bags written by BagWriter.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdint>
#include <filesystem>
#include <string>

#include "bag_bytes.hpp"
#include "bag_writer.hpp"
#include "rave/error.hpp"
#include "rave/io/scan_source.hpp"
#include "tests/harness/file_bytes.hpp"
#include "tests/harness/input_error.hpp"

namespace rave::io {
namespace {

namespace fs = std::filesystem;
using test::BagWriter;

fs::path bag_check_file(const std::string& name) {
  return rave::test::scratch_root() / ("bag_check_" + name);
}

// Two scans of the ti_mmwave preset and a twist topic.
void write_bag(const fs::path& file, BagWriter::Compression compression) {
  BagWriter bag(file.string(), compression);
  const std::vector<std::string> fields = {"x", "y", "z", "intensity", "velocity"};
  bag.cloud("/radar", 10.0, 10.0, fields,
            {{1, 0, 0, 5, 0.5f}, {0, 2, 0, 6, -0.5f}, {0, 0, 3, 7, 1}});
  bag.cloud("/radar", 10.1, 10.1, fields,
            {{1, 1, 0, 5, 0.5f}, {0, 2, 1, 6, -0.5f}, {1, 0, 3, 7, 1}});
  bag.twist_stamped("/truth", 9.9, {1, 0, 0}, {0, 0, 0});
  bag.twist_stamped("/truth", 10.2, {1, 0, 0}, {0, 0, 0});
}

using rave::test::put_u32;
using rave::test::read_bytes;
using rave::test::write_bytes;

std::string bag_check_error(const fs::path& file) {
  return rave::test::input_error_of(
      [&] {
        SourceOptions options;
        options.topic = "/radar";
        options.fields = "ti_mmwave";
        read_all(*open_source(file, options));
      },
      "no error");
}

TEST(BagCheck, WellFormedBagsOfEveryCompressionPass) {
  for (const auto compression :
       {BagWriter::Compression::none, BagWriter::Compression::bz2, BagWriter::Compression::lz4}) {
    const fs::path file = bag_check_file("good.bag");
    write_bag(file, compression);
    EXPECT_EQ(bag_check_error(file), "no error") << static_cast<int>(compression);
    fs::remove(file);
  }
}

// A bag without messages ends with its file header (index_pos = the file's size): the reader's
// own message, not a damaged bag.
TEST(BagCheck, EmptyBagIsNotDamaged) {
  const fs::path file = bag_check_file("empty.bag");
  BagWriter(file.string()).close();
  const std::string error = bag_check_error(file);
  EXPECT_NE(
      error.find("topic '/radar': expected a sensor_msgs/PointCloud2 topic, found no such topic"),
      std::string::npos)
      << error;
  fs::remove(file);
}

// What fuzz_bag found first: a header field whose length runs past its header made
// ros::Header::parse read beyond librosbag's buffer.
TEST(BagCheck, HeaderFieldLongerThanItsHeaderNamesFileAndByte) {
  const fs::path file = bag_check_file("field.bag");
  write_bag(file, BagWriter::Compression::none);
  std::string bytes = read_bytes(file);
  // The connection records of the index section, at the end, repeat "topic=/radar".
  const std::size_t field = bytes.rfind("topic=/radar");
  ASSERT_NE(field, std::string::npos);
  put_u32(bytes, field - 4, 6144);
  write_bytes(file, bytes);
  const std::string error = bag_check_error(file);
  EXPECT_NE(error.find(file.string() + ": byte "), std::string::npos) << error;
  EXPECT_NE(error.find("expected a header field inside the header's"), std::string::npos) << error;
  EXPECT_NE(error.find("found one of 6144 bytes"), std::string::npos) << error;
  fs::remove(file);
}

TEST(BagCheck, TruncatedBagsAreRefusedWithWhatIsMissing) {
  const fs::path file = bag_check_file("cut.bag");
  write_bag(file, BagWriter::Compression::none);
  const std::string whole = read_bytes(file);
  for (const std::size_t size :
       {std::size_t{5}, std::size_t{100}, whole.size() / 2, whole.size() - 30}) {
    write_bytes(file, whole.substr(0, size));
    const std::string error = bag_check_error(file);
    EXPECT_EQ(error.rfind(file.string() + ": ", 0), 0u) << size << ": " << error;
    EXPECT_NE(error.find("expected"), std::string::npos) << size << ": " << error;
  }
  write_bytes(file, "#ROSBAG V1.2\n");
  EXPECT_NE(
      bag_check_error(file).find(
          "expected a ROS 1 bag, format 2.0 (first line '#ROSBAG V2.0'), found '#ROSBAG V1.2'"),
      std::string::npos);
  fs::remove(file);
}

TEST(BagCheck, CompressedChunkOfAnotherSizeThanDeclared) {
  for (const auto compression : {BagWriter::Compression::bz2, BagWriter::Compression::lz4}) {
    const fs::path file = bag_check_file("size.bag");
    write_bag(file, compression);
    std::string bytes = read_bytes(file);
    // The chunk record's header: compression=..., op=0x05, size=<uncompressed bytes>.
    const std::size_t size_field = bytes.find("size=");
    ASSERT_NE(size_field, std::string::npos);
    const uint32_t size = rave::test::get_u32(bytes, size_field + 5);
    put_u32(bytes, size_field + 5, size + 1);
    write_bytes(file, bytes);
    const std::string error = bag_check_error(file);
    EXPECT_NE(error.find("expected"), std::string::npos) << error;
    EXPECT_NE(error.find(std::to_string(size + 1)), std::string::npos) << error;
    fs::remove(file);
  }
}

// The reader's own layout checks: rows of a cloud running past its data, and a field offset that
// wraps around uint32 (found by fuzz_bag; both read outside the message).
TEST(BagCheck, CloudLayoutOutsideItsDataIsRefused) {
  const fs::path file = bag_check_file("layout.bag");
  write_bag(file, BagWriter::Compression::none);
  const std::string whole = read_bytes(file);
  // The first cloud: point_step 20, 3 points, 60 bytes of data.
  const rave::test::CloudLayout layout = rave::test::first_cloud(whole);

  std::string rows = whole;
  put_u32(rows, layout.height, 2);
  put_u32(rows, layout.row_step, 30);
  write_bytes(file, rows);
  EXPECT_NE(bag_check_error(file).find(
                "message 0: expected row_step >= width x point_step = 60 (rows that do "
                "not overlap), found 30"),
            std::string::npos)
      << bag_check_error(file);

  std::string wrap = whole;
  put_u32(wrap, layout.first_field_offset, 0xffffffffu);
  write_bytes(file, wrap);
  EXPECT_NE(bag_check_error(file).find(
                "field 'x': expected a numeric PointField inside point_step 20, found "
                "datatype 7 at offset 4294967295"),
            std::string::npos)
      << bag_check_error(file);
  fs::remove(file);
}

}  // namespace
}  // namespace rave::io
