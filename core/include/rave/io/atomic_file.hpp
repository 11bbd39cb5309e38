// rave/io/atomic_file.hpp - an output file that appears whole or not at all.
//
// Writes go to a temporary file beside the target, renamed over it by commit(). If the writer is
// destroyed without commit() (an error part way), the temporary file is removed, so a failed run
// never leaves a half-written output behind.
#pragma once

#include <cstdio>
#include <filesystem>
#include <string>
#include <string_view>

namespace rave::io {

class AtomicFile {
 public:
  explicit AtomicFile(std::filesystem::path target);
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  void write(std::string_view text);
  // Flushes, closes and renames the temporary file onto the target. Throws InputError on failure.
  void commit();

  const std::filesystem::path& target() const { return target_; }

 private:
  std::filesystem::path target_;
  std::filesystem::path temporary_;
  std::FILE* file_ = nullptr;
};

// Creates the output folder `dir` and its parents (nothing when it is there); throws InputError
// naming it when it cannot, or when `dir` is a file (`--out FILE` where a folder is expected).
void make_output_folder(const std::filesystem::path& dir);

}  // namespace rave::io
