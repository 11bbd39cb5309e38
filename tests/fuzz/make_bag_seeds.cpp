// Writes the seed corpus of fuzz_bag (tests/fuzz/corpus/bag/) with the rosbag API, through the
// tests' BagWriter: small valid bags for each field preset, each chunk compression and each kind
// of truth topic, truncated copies (a cut chunk, a missing index), and two clouds whose layout
// fields the reader once trusted (rows running past the data, a field offset that wraps around
// uint32): both read outside the message before bag_source.cpp checked them. Run it again after
// changing what the bags hold and commit the result:
//   cmake --build build-sanitize --target make_bag_seeds
//   build-sanitize/fuzz/make_bag_seeds tests/fuzz/corpus/bag
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "tests/harness/bag_bytes.hpp"
#include "tests/harness/bag_writer.hpp"

namespace {

namespace fs = std::filesystem;
using rave::test::BagWriter;

// Two scans of three points on `topic`; the second has header stamp 0 (the reader falls back to
// the record time), the first a point at the origin (dropped).
void clouds(BagWriter& bag, const std::vector<std::string>& fields, unsigned point_step = 0) {
  std::vector<std::vector<float>> first = {{1, 0, 0}, {0, 2, 0.5f}, {0, 0, 0}};
  std::vector<std::vector<float>> second = {{3, 1, 1}, {2, -1, 0}, {1, 1, -1}};
  float value = 0.25f;
  for (auto* scan : {&first, &second}) {
    for (auto& point : *scan) {
      while (point.size() < fields.size()) point.push_back(value += 0.5f);
    }
  }
  bag.cloud("/radar", 10.0, 10.0, fields, first, point_step);
  bag.cloud("/radar", 0.0, 10.1, fields, second, point_step);
}

using rave::test::CloudLayout;
using rave::test::first_cloud;
using rave::test::put_u32;
using rave::test::read_bytes;
using rave::test::write_bytes;

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: make_bag_seeds OUTPUT_FOLDER\n");
    return 2;
  }
  const fs::path out = argv[1];
  fs::create_directories(out);
  const std::vector<std::string> ti = {"x", "y", "z", "intensity", "velocity"};
  {
    BagWriter bag((out / "ti_mmwave_twist.bag").string());
    clouds(bag, ti);
    bag.twist_stamped("/truth", 9.9, {1, 0, 0}, {0, 0, 0.1});
    bag.twist_stamped("/truth", 10.2, {1.2, 0, 0}, {0, 0, 0.1});
  }
  {
    BagWriter bag((out / "irs_pose_lz4.bag").string(), BagWriter::Compression::lz4);
    clouds(bag, {"x", "y", "z", "snr_db", "noise_db", "v_doppler_mps"});
    bag.pose("/truth", 9.9, {0, 0, 0}, Eigen::Quaterniond::Identity());
    bag.pose("/truth", 10.0, {0.1, 0, 0}, Eigen::Quaterniond::Identity());
    bag.pose("/truth", 10.2, {0.3, 0, 0}, Eigen::Quaterniond::Identity());
  }
  {
    // point_step 32 with padding after the fields, as the real ti_mmwave driver writes.
    BagWriter bag((out / "coloradar_padded_bz2.bag").string(), BagWriter::Compression::bz2);
    clouds(bag, {"x", "y", "z", "intensity", "range", "doppler"}, 32);
  }
  // Truncated copies of the first bag: inside its chunk, and before its index.
  const std::string whole = read_bytes(out / "ti_mmwave_twist.bag");
  write_bytes(out / "truncated_chunk.bag", whole.substr(0, whole.size() / 2));
  write_bytes(out / "truncated_index.bag", whole.substr(0, whole.size() - 200));
  const CloudLayout layout = first_cloud(whole);
  // 2 rows of 3 points of 20 bytes, 30 bytes apart in 60 bytes of data: the second runs past it.
  std::string rows = whole;
  put_u32(rows, layout.height, 2);
  put_u32(rows, layout.row_step, 30);
  write_bytes(out / "rows_past_data.bag", rows);
  // Offset 0xffffffff + 4 bytes of float32 wraps around uint32 to 3, inside point_step.
  std::string wrap = whole;
  put_u32(wrap, layout.first_field_offset, 0xffffffffu);
  write_bytes(out / "field_offset_wraps.bag", wrap);
  for (const auto& entry : fs::directory_iterator(out)) {
    std::printf("%s: %ju bytes\n", entry.path().c_str(),
                static_cast<std::uintmax_t>(entry.file_size()));
  }
  return 0;
}
