// Image sequences: the camera images of one run with what the robot knew
// when it took each (time, odometry, optional ground truth), the input of
// `semloc detect --images` and `semloc localize --images` (docs/vision.md
// "Image lists"). Detecting in a sequence gives the detection log
// (DESIGN.md "Formats") that `semloc filter` and `semloc localize` read.
//
// An image list is either
//  - a folder: every image file in it (.png .jpg .jpeg .bmp .pgm .ppm .tif
//    .tiff), sorted by file name, t = index x period, no odometry; or
//  - a JSON Lines file, one frame a line in the detection-log form with
//    "image" in place of "detections":
//      {"t": 0.2, "image": "frames/0002.png", "odom": {"v": 0.2, "w": 0, "dt": 0.2},
//       "truth": {"x": 1.0, "y": 0.5, "theta": 0}}
//    `t` and `odom` are required as in a log (`"odom": null`: no motion
//    information), `truth` optional, other fields kept verbatim and written
//    to the log; relative image paths are relative to the list's folder.
// Reading validates every line (log::FrameFromJson's rules, t
// non-decreasing, the image file exists) before any image is decoded and
// throws Error(kInput) "list:line: field: ..."; it never returns a part.
#pragma once

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "log/detection_log.h"
#include "vision/detector.h"

namespace semloc::vision {

struct ImageFrame {
  std::string image;  // path of the image file (resolved against the list's folder)
  log::Frame frame;   // t, odom, truth, extra fields; no detections yet
};

// True for the file name extensions OpenCV's codecs read here (see above).
bool IsImageFileName(const std::filesystem::path& path);

// Reads an image list (a folder or a JSON Lines file, see above). `period`
// (seconds, >= 0) spaces the frames of a folder. Throws Error(kInput) when
// the list is missing, holds no image, or a line is bad.
std::vector<ImageFrame> ReadImageList(const std::string& path, double period);

// Frames for images named one by one (the command line's IMAGE...): t =
// index x period, no odometry. Existence is checked when each is read.
std::vector<ImageFrame> ImageFramesFromPaths(const std::vector<std::string>& paths, double period);

// Called after each image with its index, the image and what was found
// (e.g. to write an annotated copy).
using ImageDetectedFn =
    std::function<void(size_t index, const cv::Mat& image, const std::vector<ObjectDetection>&)>;

// Detects in every image in order and returns the detection log's frames:
// each ImageFrame's frame with its detections, numbered d1, d2, ... across
// the sequence, each carrying extra["image"] (the file name). Bad images
// throw Error(kInput) naming the file (nothing is returned then).
std::vector<log::Frame> DetectSequence(const Detector& detector,
                                       const std::vector<ImageFrame>& images,
                                       const ImageDetectedFn& on_image = nullptr);

}  // namespace semloc::vision
