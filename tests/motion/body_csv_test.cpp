#include "rave/motion/body_csv.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "rave/error.hpp"
#include "tests/harness/file_bytes.hpp"

namespace rave::motion {
namespace {

using ::testing::HasSubstr;

std::filesystem::path temp(const char* name) {
  return rave::test::scratch_root() / (std::string("body_csv_") + name);
}

TEST(BodyCsv, PlanarRowsRoundTripWithOnlyTheObservableCovariance) {
  Eigen::Matrix3d cov;
  cov << 0.01, 0.002, 0.0001, 0.002, 0.04, -0.0003, 0.0001, -0.0003, 0.0009;
  std::vector<BodyEstimate> rows = {
      planar_body_estimate(1.5, BodyStatus::ok, {9.5, -0.1, 0.25}, cov),
      planar_body_estimate(1.6, BodyStatus::predicted, {9.4, -0.1, 0.26}, cov), BodyEstimate{}};
  rows[0].radars = 3;
  rows[0].measurements = 4;
  rows[2].stamp = 1.7;
  const std::string line = format_body(rows[0]);
  EXPECT_THAT(line, ::testing::StartsWith("1.500000,9.500000,-0.100000,0.000000,0.000000,0.000000,"
                                          "0.250000,ok,3,4,0.01,0.002,,,,0.0001,"));
  const auto path = temp("planar.csv");
  write_body_csv(path, rows);
  const auto back = read_body_csv(path);
  ASSERT_EQ(back.size(), 3u);
  EXPECT_TRUE(back[0].planar);
  EXPECT_EQ(back[0].radars, 3u);
  EXPECT_EQ(back[1].status, BodyStatus::predicted);
  EXPECT_EQ(back[2].status, BodyStatus::failed);
  EXPECT_NEAR((planar_motion(back[0]) - Eigen::Vector3d(9.5, -0.1, 0.25)).norm(), 0.0, 1e-12);
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) {
      EXPECT_NEAR(back[0].covariance(kPlanarAxes[r], kPlanarAxes[c]), cov(r, c), 1e-9);
    }
  }
  EXPECT_TRUE(std::isnan(back[0].covariance(2, 2)));  // vz: not observable
  EXPECT_TRUE(std::isnan(back[0].covariance(0, 3)));
  std::filesystem::remove(path);
}

TEST(BodyCsv, FullRowsKeepTheSixBySixCovariance) {
  BodyEstimate e;
  e.stamp = 2.0;
  e.status = BodyStatus::ok;
  e.planar = false;
  e.motion = {{1, 2, 3}, {0.1, 0.2, 0.3}};
  e.covariance = BodyCovariance::Identity() * 0.5;
  e.covariance(1, 4) = e.covariance(4, 1) = 0.125;
  const auto path = temp("full.csv");
  write_body_csv(path, {e});
  const auto back = read_body_csv(path);
  ASSERT_EQ(back.size(), 1u);
  EXPECT_FALSE(back[0].planar);
  EXPECT_NEAR((back[0].covariance - e.covariance).norm(), 0.0, 1e-12);
  EXPECT_NEAR(back[0].motion.angular.y(), 0.2, 1e-12);
  std::filesystem::remove(path);
}

TEST(BodyCsv, BadRowsNameTheFileLineAndColumn) {
  const auto path = temp("bad.csv");
  std::ofstream(path) << body_header() << "1.0,1,0,0,0,0,0,maybe,1,1" << std::string(21, ',')
                      << "\n";
  try {
    read_body_csv(path);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(),
                HasSubstr(":2: column 'status': expected ok, predicted or failed, found 'maybe'"));
  }
  std::ofstream(path) << body_header() << "2.0,1,0,0,0,0,0,ok,1,1" << std::string(21, ',') << "\n"
                      << "1.0,1,0,0,0,0,0,ok,1,1" << std::string(21, ',') << "\n";
  EXPECT_THROW(read_body_csv(path), InputError);
  std::ofstream(path) << "stamp,vx\n1,2\n";
  EXPECT_THROW(read_body_csv(path), InputError);
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace rave::motion
