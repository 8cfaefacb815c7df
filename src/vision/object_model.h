// ObjectModel: what the detector knows about one trained object (paper
// II.B: "features for object recognition, the distance from a camera to the
// corresponding object, and the height of the object in pixels").
//
// A model file is an OpenCV FileStorage YAML file (schema/object_model.schema.json
// describes its fields; descriptors are stored base64-encoded):
//   format: "semloc-object-model", version: 1, label, reference_distance_m,
//   reference_height_px, image_width, image_height, outline (4 corners, pixels of
//   the training image, clockwise from top-left), keypoints (n x 2 float: x, y),
//   descriptors (n x 128, CV_8U SIFT).
// Load validates every field; a file whose version is newer than
// kObjectModelVersion is refused with a message saying so. Errors are
// Error(kInput) starting "file: ".
#pragma once

#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

namespace semloc::vision {

inline constexpr int kObjectModelVersion = 1;
inline constexpr const char* kObjectModelFormat = "semloc-object-model";

struct ObjectModel {
  std::string label;                   // class or landmark label, e.g. "doorplate_a"
  double reference_distance_m = 0;     // camera-object distance of the training image
  double reference_height_px = 0;      // object height in the training image (outline)
  cv::Size image_size;                 // training image size
  std::vector<cv::Point2f> outline;    // TL, TR, BR, BL in training-image pixels
  std::vector<cv::Point2f> keypoints;  // positions of the features
  cv::Mat descriptors;                 // keypoints.size() x 128, CV_8U

  void Save(const std::string& path) const;
  static ObjectModel Load(const std::string& path);
};

// The training instructions of one image: its sidecar JSON
//   {"label": "box", "reference_distance_m": 0.5,
//    "bbox": [x, y, w, h]          // optional: the object's box in the image
//    "mask": "box_mask.png"}       // optional: non-zero pixels are the object
// (relative mask paths are relative to the sidecar).
struct TrainingSpec {
  std::string label;
  double reference_distance_m = 0;
  std::optional<cv::Rect> bbox;
  std::string mask_path;  // "" when there is none
};

// Reads and validates a sidecar (Error(kInput) "file:line:col: ..." / "file: ...").
TrainingSpec LoadTrainingSpec(const std::string& path);

struct TrainingOptions {
  int max_features = 1000;  // strongest SIFT keypoints kept per model
};

// Trains a model from a grey or colour image of one object; `mask` (optional,
// CV_8U, same size) restricts features to the object. The outline is the bbox,
// else the mask's bounding box, else the whole image; the reference height is
// the outline's height. Throws Error(kInput) naming `what` when the image is
// empty, the bbox leaves the image, or too few features (< 8) are found.
ObjectModel TrainObjectModel(const cv::Mat& image, const TrainingSpec& spec,
                             const std::string& what, const TrainingOptions& options = {},
                             const cv::Mat& mask = cv::Mat());

// Reads an image as 8-bit grey; throws Error(kInput) naming the path when the
// file is missing, empty or not a decodable image.
cv::Mat ReadGreyImage(const std::string& path);

}  // namespace semloc::vision
