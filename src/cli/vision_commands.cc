// `semloc models train` and `semloc detect`: the vision stage on the command
// line (docs/vision.md). Training reads IMAGE + IMAGE-stem.json sidecars and
// writes one versioned model file per image; detection writes a detection log
// (DESIGN.md "Formats") that `semloc filter` and `semloc localize` read.
#include <filesystem>
#include <fstream>
#include <iostream>
#include <opencv2/imgcodecs.hpp>
#include <set>
#include <sstream>

#include "cli/commands.h"
#include "cli/output.h"
#include "common/error.h"
#include "log/detection_log.h"
#include "vision/detector.h"

namespace semloc::cli {
namespace {

namespace fs = std::filesystem;

bool IsImageFile(const fs::path& p) {
  static const std::set<std::string> kExtensions = {".png", ".jpg", ".jpeg", ".bmp",
                                                    ".pgm", ".ppm", ".tif",  ".tiff"};
  std::string ext = p.extension().string();
  for (auto& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return kExtensions.count(ext) > 0;
}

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
    if (IsImageFile(entry.path())) images.push_back(entry.path());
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
  fs::create_directories(args.out, ec);
  if (ec) ThrowInput(args.out + ": cannot create the model directory: " + ec.message());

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
  std::string out;
  std::string annotate;
  double period = 1.0;
  int min_inliers = 10;
  unsigned seed = 0;
  OutputFormat format = OutputFormat::kTable;
};

void RunDetect(const DetectArgs& args) {
  if (!(args.period >= 0)) ThrowInput("--period must be >= 0 seconds");
  vision::Camera camera = vision::Camera::Load(args.camera);
  vision::DetectorOptions options;
  options.min_inliers = args.min_inliers;
  options.seed = args.seed;
  vision::Detector detector(vision::LoadModelDirectory(args.models), camera, options);
  std::error_code ec;
  if (!args.annotate.empty()) {
    fs::create_directories(args.annotate, ec);
    if (ec) ThrowInput(args.annotate + ": cannot create the directory: " + ec.message());
  }

  // The whole log is built before anything is written: a bad image fails the
  // run without leaving a partial log behind.
  std::ostringstream log_text;
  Table table{{"image", "id", "label", "score", "range_m", "bearing_rad", "height_px", "inliers"},
              {}};
  int next_id = 1;
  for (size_t i = 0; i < args.images.size(); ++i) {
    const std::string& path = args.images[i];
    cv::Mat image = vision::ReadGreyImage(path);
    auto found = detector.DetectObjects(image, path);
    log::Frame frame;
    frame.t = static_cast<double>(i) * args.period;
    for (const auto& d : found) {
      log::Detection det = vision::ToLogDetection(d);
      det.id = "d" + std::to_string(next_id++);
      det.extra["image"] = fs::path(path).filename().string();
      table.rows.push_back({path, det.id, det.label, det.score, det.range, det.bearing, d.height_px,
                            static_cast<int64_t>(d.inliers)});
      frame.detections.push_back(std::move(det));
    }
    log::WriteFrame(log_text, frame);
    if (!args.annotate.empty()) {
      fs::path out = fs::path(args.annotate) / (fs::path(path).stem().string() + ".png");
      if (!cv::imwrite(out.string(), vision::DrawDetections(image, found))) {
        ThrowRuntime(out.string() + ": cannot write the annotated image");
      }
    }
  }
  if (args.out.empty()) {
    std::cout << log_text.str();
    return;
  }
  std::ofstream file(args.out, std::ios::binary);
  if (!file) ThrowInput(args.out + ": cannot write the detection log");
  file << log_text.str();
  file.close();
  if (!file) ThrowRuntime(args.out + ": error writing the detection log");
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
      "Writes a detection log, one frame per image (t = index x --period); to stdout\n"
      "unless --out is given, then a table of the detections is printed.");
  detect->add_option("--models", detect_args->models, "Directory of model files (*.yml)")
      ->required();
  detect
      ->add_option("--camera", detect_args->camera,
                   "Camera file: width, height, fx, fy, cx, cy, optional distortion")
      ->required();
  detect->add_option("images", detect_args->images, "Images, in time order")->required();
  detect->add_option("--out", detect_args->out, "Write the detection log (JSON Lines) here");
  detect->add_option("--annotate", detect_args->annotate,
                     "Write each image with outlines and labels drawn into this directory");
  detect->add_option("--period", detect_args->period, "Seconds between images (default 1)");
  detect
      ->add_option("--min-inliers", detect_args->min_inliers,
                   "RANSAC inliers an object needs (default 10)")
      ->check(CLI::Range(4, 100000));
  detect->add_option("--seed", detect_args->seed, "Seed of the matcher's kd-trees (default 0)");
  AddFormatOption(detect, &detect_args->format);
  detect->callback([detect_args] { RunDetect(*detect_args); });
}

}  // namespace semloc::cli
