#include "log/mrclam_importer.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>

#include "common/error.h"

namespace semloc::log {
namespace {

namespace fs = std::filesystem;

std::string TinyDataset() { return std::string(SEMLOC_SOURCE_DIR) + "/data/logs/mrclam_tiny"; }

map::Map TinyMap() {
  map::Map m;
  m.name = "tiny";
  m.landmarks.push_back({"L6", "tube_red", 1.0, 2.0, 0.3, 0, 0.1, 0.4});
  m.landmarks.push_back({"L7", "tube_blue", -1.5, 0.5, 0.3, 0, 0.1, 0.4});
  return m;
}

// Frames at measurements only (the odometry-only frames have their own test).
MrclamOptions TinyOptions() {
  MrclamOptions o;
  o.dataset_dir = TinyDataset();
  o.robot = 1;
  o.max_odometry_step = 0;
  return o;
}

// A copy of the tiny dataset in a fresh folder, with `file` replaced by
// `text` (nothing replaced when file is empty).
std::string TinyCopyWith(const std::string& name, const std::string& file,
                         const std::string& text) {
  fs::path dir =
      fs::temp_directory_path() / ("semloc_mrclam_test_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  for (const auto& e : fs::directory_iterator(TinyDataset())) {
    fs::copy_file(e.path(), dir / e.path().filename());
  }
  if (!file.empty()) std::ofstream(dir / file, std::ios::trunc) << text;
  return dir.string();
}

// The kInput message of importing the tiny dataset with `file` replaced.
std::string ImportError(const std::string& name, const std::string& file, const std::string& text,
                        int robot = 1) {
  MrclamOptions o = TinyOptions();
  o.dataset_dir = TinyCopyWith(name, file, text);
  o.robot = robot;
  try {
    ImportMrclam(o, TinyMap(), nullptr);
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), Error::Kind::kInput);
    return e.what();
  }
  return "";
}

TEST(MrclamImporter, GroupsSharedTimestampsIntoFrames) {
  MrclamSummary s;
  std::vector<Frame> frames = ImportMrclam(TinyOptions(), TinyMap(), &s);
  ASSERT_EQ(frames.size(), 3u);
  EXPECT_EQ(frames[0].t, 10.0);
  EXPECT_EQ(frames[1].t, 10.5);
  EXPECT_EQ(frames[2].t, 11.25);
  ASSERT_EQ(frames[0].detections.size(), 2u);  // the two rows at 10.000
  EXPECT_EQ(frames[1].detections.size(), 1u);
  EXPECT_EQ(frames[2].detections.size(), 1u);
  EXPECT_EQ(s.frames, 3);
  EXPECT_EQ(s.detections, 4);
  EXPECT_EQ(s.landmark_detections, 2);
  EXPECT_EQ(s.robot_detections, 1);
  EXPECT_EQ(s.unknown_barcode_detections, 1);
  EXPECT_EQ(s.frames_with_truth, 2);
  EXPECT_EQ(s.first_t, 10.0);
  EXPECT_EQ(s.last_t, 11.25);
}

TEST(MrclamImporter, FillsLongGapsWithOdometryOnlyFrames) {
  MrclamOptions o = TinyOptions();
  o.max_odometry_step = 0.25;
  MrclamSummary s;
  std::vector<Frame> frames = ImportMrclam(o, TinyMap(), &s);
  // 10.0 | 10.25 | 10.5 | 10.75 11.0 | 11.25: one frame inside the first gap
  // (0.5 s), two inside the second (0.75 s).
  std::vector<double> times;
  for (const Frame& f : frames) times.push_back(f.t);
  EXPECT_EQ(times, (std::vector<double>{10.0, 10.25, 10.5, 10.75, 11.0, 11.25}));
  EXPECT_EQ(s.odometry_frames, 3);
  EXPECT_EQ(s.detections, 4);
  EXPECT_TRUE(frames[1].detections.empty());
  EXPECT_EQ(frames[2].detections.size(), 1u);
  // The steps chain to the same motion as the single increment: compose the
  // robot-frame increments 10.5 -> 10.75 -> 11.0 -> 11.25.
  double x = 0, y = 0, th = 0;
  for (int i = 3; i <= 5; ++i) {
    ASSERT_EQ(frames[i].odom.kind, Odometry::Kind::kIncrement);
    x += frames[i].odom.dx * std::cos(th) - frames[i].odom.dy * std::sin(th);
    y += frames[i].odom.dx * std::sin(th) + frames[i].odom.dy * std::cos(th);
    th += frames[i].odom.dtheta;
  }
  EXPECT_NEAR(x, 0.158208082664, 1e-11);
  EXPECT_NEAR(y, 0.017865404350, 1e-11);
  EXPECT_NEAR(th, 0.425, 1e-12);
  // Negative steps are refused.
  o.max_odometry_step = -1;
  EXPECT_THROW(ImportMrclam(o, TinyMap(), nullptr), Error);
}

TEST(MrclamImporter, RowsOfOneImageAFewMillisecondsApartShareAFrame) {
  // MRCLAM logs one image's detections up to 3 ms apart (dataset 6: 935
  // pairs, always of different subjects): tube 7 at 10.002 belongs to the
  // image of 10.000; 10.020 is past the window and starts a frame.
  MrclamOptions o = TinyOptions();
  o.dataset_dir = TinyCopyWith("window", "Robot1_Measurement.dat",
                               "# h\n# h\n# h\n# h\n"
                               "10.000 63 2.0 0.1\n"
                               "10.002 81 3.0 0.2\n"
                               "10.020 14 1.0 0.0\n");
  MrclamSummary s;
  std::vector<Frame> frames = ImportMrclam(o, TinyMap(), &s);
  ASSERT_EQ(frames.size(), 2u);
  EXPECT_EQ(frames[0].t, 10.0);
  ASSERT_EQ(frames[0].detections.size(), 2u);
  EXPECT_EQ(frames[0].detections[1].label, "tube_blue");
  EXPECT_EQ(frames[1].t, 10.02);
  EXPECT_EQ(s.detections, 3);
  // Window 0: only equal stamps are grouped, as before.
  o.same_frame_window = 0;
  EXPECT_EQ(ImportMrclam(o, TinyMap(), nullptr).size(), 3u);
  o.same_frame_window = -0.1;
  EXPECT_THROW(ImportMrclam(o, TinyMap(), nullptr), Error);
}

TEST(MrclamImporter, LabelsLandmarksRobotsAndUnknownBarcodes) {
  std::vector<Frame> frames = ImportMrclam(TinyOptions(), TinyMap(), nullptr);
  const Detection& landmark = frames[0].detections[0];
  EXPECT_EQ(landmark.id, "r1_1");
  EXPECT_EQ(landmark.label, "tube_red");  // barcode 63 -> subject 6 -> L6's class
  EXPECT_EQ(landmark.score, 1.0);
  EXPECT_EQ(landmark.range, 2.0);
  EXPECT_EQ(landmark.bearing, 0.1);
  EXPECT_EQ(landmark.extra["barcode"], 63);
  EXPECT_EQ(landmark.extra["subject"], 6);
  EXPECT_EQ(landmark.extra["landmark"], "L6");

  const Detection& robot = frames[0].detections[1];
  EXPECT_EQ(robot.id, "r1_2");
  EXPECT_EQ(robot.label, "robot");  // barcode 14 -> subject 2, not a landmark
  EXPECT_EQ(robot.extra["subject"], 2);
  EXPECT_FALSE(robot.extra.contains("landmark"));

  const Detection& unknown = frames[1].detections[0];
  EXPECT_EQ(unknown.id, "r1_3");
  EXPECT_EQ(unknown.label, "unknown_barcode_99");
  EXPECT_EQ(unknown.extra["barcode"], 99);
  EXPECT_FALSE(unknown.extra.contains("subject"));

  EXPECT_EQ(frames[2].detections[0].label, "tube_blue");
  EXPECT_EQ(frames[2].detections[0].id, "r1_4");
}

TEST(MrclamImporter, IntegratesOdometryIncludingPartialIntervals) {
  std::vector<Frame> frames = ImportMrclam(TinyOptions(), TinyMap(), nullptr);
  // First frame: no previous frame, no motion information.
  EXPECT_EQ(frames[0].odom.kind, Odometry::Kind::kNone);
  // 10.0 -> 10.5: at rest until 10.2 (the 9.0 command), then v = 0.2 for the
  // first 0.3 s of the 10.2 command's 0.5 s: dx = 0.06.
  ASSERT_EQ(frames[1].odom.kind, Odometry::Kind::kIncrement);
  EXPECT_NEAR(frames[1].odom.dx, 0.06, 1e-12);
  EXPECT_NEAR(frames[1].odom.dy, 0.0, 1e-12);
  EXPECT_NEAR(frames[1].odom.dtheta, 0.0, 1e-12);
  // 10.5 -> 11.25: the remaining 0.2 s of v = 0.2 (0.04 straight), then an
  // arc v = 0.4, w = 1 for 0.3 s (radius 0.4: 0.4 sin 0.3 ahead,
  // 0.4 (1 - cos 0.3) left), then a turn on the spot w = 0.5 for the first
  // 0.25 s of the 11.0 command.
  ASSERT_EQ(frames[2].odom.kind, Odometry::Kind::kIncrement);
  EXPECT_NEAR(frames[2].odom.dx, 0.04 + 0.4 * std::sin(0.3), 1e-12);
  EXPECT_NEAR(frames[2].odom.dy, 0.4 * (1 - std::cos(0.3)), 1e-12);
  EXPECT_NEAR(frames[2].odom.dtheta, 0.3 + 0.125, 1e-12);
  EXPECT_NEAR(frames[2].odom.dx, 0.158208082664, 1e-11);  // by hand
  EXPECT_NEAR(frames[2].odom.dy, 0.017865404350, 1e-11);
}

TEST(MrclamImporter, InterpolatesTruthOnTheCircleAndRespectsTheGap) {
  std::vector<Frame> frames = ImportMrclam(TinyOptions(), TinyMap(), nullptr);
  // 10.0 is halfway between (0, 0, 3.1) at 9.99 and (0.2, 0, -3.0) at 10.01:
  // the heading goes the short way through pi, 3.1 + (2 pi - 6.1) / 2.
  ASSERT_TRUE(frames[0].truth.has_value());
  EXPECT_NEAR(frames[0].truth->x, 0.1, 1e-9);
  EXPECT_NEAR(frames[0].truth->y, 0.0, 1e-9);
  EXPECT_NEAR(frames[0].truth->theta, NormalizeAngle(3.1 + (2 * std::numbers::pi - 6.1) / 2), 1e-9);
  EXPECT_LT(frames[0].truth->theta, 0);  // wrapped into (-pi, pi]
  ASSERT_TRUE(frames[1].truth.has_value());
  EXPECT_NEAR(frames[1].truth->x, 1.0, 1e-12);
  EXPECT_NEAR(frames[1].truth->theta, 0.5, 1e-12);
  // 11.25 lies between samples 3.49 s apart: beyond the default 1 s gap.
  EXPECT_FALSE(frames[2].truth.has_value());

  MrclamOptions wide = TinyOptions();
  wide.max_truth_gap = 5;
  auto again = ImportMrclam(wide, TinyMap(), nullptr);
  ASSERT_TRUE(again[2].truth.has_value());
  double f = (11.25 - 10.51) / (14.0 - 10.51);
  EXPECT_NEAR(again[2].truth->x, 1.0 + f, 1e-9);
  EXPECT_NEAR(again[2].truth->theta, 0.5 - 0.5 * f, 1e-9);
}

TEST(MrclamImporter, ExcerptKeepsIdsAndStartsWithoutOdometry) {
  MrclamOptions o = TinyOptions();
  o.start = 0.5;      // from 10.5
  o.duration = 0.75;  // to 11.25, exclusive
  auto frames = ImportMrclam(o, TinyMap(), nullptr);
  ASSERT_EQ(frames.size(), 1u);
  EXPECT_EQ(frames[0].t, 10.5);
  EXPECT_EQ(frames[0].odom.kind, Odometry::Kind::kNone);
  EXPECT_EQ(frames[0].detections[0].id, "r1_3");
  o.duration = 0.76;
  EXPECT_EQ(ImportMrclam(o, TinyMap(), nullptr).size(), 2u);
  o.start = 100;
  o.duration.reset();
  EXPECT_TRUE(ImportMrclam(o, TinyMap(), nullptr).empty());
}

TEST(MrclamImporter, OdometryIntegratorBoundaries) {
  OdometryIntegrator odo({{1.0, 1.0, 0.0}, {2.0, 1.0, 0.0}, {2.0, 3.0, 0.0}, {3.0, 0.0, 0.0}});
  EXPECT_EQ(odo.Between(0.0, 1.0).x, 0.0);  // before the first command: at rest
  EXPECT_NEAR(odo.Between(0.0, 1.5).x, 0.5, 1e-12);
  EXPECT_NEAR(odo.Between(1.5, 2.5).x, 0.5 + 1.5, 1e-12);  // zero-length command skipped
  EXPECT_EQ(odo.Between(3.0, 10.0).x, 0.0);                // after the last: at rest
  EXPECT_EQ(odo.Between(2.5, 2.5).x, 0.0);
  EXPECT_EQ(OdometryIntegrator({}).Between(0, 1).x, 0.0);
}

TEST(MrclamImporter, MissingLandmarkInMapIsAnError) {
  map::Map m = TinyMap();
  m.landmarks.pop_back();
  m.source_path = "maps/x.json";
  try {
    ImportMrclam(TinyOptions(), m, nullptr);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), Error::Kind::kInput);
    EXPECT_NE(std::string(e.what()).find("maps/x.json: map has no landmark 'L7'"),
              std::string::npos)
        << e.what();
  }
}

TEST(MrclamImporter, WarnsWhenTheMapsLandmarksAreNotTheDatasets) {
  MrclamSummary same;
  ImportMrclam(TinyOptions(), TinyMap(), &same);
  EXPECT_TRUE(same.warnings.empty());
  // A map of another run: L7 0.5 m away from where the dataset puts it.
  map::Map other = TinyMap();
  other.landmarks[1].x += 0.5;
  MrclamSummary s;
  auto frames = ImportMrclam(TinyOptions(), other, &s);
  EXPECT_FALSE(frames.empty());  // a warning, not an error
  ASSERT_EQ(s.warnings.size(), 2u);
  EXPECT_NE(s.warnings[0].find("map landmark L7 is at (-1, 0.5), 0.5 m from where"),
            std::string::npos)
      << s.warnings[0];
  EXPECT_NE(s.warnings[0].find("Landmark_Groundtruth.dat puts subject 7 (-1.5, 0.5)"),
            std::string::npos)
      << s.warnings[0];
  EXPECT_NE(s.warnings[1].find("1 of 2 landmarks are more than 0.1 m off"), std::string::npos)
      << s.warnings[1];
}

TEST(MrclamImporter, MissingFilesAndRobotsAreErrors) {
  EXPECT_NE(
      ImportError("robot3", "", "", 3).find("robot 3 is not in this dataset (robots present: 1)"),
      std::string::npos);
  std::string dir = TinyCopyWith("nobarcodes", "", "");
  fs::remove(fs::path(dir) / "Barcodes.dat");
  MrclamOptions o = TinyOptions();
  o.dataset_dir = dir;
  try {
    ImportMrclam(o, TinyMap(), nullptr);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("Barcodes.dat: MRCLAM dataset file not found"),
              std::string::npos);
  }
  o.dataset_dir = "/nonexistent/mrclam";
  EXPECT_THROW(ImportMrclam(o, TinyMap(), nullptr), Error);
}

TEST(MrclamImporter, MalformedLinesNameFileAndLine) {
  const std::string header = "# a\n# b\n# c\n# d\n";
  EXPECT_NE(
      ImportError("m1", "Robot1_Measurement.dat", header + "10.0 63 2.0 0.1\n10.0 63 abc 0.1\n")
          .find("Robot1_Measurement.dat:6: column 3 (range [m]): 'abc' is not a finite number"),
      std::string::npos);
  EXPECT_NE(
      ImportError("m2", "Robot1_Measurement.dat", header + "10.0 63 2.0\n")
          .find("Robot1_Measurement.dat:5: expected 4 columns, found 3 (missing bearing [rad])"),
      std::string::npos);
  EXPECT_NE(ImportError("m3", "Robot1_Measurement.dat", header + "10.0 63 2.0 0.1 7\n")
                .find("Robot1_Measurement.dat:5: expected 4 columns"),
            std::string::npos);
  EXPECT_NE(ImportError("m4", "Robot1_Measurement.dat", header + "10.0 63.5 2.0 0.1\n")
                .find("Robot1_Measurement.dat:5: column 2 (barcode): must be an integer"),
            std::string::npos);
  EXPECT_NE(ImportError("m5", "Robot1_Measurement.dat", header + "10.0 63 -2.0 0.1\n")
                .find("Robot1_Measurement.dat:5: column 3 (range [m]): must be >= 0"),
            std::string::npos);
  EXPECT_NE(ImportError("m6", "Robot1_Measurement.dat", header + "11.0 63 2 0\n10.0 63 2 0\n")
                .find("Robot1_Measurement.dat:6: column 1 (time [s]): time 10 is before"),
            std::string::npos);
  EXPECT_NE(ImportError("o1", "Robot1_Odometry.dat", header + "9.0 0 nan\n")
                .find("Robot1_Odometry.dat:5: column 3 (w [rad/s]): 'nan' is not a finite number"),
            std::string::npos);
  EXPECT_NE(ImportError("g1", "Robot1_Groundtruth.dat", header + "9.0 0 0\n")
                .find("Robot1_Groundtruth.dat:5: expected 4 columns, found 3"),
            std::string::npos);
  EXPECT_NE(ImportError("b1", "Barcodes.dat", "1 5\n2 5\n6 63\n7 81\n")
                .find("Barcodes.dat:2: barcode 5 listed twice"),
            std::string::npos);
  EXPECT_NE(ImportError("l1", "Landmark_Groundtruth.dat", "6 1 2 0 0\n6 1 2 0 0\n")
                .find("Landmark_Groundtruth.dat:2: subject 6 listed twice"),
            std::string::npos);
}

TEST(MrclamImporter, SubjectsAreDerivedFromTheData) {
  // Subject 7 no longer a landmark: it becomes a robot; subject 2 becomes a
  // landmark once the landmark table (and the map) list it.
  std::string dir = TinyCopyWith("derived", "Landmark_Groundtruth.dat", "6 1 2 0 0\n2 0 0 0 0\n");
  map::Map m = TinyMap();
  m.landmarks[1].id = "L2";
  MrclamOptions o = TinyOptions();
  o.dataset_dir = dir;
  auto frames = ImportMrclam(o, m, nullptr);
  EXPECT_EQ(frames[0].detections[1].label, "tube_blue");  // subject 2
  EXPECT_EQ(frames[2].detections[0].label, "robot");      // subject 7
}

TEST(MrclamImporter, LinesMayEndInCrLfOrALoneCr) {
  // Every file of the tiny dataset rewritten with the other line ends gives
  // the same frames; a file of lone \r read as one line would be one comment.
  MrclamOptions lf = TinyOptions();
  lf.max_odometry_step = 0.25;
  const std::vector<Frame> expected = ImportMrclam(lf, TinyMap(), nullptr);
  for (const std::string ending : {"\r\n", "\r"}) {
    std::string dir = TinyCopyWith(ending == "\r" ? "cr" : "crlf", "", "");
    for (const auto& e : fs::directory_iterator(dir)) {
      std::ifstream in(e.path());
      std::string text, line;
      while (std::getline(in, line)) text += line + ending;
      in.close();
      std::ofstream(e.path(), std::ios::trunc | std::ios::binary) << text;
    }
    MrclamOptions o = lf;
    o.dataset_dir = dir;
    MrclamSummary s;
    std::vector<Frame> frames = ImportMrclam(o, TinyMap(), &s);
    ASSERT_EQ(frames.size(), expected.size());
    for (size_t i = 0; i < frames.size(); ++i) {
      EXPECT_EQ(frames[i].t, expected[i].t);
      EXPECT_EQ(frames[i].odom.dx, expected[i].odom.dx);
      EXPECT_EQ(frames[i].detections.size(), expected[i].detections.size());
    }
    EXPECT_TRUE(s.warnings.empty()) << s.warnings.front();
  }
  // Line numbers count a lone \r as a line end too.
  EXPECT_NE(ImportError("crline", "Robot1_Measurement.dat", "# a\r# b\r10.0 63 x 0.1\r")
                .find("Robot1_Measurement.dat:3: column 3"),
            std::string::npos);
}

TEST(MrclamImporter, GapsAreFilledOnlyWhileOdometryRunsAndAMistypedTimeIsAnError) {
  MrclamOptions o = TinyOptions();
  o.max_odometry_step = 0.25;
  // The last command is at 12.0: a measurement at 20.0 is reached by filling
  // up to 12.0 and no further (at rest after the last command).
  o.dataset_dir =
      TinyCopyWith("rest", "Robot1_Measurement.dat", "10.000 63 2.0 0.1\n20.000 81 4.0 0.3\n");
  std::vector<Frame> frames = ImportMrclam(o, TinyMap(), nullptr);
  ASSERT_EQ(frames.size(), 10u);  // 10.0, fill 10.25 .. 12.0 (8), 20.0
  EXPECT_EQ(frames[8].t, 12.0);
  EXPECT_EQ(frames[9].t, 20.0);
  EXPECT_EQ(frames[9].odom.dx, 0.0);  // nothing moves after 12.0
  // A measurement time mistyped by 1e6 s is refused at its line, before the
  // odometry file's last command (mistyped too) asks for 4e6 frames.
  std::string dir =
      TinyCopyWith("typo", "Robot1_Measurement.dat", "10.000 63 2.0 0.1\n1000010.5 81 4.0 0.3\n");
  std::ofstream(fs::path(dir) / "Robot1_Odometry.dat", std::ios::trunc)
      << "9.0 0 0\n10.2 0.2 0\n1000012.0 0 0\n";
  o.dataset_dir = dir;
  try {
    ImportMrclam(o, TinyMap(), nullptr);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), Error::Kind::kInput);
    EXPECT_NE(std::string(e.what()).find("Robot1_Measurement.dat:2: 1000000.5 s after the previous "
                                         "measurement (line 1)"),
              std::string::npos)
        << e.what();
  }
  o.max_odometry_step = 0;  // without filling it imports
  EXPECT_EQ(ImportMrclam(o, TinyMap(), nullptr).size(), 2u);
}

TEST(MrclamImporter, WarnsOfSubjectsItGuessesAndFilesWithoutRows) {
  // Subject 7 left out of the landmark table (but numbered after landmark 6):
  // read as a robot, with a warning; the map's L7 is not in the dataset.
  MrclamOptions o = TinyOptions();
  o.dataset_dir = TinyCopyWith("guess", "Landmark_Groundtruth.dat", "6 1.0 2.0 0.0001 0.0001\n");
  map::Map m = TinyMap();
  MrclamSummary s;
  ImportMrclam(o, m, &s);
  ASSERT_EQ(s.warnings.size(), 2u);
  EXPECT_NE(s.warnings[0].find("Barcodes.dat: subjects 7 are not in"), std::string::npos)
      << s.warnings[0];
  EXPECT_NE(s.warnings[1].find("map landmarks of subjects 7 are not in"), std::string::npos)
      << s.warnings[1];
  // An excerpt past the end of the run: no frames, said so.
  MrclamOptions late = TinyOptions();
  late.start = 5000;
  EXPECT_TRUE(ImportMrclam(late, TinyMap(), &s).empty());
  ASSERT_EQ(s.warnings.size(), 1u);
  EXPECT_NE(s.warnings[0].find("no measurement in the excerpt (--start 5000 s): the run's "
                               "measurements span 1.25 s from its first"),
            std::string::npos)
      << s.warnings[0];
  // A header-only odometry file: at rest, said so.
  o.dataset_dir = TinyCopyWith("noodo", "Robot1_Odometry.dat", "# t v w\n");
  ImportMrclam(o, TinyMap(), &s);
  ASSERT_EQ(s.warnings.size(), 1u);
  EXPECT_NE(s.warnings[0].find("Robot1_Odometry.dat: no data rows: the robot is taken to be at "
                               "rest"),
            std::string::npos);
}

TEST(MrclamImporter, ARobotMissingOneFileIsToldSo) {
  std::string dir = TinyCopyWith("notruth", "", "");
  fs::remove(fs::path(dir) / "Robot1_Groundtruth.dat");
  MrclamOptions o = TinyOptions();
  o.dataset_dir = dir;
  try {
    ImportMrclam(o, TinyMap(), nullptr);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("robot 1 has a measurement file but no "
                                         "Robot1_Groundtruth.dat"),
              std::string::npos)
        << e.what();
  }
  EXPECT_NE(ImportError("dupsubject", "Barcodes.dat", "1 5\n6 63\n7 81\n7 82\n")
                .find("Barcodes.dat:4: subject 7 listed twice (first on line 3)"),
            std::string::npos);
  EXPECT_NE(ImportError("far", "Robot1_Groundtruth.dat", "9.9 0 0 0\n10.0 1e300 0 0\n")
                .find("Robot1_Groundtruth.dat:2: column 2 (x [m]): 1e+300 is beyond +-1e+07 m"),
            std::string::npos);
  EXPECT_NE(ImportError("m4b", "Robot1_Measurement.dat", "10.0 63.5 2.0 0.1\n")
                .find("column 2 (barcode): must be an integer, got 63.5"),
            std::string::npos);
}

// Against the real MRCLAM dataset 6 (skipped when ../shared/data is absent):
// every measurement row becomes one detection, and dead reckoning from the
// imported increments stays close to the ground truth over 20 s.
TEST(MrclamImporter, RealDatasetSix) {
  const std::string dir = std::string(SEMLOC_SOURCE_DIR) + "/../shared/data/mrclam/MRCLAM_Dataset6";
  if (!fs::exists(dir + "/Barcodes.dat")) GTEST_SKIP() << "MRCLAM dataset 6 not found at " << dir;
  map::Map m;
  for (const MrclamRow& row : ReadMrclamTable(dir + "/Landmark_Groundtruth.dat",
                                              {"subject", "x", "y", "sdx", "sdy"}, false)) {
    int subject = static_cast<int>(row.values[0]);
    m.landmarks.push_back({"L" + std::to_string(subject), "tube_" + std::to_string(subject),
                           row.values[1], row.values[2], 0.3, 0, 0.1, 0.3});
  }
  MrclamOptions o;
  o.dataset_dir = dir;
  o.robot = 1;
  MrclamSummary s;
  std::vector<Frame> frames = ImportMrclam(o, m, &s);
  size_t rows =
      ReadMrclamTable(dir + "/Robot1_Measurement.dat", {"t", "code", "r", "b"}, true).size();
  EXPECT_EQ(static_cast<size_t>(s.detections), rows);
  EXPECT_EQ(s.detections,
            s.landmark_detections + s.robot_detections + s.unknown_barcode_detections);
  EXPECT_GT(s.landmark_detections, s.detections / 2);
  EXPECT_GT(s.frames, 100);
  // Frames strictly increase in time (equal stamps were grouped).
  for (size_t i = 1; i < frames.size(); ++i) ASSERT_LT(frames[i - 1].t, frames[i].t);

  // Dead reckoning over 20 s windows from the first 300 s.
  int windows = 0;
  double worst = 0;
  for (size_t i = 0; i < frames.size() && frames[i].t < frames[0].t + 300; ++i) {
    if (!frames[i].truth) continue;
    Pose2 pose = *frames[i].truth;
    size_t j = i;
    while (j + 1 < frames.size() && frames[j + 1].t <= frames[i].t + 20) {
      ++j;
      Pose2 inc = frames[j].odom.AsIncrement();
      pose = ComposeIncrements(pose, inc);
    }
    if (j == i || !frames[j].truth || frames[j].t < frames[i].t + 15) continue;
    ++windows;
    worst = std::max(worst, std::hypot(pose.x - frames[j].truth->x, pose.y - frames[j].truth->y));
  }
  EXPECT_GT(windows, 5);
  EXPECT_LT(worst, 1.5) << "dead reckoning drifts more than 1.5 m in 20 s";
}

}  // namespace
}  // namespace semloc::log
