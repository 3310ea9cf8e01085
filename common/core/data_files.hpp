#pragma once
// Where a program finds the project's deployable files - vehicle models, thruster geometries,
// scenarios, stacks, node configs, QoS profiles, the security policy - laid out as deploy/ is in
// the repository (config/, qos/, scenarios/, security/, stacks/, vehicles/, ...):
//
//   $HOV_DATA_DIR                                   when it is set and not empty;
//   <directory of the running program>/../share/hov_ftc   otherwise.
//
// An installed program (PREFIX/bin/hov_x, from `cmake --install` or the Debian package) finds
// PREFIX/share/hov_ftc; a program in a build tree (BUILD/bin/hov_x) finds BUILD/share/hov_ftc, a
// link to the repository's deploy/ that CMake makes. No path is compiled in, so a package
// extracted anywhere (dpkg-deb -x) works as installed (tests/cli/package_test.sh).
#include <filesystem>
#include <string>

namespace hov {

/// The environment variable that overrides the data directory.
inline constexpr const char* kDataDirVariable = "HOV_DATA_DIR";

/// The running program's own file (/proc/self/exe); empty if the kernel does not say.
std::filesystem::path running_program();

/// The data directory as above (not checked for existence; never throws).
std::filesystem::path data_dir();

/// Where data_dir() came from, for messages: "$HOV_DATA_DIR" or "next to PROGRAM".
std::string data_dir_origin();

/// data_dir() / relative. Throws hov::ConfigError when that is not a regular file, naming the
/// path, where the directory came from and how to point elsewhere.
std::filesystem::path data_file(const std::filesystem::path& relative);

}  // namespace hov
