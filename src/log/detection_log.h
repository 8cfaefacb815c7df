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
#pragma once

#include <iosfwd>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "common/geometry.h"

namespace semloc::log {

struct Odometry {
  enum class Kind { kNone, kVelocity, kIncrement };
  Kind kind = Kind::kNone;
  double v = 0, w = 0, dt = 0;          // kVelocity: m/s, rad/s, s (dt >= 0)
  double dx = 0, dy = 0, dtheta = 0;    // kIncrement: robot frame at frame start
  // The motion as a robot-frame increment (velocity integrated over dt).
  Pose2 AsIncrement() const;
};

struct Detection {
  std::string id;                  // unique within the log, e.g. "d17"
  std::string label;               // class or landmark label from the detector
  double score = 1.0;              // p(o|z) in [0, 1]
  double range = 0;                // metres, >= 0
  double bearing = 0;              // radians, robot frame, left positive
  std::optional<double> z;         // height above floor, metres
  std::optional<double> height_px; // apparent height in the image
  nlohmann::json extra = nlohmann::json::object();  // unknown fields, verbatim
};

struct Frame {
  double t = 0;  // seconds, non-decreasing along a log
  Odometry odom;
  std::vector<Detection> detections;
  std::optional<Pose2> truth;
  int line = 0;  // 1-based source line (0 when not read from a file)
};

// Parses one frame; `where` prefixes errors ("file:line").
Frame FrameFromJson(const nlohmann::json& j, const std::string& where);
nlohmann::json FrameToJson(const Frame& frame);

// Reads a whole log (throws on the first bad line; see above).
std::vector<Frame> ReadDetectionLog(const std::string& path);
// Streams frames one by one without keeping the log in memory.
class DetectionLogReader {
 public:
  explicit DetectionLogReader(const std::string& path);
  ~DetectionLogReader();
  // Fills `frame` and returns true, or returns false at end of file.
  bool Next(Frame& frame);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Writes one frame as one line (compact JSON + '\n').
void WriteFrame(std::ostream& out, const Frame& frame);

}  // namespace semloc::log
