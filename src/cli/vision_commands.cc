// `semloc models train` and `semloc detect`: the vision stage on the command
// line (docs/vision.md). Training reads IMAGE + IMAGE-stem.json sidecars and
// writes one versioned model file per image; detection writes a detection log
// (DESIGN.md "Formats") that `semloc filter` and `semloc localize` read.
#include <filesystem>
#include <iostream>
#include <set>
#include <sstream>

#include "cli/commands.h"
#include "cli/output.h"
#include "cli/validators.h"
#include "common/error.h"
#include "common/output_file.h"
#include "common/text.h"
#include "imageio/image_io.h"
#include "log/detection_log.h"
#include "vision/detector.h"
#include "vision/image_sequence.h"

namespace semloc::cli {
namespace {

namespace fs = std::filesystem;

struct TrainArgs {
  std::string images;
  std::string out;
  int max_features = 1000;
  OutputFormat format = OutputFormat::kTable;
};

void RunTrain(const TrainArgs& args) {
  std::error_code ec;
  if (!fs::is_directory(args.images, ec)) ThrowInput(args.images + ": no such image directory");
  // Sidecars first: an image named as another's mask is not a training image.
  std::vector<fs::path> images;
  std::set<fs::path> masks;
  for (const auto& entry : fs::directory_iterator(args.images, ec)) {
    if (!entry.is_regular_file()) continue;
    if (vision::IsImageFileName(entry.path())) images.push_back(entry.path());
  }
  std::sort(images.begin(), images.end());
  std::vector<std::pair<fs::path, vision::TrainingSpec>> jobs;
  for (const auto& image : images) {
    fs::path sidecar = image;
    sidecar.replace_extension(".json");
    if (!fs::exists(sidecar, ec)) continue;
    vision::TrainingSpec spec = vision::LoadTrainingSpec(sidecar.string());
    if (!spec.mask_path.empty()) masks.insert(fs::weakly_canonical(spec.mask_path, ec));
    jobs.emplace_back(image, spec);
  }
  for (const auto& image : images) {
    fs::path sidecar = image;
    sidecar.replace_extension(".json");
    if (!fs::exists(sidecar, ec) && !masks.count(fs::weakly_canonical(image, ec))) {
      ThrowInput(image.string() + ": no sidecar " + sidecar.filename().string() +
                 " giving the object's label and reference_distance_m");
    }
  }
  if (jobs.empty()) ThrowInput(args.images + ": no training images with sidecar JSON files");
  CreateFolder(args.out, "model directory");

  Table table{{"model", "label", "features", "reference_distance_m", "reference_height_px"}, {}};
  vision::TrainingOptions options;
  options.max_features = args.max_features;
  for (const auto& [image, spec] : jobs) {
    cv::Mat grey = vision::ReadGreyImage(image.string());
    cv::Mat mask;
    if (!spec.mask_path.empty()) mask = vision::ReadGreyImage(spec.mask_path);
    vision::ObjectModel model = vision::TrainObjectModel(grey, spec, image.string(), options, mask);
    fs::path out = fs::path(args.out) / (image.stem().string() + ".yml");
    model.Save(out.string());
    table.rows.push_back({out.string(), model.label, static_cast<int64_t>(model.keypoints.size()),
                          model.reference_distance_m, model.reference_height_px});
  }
  PrintTable(table, args.format, std::cout);
}

struct DetectArgs {
  std::string models;
  std::string camera;
  std::vector<std::string> images;
  std::string image_list;
  std::string out;
  std::string annotate;
  double period = 1.0;
  int min_inliers = 10;
  unsigned seed = 0;
  OutputFormat format = OutputFormat::kTable;
};

void RunDetect(const DetectArgs& args) {
  if (args.images.empty() == args.image_list.empty()) {
    ThrowInput("detect: give the images either as arguments or as --images LIST (not both)");
  }
  // The list is read and checked before the (slow) models are loaded.
  std::vector<vision::ImageFrame> images =
      args.image_list.empty() ? vision::ImageFramesFromPaths(args.images, args.period)
                              : vision::ReadImageList(args.image_list, args.period);
  vision::DetectorOptions options;
  options.min_inliers = args.min_inliers;
  options.seed = args.seed;
  vision::Detector detector(vision::LoadModelDirectory(args.models),
                            vision::Camera::Load(args.camera), options);
  if (!args.annotate.empty()) CreateFolder(args.annotate, "directory");
  Table table{{"image", "id", "label", "score", "range_m", "bearing_rad", "height_px", "inliers"},
              {}};
  // The whole log is built before anything is written: a bad image fails the
  // run without leaving a partial log behind.
  std::vector<log::Frame> frames = vision::DetectSequence(
      detector, images,
      [&](size_t i, const cv::Mat& image, const std::vector<vision::ObjectDetection>& found) {
        if (args.annotate.empty()) return;
        fs::path out =
            fs::path(args.annotate) / (fs::path(images[i].image).stem().string() + ".png");
        imageio::WriteImage(out.string(), vision::DrawDetections(image, found));
      });
  std::ostringstream log_text;
  for (size_t i = 0; i < frames.size(); ++i) {
    for (const auto& d : frames[i].detections) {
      table.rows.push_back({images[i].image, d.id, d.label, d.score, d.range, d.bearing,
                            d.height_px.value_or(0), d.extra.value("inliers", int64_t{0})});
    }
    log::WriteFrame(log_text, frames[i]);
  }
  if (args.out.empty()) {
    std::cout << log_text.str();
    return;
  }
  WriteOutputFile(args.out, log_text.str());
  PrintTable(table, args.format, std::cout);
}

}  // namespace

void RegisterVisionCommands(CLI::App& app) {
  auto* models = app.add_subcommand("models", "Object models for the camera detector");
  models->require_subcommand(1);
  auto train_args = std::make_shared<TrainArgs>();
  auto* train = models->add_subcommand(
      "train",
      "Train one object model per image of DIR. Each image holds one object and has a sidecar\n"
      "JSON of the same name (box.png -> box.json): {\"label\": \"box\",\n"
      "\"reference_distance_m\": 0.5, \"bbox\": [x, y, w, h] (optional), \"mask\": \"m.png\"\n"
      "(optional)}. Writes MODEL_DIR/<image name>.yml (SIFT features, reference distance\n"
      "and pixel height, outline; format version 1).");
  train->add_option("--images", train_args->images, "Directory of training images + sidecars")
      ->required();
  train->add_option("--out", train_args->out, "Directory to write the model files to")->required();
  train
      ->add_option("--max-features", train_args->max_features,
                   "Strongest SIFT features kept per model")
      ->check(CLI::Range(8, 100000));
  AddFormatOption(train, &train_args->format);
  train->callback([train_args] { RunTrain(*train_args); });

  auto detect_args = std::make_shared<DetectArgs>();
  auto* detect = app.add_subcommand(
      "detect",
      "Recognise trained objects in images (SIFT, ratio test, RANSAC homography) and\n"
      "measure them: range = reference distance x reference height / pixel height,\n"
      "bearing = -atan((u - cx) / fx) in the robot frame (left positive), score p(o|z).\n"
      "Writes a detection log, one frame per image, to stdout unless --out is given (then\n"
      "a table of the detections is printed). Images come as arguments (t = index x\n"
      "--period, no odometry) or as --images LIST: a folder (sorted by name) or a JSON Lines\n"
      "file {\"t\", \"image\", \"odom\", \"truth\"} a line, whose odometry and truth go into\n"
      "the log (docs/vision.md \"Image lists\").");
  detect->add_option("--models", detect_args->models, "Directory of model files (*.yml)")
      ->required();
  detect
      ->add_option("--camera", detect_args->camera,
                   "Camera file: width, height, fx, fy, cx, cy, optional distortion")
      ->required();
  detect->add_option("images", detect_args->images, "Images, in time order");
  detect->add_option("--images", detect_args->image_list,
                     "Image list: a folder of images, or a JSON Lines file with t, image, odom "
                     "and optional truth per line");
  detect->add_option("--out,--log-out", detect_args->out,
                     "Write the detection log (JSON Lines) here");
  detect->add_option("--annotate", detect_args->annotate,
                     "Write each image with outlines and labels drawn into this directory");
  detect
      ->add_option("--period", detect_args->period,
                   "Seconds between images given as arguments or as a folder (default 1)")
      ->check(FinitePositive());
  detect
      ->add_option("--min-inliers", detect_args->min_inliers,
                   "RANSAC inliers an object needs (default 10)")
      ->check(CLI::Range(4, 100000));
  detect->add_option("--seed", detect_args->seed, "Seed of the matcher's kd-trees (default 0)")
      ->check(AtLeastZero());
  AddFormatOption(detect, &detect_args->format);
  detect->callback([detect_args] { RunDetect(*detect_args); });
}

}  // namespace semloc::cli
