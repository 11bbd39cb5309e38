#include "rave/io/pcd.hpp"

#include <gtest/gtest.h>

#include "dataset_files.hpp"
#include "rave/error.hpp"

namespace rave::test {
namespace {

std::string message_of(const std::string& bytes) {
  try {
    io::parse_pcd(bytes, "f.pcd");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(Pcd, BinaryFieldsOfEveryTypeReadAsDoubles) {
  const std::vector<NsPoint> points = {{1.5, -2.25, -0.5, 0.75, 3.0, 3},
                                       {10.0, 0.125, 1.0, 2.0, -4.0, 0}};
  for (bool float64 : {false, true}) {
    const io::PcdCloud cloud = io::parse_pcd(pcd_bytes(points, float64), "f.pcd");
    ASSERT_EQ(cloud.points, 2u);
    EXPECT_EQ(cloud.fields.size(), 10u);
    EXPECT_EQ(cloud.column("x", "f.pcd")[0], 1.5);
    EXPECT_EQ(cloud.column("y", "f.pcd")[1], 0.125);
    EXPECT_EQ(cloud.column("vx", "f.pcd")[0], -0.5);
    EXPECT_EQ(cloud.column("rcs", "f.pcd")[1], -4.0);
    EXPECT_EQ(cloud.column("dyn_prop", "f.pcd")[0], 3.0);
    EXPECT_EQ(cloud.column("id", "f.pcd")[1], 7.0);
  }
}

TEST(Pcd, AsciiDataReadsToo) {
  const io::PcdCloud cloud = io::parse_pcd(
      "VERSION 0.7\nFIELDS x y\nSIZE 4 4\nTYPE F F\nCOUNT 1 1\nWIDTH 2\nHEIGHT 1\nPOINTS 2\nDATA "
      "ascii\n"
      "1.5 2\n-3 4.25\n",
      "a.pcd");
  EXPECT_EQ(cloud.column("y", "a.pcd")[1], 4.25);
  EXPECT_NE(message_of("FIELDS x\nSIZE 4\nTYPE F\nPOINTS 2\nDATA ascii\n1\nabc\n")
                .find("f.pcd: point 1: field 'x': expected a number, found 'abc'"),
            std::string::npos);
}

TEST(Pcd, DamagedHeadersAndDataNameTheProblem) {
  const std::string good = pcd_bytes({{1.0, 2.0, 0.0, 0.0, 1.0, 1}}, false);
  EXPECT_NE(message_of(good.substr(0, good.size() - 1))
                .find("f.pcd: expected 1 points of 35 bytes after the header, found 34 bytes"),
            std::string::npos)
      << message_of(good.substr(0, good.size() - 1));
  EXPECT_NE(
      message_of("VERSION 0.7\nFIELDS x\n").find("expected a PCD header ending in a DATA line"),
      std::string::npos);
  EXPECT_NE(message_of("FIELDS x y\nSIZE 4\nTYPE F F\nPOINTS 1\nDATA binary\n")
                .find("one entry per field"),
            std::string::npos);
  EXPECT_NE(message_of("FIELDS x\nSIZE 2\nTYPE F\nPOINTS 1\nDATA binary\nab")
                .find("field 'x': expected TYPE F with SIZE 4 or 8"),
            std::string::npos);
  EXPECT_NE(message_of("FIELDS x\nSIZE 4\nTYPE F\nWIDTH 3\nHEIGHT 1\nPOINTS 2\nDATA binary\n")
                .find("expected POINTS = WIDTH x HEIGHT"),
            std::string::npos);
  EXPECT_NE(message_of("FIELDS x\nSIZE 4\nTYPE F\nPOINTS 1\nDATA binary_compressed\n")
                .find("DATA: expected binary or ascii"),
            std::string::npos);
  EXPECT_NE(message_of("FIELDS x\nSIZE 4\nTYPE F\nPOINTS -1\nDATA binary\n")
                .find("POINTS: expected a count, found '-1'"),
            std::string::npos);
  EXPECT_NE(message_of("HELLO\n").find("f.pcd:1: expected a PCD header line"), std::string::npos);
  const io::PcdCloud cloud = io::parse_pcd(good, "f.pcd");
  EXPECT_THROW(cloud.column("vz", "f.pcd"), InputError);
}

}  // namespace
}  // namespace rave::test
