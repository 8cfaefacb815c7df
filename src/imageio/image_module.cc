// semloc_imageio.so: the image codec module (module_abi.h). The only semloc
// code linked with libopencv_imgcodecs; loaded by image_io.cc on the first
// image read or write. Every entry point turns any exception into a status and
// a message, so none crosses the dlopen() boundary.
#include <cstdlib>
#include <new>
#include <opencv2/imgcodecs.hpp>

#include "imageio/module_abi.h"

namespace {

// The formats cv::imread reads in this OpenCV build (Debian 12's 4.6).
constexpr const char* kFormats =
    "PNG, JPEG, BMP, PBM/PGM/PPM/PFM, TIFF, WebP, JPEG 2000, OpenEXR, Radiance HDR, Sun raster";

int Fail(std::string* error, int status, std::string message) {
  *error = std::move(message);
  return status;
}

// What one entry point says when an exception escapes its body.
struct FailureWords {
  int codec_status;    // status of a cv::Exception (the codec refused the data)
  const char* codec;   // prefix of the codec's message
  const char* memory;  // out of memory
  const char* other;   // prefix of any other exception's message
};

// Runs `body` (returning a status) and turns every exception into a status
// and a message: nothing may cross the dlopen() boundary.
template <typename Body>
int Guarded(std::string* error, const FailureWords& words, Body&& body) {
  try {
    return body();
  } catch (const cv::Exception& e) {
    return Fail(error, words.codec_status, words.codec + e.err);
  } catch (const std::bad_alloc&) {
    return Fail(error, SEMLOC_IMAGEIO_RUNTIME, words.memory);
  } catch (const std::exception& e) {
    return Fail(error, SEMLOC_IMAGEIO_RUNTIME, words.other + std::string(e.what()));
  } catch (...) {
    return Fail(error, SEMLOC_IMAGEIO_RUNTIME, words.other + std::string("unknown failure"));
  }
}

}  // namespace

extern "C" {

__attribute__((visibility("default"))) int semloc_imageio_abi(void) { return SEMLOC_IMAGEIO_ABI; }

__attribute__((visibility("default"))) const char* semloc_imageio_opencv_version(void) {
  return CV_VERSION;
}

__attribute__((visibility("default"))) int semloc_imageio_read(const char* path, int mode,
                                                               cv::Mat* out, std::string* error) {
  static constexpr FailureWords kWords{
      SEMLOC_IMAGEIO_INPUT, "cannot decode the image: ", "out of memory while decoding the image",
      "cannot read the image: "};
  return Guarded(error, kWords, [&] {
    int flags = 0;
    switch (mode) {
      case 0:
        flags = cv::IMREAD_GRAYSCALE;
        break;
      case 1:
        flags = cv::IMREAD_COLOR;
        break;
      case 2:
        flags = cv::IMREAD_UNCHANGED;
        break;
      default:
        return Fail(error, SEMLOC_IMAGEIO_RUNTIME,
                    "unknown image read mode " + std::to_string(mode) + " (a bug)");
    }
    cv::Mat image;
    try {
      image = cv::imread(path, flags);
    } catch (const cv::Exception& e) {
      // validateInputImageSize's check on the header (image_io.h, "Size").
      if (e.err.find("MAX_IMAGE_PIXELS") == std::string::npos) throw;
      const char* limit = std::getenv("OPENCV_IO_MAX_IMAGE_PIXELS");
      return Fail(error, SEMLOC_IMAGEIO_INPUT,
                  std::string("the image has more pixels than the ") + (limit ? limit : "?") +
                      " semloc decodes (set OPENCV_IO_MAX_IMAGE_PIXELS to allow more)");
    }
    if (image.empty()) {
      // haveImageReader looks at the file's signature only: it tells "not an
      // image" apart from "an image, but damaged".
      if (!cv::haveImageReader(path)) {
        return Fail(error, SEMLOC_IMAGEIO_INPUT,
                    std::string("not an image in a format semloc reads (") + kFormats + ")");
      }
      return Fail(error, SEMLOC_IMAGEIO_INPUT,
                  "cannot decode the image (the file is corrupt or truncated)");
    }
    *out = std::move(image);
    return SEMLOC_IMAGEIO_OK;
  });
}

__attribute__((visibility("default"))) int semloc_imageio_write(const char* path,
                                                                const cv::Mat* image,
                                                                int jpeg_quality,
                                                                std::string* error) {
  static constexpr FailureWords kWords{
      SEMLOC_IMAGEIO_RUNTIME, "cannot write the image: ", "out of memory while encoding the image",
      "cannot write the image: "};
  return Guarded(error, kWords, [&] {
    if (!cv::haveImageWriter(path)) {
      return Fail(error, SEMLOC_IMAGEIO_INPUT,
                  "the file name's extension names no image format semloc writes (use .png, "
                  ".jpg, .bmp, .tif, .webp, .ppm, ...)");
    }
    std::vector<int> params;
    if (jpeg_quality >= 0) params = {cv::IMWRITE_JPEG_QUALITY, jpeg_quality};
    if (!cv::imwrite(path, *image, params)) {
      return Fail(error, SEMLOC_IMAGEIO_RUNTIME,
                  "cannot write the image (does its folder exist, and may it be written?)");
    }
    return SEMLOC_IMAGEIO_OK;
  });
}

}  // extern "C"
