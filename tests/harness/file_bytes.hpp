// The tests' files: a whole file as a string and back (for the tests that compare or damage
// outputs), a temporary folder, an estimates CSV without its timing column.
#pragma once

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <system_error>

namespace rave::test {

inline std::string read_bytes(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

inline void write_bytes(const std::filesystem::path& file, const std::string& bytes) {
  std::ofstream(file, std::ios::binary) << bytes;
}

// The folder a test process writes its scratch files under: rave_test_<pid> in the temporary
// directory, made on first use and removed with everything in it when the process ends. Before,
// each helper made rave_<something>_<pid> of its own and most never removed it: every ctest run
// left about a hundred folders in /tmp. The process that made it removes it, not a forked child
// that exits (the crash-isolation tests fork). ctest runs every test in a process of its own, so
// parallel tests never share it.
inline const std::filesystem::path& scratch_root() {
  struct Root {
    std::filesystem::path dir =
        std::filesystem::temp_directory_path() / ("rave_test_" + std::to_string(::getpid()));
    pid_t owner = ::getpid();
    Root() {
      std::filesystem::remove_all(dir);
      std::filesystem::create_directories(dir);
    }
    ~Root() {
      std::error_code ignored;  // a destructor at exit: nothing to report a failure to
      if (::getpid() == owner) std::filesystem::remove_all(dir, ignored);
    }
  };
  static const Root root;
  return root.dir;
}

// A fresh folder scratch_root()/<name>, empty when made (a name used twice in one process starts
// again), removed with everything in it when the object goes.
struct TempFolder {
  std::filesystem::path dir;
  explicit TempFolder(const std::string& name) : dir(scratch_root() / name) {
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
  }
  ~TempFolder() {
    std::error_code ignored;
    std::filesystem::remove_all(dir, ignored);
  }
  TempFolder(const TempFolder&) = delete;
  TempFolder& operator=(const TempFolder&) = delete;
};

// A fresh folder scratch_root()/<name> for a test's files, left until the process ends.
inline std::filesystem::path fresh_folder(const std::string& name) {
  const std::filesystem::path dir = scratch_root() / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

// An estimates CSV without its last column (runtime_us), the one that differs between two runs.
inline std::string without_runtime(const std::string& csv) {
  std::string out;
  std::istringstream in(csv);
  for (std::string line; std::getline(in, line);) out += line.substr(0, line.rfind(',')) + "\n";
  return out;
}

}  // namespace rave::test
