#include "imageio/image_io.h"

#include <dlfcn.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <mutex>
#include <system_error>

#include "common/error.h"
#include "common/install_layout.h"
#include "imageio/module_abi.h"

namespace semloc::imageio {
namespace {

namespace fs = std::filesystem;

constexpr const char* kModuleFileName = "semloc_imageio.so";
constexpr const char* kOverrideVariable = "SEMLOC_IMAGEIO_MODULE";

// Throws the Error a module call asked for, prefixed with the image's path.
void ThrowStatus(int status, const std::string& path, const std::string& message) {
  if (status == SEMLOC_IMAGEIO_INPUT) ThrowInput(path + ": " + message);
  ThrowRuntime(path + ": " + message);
}

void* Symbol(void* handle, const std::string& module, const char* name) {
  dlerror();  // clears an earlier error, so that a null symbol is told apart
  void* symbol = dlsym(handle, name);
  if (symbol == nullptr) {
    ThrowRuntime(module + ": not a semloc image codec module (it has no entry point " + name +
                 "); rebuild semloc, or point " + kOverrideVariable + " at its semloc_imageio.so");
  }
  return symbol;
}

std::string JoinPaths(const std::vector<std::string>& paths) {
  std::string text;
  for (const auto& p : paths) text += (text.empty() ? "" : ", ") + p;
  return text.empty() ? "(no candidate)" : text;
}

// The process's module, opened on first use (see the header: the one global).
const ImageModule& ProcessModule() {
  static std::once_flag once;
  static std::optional<ImageModule> module;
  static std::string failure;
  std::call_once(once, [] {
    // Read by libopencv_imgcodecs's static initialisers, so set before the
    // module (which links it) is loaded; a value the user set wins.
    setenv("OPENCV_IO_MAX_IMAGE_PIXELS", std::to_string(kMaxImagePixels).c_str(), 0);
    try {
      module = ImageModule::Open(ModuleSearchPath());
    } catch (const Error& e) {
      failure = e.what();
    }
  });
  if (!module) ThrowRuntime(failure);
  return *module;
}

}  // namespace

std::vector<std::string> ModuleSearchPath() {
  const char* override_path = std::getenv(kOverrideVariable);
  if (override_path != nullptr && *override_path != '\0') return {override_path};
  std::vector<std::string> candidates;
  auto add = [&](const fs::path& p) {
    std::string normal = p.lexically_normal().string();
    for (const auto& c : candidates) {
      if (c == normal) return;
    }
    candidates.push_back(normal);
  };
  if (std::string exe_dir = ExecutableDir(); !exe_dir.empty()) {
    add(fs::path(exe_dir) / kModuleFileName);
    add(fs::path(exe_dir) / ".." / "lib" / kModuleFileName);             // the build tree
    add(fs::path(exe_dir) / ".." / "lib" / "semloc" / kModuleFileName);  // installed
  }
  add(SEMLOC_IMAGEIO_BUILD_PATH);
  return candidates;
}

ImageModule ImageModule::Open(const std::vector<std::string>& candidates) {
  std::error_code ec;
  for (const auto& candidate : candidates) {
    if (!fs::exists(candidate, ec)) continue;
    // RTLD_LOCAL: the codec libraries' symbols stay out of the global scope;
    // RTLD_NOW: a missing dependency is reported here, not at the first call.
    void* handle = dlopen(candidate.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (handle == nullptr) {
      const char* reason = dlerror();
      ThrowRuntime(candidate +
                   ": cannot load the image codec module: " + (reason ? reason : "unknown reason"));
    }
    auto abi = reinterpret_cast<int (*)()>(Symbol(handle, candidate, "semloc_imageio_abi"));
    auto version = reinterpret_cast<const char* (*)()>(
        Symbol(handle, candidate, "semloc_imageio_opencv_version"));
    if (abi() != SEMLOC_IMAGEIO_ABI || std::strcmp(version(), CV_VERSION) != 0) {
      ThrowRuntime(candidate + ": the image codec module is of another build (ABI " +
                   std::to_string(abi()) + ", OpenCV " + version() + "; this semloc needs ABI " +
                   std::to_string(SEMLOC_IMAGEIO_ABI) + ", OpenCV " + CV_VERSION +
                   "): rebuild semloc, or point " + kOverrideVariable + " at the matching one");
    }
    ImageModule module;
    module.path_ = candidate;
    module.read_ = reinterpret_cast<ReadFn>(Symbol(handle, candidate, "semloc_imageio_read"));
    module.write_ = reinterpret_cast<WriteFn>(Symbol(handle, candidate, "semloc_imageio_write"));
    return module;
  }
  ThrowRuntime(std::string("cannot find semloc's image codec module ") + kModuleFileName +
               " (looked at: " + JoinPaths(candidates) + "); build the target " +
               "semloc_imageio_module, or set " + kOverrideVariable + " to its path");
}

cv::Mat ImageModule::Read(const std::string& path, ReadMode mode) const {
  cv::Mat image;
  std::string error;
  int status = read_(path.c_str(), static_cast<int>(mode), &image, &error);
  if (status != SEMLOC_IMAGEIO_OK) ThrowStatus(status, path, error);
  return image;
}

void ImageModule::Write(const std::string& path, const cv::Mat& image,
                        const WriteOptions& options) const {
  std::string error;
  int status = write_(path.c_str(), &image, options.jpeg_quality.value_or(-1), &error);
  if (status != SEMLOC_IMAGEIO_OK) ThrowStatus(status, path, error);
}

cv::Mat ReadImage(const std::string& path, ReadMode mode) {
  // Checked here, before the module is loaded: a wrong path is told as such
  // even where the codecs are missing, and costs no dlopen.
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) ThrowInput(path + ": no such image file");
  if (fs::file_size(path, ec) == 0) ThrowInput(path + ": image file is empty");
  if (std::FILE* f = std::fopen(path.c_str(), "rb")) {
    std::fclose(f);
  } else {
    ThrowInput(path + ": cannot open the image file: " + std::generic_category().message(errno));
  }
  return ProcessModule().Read(path, mode);
}

void WriteImage(const std::string& path, const cv::Mat& image, const WriteOptions& options) {
  if (image.empty()) ThrowRuntime(path + ": no picture to write (the image is empty)");
  if (options.jpeg_quality && (*options.jpeg_quality < 0 || *options.jpeg_quality > 100)) {
    ThrowRuntime(path + ": JPEG quality must be 0-100, got " +
                 std::to_string(*options.jpeg_quality));
  }
  ProcessModule().Write(path, image, options);
}

}  // namespace semloc::imageio
