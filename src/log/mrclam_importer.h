// MRCLAM importer: one robot of a UTIAS MRCLAM dataset (Leung et al., IJRR
// 2011) as a detection log (detection_log.h). docs/formats.md, "MRCLAM
// import", states every convention; in short:
//
// - Barcodes.dat maps subject -> barcode. Subjects listed in
//   Landmark_Groundtruth.dat are landmarks; the other subjects of
//   Barcodes.dat are robots. A landmark subject S is the map landmark with id
//   "L<S>" ("L6".."L20" in dataset 6) and is labelled with that landmark's
//   class; robots are labelled "robot"; barcodes in no table
//   "unknown_barcode_<code>". Nothing is dropped: the plausibility rules, not
//   the importer, reject robots and false reads.
// - One frame per camera image: a row within same_frame_window seconds of
//   the first row of the current frame joins that frame (MRCLAM logs the
//   detections of one image up to 3 ms apart: 935 such pairs in dataset 6,
//   always of different subjects, while images come every 0.23 s); t is the
//   first row's time on the dataset's own clock (Unix seconds). Split, the
//   frame would tell a localizer with negative information that the
//   landmarks reported 1 ms later were in view and not seen.
// - odom is the robot-frame increment {dx, dy, dtheta} since the previous
//   frame: the exact unicycle integral of the piecewise-constant commands
//   (each holds from its time stamp to the next one; at rest before the first
//   and after the last). The first frame has "odom": null.
// - Between two measurement times more than max_odometry_step apart, frames
//   without detections are added every max_odometry_step seconds (odom and
//   truth as above): MRCLAM robots go up to a minute without a measurement,
//   and a filter fed one net increment for a whole curved path gets the
//   noise of the straight chord (the odometry noise scales with the motion),
//   so it leaves the gap in the wrong place. 0 turns this off. Only the part
//   of a gap inside the odometry commands' span is filled (the robot is at
//   rest outside it), and a gap of more than kMaxFilledGapS there is an error.
// - truth is the 100 Hz ground truth interpolated linearly at t (heading on
//   the circle); absent when t is outside the ground truth or its bracketing
//   samples are more than max_truth_gap apart.
// - Detection ids "r<robot>_<k>", k the 1-based record number in
//   Measurement.dat (so an excerpt keeps the ids of the full log); score 1.0
//   (MRCLAM has no recognition score); extra fields "barcode", and "subject"
//   and "landmark" (the map id) when known.
//
// Malformed input throws Error(kInput) with "file:line: ...".
#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "common/geometry.h"
#include "log/detection_log.h"
#include "map/map.h"

namespace semloc::log {

// One data row of a MRCLAM .dat file.
struct MrclamRow {
  int line = 0;
  std::vector<double> values;
};

// Reads the whitespace-separated numeric rows of a .dat file ('#' lines and
// blank lines skipped); every row must have `columns` finite numbers, and
// column 0 must be non-decreasing when `time_ordered`. `column_names` (one a
// column) name the columns in errors.
std::vector<MrclamRow> ReadMrclamTable(const std::string& path,
                                       const std::vector<std::string>& column_names,
                                       bool time_ordered);

// Integrates piecewise-constant (v, w) commands; see the header comment.
class OdometryIntegrator {
 public:
  struct Command {
    double t = 0, v = 0, w = 0;
  };
  // `commands` sorted by time (equal times allowed: the earlier one lasts 0 s).
  explicit OdometryIntegrator(std::vector<Command> commands);
  // The robot-frame motion from time a to time b >= a.
  Pose2 Between(double a, double b) const;

 private:
  std::vector<Command> commands_;
};

// Linear interpolation of time-stamped poses; see the header comment.
class TruthInterpolator {
 public:
  struct Sample {
    double t = 0;
    Pose2 pose;
  };
  TruthInterpolator(std::vector<Sample> samples, double max_gap);
  std::optional<Pose2> At(double t) const;

 private:
  std::vector<Sample> samples_;
  double max_gap_;
};

struct MrclamOptions {
  std::string dataset_dir;
  int robot = 1;
  // Excerpt [first measurement + start, ... + start + duration), seconds.
  double start = 0;
  std::optional<double> duration;
  double max_truth_gap = 1.0;       // seconds
  double max_odometry_step = 0.25;  // seconds; 0: frames only at measurements
  double same_frame_window = 0.01;  // seconds; 0: only equal time stamps share a frame
};

struct MrclamSummary {
  int frames = 0;
  int odometry_frames = 0;  // frames without detections (max_odometry_step)
  int detections = 0;
  int landmark_detections = 0;
  int robot_detections = 0;
  int unknown_barcode_detections = 0;
  int frames_with_truth = 0;
  double first_t = 0, last_t = 0;  // of the frames written (0 when none)
  // Problems that do not stop the import, one line each: map landmarks that
  // lie more than kLandmarkMismatchM from where the dataset's
  // Landmark_Groundtruth.dat puts them, or that it does not list (a map of
  // another MRCLAM run); non-landmark subjects of Barcodes.dat that have no
  // Robot<S>_Measurement.dat (labelled robot, perhaps a landmark left out of
  // the landmark table); an odometry or measurement file without data rows.
  std::vector<std::string> warnings;
};

// How far (metres) a map landmark "L<S>" may lie from the dataset's subject S
// before the import warns. The dataset's own landmark standard deviations
// are below a millimetre, and a map made from the dataset by
// tools/maps/make_maps.py copies them exactly.
inline constexpr double kLandmarkMismatchM = 0.1;
// The longest gap between two measurements (while odometry commands are
// known) that max_odometry_step filling fills; a longer one is an input error
// (a mistyped time would otherwise ask for millions of frames). A day.
inline constexpr double kMaxFilledGapS = 86400;

// Label of each landmark subject: the class of map landmark "L<subject>".
// Throws Error(kInput) naming the map when one is missing.
std::map<int, std::string> MrclamLandmarkClasses(const map::Map& map,
                                                 const std::vector<int>& landmark_subjects);

// Reads the dataset files of options.robot and builds the frames. `map`
// supplies the landmark classes.
std::vector<Frame> ImportMrclam(const MrclamOptions& options, const map::Map& map,
                                MrclamSummary* summary);

}  // namespace semloc::log
