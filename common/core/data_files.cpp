#include "core/data_files.hpp"

#include <unistd.h>

#include <array>
#include <cstdlib>

#include "core/config.hpp"

#ifndef HOV_DATA_SUBDIR
#error "HOV_DATA_SUBDIR (share/<project>, relative to the programs' prefix) is set by common/CMakeLists.txt"
#endif

namespace hov {

namespace fs = std::filesystem;

namespace {

const char* variable_value() {
  const char* value = std::getenv(kDataDirVariable);
  return value != nullptr && *value != '\0' ? value : nullptr;
}

}  // namespace

fs::path running_program() {
  std::array<char, 4096> buffer{};
  const ssize_t n = ::readlink("/proc/self/exe", buffer.data(), buffer.size() - 1);
  if (n <= 0) return {};
  return fs::path(std::string(buffer.data(), static_cast<std::size_t>(n)));
}

fs::path data_dir() {
  if (const char* value = variable_value()) return fs::path(value);
  const fs::path program = running_program();
  if (program.empty()) return fs::path("..") / HOV_DATA_SUBDIR;
  return (program.parent_path().parent_path() / HOV_DATA_SUBDIR).lexically_normal();
}

std::string data_dir_origin() {
  if (variable_value() != nullptr) return std::string("$") + kDataDirVariable;
  return "next to " + running_program().string();
}

fs::path data_file(const fs::path& relative) {
  const fs::path file = data_dir() / relative;
  if (const char* why = why_not_a_regular_file(file)) {
    throw ConfigError(file.string() + ": " + why + " (the data directory " + data_dir().string() + " is " +
                      data_dir_origin() + "; set " + kDataDirVariable +
                      " to the directory that holds config/, qos/, scenarios/, ...)");
  }
  return file;
}

}  // namespace hov
