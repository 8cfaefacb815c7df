// Detection logs: the JSON Lines format of DESIGN.md ("Formats"), one frame a
// line, read and written here and nowhere else.
//
//   {"t": 12.3, "odom": {"v": 0.2, "w": 0.1, "dt": 0.2},
//    "detections": [{"id": "d17", "label": "doorplate_a", "score": 0.92,
//                    "range": 2.4, "bearing": -0.31, "z": 1.5}],
//    "truth": {"x": 3.1, "y": 7.0, "theta": 1.57}}
//
// `odom` is either velocities {v, w, dt} or a robot-frame increment
// {dx, dy, dtheta}; `z`, `height_px` and `truth` are optional. Fields a
// detection carries beyond the known ones are kept verbatim in `extra` and
// written back unchanged (so `semloc filter` preserves everything).
//
// Reading validates every line against schema/detection_log.schema.json's
// rules and throws Error(kInput) whose message starts "file:line: " and names
// the bad field (e.g. "log.jsonl:7: detections[2].range: must be a finite
// number >= 0"). A log is valid only as a whole: readers never return a
// partial log.
//
// Decisions (docs/formats.md): `odom` is required; `"odom": null` means "no
// motion information" (Kind::kNone, e.g. the first frame of a log). Blank
// lines are skipped. Detection ids are unique across the whole log. Unknown
// top-level fields of a frame are kept in Frame::extra; unknown fields inside
// `odom` or `truth` are errors. Numbers are written in the shortest form that
// reads back as the same double.
#pragma once

#include <cstddef>
#include <iosfwd>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "common/geometry.h"

namespace semloc::log {

struct Odometry {
  enum class Kind { kNone, kVelocity, kIncrement };
  Kind kind = Kind::kNone;
  double v = 0, w = 0, dt = 0;        // kVelocity: m/s, rad/s, s (dt >= 0)
  double dx = 0, dy = 0, dtheta = 0;  // kIncrement: robot frame at frame start
  // The motion as a robot-frame increment (velocity integrated over dt;
  // kNone is the zero motion).
  Pose2 AsIncrement() const;
};

// Exact unicycle motion: constant forward velocity v and turn rate w held for
// dt seconds, from the pose (0, 0, 0). Stable for w -> 0.
Pose2 UnicycleIncrement(double v, double w, double dt);
// `second` applied after `first`, both robot-frame increments: the pose
// composition first (+) second.
Pose2 ComposeIncrements(const Pose2& first, const Pose2& second);

// The most detections one frame may hold. The localizer's contextual model
// compares every pair of a frame's detections (o-o relations), so its memory
// and time grow with the square of their number: 2,000 in one frame took 2 GB
// and 4,000 ran out of memory. A camera frame of landmarks holds a handful.
inline constexpr size_t kMaxDetectionsPerFrame = 256;

// The largest |t| of a frame, seconds (31,700 years from any epoch; Unix time
// is 1.8e9): a double there still resolves 0.1 ms. Larger times are
// milliseconds or nanoseconds, not seconds, or garbage: near 1e308 adding the
// convergence hold to a time changed nothing, so every run "converged" at once.
inline constexpr double kMaxLogTime = 1e12;

struct Detection {
  std::string id;                                   // unique within the log, e.g. "d17"
  std::string label;                                // class or landmark label from the detector
  double score = 1.0;                               // p(o|z) in [0, 1]
  double range = 0;                                 // metres, >= 0
  double bearing = 0;                               // radians, robot frame, left positive
  std::optional<double> z;                          // height above floor, metres
  std::optional<double> height_px;                  // apparent height in the image
  nlohmann::json extra = nlohmann::json::object();  // unknown fields, verbatim
};

struct Frame {
  double t = 0;  // seconds, non-decreasing along a log
  Odometry odom;
  std::vector<Detection> detections;
  std::optional<Pose2> truth;
  nlohmann::json extra = nlohmann::json::object();  // unknown top-level fields, verbatim
  int line = 0;  // 1-based source line (0 when not read from a file)
};

// Parses one frame; `where` prefixes errors ("file:line"). Checks everything
// that one frame can show (ids unique within the frame); order of t and ids
// unique across frames are checked by the readers.
Frame FrameFromJson(const nlohmann::json& j, const std::string& where);
// The frame as JSON (kNone odometry as null). Throws Error(kRuntime) when the
// frame would not read back (a non-finite number, an empty label, ...).
nlohmann::json FrameToJson(const Frame& frame);

// Reads a whole log (throws on the first bad line; see above).
std::vector<Frame> ReadDetectionLog(const std::string& path);
// Streams frames one by one without keeping the log in memory.
class DetectionLogReader {
 public:
  explicit DetectionLogReader(const std::string& path);
  ~DetectionLogReader();
  // Fills `frame` and returns true, or returns false at end of file.
  // Throws Error(kInput) at the first bad line.
  bool Next(Frame& frame);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Writes one frame as one line (compact JSON + '\n').
void WriteFrame(std::ostream& out, const Frame& frame);

}  // namespace semloc::log
