// tests/harness/shared_data.hpp - where the tests find the recorded data sets.
//
// The whole recorded sequences are not part of the project (../shared/data beside the source
// tree on the development machines); a test that uses them skips, saying so, when they are
// absent, and a committed excerpt in tests/data covers the same code. $RAVE_SHARED_DATA points
// elsewhere (e.g. from a git worktree, whose ../shared is not the data), as it does for
// tools/compare-outputs.sh.
#pragma once

#include <cstdlib>
#include <filesystem>

namespace rave::test {

inline std::filesystem::path shared_data_dir() {
  const char* override_dir = std::getenv("RAVE_SHARED_DATA");
  return override_dir != nullptr
             ? std::filesystem::path(override_dir)
             : std::filesystem::path(RAVE_SOURCE_DIR) / ".." / "shared" / "data";
}

}  // namespace rave::test
