#include "rave/io/atomic_file.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "rave/error.hpp"
#include "tests/harness/file_bytes.hpp"

namespace rave::io {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

std::size_t entries(const fs::path& dir) {
  std::size_t n = 0;
  for ([[maybe_unused]] const auto& entry : fs::directory_iterator(dir)) ++n;
  return n;
}

TEST(AtomicFile, TheOutputAppearsWholeOnCommitAndNotAtAllWithout) {
  const test::TempFolder folder("atomic_file_commit");
  const fs::path target = folder.dir / "out.csv";
  {
    AtomicFile file(target);
    file.write("a,b\n");
    EXPECT_FALSE(fs::exists(target));  // written beside it, not into it
  }
  EXPECT_EQ(entries(folder.dir), 0u);  // destroyed without commit: the temporary file is gone
  AtomicFile file(target);
  file.write("a,b\n1,2\n");
  file.commit();
  EXPECT_EQ(test::read_bytes(target), "a,b\n1,2\n");
  EXPECT_EQ(entries(folder.dir), 1u);
}

// `--out DIR` used to run the whole estimate, then fail with "cannot rename ...: Success".
TEST(AtomicFile, AFolderAsTheTargetIsAnErrorBeforeAnyWork) {
  const test::TempFolder folder("atomic_file_folder");
  try {
    AtomicFile file(folder.dir);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("expected an output file, found a folder"));
  }
  EXPECT_EQ(entries(folder.dir), 0u);
}

TEST(AtomicFile, AFailedRenameSaysWhyAndLeavesNoTemporaryFile) {
  const test::TempFolder folder("atomic_file_rename");
  const fs::path target = folder.dir / "out.csv";
  AtomicFile file(target);
  file.write("a\n");
  fs::create_directory(target);  // the target turns into a folder while the output is written
  std::ofstream(target / "keep") << "x";
  try {
    file.commit();
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("cannot rename the finished output into place: "));
    EXPECT_THAT(e.what(), ::testing::Not(HasSubstr("Success")));
  }
  EXPECT_EQ(entries(folder.dir), 1u);  // the folder only
}

TEST(AtomicFile, AnOutputFolderIsMadeWithItsParentsAndAFileInItsPlaceIsAnError) {
  const test::TempFolder folder("output_folder");
  make_output_folder(folder.dir / "a" / "b");
  EXPECT_TRUE(fs::is_directory(folder.dir / "a" / "b"));
  make_output_folder(folder.dir / "a" / "b");  // there already: nothing to do
  std::ofstream(folder.dir / "file") << "x";
  try {
    make_output_folder(folder.dir / "file");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("file: expected an output folder, found a file"));
  }
  try {
    make_output_folder(folder.dir / "file" / "sub");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("sub: cannot create the output folder: Not a directory"));
  }
}

}  // namespace
}  // namespace rave::io
