// Image files: the one way semloc reads and writes them (docs/vision.md,
// "Image files and the codec module").
//
// OpenCV's codec library, libopencv_imgcodecs, brings ~115 more shared
// libraries (GDAL, GDCM, poppler, HDF5, ...) whose loading and static
// initialisers cost 0.1-0.18 s at every process start, whether or not the
// process touches an image. So neither the `semloc` binary nor any semloc
// library links it: the codecs live in a small module, semloc_imageio.so
// (image_module.cc, entry points in module_abi.h), that this library loads
// with dlopen() on the first ReadImage/WriteImage. Every format cv::imread and
// cv::imwrite handle is kept (PNG, JPEG, BMP, PBM/PGM/PPM/PFM, TIFF, WebP,
// JPEG 2000, OpenEXR, Radiance HDR, Sun raster).
//
// Where the module is looked for (ModuleSearchPath), in this order:
//   1. $SEMLOC_IMAGEIO_MODULE, when set and not empty: that file and no other;
//   2. next to the running executable: <exe dir>/semloc_imageio.so;
//   3. <exe dir>/../lib/semloc_imageio.so (the build tree puts it there, for
//      build/<preset>/bin/semloc);
//   4. <exe dir>/../lib/semloc/semloc_imageio.so (where `cmake --install`
//      puts it, for <prefix>/bin/semloc);
//   5. the path where this build wrote it (fixed at compile time), so that
//      test executables elsewhere in the build tree find it.
// The first candidate that exists is opened; when none exists, or it cannot be
// opened, or it is not a module of this build (ABI number or OpenCV version
// differs), ReadImage/WriteImage throw Error(kRuntime) naming every path
// looked at and the reason. Never a crash.
//
// Global state: the process's module is found and opened once, under
// std::call_once (so concurrent first calls are safe), and is immutable
// afterwards: the function table, or the error message when the module could
// not be opened (the search is not repeated, so every call reports the same).
// That is the only global; it holds no mutable state, only how to reach the
// codecs. A module is never dlclose()d: unloading OpenCV's codec libraries and
// their dependencies is not safe while their static objects are alive.
//
// Errors of ReadImage/WriteImage start with the image's path: Error(kInput)
// for a missing, empty, unreadable or undecodable file, for an image of more
// than kMaxImagePixels pixels and for a path whose extension names no format;
// Error(kRuntime) when a file cannot be written.
//
// Size: OpenCV decodes any image of up to 2^30 pixels (a 30000 x 30000 PNG
// is 2.7 GB of 8-bit BGR). Before opening the module, semloc sets
// OPENCV_IO_MAX_IMAGE_PIXELS (which the codec library reads when it loads) to
// kMaxImagePixels unless the environment sets it already, so such an image is
// refused from its header, before any decoding.
#pragma once

#include <cstddef>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

namespace semloc::imageio {

// The most pixels an image may have (128 Mi: 12 000 x 11 000; a camera frame
// of 24 megapixels is a fifth of it); see "Size" above.
inline constexpr size_t kMaxImagePixels = size_t{1} << 27;

enum class ReadMode {
  kGrey,       // 8-bit, one channel (colour images are converted)
  kColour,     // 8-bit, three channels BGR (grey images are expanded)
  kUnchanged,  // as stored: depth, channels, alpha
};

struct WriteOptions {
  std::optional<int> jpeg_quality;  // 0-100; unset: OpenCV's default (95)
};

// Decodes the image file at `path`.
cv::Mat ReadImage(const std::string& path, ReadMode mode);

// Encodes `image` (8-bit, or what the format takes) into `path`, in the format
// its extension names (.png, .jpg, ...), replacing the file.
void WriteImage(const std::string& path, const cv::Mat& image, const WriteOptions& options = {});

// The candidate module paths for this process, in search order (see above).
std::vector<std::string> ModuleSearchPath();

// The entry points of one opened module. A plain value: copies share the
// (never closed) library.
class ImageModule {
 public:
  // Opens the first file of `candidates` that exists. Throws Error(kRuntime)
  // listing the candidates when none exists, and naming the file with the
  // reason when it is not a loadable module of this build.
  static ImageModule Open(const std::vector<std::string>& candidates);

  // As ReadImage/WriteImage, without the file checks done before loading.
  cv::Mat Read(const std::string& path, ReadMode mode) const;
  void Write(const std::string& path, const cv::Mat& image, const WriteOptions& options) const;

  const std::string& path() const { return path_; }  // the file opened

 private:
  using ReadFn = int (*)(const char*, int, cv::Mat*, std::string*);
  using WriteFn = int (*)(const char*, const cv::Mat*, int, std::string*);
  ImageModule() = default;

  std::string path_;
  ReadFn read_ = nullptr;
  WriteFn write_ = nullptr;
};

}  // namespace semloc::imageio
