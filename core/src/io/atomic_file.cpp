#include "rave/io/atomic_file.hpp"

#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <system_error>

#include "rave/error.hpp"

namespace rave::io {

AtomicFile::AtomicFile(std::filesystem::path target) : target_(std::move(target)) {
  // Before any work is done for it: the rename at the end would fail on a folder.
  std::error_code ignored;
  if (std::filesystem::is_directory(target_, ignored)) {
    throw InputError(target_.string() + ": expected an output file, found a folder");
  }
  temporary_ = target_;
  temporary_ += ".tmp." + std::to_string(::getpid());
  file_ = std::fopen(temporary_.c_str(), "wb");
  if (file_ == nullptr) {
    throw InputError(target_.string() + ": cannot create output file: " + std::strerror(errno));
  }
}

AtomicFile::~AtomicFile() {
  if (file_ != nullptr) {
    std::fclose(file_);
    std::error_code ignored;
    std::filesystem::remove(temporary_, ignored);
  }
}

void AtomicFile::write(std::string_view text) {
  if (std::fwrite(text.data(), 1, text.size(), file_) != text.size()) {
    throw InputError(target_.string() + ": write failed: " + std::strerror(errno));
  }
}

void AtomicFile::commit() {
  const bool flushed = std::fflush(file_) == 0;
  const bool closed = std::fclose(file_) == 0;
  file_ = nullptr;
  if (!flushed || !closed) {
    std::error_code ignored;
    std::filesystem::remove(temporary_, ignored);
    throw InputError(target_.string() + ": write failed: " + std::strerror(errno));
  }
  std::error_code error;
  std::filesystem::rename(temporary_, target_, error);
  if (error) {
    std::error_code ignored;
    std::filesystem::remove(temporary_, ignored);
    throw InputError(target_.string() +
                     ": cannot rename the finished output into place: " + error.message());
  }
}

void make_output_folder(const std::filesystem::path& dir) {
  std::error_code error;
  if (std::filesystem::exists(dir, error) && !std::filesystem::is_directory(dir, error)) {
    throw InputError(dir.string() + ": expected an output folder, found a file");
  }
  std::filesystem::create_directories(dir, error);
  if (error) {
    throw InputError(dir.string() + ": cannot create the output folder: " + error.message());
  }
}

}  // namespace rave::io
