// The C entry points of the image codec module (semloc_imageio.so), shared by
// the module (image_module.cc) and its loader (image_io.cc).
//
// extern "C" so that dlsym() finds them by these plain names. Both sides are
// built by the same build with the same compiler and the same OpenCV, and
// they check it: the loader refuses a module whose ABI number or OpenCV
// version differs from its own, so passing cv::Mat and std::string by pointer
// is safe. No exception crosses the boundary: every entry point catches
// everything and returns a status with a message instead.
#pragma once

#include <opencv2/core.hpp>
#include <string>

// Bumped whenever a signature or a meaning below changes.
#define SEMLOC_IMAGEIO_ABI 1

// Status of a call: 0, or the semloc::Error::Kind to throw with the message.
#define SEMLOC_IMAGEIO_OK 0
#define SEMLOC_IMAGEIO_RUNTIME 1  // the tool failed (I/O, out of memory, a bug)
#define SEMLOC_IMAGEIO_INPUT 2    // the user's file or path is at fault

extern "C" {

// SEMLOC_IMAGEIO_ABI of the module.
int semloc_imageio_abi(void);

// CV_VERSION the module was compiled against.
const char* semloc_imageio_opencv_version(void);

// Decodes the image file `path` into *out. `mode`: 0 grey (8-bit, 1 channel),
// 1 colour (8-bit BGR), 2 unchanged (depth, channels and alpha as stored).
// On failure *error is a sentence without the path (the loader adds it).
int semloc_imageio_read(const char* path, int mode, cv::Mat* out, std::string* error);

// Encodes `image` to `path` in the format of the path's extension.
// `jpeg_quality`: 0-100, or -1 for the codec's default.
int semloc_imageio_write(const char* path, const cv::Mat* image, int jpeg_quality,
                         std::string* error);

}  // extern "C"
