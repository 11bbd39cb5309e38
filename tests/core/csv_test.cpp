#include "rave/io/csv.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

#include "rave/io/estimates_csv.hpp"
#include "rave/io/number_parse.hpp"
#include "rave/io/scan_source.hpp"
#include "tests/harness/file_bytes.hpp"
#include "tests/harness/input_error.hpp"

using ::testing::HasSubstr;

namespace {

// The readers' one rule (rave/io/number_parse.hpp): the number is the whole text.
TEST(NumberParse, TheWholeTextIsTheNumberOrThereIsNone) {
  using rave::io::parse_number;
  EXPECT_EQ(parse_number<double>("-0.25"), -0.25);
  EXPECT_EQ(parse_number<double>("1e-3"), 1e-3);
  EXPECT_EQ(parse_number<unsigned>("120"), 120u);
  EXPECT_EQ(parse_number<long>("-7"), -7);
  for (const char* text : {"", " 1", "1 ", "+1", "1.5s", "1,5", "0x10", "--1"}) {
    EXPECT_FALSE(parse_number<double>(text).has_value()) << "'" << text << "'";
  }
  EXPECT_FALSE(parse_number<double>("1e400").has_value());  // out of range, not infinity
  EXPECT_FALSE(parse_number<unsigned>("-1").has_value());   // not 4294967295
  EXPECT_FALSE(parse_number<uint32_t>("4294967296").has_value());
  EXPECT_FALSE(parse_number<int>("1.5").has_value());
  // "nan" and "inf" are numbers to from_chars: a reader that needs a finite one says so.
  EXPECT_TRUE(std::isnan(*parse_number<double>("nan")));
}

std::filesystem::path write_file(const std::string& name, const std::string& text) {
  const auto path = rave::test::scratch_root() / name;
  std::ofstream(path) << text;
  return path;
}

std::vector<rave::Scan> read(const std::string& text, bool skip = false,
                             std::vector<std::string>* notes = nullptr) {
  rave::io::SourceOptions options;
  options.skip_bad_rows = skip;
  auto source = rave::io::open_source(write_file("scans.csv", text), options);
  auto scans = rave::io::read_all(*source);
  if (notes) *notes = source->notes();
  return scans;
}

std::string csv_error(const std::string& text) {
  return rave::test::input_error_of([&] { read(text); });
}

}  // namespace

TEST(CsvScans, GroupsRowsByStamp) {
  const auto scans = read("stamp,x,y,z,doppler\n1.0,1,0,0,-1\n1.0,0,1,0,-2\n2.0,1,1,0,0.5\n");
  ASSERT_EQ(scans.size(), 2u);
  EXPECT_EQ(scans[0].size(), 2u);
  EXPECT_DOUBLE_EQ(scans[0].stamp, 1.0);
  EXPECT_DOUBLE_EQ(scans[0].doppler[1], -2.0);
  EXPECT_EQ(scans[1].size(), 1u);
  EXPECT_FALSE(scans[0].has_snr());
  EXPECT_FALSE(scans[0].has_labels());
}

TEST(CsvScans, AcceptsAnyColumnOrderAndIgnoresUnknownColumns) {
  const auto scans =
      read("label,doppler,colour,z,y,x,snr,stamp,rcs\n1,-1.5,red,0,2,3,12.5,7,3.1\n");
  ASSERT_EQ(scans.size(), 1u);
  EXPECT_DOUBLE_EQ(scans[0].x[0], 3.0);
  EXPECT_DOUBLE_EQ(scans[0].y[0], 2.0);
  EXPECT_DOUBLE_EQ(scans[0].doppler[0], -1.5);
  EXPECT_DOUBLE_EQ(scans[0].snr[0], 12.5);
  EXPECT_EQ(scans[0].label[0], 1);
}

TEST(CsvScans, MissingColumnNamesTheColumnAndTheHeader) {
  const std::string e = csv_error("stamp,x,y,doppler\n1,1,0,0\n");
  EXPECT_THAT(e, HasSubstr("scans.csv:1: missing column 'z'"));
  EXPECT_THAT(e, HasSubstr("stamp,x,y,doppler"));
}

TEST(CsvScans, BadNumberNamesLineColumnAndValue) {
  const std::string e = csv_error("stamp,x,y,z,doppler\n1,1,0,0,-1\n1,1,abc,0,-1\n");
  EXPECT_THAT(e, HasSubstr("scans.csv:3: column 'y': expected a number, found 'abc'"));
}

TEST(CsvScans, NanAndInfAreErrors) {
  EXPECT_THAT(csv_error("stamp,x,y,z,doppler\n1,nan,0,0,-1\n"),
              HasSubstr(":2: column 'x': expected a finite number, found 'nan'"));
  EXPECT_THAT(csv_error("stamp,x,y,z,doppler\n1,1,0,0,inf\n"),
              HasSubstr(":2: column 'doppler': expected a finite number"));
}

TEST(CsvScans, StampGoingBackwardsIsAnError) {
  EXPECT_THAT(csv_error("stamp,x,y,z,doppler\n2,1,0,0,-1\n1,1,0,0,-1\n"),
              HasSubstr(":3: column 'stamp': expected a time >= 2"));
}

TEST(CsvScans, WrongFieldCountAndOriginAreErrors) {
  EXPECT_THAT(csv_error("stamp,x,y,z,doppler\n1,1,0,0\n"),
              HasSubstr(":2: expected 5 fields as in the header, found 4"));
  EXPECT_THAT(csv_error("stamp,x,y,z,doppler\n1,0,0,0,1\n"),
              HasSubstr(":2: expected a detection away"));
}

TEST(CsvScans, EmptyFileIsAnError) {
  EXPECT_THAT(csv_error(""), HasSubstr("empty file, expected a header line"));
}

TEST(CsvScans, SkipBadRowsDropsAndCountsThem) {
  std::vector<std::string> notes;
  const auto scans =
      read("stamp,x,y,z,doppler\n1,1,0,0,-1\n1,nan,0,0,-1\n1,0,1,0,x\n2,1,1,0,0\n0.5,1,0,0,1\n",
           true, &notes);
  ASSERT_EQ(scans.size(), 2u);
  EXPECT_EQ(scans[0].size(), 1u);
  ASSERT_EQ(notes.size(), 1u);
  EXPECT_THAT(notes[0], HasSubstr("skipped 3 bad row(s)"));
  EXPECT_THAT(notes[0], HasSubstr(":3:"));
}

// No scan at all is bad input for every consumer (open_source refuses it for every format), with
// the reason when rows were skipped.
TEST(CsvScans, HeaderOnlyOrEveryRowSkippedIsAnError) {
  EXPECT_THAT(csv_error("stamp,x,y,z,doppler\n"),
              HasSubstr("scans.csv: expected at least one scan, found none"));
  const std::string skipped = rave::test::input_error_of(
      [&] { read("stamp,x,y,z,doppler\n1,nan,0,0,-1\n", /*skip=*/true); });
  EXPECT_THAT(skipped, HasSubstr("expected at least one scan, found none; "));
  EXPECT_THAT(skipped, HasSubstr("skipped 1 bad row(s)"));
}

TEST(CsvTruth, ReadsSiblingTruthAndChecksOrder) {
  const auto dir = rave::test::fresh_folder("csv_truth");
  std::ofstream(dir / "scans.csv") << "stamp,x,y,z,doppler\n1,1,0,0,-1\n";
  std::ofstream(dir / "truth.csv") << "stamp,vx,vy,vz\n0.5,1,0,0\n1.5,2,0,0\n";
  auto source = rave::io::open_source(dir);
  ASSERT_NE(source->truth(), nullptr);
  EXPECT_EQ(source->truth()->size(), 2u);
  std::ofstream(dir / "bad_truth.csv") << "stamp,vx,vy\n1,1,0\n1,2,0\n";
  EXPECT_THROW(rave::io::read_truth_csv(dir / "bad_truth.csv"), rave::InputError);
}

TEST(OpenSource, UnknownExtensionAndMissingFileAreErrors) {
  try {
    rave::io::open_source(write_file("scans.xyz", "x"));
    FAIL();
  } catch (const rave::InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("unknown scan format '.xyz'"));
  }
  EXPECT_THROW(rave::io::open_source("/nonexistent/scans.csv"), rave::InputError);
}

// A failed or refused scan may lack the solver's or the rejector's statistics; its row must
// still have the header's field count, or rave eval refuses the file rave estimate --stats wrote.
TEST(EstimatesCsv, EveryRowWithStatsHasTheHeadersFieldsWhateverStatsItHas) {
  const rave::io::EstimateColumns columns{/*stats=*/true};
  std::string text = rave::io::estimates_header(columns);
  const auto header_fields = std::count(text.begin(), text.end(), ',');
  int row_count = 0;
  for (const bool rejector : {false, true}) {
    for (const bool solver : {false, true}) {
      rave::ScanEstimate e;
      e.stamp = ++row_count;
      e.status = solver ? rave::EstimateStatus::rejected : rave::EstimateStatus::failed;
      e.velocity = solver ? Eigen::Vector3d(1, 2, 0) : Eigen::Vector3d::Constant(NAN);
      e.has_rejector_stats = rejector;
      e.has_solver_stats = solver;
      e.failure = "no mode, not even one";  // free text with a comma
      const std::string row = rave::io::format_estimate(e, columns);
      EXPECT_EQ(std::count(row.begin(), row.end(), ','), header_fields)
          << "rejector stats " << rejector << ", solver stats " << solver << ": " << row;
      text += row;
    }
  }
  const auto rows = rave::io::read_estimates_csv(write_file("estimates.csv", text));
  ASSERT_EQ(rows.size(), 4u);
  EXPECT_EQ(rows[3].status, rave::EstimateStatus::rejected);
}
