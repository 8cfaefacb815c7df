// `semloc import mrclam`: one MRCLAM robot as a detection log (conventions in
// log/mrclam_importer.h and docs/formats.md). The log goes to --out, the
// progress and the summary to standard error.
#include <iomanip>
#include <iostream>

#include "cli/commands.h"
#include "cli/validators.h"
#include "common/error.h"
#include "common/output_file.h"
#include "contextmap/checked_map.h"
#include "log/detection_log.h"
#include "log/mrclam_importer.h"
#include "map/map.h"

namespace semloc::cli {

namespace {

struct MrclamArgs {
  log::MrclamOptions options;
  std::string map_path;
  std::string out_path;
};

// Writes all frames to `path` (through OutputFile: a failure never leaves a
// half-written log behind), or to standard output for "-".
void WriteLog(const std::vector<log::Frame>& frames, const std::string& path) {
  if (path == "-") {
    for (const log::Frame& f : frames) log::WriteFrame(std::cout, f);
    std::cout.flush();
    if (!std::cout) ThrowRuntime("cannot write the log to standard output");
    return;
  }
  OutputFile out(path);
  for (const log::Frame& f : frames) log::WriteFrame(out.stream(), f);
  out.Commit();
}

void RunImportMrclam(const MrclamArgs& args) {
  std::cerr << "semloc import mrclam: reading map " << args.map_path << "\n";
  map::Map map = contextmap::LoadCheckedMap(args.map_path);
  std::cerr << "semloc import mrclam: reading robot " << args.options.robot << " from "
            << args.options.dataset_dir << "\n";
  log::MrclamSummary s;
  std::vector<log::Frame> frames = log::ImportMrclam(args.options, map, &s);
  WriteLog(frames, args.out_path);
  std::cerr << "semloc import mrclam: wrote " << s.frames << " frames (" << s.frames_with_truth
            << " with ground truth, " << s.odometry_frames << " odometry-only) to " << args.out_path
            << "\n"
            << "  detections: " << s.detections << " = " << s.landmark_detections << " landmark + "
            << s.robot_detections << " robot + " << s.unknown_barcode_detections
            << " unknown barcode\n";
  if (s.frames > 0) {
    std::cerr << std::fixed << std::setprecision(3) << "  time: " << s.first_t << " .. " << s.last_t
              << " (" << (s.last_t - s.first_t) << " s)\n"
              << std::defaultfloat;
  }
  for (const std::string& w : s.warnings)
    std::cerr << "semloc import mrclam: warning: " << w << "\n";
}

}  // namespace

void RegisterImportCommands(CLI::App& app) {
  CLI::App* import = app.add_subcommand("import", "Convert datasets into detection logs");
  import->require_subcommand(1);

  auto args = std::make_shared<MrclamArgs>();
  CLI::App* mrclam = import->add_subcommand(
      "mrclam",
      "Convert one robot of a UTIAS MRCLAM dataset into a detection log (JSON Lines).\n"
      "Barcodes become landmark classes from --map (MRCLAM subject S = map landmark \"L<S>\"),\n"
      "\"robot\" or \"unknown_barcode_<code>\"; one frame per measurement time; odometry\n"
      "commands integrated into {dx, dy, dtheta}; ground truth interpolated. See\n"
      "docs/formats.md.");
  mrclam
      ->add_option("--dataset", args->options.dataset_dir,
                   "Dataset folder (Barcodes.dat, Landmark_Groundtruth.dat, Robot<N>_*.dat)")
      ->required();
  mrclam->add_option("--robot", args->options.robot, "Robot number N (Robot<N>_*.dat)")->required();
  mrclam->add_option("--map", args->map_path, "Map whose landmarks L<S> give the classes")
      ->required();
  mrclam->add_option("--out", args->out_path, "Output detection log (.jsonl; - for stdout)")
      ->required();
  mrclam->add_option("--start", args->options.start,
                     "Excerpt start, seconds after the robot's first measurement (default 0)");
  mrclam->add_option("--duration", args->options.duration,
                     "Excerpt length in seconds (default: to the end)");
  mrclam
      ->add_option("--max-truth-gap", args->options.max_truth_gap,
                   "Omit truth where ground-truth samples are further apart (s, default 1)")
      ->check(FiniteNonNegative());
  mrclam
      ->add_option("--max-odometry-step", args->options.max_odometry_step,
                   "Add frames without detections every S seconds inside longer gaps between\n"
                   "measurements, so the filter follows curved paths (0: off)")
      ->check(FiniteNonNegative())
      ->capture_default_str();
  mrclam
      ->add_option("--same-frame-window", args->options.same_frame_window,
                   "Rows within S seconds of a frame's first row belong to the same camera\n"
                   "image and frame (0: only equal time stamps)")
      ->check(FiniteNonNegative())
      ->capture_default_str();
  mrclam->callback([args] { RunImportMrclam(*args); });
}

}  // namespace semloc::cli
