#include "log/mrclam_importer.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <optional>
#include <set>
#include <sstream>

#include "common/error.h"
#include "common/text.h"

namespace semloc::log {

namespace {

namespace fs = std::filesystem;

// x as the file would write it: the shortest text that reads back as x
// (14.5, 5000, 1e+300).
std::string FormatNumber(double x) {
  char text[32];
  auto [end, ec] = std::to_chars(text, text + sizeof text, x);
  return std::string(text, end);
}

// The integer a numeric column holds, or an error naming the row.
int IntegerColumn(const MrclamRow& row, size_t column, const std::string& path,
                  const std::string& name) {
  double x = row.values[column];
  if (x != std::floor(x) || std::abs(x) > 1e9) {
    ThrowInput(path + ":" + std::to_string(row.line) + ": column " + std::to_string(column + 1) +
               " (" + name + "): must be an integer, got " + FormatNumber(x));
  }
  return static_cast<int>(x);
}

std::string RequireFile(const std::string& dir, const std::string& name) {
  std::string path = (fs::path(dir) / name).string();
  if (!fs::is_regular_file(path)) {
    ThrowInput(path + ": MRCLAM dataset file not found (is --dataset the folder holding " + name +
               "?)");
  }
  return path;
}

// `items` in decimal, joined by `separator`.
template <typename Ints>
std::string JoinInts(const Ints& items, std::string_view separator) {
  std::vector<std::string> parts;
  for (int i : items) parts.push_back(std::to_string(i));
  return JoinStrings(parts, separator);
}

// Robots whose Measurement file is in `dir`, for the "not present" message.
std::string RobotsPresent(const std::string& dir) {
  std::set<int> robots;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    std::string n = entry.path().filename().string();
    const std::string suffix = "_Measurement.dat";
    if (n.rfind("Robot", 0) == 0 && n.size() > 5 + suffix.size() &&
        n.compare(n.size() - suffix.size(), suffix.size(), suffix) == 0) {
      int r = 0;
      auto digits = n.substr(5, n.size() - 5 - suffix.size());
      auto [p, e] = std::from_chars(digits.data(), digits.data() + digits.size(), r);
      if (e == std::errc() && p == digits.data() + digits.size()) robots.insert(r);
    }
  }
  return robots.empty() ? "none" : JoinInts(robots, " ");
}

enum class SubjectKind { kLandmark, kRobot, kUnknown };

// What a barcode read means: subject, kind and label.
struct BarcodeMeaning {
  SubjectKind kind = SubjectKind::kUnknown;
  int subject = 0;
  std::string label;
  std::string landmark_id;
};

// The warnings of MrclamSummary::warnings for map landmarks away from the
// dataset's: the first three in full, then a count.
std::vector<std::string> LandmarkMismatches(const map::Map& map, const std::map<int, Vec2>& dataset,
                                            const std::string& landmarks_path) {
  std::vector<std::string> lines;
  int count = 0;
  for (const auto& [subject, where] : dataset) {
    const std::string id = "L" + std::to_string(subject);
    const std::optional<int> i = map.FindLandmark(id);
    if (!i) continue;  // MrclamLandmarkClasses has refused the map
    const map::Landmark& l = map.landmarks[*i];
    const double d = std::hypot(l.x - where.x, l.y - where.y);
    if (!(d <= kLandmarkMismatchM) && ++count <= 3) {
      std::ostringstream line;
      line << std::setprecision(3) << "map landmark " << id << " is at (" << l.x << ", " << l.y
           << "), " << d << " m from where " << landmarks_path << " puts subject " << subject
           << " (" << where.x << ", " << where.y << ")";
      lines.push_back(line.str());
    }
  }
  if (count > 0) {
    std::ostringstream off;
    off << kLandmarkMismatchM;
    lines.push_back(std::to_string(count) + " of " + std::to_string(dataset.size()) +
                    " landmarks are more than " + off.str() +
                    " m off: the map may be of another MRCLAM run (`python3 "
                    "tools/maps/make_maps.py --mrclam DATASET --out DIR` makes maps of this one)");
  }
  return lines;
}

// Columns 2 and 3 (x, y in metres) within map::kMaxCoordinate, as a map's
// coordinates must be: a mistyped 1e300 would make every error infinite.
void RequireCoordinates(const MrclamRow& row, const std::string& path) {
  for (size_t c : {1, 2}) {
    if (std::abs(row.values[c]) > map::kMaxCoordinate) {
      ThrowInput(path + ":" + std::to_string(row.line) + ": column " + std::to_string(c + 1) +
                 (c == 1 ? " (x [m])" : " (y [m])") + ": " + FormatNumber(row.values[c]) +
                 " is beyond +-" + FormatNumber(map::kMaxCoordinate) + " m");
    }
  }
}

// Warnings for subjects the importer can only guess at (MrclamSummary::
// warnings): a Barcodes.dat subject that Landmark_Groundtruth.dat does not
// list is taken for a robot, right for MRCLAM's robots (numbered before the
// landmarks: 1-5, then 6-20) but not for a landmark left out of the landmark
// table, so such subjects numbered after the first landmark are named; and
// map landmarks "L<S>" whose subject the dataset does not list.
std::vector<std::string> SubjectWarnings(const map::Map& map,
                                         const std::map<int, BarcodeMeaning>& barcodes,
                                         const std::map<int, Vec2>& landmarks,
                                         const std::string& barcodes_path,
                                         const std::string& landmarks_path) {
  std::vector<std::string> lines;
  std::set<int> guessed;
  for (const auto& [code, meaning] : barcodes) {
    if (meaning.kind == SubjectKind::kRobot && !landmarks.empty() &&
        meaning.subject > landmarks.begin()->first)
      guessed.insert(meaning.subject);
  }
  if (!guessed.empty()) {
    lines.push_back(barcodes_path + ": subjects " + JoinInts(guessed, ", ") + " are not in " +
                    landmarks_path + " but numbered among its landmarks (from " +
                    std::to_string(landmarks.begin()->first) +
                    "); their reads are labelled robot (a landmark left out of the landmark "
                    "table?)");
  }
  std::vector<int> absent;  // in the map's order
  for (const map::Landmark& l : map.landmarks) {
    if (l.id.size() < 2 || l.id[0] != 'L') continue;
    int subject = 0;
    auto [p, e] = std::from_chars(l.id.data() + 1, l.id.data() + l.id.size(), subject);
    if (e == std::errc() && p == l.id.data() + l.id.size() && !landmarks.count(subject))
      absent.push_back(subject);
  }
  if (!absent.empty()) {
    lines.push_back("map landmarks of subjects " + JoinInts(absent, ", ") + " are not in " +
                    landmarks_path + ": the map may be of another MRCLAM run");
  }
  return lines;
}

}  // namespace

std::vector<MrclamRow> ReadMrclamTable(const std::string& path,
                                       const std::vector<std::string>& column_names,
                                       bool time_ordered) {
  std::ifstream in(path, std::ios::binary);
  if (!in) ThrowInput(path + ": cannot open");
  std::ostringstream whole;
  whole << in.rdbuf();
  if (in.bad()) ThrowRuntime(path + ": read error");
  const std::string content = whole.str();
  std::vector<MrclamRow> rows;
  int line = 0;
  const size_t columns = column_names.size();
  // Lines end in \n, \r\n or a lone \r (old Mac editors): a file of \r
  // endings read as one line would be one '#' comment, silently empty.
  for (size_t begin = 0; begin < content.size();) {
    size_t end = content.find_first_of("\r\n", begin);
    if (end == std::string::npos) end = content.size();
    std::string text = content.substr(begin, end - begin);
    begin = end + (content.compare(end, 2, "\r\n") == 0 ? 2 : 1);
    ++line;
    size_t first = text.find_first_not_of(" \t");
    if (first == std::string::npos || text[first] == '#') continue;
    std::string where = path + ":" + std::to_string(line);
    MrclamRow row;
    row.line = line;
    std::istringstream tokens(text);
    std::string token;
    while (tokens >> token) {
      if (row.values.size() == columns) {
        ThrowInput(where + ": expected " + std::to_string(columns) + " columns (" + [&] {
          std::string s;
          for (const auto& n : column_names) s += (s.empty() ? "" : ", ") + n;
          return s;
        }() + "), found more");
      }
      double x = 0;
      auto [p, ec] = std::from_chars(token.data(), token.data() + token.size(), x);
      if (ec != std::errc() || p != token.data() + token.size() || !std::isfinite(x)) {
        ThrowInput(where + ": column " + std::to_string(row.values.size() + 1) + " (" +
                   column_names[row.values.size()] + "): '" + token + "' is not a finite number");
      }
      row.values.push_back(x);
    }
    if (row.values.size() < columns) {
      ThrowInput(where + ": expected " + std::to_string(columns) + " columns, found " +
                 std::to_string(row.values.size()) + " (missing " +
                 column_names[row.values.size()] + ")");
    }
    if (time_ordered && !rows.empty() && row.values[0] < rows.back().values[0]) {
      std::ostringstream msg;
      msg.precision(17);
      msg << where << ": column 1 (" << column_names[0] << "): time " << row.values[0]
          << " is before the previous row's " << rows.back().values[0] << " (line "
          << rows.back().line << "); rows must be in time order";
      ThrowInput(msg.str());
    }
    rows.push_back(std::move(row));
  }
  return rows;
}

OdometryIntegrator::OdometryIntegrator(std::vector<Command> commands)
    : commands_(std::move(commands)) {}

Pose2 OdometryIntegrator::Between(double a, double b) const {
  Pose2 total;
  if (commands_.empty() || b <= a) return total;
  // First command whose interval [t_i, t_{i+1}) reaches past a.
  auto it = std::upper_bound(commands_.begin(), commands_.end(), a,
                             [](double t, const Command& c) { return t < c.t; });
  size_t i = it == commands_.begin() ? 0 : static_cast<size_t>(it - commands_.begin()) - 1;
  // The last command has no end: the robot is at rest after it (no command
  // known); before the first command it is at rest too.
  for (; i + 1 < commands_.size() && commands_[i].t < b; ++i) {
    double from = std::max(a, commands_[i].t);
    double to = std::min(b, commands_[i + 1].t);
    if (to <= from) continue;
    total = ComposeIncrements(total, UnicycleIncrement(commands_[i].v, commands_[i].w, to - from));
  }
  return total;
}

TruthInterpolator::TruthInterpolator(std::vector<Sample> samples, double max_gap)
    : samples_(std::move(samples)), max_gap_(max_gap) {}

std::optional<Pose2> TruthInterpolator::At(double t) const {
  if (samples_.empty() || t < samples_.front().t || t > samples_.back().t) return std::nullopt;
  // First sample at or after t.
  auto hi = std::lower_bound(samples_.begin(), samples_.end(), t,
                             [](const Sample& s, double x) { return s.t < x; });
  if (hi->t == t) return hi->pose;
  auto lo = hi - 1;
  double gap = hi->t - lo->t;
  if (gap > max_gap_) return std::nullopt;
  double f = (t - lo->t) / gap;
  const Pose2& p = lo->pose;
  const Pose2& q = hi->pose;
  return Pose2{p.x + f * (q.x - p.x), p.y + f * (q.y - p.y),
               NormalizeAngle(p.theta + f * AngleDiff(q.theta, p.theta))};
}

std::map<int, std::string> MrclamLandmarkClasses(const map::Map& map,
                                                 const std::vector<int>& landmark_subjects) {
  std::map<int, std::string> classes;
  for (int subject : landmark_subjects) {
    std::string id = "L" + std::to_string(subject);
    const std::optional<int> index = map.FindLandmark(id);
    if (!index) {
      std::vector<std::string> ids;
      for (const auto& l : map.landmarks) ids.push_back(l.id);
      std::string known;
      for (size_t k = 0; k < ids.size() && k < 8; ++k) known += (k ? ", " : "") + ids[k];
      if (ids.size() > 8) known += ", ...";
      ThrowInput((map.source_path.empty() ? map.name : map.source_path) +
                 ": map has no landmark '" + id + "' for MRCLAM landmark subject " +
                 std::to_string(subject) + " (MRCLAM subject S is map landmark \"L<S>\"; " +
                 "the map has " + (known.empty() ? "no landmarks" : known) + ")");
    }
    classes[subject] = map.landmarks[*index].cls;
  }
  return classes;
}

std::vector<Frame> ImportMrclam(const MrclamOptions& options, const map::Map& map,
                                MrclamSummary* summary) {
  const std::string& dir = options.dataset_dir;
  if (!fs::is_directory(dir)) ThrowInput(dir + ": MRCLAM dataset folder not found");
  if (options.duration && !(*options.duration >= 0)) {
    ThrowInput("--duration must be >= 0 seconds");
  }
  if (!std::isfinite(options.start)) ThrowInput("--start must be a finite number of seconds");
  const std::string barcodes_path = RequireFile(dir, "Barcodes.dat");
  const std::string landmarks_path = RequireFile(dir, "Landmark_Groundtruth.dat");
  const std::string robot = "Robot" + std::to_string(options.robot);
  for (const char* kind : {"_Measurement.dat", "_Odometry.dat", "_Groundtruth.dat"}) {
    std::string path = (fs::path(dir) / (robot + kind)).string();
    if (!fs::is_regular_file(path)) {
      if (fs::is_regular_file(fs::path(dir) / (robot + "_Measurement.dat"))) {
        ThrowInput(path + ": not found: robot " + std::to_string(options.robot) +
                   " has a measurement file but no " + robot + kind +
                   " (each robot needs _Measurement.dat, _Odometry.dat and _Groundtruth.dat)");
      }
      ThrowInput(path + ": not found: robot " + std::to_string(options.robot) +
                 " is not in this dataset (robots present: " + RobotsPresent(dir) + ")");
    }
  }
  const std::string measurement_path = (fs::path(dir) / (robot + "_Measurement.dat")).string();
  const std::string odometry_path = (fs::path(dir) / (robot + "_Odometry.dat")).string();
  const std::string truth_path = (fs::path(dir) / (robot + "_Groundtruth.dat")).string();

  // Landmark subjects come from the data, not from dataset 6's numbering.
  // Each landmark subject and where the dataset puts it.
  std::map<int, Vec2> landmark_positions;
  for (const MrclamRow& row :
       ReadMrclamTable(landmarks_path, {"subject", "x [m]", "y [m]", "sd x", "sd y"}, false)) {
    int s = IntegerColumn(row, 0, landmarks_path, "subject");
    RequireCoordinates(row, landmarks_path);
    if (!landmark_positions.emplace(s, Vec2{row.values[1], row.values[2]}).second) {
      ThrowInput(landmarks_path + ":" + std::to_string(row.line) + ": subject " +
                 std::to_string(s) + " listed twice");
    }
  }
  std::vector<int> landmark_subjects;
  for (const auto& [subject, where] : landmark_positions) landmark_subjects.push_back(subject);
  std::map<int, std::string> classes = MrclamLandmarkClasses(map, landmark_subjects);
  std::map<int, BarcodeMeaning> barcodes;
  std::map<int, int> subject_lines;  // subject -> its line in Barcodes.dat
  for (const MrclamRow& row : ReadMrclamTable(barcodes_path, {"subject", "barcode"}, false)) {
    BarcodeMeaning m;
    m.subject = IntegerColumn(row, 0, barcodes_path, "subject");
    int code = IntegerColumn(row, 1, barcodes_path, "barcode");
    if (auto [it, fresh] = subject_lines.emplace(m.subject, row.line); !fresh) {
      ThrowInput(barcodes_path + ":" + std::to_string(row.line) + ": subject " +
                 std::to_string(m.subject) + " listed twice (first on line " +
                 std::to_string(it->second) + ")");
    }
    if (landmark_positions.count(m.subject)) {
      m.kind = SubjectKind::kLandmark;
      m.label = classes.at(m.subject);
      m.landmark_id = "L" + std::to_string(m.subject);
    } else {
      m.kind = SubjectKind::kRobot;
      m.label = "robot";
    }
    if (!barcodes.emplace(code, m).second) {
      ThrowInput(barcodes_path + ":" + std::to_string(row.line) + ": barcode " +
                 std::to_string(code) + " listed twice");
    }
  }

  std::vector<OdometryIntegrator::Command> commands;
  for (const MrclamRow& row :
       ReadMrclamTable(odometry_path, {"time [s]", "v [m/s]", "w [rad/s]"}, true)) {
    commands.push_back({row.values[0], row.values[1], row.values[2]});
  }
  // When commands are known (before the first and after the last the robot
  // is at rest, so a gap there needs no filling).
  std::optional<std::pair<double, double>> odometry_span;
  if (!commands.empty()) odometry_span = {commands.front().t, commands.back().t};
  OdometryIntegrator odometry(std::move(commands));
  std::vector<TruthInterpolator::Sample> samples;
  for (const MrclamRow& row :
       ReadMrclamTable(truth_path, {"time [s]", "x [m]", "y [m]", "theta [rad]"}, true)) {
    RequireCoordinates(row, truth_path);
    samples.push_back({row.values[0], {row.values[1], row.values[2], row.values[3]}});
  }
  if (!(options.max_odometry_step >= 0) || !std::isfinite(options.max_odometry_step))
    ThrowInput("max_odometry_step must be a finite number >= 0 (0: off)");
  if (!(options.same_frame_window >= 0) || !std::isfinite(options.same_frame_window))
    ThrowInput("same_frame_window must be a finite number >= 0 (0: equal times only)");
  TruthInterpolator truth(std::move(samples), options.max_truth_gap);
  std::vector<MrclamRow> measurements = ReadMrclamTable(
      measurement_path, {"time [s]", "barcode", "range [m]", "bearing [rad]"}, true);

  MrclamSummary s;
  s.warnings = LandmarkMismatches(map, landmark_positions, landmarks_path);
  for (std::string& w :
       SubjectWarnings(map, barcodes, landmark_positions, barcodes_path, landmarks_path))
    s.warnings.push_back(std::move(w));
  if (!odometry_span)
    s.warnings.push_back(odometry_path + ": no data rows: the robot is taken to be at rest");
  if (measurements.empty())
    s.warnings.push_back(measurement_path + ": no data rows: the log has no frames");
  std::vector<Frame> frames;
  // A frame at time t: odometry since the previous frame, truth at t.
  auto make_frame = [&](double t) {
    Frame f;
    f.t = t;
    if (!frames.empty()) {
      Pose2 inc = odometry.Between(frames.back().t, t);
      f.odom.kind = Odometry::Kind::kIncrement;
      f.odom.dx = inc.x;
      f.odom.dy = inc.y;
      f.odom.dtheta = inc.theta;
    }
    f.truth = truth.At(t);
    return f;
  };
  int frame_line = 0;  // the Measurement.dat line of the last frame's first row
  if (!measurements.empty()) {
    const double begin = measurements.front().values[0] + options.start;
    const double end = options.duration ? begin + *options.duration : HUGE_VAL;
    for (size_t k = 0; k < measurements.size(); ++k) {
      const MrclamRow& row = measurements[k];
      const double t = row.values[0];
      std::string where = measurement_path + ":" + std::to_string(row.line);
      int code = IntegerColumn(row, 1, measurement_path, "barcode");
      if (row.values[2] < 0) ThrowInput(where + ": column 3 (range [m]): must be >= 0");
      if (t < begin || t >= end) continue;
      // Rows of one camera image are one frame (see the header comment);
      // frames.back() is the last measurement frame here, since odometry-only
      // frames are only added just before one.
      if (frames.empty() || t - frames.back().t > options.same_frame_window) {
        if (!frames.empty() && options.max_odometry_step > 0 && odometry_span) {
          // Odometry-only frames inside a long gap (see the header comment),
          // at last + i step, where a step (p_i - step, p_i] meets the
          // commands' span.
          const double last = frames.back().t, step = options.max_odometry_step;
          const double from = std::max(last, odometry_span->first);
          const double to = std::min(t, odometry_span->second);
          if (to - from > kMaxFilledGapS) {
            std::ostringstream msg;
            msg << where << ": " << FormatNumber(t - last)
                << " s after the previous measurement (line " << frame_line
                << ") while odometry runs on: filling the gap every " << FormatNumber(step)
                << " s would take " << FormatNumber(std::ceil((to - from) / step))
                << " frames; is a time mistyped? (--max-odometry-step 0 imports without filling)";
            ThrowInput(msg.str());
          }
          if (to > from) {
            const auto steps = static_cast<int64_t>(std::ceil((t - last) / step));
            const auto first = static_cast<int64_t>(std::floor((from - last) / step)) + 1;
            const auto final =
                std::min(steps - 1, static_cast<int64_t>(std::ceil((to - last) / step)));
            for (int64_t i = std::max<int64_t>(first, 1); i <= final; ++i) {
              frames.push_back(make_frame(last + static_cast<double>(i) * step));
              ++s.odometry_frames;
            }
          }
        }
        frames.push_back(make_frame(t));
        frame_line = row.line;
      }
      Detection d;
      d.id = "r" + std::to_string(options.robot) + "_" + std::to_string(k + 1);
      d.score = 1.0;
      d.range = row.values[2];
      d.bearing = row.values[3];
      d.extra["barcode"] = code;
      auto it = barcodes.find(code);
      if (it == barcodes.end()) {
        d.label = "unknown_barcode_" + std::to_string(code);
        ++s.unknown_barcode_detections;
      } else {
        d.label = it->second.label;
        d.extra["subject"] = it->second.subject;
        if (it->second.kind == SubjectKind::kLandmark) {
          d.extra["landmark"] = it->second.landmark_id;
          ++s.landmark_detections;
        } else {
          ++s.robot_detections;
        }
      }
      ++s.detections;
      frames.back().detections.push_back(std::move(d));
    }
  }
  if (frames.empty() && !measurements.empty()) {
    s.warnings.push_back(
        "no measurement in the excerpt (--start " + FormatNumber(options.start) + " s" +
        (options.duration ? ", --duration " + FormatNumber(*options.duration) + " s" : "") +
        "): the run's measurements span " +
        FormatNumber(measurements.back().values[0] - measurements.front().values[0]) +
        " s from its first");
  }
  s.frames = static_cast<int>(frames.size());
  for (const Frame& f : frames) s.frames_with_truth += f.truth ? 1 : 0;
  if (!frames.empty()) {
    s.first_t = frames.front().t;
    s.last_t = frames.back().t;
  }
  if (summary) *summary = s;
  return frames;
}

}  // namespace semloc::log
