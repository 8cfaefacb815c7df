#include "common/install_layout.h"

#include <filesystem>
#include <system_error>

namespace semloc {

namespace fs = std::filesystem;

std::string ExecutableDir() {
  std::error_code ec;
  fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  return ec ? std::string() : exe.parent_path().string();
}

std::string ShippedFilesDir() {
  std::string exe_dir = ExecutableDir();
  if (!exe_dir.empty()) {
    fs::path installed = (fs::path(exe_dir) / ".." / "share" / "semloc").lexically_normal();
    std::error_code ec;
    if (fs::is_directory(installed / "rules", ec)) return installed.string();
  }
  return SEMLOC_SOURCE_DIR;
}

}  // namespace semloc
