// core/data_files.hpp: a program finds the deployable files from its own location (../share/hov_ftc)
// or $HOV_DATA_DIR, never from a path compiled in. This test program lives in BUILD/bin, so its data
// directory is BUILD/share/hov_ftc, the link CMake makes to the repository's deploy/.
#include "core/data_files.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <optional>
#include <string>

#include "core/config.hpp"

namespace {

namespace fs = std::filesystem;

/// Sets (or, with nullopt, unsets) HOV_DATA_DIR for one test.
class DataDirVariable {
 public:
  explicit DataDirVariable(const std::optional<std::string>& value) {
    if (const char* old = std::getenv(hov::kDataDirVariable)) old_ = old;
    if (value) {
      ::setenv(hov::kDataDirVariable, value->c_str(), 1);
    } else {
      ::unsetenv(hov::kDataDirVariable);
    }
  }
  ~DataDirVariable() {
    if (old_) {
      ::setenv(hov::kDataDirVariable, old_->c_str(), 1);
    } else {
      ::unsetenv(hov::kDataDirVariable);
    }
  }
  DataDirVariable(const DataDirVariable&) = delete;
  DataDirVariable& operator=(const DataDirVariable&) = delete;

 private:
  std::optional<std::string> old_;
};

TEST(DataFiles, AProgramFindsShareHovFtcBesideItsBinDirectory) {
  const DataDirVariable unset(std::nullopt);
  const fs::path program = hov::running_program();
  EXPECT_EQ(program.filename(), "data_files_test");
  EXPECT_EQ(hov::data_dir(), (program.parent_path().parent_path() / "share/hov_ftc").lexically_normal());
  // In the build tree that is deploy/ of the sources (a link).
  EXPECT_TRUE(fs::equivalent(hov::data_dir(), fs::path(HOV_SOURCE_DIR) / "deploy"));
  EXPECT_EQ(hov::data_dir_origin(), "next to " + program.string());
  EXPECT_EQ(hov::data_file("qos/hov_profiles.xml"), hov::data_dir() / "qos/hov_profiles.xml");
}

TEST(DataFiles, TheVariableOverridesAndAnEmptyOneDoesNot) {
  {
    const DataDirVariable set("/srv/hov data");
    EXPECT_EQ(hov::data_dir(), fs::path("/srv/hov data"));
    EXPECT_EQ(hov::data_dir_origin(), "$HOV_DATA_DIR");
  }
  const DataDirVariable empty(std::string{});
  EXPECT_EQ(hov::data_dir_origin(), "next to " + hov::running_program().string());
}

TEST(DataFiles, AMissingFileNamesThePathWhereTheDirectoryCameFromAndTheVariable) {
  const DataDirVariable set("/nonexistent/share/hov_ftc");
  try {
    (void)hov::data_file("scenarios/f_qp_mpc_exact.yaml");
    ADD_FAILURE() << "no error";
  } catch (const hov::ConfigError& e) {
    EXPECT_STREQ(e.what(),
                 "/nonexistent/share/hov_ftc/scenarios/f_qp_mpc_exact.yaml: cannot open file (no such file) (the data "
                 "directory /nonexistent/share/hov_ftc is $HOV_DATA_DIR; set HOV_DATA_DIR to the directory that holds "
                 "config/, qos/, scenarios/, ...)");
  }
  const DataDirVariable deploy(std::string(HOV_SOURCE_DIR) + "/deploy");
  try {
    (void)hov::data_file("scenarios");  // a directory
    ADD_FAILURE() << "no error";
  } catch (const hov::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("/deploy/scenarios: is a directory, not a file (the data directory "),
              std::string::npos) << e.what();
  }
}

}  // namespace
