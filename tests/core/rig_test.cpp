#include "rave/rig.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "rave/error.hpp"
#include "tests/harness/input_error.hpp"

namespace rave {
namespace {

using ::testing::HasSubstr;

std::string rig_error(const std::string& text) {
  return rave::test::input_error_of([&] { parse_rig(text, "/rigs/car.toml"); }, "no error");
}

constexpr const char* kTwoRadars = R"([[radar]]
name = "front"
folder = "front"
x = 3.4
y = 0
z = 0.5
yaw = 0.0

[[radar]]
name = "left"
folder = "sub/left"
x = 2
y = 0.8
z = 0.7
yaw = 1.5707963267948966
pitch = 0.1
)";

TEST(Rig, ReadsMountingsAndResolvesFoldersAgainstTheFile) {
  const Rig rig = parse_rig(kTwoRadars, "/rigs/car.toml");
  ASSERT_EQ(rig.radars.size(), 2u);
  EXPECT_EQ(rig.radars[0].name, "front");
  EXPECT_EQ(rig.radars[1].folder, std::filesystem::path("/rigs/sub/left"));
  EXPECT_DOUBLE_EQ(rig.radars[0].translation.x(), 3.4);
  EXPECT_DOUBLE_EQ(rig.radars[1].translation.z(), 0.7);
  EXPECT_TRUE(rig.radars[0].planar());
  EXPECT_FALSE(rig.radars[1].planar());
  EXPECT_EQ(rig.index_of("left"), 1u);
}

TEST(Rig, RotationTakesTheBoresightIntoTheCarFrame) {
  // Yaw 90 deg: the radar's x (boresight) points along the car's y (left).
  const Eigen::Vector3d boresight =
      mount_rotation(0.0, 0.0, std::numbers::pi / 2) * Eigen::Vector3d::UnitX();
  EXPECT_NEAR(boresight.x(), 0.0, 1e-12);
  EXPECT_NEAR(boresight.y(), 1.0, 1e-12);
  // Pitch about y then yaw: R = Rz Ry Rx.
  const Eigen::Matrix3d r = mount_rotation(0.2, 0.1, 0.3);
  EXPECT_NEAR((r.transpose() * r - Eigen::Matrix3d::Identity()).norm(), 0.0, 1e-12);
  EXPECT_NEAR(std::asin(-r(2, 0)), 0.1, 1e-12);
}

TEST(Rig, ErrorsNameFileLineKeyExpectedAndFound) {
  std::string text = kTwoRadars;
  text.replace(text.find("x = 2"), 5, "x = \"2\"");
  EXPECT_THAT(
      rig_error(text),
      HasSubstr(
          "/rigs/car.toml:12: [[radar]] 2: key 'x': expected a number, found the string \"2\""));
  EXPECT_THAT(
      rig_error("[[radar]]\nname = \"a\"\nfolder = \"a\"\nx = 1\ny = 0\nz = 0\n"),
      HasSubstr("/rigs/car.toml:1: [[radar]] 1: key 'yaw': expected a number, found nothing"));
  EXPECT_THAT(rig_error(std::string(kTwoRadars) + "colour = 1\n"),
              HasSubstr(":17: [[radar]] 2: unknown key 'colour'"));
  EXPECT_THAT(rig_error("answer = 42\n"), HasSubstr(":1: unknown key 'answer'"));
  EXPECT_THAT(rig_error("# nothing\n"),
              HasSubstr("expected at least one [[radar]] table, found none"));
  EXPECT_THAT(rig_error("[[radar]\n"), HasSubstr("/rigs/car.toml:1: invalid TOML"));
  std::string twice = kTwoRadars;
  twice.replace(twice.find("\"left\""), 6, "\"front\"");
  EXPECT_THAT(rig_error(twice), HasSubstr("expected a unique name, found \"front\" a second time"));
  EXPECT_THAT(rig_error(std::string(kTwoRadars)
                            .replace(std::string(kTwoRadars).find("yaw = 0.0"), 9, "yaw = nan")),
              AllOf(HasSubstr("[[radar]] 1: key 'yaw': expected a number"),
                    HasSubstr("found the number nan")));
}

TEST(Rig, UnknownRadarNameListsTheRigsRadars) {
  const Rig rig = parse_rig(kTwoRadars, "/rigs/car.toml");
  try {
    rig.radar("rear");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(),
                HasSubstr("/rigs/car.toml: expected a radar named 'rear', found only front, left"));
  }
}

TEST(Rig, WrittenTomlReadsBackToTheSameMountings) {
  Rig rig;
  rig.radars = {make_mount("front", {3.412, 0.0, 0.5}, 0.0035),
                make_mount("tilted", {1.0, -0.2, 1.5}, 1.5, 0.25, -0.125),
                make_mount("integral", {3.0, 1.0, 2.0}, 0.0)};
  EXPECT_EQ(rig.radars[0].folder, std::filesystem::path("front"));
  const std::string text = format_rig_toml(rig, "three radars");
  EXPECT_EQ(text.rfind("# three radars\n", 0), 0u);
  EXPECT_NE(text.find("x = 3.0\n"), std::string::npos);  // a TOML float, not the integer 3
  const Rig back = parse_rig(text, "/rigs/car.toml");
  ASSERT_EQ(back.radars.size(), 3u);
  for (std::size_t k = 0; k < 3; ++k) {
    const RadarMount &a = rig.radars[k], &b = back.radars[k];
    EXPECT_EQ(b.name, a.name);
    EXPECT_EQ(b.folder, std::filesystem::path("/rigs") / a.name);
    EXPECT_EQ(b.translation, a.translation);  // shortest round-trip text: exact
    EXPECT_EQ(b.roll, a.roll);
    EXPECT_EQ(b.pitch, a.pitch);
    EXPECT_EQ(b.yaw, a.yaw);
    EXPECT_TRUE(b.rotation.isApprox(a.rotation, 1e-15));
  }
  EXPECT_TRUE(back.radars[0].planar());
  EXPECT_FALSE(back.radars[1].planar());
}

// A radar's clock: read where given (0 elsewhere), written back only where not 0, and an offset
// of more than 10 s is refused as a wrong unit.
TEST(Rig, TimeOffsetIsReadWrittenBackAndBounded) {
  const Rig rig = parse_rig(std::string(kTwoRadars) + "time_offset = -0.1\n", "/rigs/car.toml");
  EXPECT_EQ(rig.radars[0].time_offset, 0.0);
  EXPECT_EQ(rig.radars[1].time_offset, -0.1);
  const std::string text = format_rig_toml(rig, "clocks");
  EXPECT_EQ(text.find("time_offset"), text.rfind("time_offset"));  // once: radar 1 has none
  EXPECT_EQ(parse_rig(text, "/rigs/car.toml").radars[1].time_offset, -0.1);
  EXPECT_THAT(rig_error(std::string(kTwoRadars) + "time_offset = 100\n"),
              HasSubstr(":17: [[radar]] 2: key 'time_offset': expected a number >= -10 and <= 10, "
                        "found the integer 100"));
}

TEST(Rig, MissingFileIsAnInputError) {
  EXPECT_THROW(load_rig("/nonexistent/radars.toml"), InputError);
}

}  // namespace
}  // namespace rave
