#include "rave/config/toml_table.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <functional>
#include <limits>

#include "rave/error.hpp"
#include "tests/harness/input_error.hpp"

using ::testing::HasSubstr;

namespace {

std::string toml_error(const std::function<void()>& read) {
  return rave::test::input_error_of(read);
}

const char* kText =
    "threads = 3\n"
    "[filter]\n"
    "window = \"five\"\n"
    "scale = 1.5\n"
    "[[pipeline]]\n"
    "name = \"a\"\n"
    "[[pipeline]]\n"
    "name = \"b\"\n"
    "colour = 3\n"
    "offset = [1, 2.5, 3]\n";

}  // namespace

TEST(TomlTable, TypedReadsReturnTheValues) {
  const toml::table document = rave::parse_toml(kText, "t.toml");
  rave::TomlTable root(document, "t.toml");
  EXPECT_EQ(root.integer("threads", 1, 8), 3);
  EXPECT_EQ(root.number("threads"), 3.0);  // an integer is a number
  EXPECT_EQ(root.string("absent"), std::nullopt);
  rave::TomlTable filter = root.table("filter");
  EXPECT_DOUBLE_EQ(*filter.number("scale", {0.0, 2.0}), 1.5);
  auto pipelines = root.tables("pipeline");
  ASSERT_EQ(pipelines.size(), 2u);
  EXPECT_EQ(pipelines[0].require_string("name"), "a");
  EXPECT_EQ(*pipelines[1].numbers("offset", 3), (std::vector<double>{1.0, 2.5, 3.0}));
  EXPECT_FALSE(root.table("absent").present());
}

// A range names only the bounds it has: no ">= -inf" for a key open below.
TEST(TomlTable, ARangeErrorNamesOnlyTheBoundsThereAre) {
  const toml::table document = rave::parse_toml("a = nan\nb = 6\nc = -1\n", "r.toml");
  rave::TomlTable root(document, "r.toml");
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_EQ(toml_error([&] { root.number("a"); }),
            "r.toml:1: key 'a': expected a number (not nan), found the number nan");
  EXPECT_EQ(toml_error([&] {
              root.number("b", {-inf, 5.0});
            }),
            "r.toml:2: key 'b': expected a number <= 5, found the integer 6");
  EXPECT_EQ(toml_error([&] {
              root.number("c", {0.0, inf, true});
            }),
            "r.toml:3: key 'c': expected a number > 0, found the integer -1");
  EXPECT_EQ(root.number("b", {0.0, inf}), 6.0);
}

TEST(TomlTable, ErrorsNameFileLineKeyExpectedAndFound) {
  const toml::table document = rave::parse_toml(kText, "t.toml");
  rave::TomlTable root(document, "t.toml");
  rave::TomlTable filter = root.table("filter");
  EXPECT_EQ(toml_error([&] { filter.integer("window", 1, 10); }),
            "t.toml:3: key 'filter.window': expected an integer, found the string \"five\"");
  EXPECT_EQ(toml_error([&] {
              filter.number("scale", {0.0, 1.0});
            }),
            "t.toml:4: key 'filter.scale': expected a number >= 0 and <= 1, found the number 1.5");
  EXPECT_EQ(toml_error([&] { root.integer("threads", 4, 8); }),
            "t.toml:1: key 'threads': expected an integer from 4 to 8, found the integer 3");
  auto pipelines = root.tables("pipeline");
  EXPECT_THAT(toml_error([&] { pipelines[0].require_string("label"); }),
              HasSubstr("t.toml:5: [[pipeline]] 1: key 'label': expected a string, found nothing"));
  EXPECT_THAT(
      toml_error([&] { pipelines[1].numbers("offset", 2); }),
      HasSubstr("key 'offset': expected an array of 2 finite numbers, found an array of 3"));
  EXPECT_THAT(toml_error([&] { root.tables("sequence", true); }),
              HasSubstr("expected at least one [[sequence]] table"));
}

TEST(TomlTable, FinishRefusesKeysNoReadAskedFor) {
  const toml::table document = rave::parse_toml(kText, "t.toml");
  rave::TomlTable root(document, "t.toml");
  auto pipelines = root.tables("pipeline");
  pipelines[1].string("name");
  pipelines[1].numbers("offset", 3);
  EXPECT_EQ(toml_error([&] { pipelines[1].finish(); }),
            "t.toml:9: [[pipeline]] 2: unknown key 'colour'; expected one of name, offset");
  pipelines[0].string("name");
  EXPECT_NO_THROW(pipelines[0].finish());
  EXPECT_THAT(toml_error([&] { root.finish("table"); }),
              "t.toml:2: unknown table 'filter'; expected one of pipeline");
}

TEST(TomlTable, ParseErrorsAndScalarsFromText) {
  EXPECT_THAT(toml_error([] { rave::parse_toml("[filter\n", "t.toml"); }),
              HasSubstr("t.toml:1: invalid TOML"));
  EXPECT_EQ(rave::parse_toml_scalar("true", "option 'a'").type, RAVE_VALUE_BOOL);
  EXPECT_EQ(rave::parse_toml_scalar("3", "option 'a'").int_value, 3);
  EXPECT_DOUBLE_EQ(rave::parse_toml_scalar("0.25", "option 'a'").double_value, 0.25);
  EXPECT_EQ(rave::parse_toml_scalar("\"msac\"", "option 'a'").string_value, "msac");
  EXPECT_THAT(toml_error([] { rave::parse_toml_scalar("[1, 2]", "option 'a'"); }),
              HasSubstr("option 'a': expected a boolean, number or string, found an array"));
  EXPECT_THAT(toml_error([] { rave::parse_toml_scalar("1.2.3", "option 'a'"); }),
              HasSubstr("option 'a': expected a TOML value, found '1.2.3'"));
}
