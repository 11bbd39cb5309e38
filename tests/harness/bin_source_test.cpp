#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "rave/error.hpp"
#include "rave/io/scan_source.hpp"
#include "tests/harness/file_bytes.hpp"

namespace rave::io {
namespace {

namespace fs = std::filesystem;

fs::path fresh_folder(const std::string& name) { return rave::test::fresh_folder("bin_" + name); }

// A VoD-style scan of static points seen from a radar moving with v: v_r = -(p/|p|).v + moving
// offsets for the listed points, v_r_compensated = v_r - (-(p/|p|).v).
void write_scan(const fs::path& file, const Eigen::Vector3d& v, int points, bool planar = false) {
  std::ofstream out(file, std::ios::binary);
  for (int i = 0; i < points; ++i) {
    const double az = -0.8 + 1.6 * i / (points - 1), el = planar ? 0.0 : 0.3 * std::sin(3.0 * i);
    const Eigen::Vector3d p =
        (5.0 + i) *
        Eigen::Vector3d(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
    const double ego = -p.normalized().dot(v);
    const double moving = i % 4 == 0 ? 2.5 : 0.0;  // every 4th point is on a moving object
    const float row[7] = {static_cast<float>(p.x()),
                          static_cast<float>(p.y()),
                          static_cast<float>(p.z()),
                          3.0f,
                          static_cast<float>(ego + moving),
                          static_cast<float>(moving),
                          0.01f * i};
    out.write(reinterpret_cast<const char*>(row), sizeof row);
  }
}

TEST(BinSource, FolderIsASequenceInFileNameOrderWithTimestampsFile) {
  const fs::path dir = fresh_folder("seq");
  write_scan(dir / "00001.bin", {2.0, 0.1, 0.0}, 20);
  write_scan(dir / "00000.bin", {1.0, 0.0, 0.0}, 10);
  std::ofstream(dir / "timestamps.txt") << "100.0\n100.1\n";
  const auto source = open_source(dir);
  const std::vector<Scan> scans = read_all(*source);
  ASSERT_EQ(scans.size(), 2u);
  EXPECT_EQ(scans[0].size(), 10u);
  EXPECT_EQ(scans[1].size(), 20u);
  EXPECT_DOUBLE_EQ(scans[0].stamp, 100.0);
  EXPECT_DOUBLE_EQ(scans[1].stamp, 100.1);
  EXPECT_FALSE(scans[0].has_snr());  // RCS is not an SNR
  ASSERT_NE(source->truth(), nullptr);
  ASSERT_EQ(source->truth()->size(), 2u);
  // float32 storage limits the fit to ~1e-6 relative.
  EXPECT_NEAR((*source->truth())[1].velocity.x(), 2.0, 1e-4);
  EXPECT_NEAR((*source->truth())[1].velocity.y(), 0.1, 1e-4);
  EXPECT_NEAR((*source->truth())[1].velocity.z(), 0.0, 1e-4);
  EXPECT_NEAR(scans[1].doppler[1],
              -Eigen::Vector3d(scans[1].x[1], scans[1].y[1], scans[1].z[1])
                   .normalized()
                   .dot(Eigen::Vector3d(2.0, 0.1, 0.0)),
              1e-4);
  fs::remove_all(dir);
}

TEST(BinSource, WithoutTimestampsScansAreTenHertzAndSayingSo) {
  const fs::path dir = fresh_folder("rate");
  for (int k = 0; k < 3; ++k)
    write_scan(dir / ("00000" + std::to_string(k) + ".bin"), {1.0, 0.0, 0.0}, 8);
  const auto source = open_source(dir);
  const auto scans = read_all(*source);
  ASSERT_EQ(scans.size(), 3u);
  EXPECT_DOUBLE_EQ(scans[2].stamp, 0.2);
  bool said = false;
  for (const auto& note : source->notes())
    said = said || note.find("k / 10 Hz") != std::string::npos;
  EXPECT_TRUE(said);
  fs::remove_all(dir);
}

TEST(BinSource, PlanarScanGivesTwoDimensionalTruth) {
  const fs::path dir = fresh_folder("planar");
  write_scan(dir / "a.bin", {3.0, -1.0, 0.0}, 12, true);
  const auto source = open_source(dir / "a.bin");
  read_all(*source);
  ASSERT_NE(source->truth(), nullptr);
  EXPECT_NEAR((*source->truth())[0].velocity.x(), 3.0, 1e-4);
  EXPECT_NEAR((*source->truth())[0].velocity.y(), -1.0, 1e-4);
  EXPECT_EQ((*source->truth())[0].velocity.z(), 0.0);
  fs::remove_all(dir);
}

TEST(BinSource, ErrorsNameTheFileAndWhatWasExpected) {
  const fs::path dir = fresh_folder("bad");
  std::ofstream(dir / "broken.bin", std::ios::binary) << "0123456789";
  try {
    open_source(dir / "broken.bin");
    FAIL() << "no error";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("broken.bin"), std::string::npos) << m;
    EXPECT_NE(m.find("a multiple of 28 bytes, found 10 bytes"), std::string::npos) << m;
  }
  fs::remove(dir / "broken.bin");
  write_scan(dir / "0.bin", {1, 0, 0}, 6);
  write_scan(dir / "1.bin", {1, 0, 0}, 6);
  std::ofstream(dir / "timestamps.txt") << "1.0\n";
  try {
    open_source(dir);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("expected one stamp per .bin file (2), found 1"),
              std::string::npos)
        << e.what();
  }
  // A stamp followed by anything but spaces is an error, not the number it starts with.
  std::ofstream(dir / "timestamps.txt") << "1.0\n1.1 \r\n";
  EXPECT_NO_THROW(open_source(dir));
  std::ofstream(dir / "timestamps.txt") << "1.0\n1.1s\n";
  try {
    open_source(dir);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("timestamps.txt:2: expected a stamp in seconds, found "
                                         "'1.1s'"),
              std::string::npos)
        << e.what();
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace rave::io
