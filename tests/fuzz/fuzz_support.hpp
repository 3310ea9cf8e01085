#pragma once
// Shared by the fuzz targets (tests/fuzz/*_fuzz.cpp, built with -DHOV_FUZZ=ON and clang; see
// tools/fuzz.sh). A target returns normally on input it rejects with the error the docs promise
// (hov::ConfigError, McapError, ...); anything else - another exception type, a crash, undefined
// behaviour, a leak - is a finding, and its input becomes a regression case in the corpus.
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <string>

namespace hov::fuzz {

/// The input as a file of its own (readers that take a path), removed by the destructor.
class InputFile {
 public:
  InputFile(const std::uint8_t* data, std::size_t size, const std::string& suffix)
      : path_(std::filesystem::temp_directory_path() / ("hov_fuzz_" + std::to_string(getpid()) + suffix)) {
    std::ofstream(path_, std::ios::binary).write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  }
  ~InputFile() {
    std::error_code ec;
    std::filesystem::remove(path_, ec);
  }
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

/// A finding: an exception the reader's contract does not allow.
[[noreturn]] inline void unexpected(const char* where, const std::exception& e) {
  std::fprintf(stderr, "%s: unexpected exception (%s)\n", where, e.what());
  std::abort();
}

}  // namespace hov::fuzz
