#include "common/install_layout.h"

#include <gtest/gtest.h>

#include <filesystem>

namespace semloc {
namespace {

namespace fs = std::filesystem;

TEST(InstallLayoutTest, TheExecutableDirIsThisTestsFolder) {
  EXPECT_EQ(ExecutableDir(), fs::read_symlink("/proc/self/exe").parent_path().string());
}

// A test binary lives in the build tree, which holds no share/semloc: the
// shipped files are the source tree's. (The installed case runs the
// installed semloc: ctest InstalledSemlocUsesItsOwnFiles.)
TEST(InstallLayoutTest, FromTheBuildTreeTheShippedFilesAreTheSourceTree) {
  EXPECT_EQ(ShippedFilesDir(), SEMLOC_SOURCE_DIR);
  EXPECT_TRUE(fs::is_directory(fs::path(ShippedFilesDir()) / "rules"));
}

}  // namespace
}  // namespace semloc
