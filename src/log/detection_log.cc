#include "log/detection_log.h"

#include <cmath>
#include <fstream>
#include <istream>
#include <ostream>
#include <sstream>
#include <unordered_map>

#include "common/error.h"
#include "common/json_lines.h"
#include "common/json_text.h"
#include "map/map.h"

namespace semloc::log {

namespace {

using nlohmann::json;

[[noreturn]] void Fail(const std::string& where, const std::string& path, const std::string& what) {
  ThrowInput(where + ": " + path + ": " + what);
}

std::string Join(const std::string& path, const std::string& key) {
  return path.empty() ? key : path + "." + key;
}

// The constraint a number must meet beyond being finite. kCoordinate: a
// position on a map, |x| <= map::kMaxCoordinate as the map loader demands (a
// truth at 1e300 made the run's ATE infinite, written as null).
enum class Bound { kAny, kNonNegative, kUnitInterval, kCoordinate };

double NumberValue(const json& value, const std::string& where, const std::string& path,
                   Bound bound) {
  const char* need = bound == Bound::kAny           ? "must be a finite number"
                     : bound == Bound::kNonNegative ? "must be a finite number >= 0"
                     : bound == Bound::kCoordinate  ? "must be a coordinate within +-1e+07 m"
                                                    : "must be a number in [0, 1]";
  if (!value.is_number()) Fail(where, path, std::string(need) + ", got " + JsonTypeName(value));
  double x = value.get<double>();
  bool ok = std::isfinite(x);
  switch (bound) {
    case Bound::kAny:
      break;
    case Bound::kNonNegative:
      ok = ok && x >= 0;
      break;
    case Bound::kUnitInterval:
      ok = ok && x >= 0 && x <= 1;
      break;
    case Bound::kCoordinate:
      ok = ok && std::abs(x) <= map::kMaxCoordinate;
      break;
  }
  if (!ok) {
    std::ostringstream got;
    got << x;
    Fail(where, path, std::string(need) + ", got " + got.str());
  }
  return x;
}

// Required number `key` of object `obj` (at `path`).
double RequiredNumber(const json& obj, const char* key, const std::string& where,
                      const std::string& path, Bound bound = Bound::kAny) {
  auto it = obj.find(key);
  if (it == obj.end()) Fail(where, Join(path, key), "missing (required)");
  return NumberValue(*it, where, Join(path, key), bound);
}

std::string NonEmptyString(const json& obj, const char* key, const std::string& where,
                           const std::string& path) {
  auto it = obj.find(key);
  std::string p = Join(path, key);
  if (it == obj.end()) Fail(where, p, "missing (required)");
  if (!it->is_string()) Fail(where, p, "must be a non-empty string, got " + JsonTypeName(*it));
  std::string s = it->get<std::string>();
  if (s.empty()) Fail(where, p, "must be a non-empty string");
  return s;
}

// Rejects fields of a closed object (odom, truth) other than `allowed`.
void OnlyFields(const json& obj, std::initializer_list<const char*> allowed,
                const std::string& where, const std::string& path) {
  for (auto it = obj.begin(); it != obj.end(); ++it) {
    bool known = false;
    std::string names;
    for (const char* a : allowed) {
      known = known || it.key() == a;
      names += names.empty() ? a : std::string(", ") + a;
    }
    if (!known) Fail(where, Join(path, it.key()), "unknown field (expected " + names + ")");
  }
}

Odometry OdometryFromJson(const json& j, const std::string& where) {
  Odometry odom;
  if (j.is_null()) return odom;  // explicit "no motion information"
  if (!j.is_object()) {
    Fail(where, "odom", "must be {v, w, dt}, {dx, dy, dtheta} or null, got " + JsonTypeName(j));
  }
  bool velocity = j.contains("v") || j.contains("w") || j.contains("dt");
  bool increment = j.contains("dx") || j.contains("dy") || j.contains("dtheta");
  if (velocity && increment) {
    Fail(where, "odom",
         "mixes velocity {v, w, dt} and increment {dx, dy, dtheta} fields; use one form");
  }
  if (velocity) {
    OnlyFields(j, {"v", "w", "dt"}, where, "odom");
    odom.kind = Odometry::Kind::kVelocity;
    odom.v = RequiredNumber(j, "v", where, "odom");
    odom.w = RequiredNumber(j, "w", where, "odom");
    odom.dt = RequiredNumber(j, "dt", where, "odom", Bound::kNonNegative);
  } else if (increment) {
    OnlyFields(j, {"dx", "dy", "dtheta"}, where, "odom");
    odom.kind = Odometry::Kind::kIncrement;
    odom.dx = RequiredNumber(j, "dx", where, "odom");
    odom.dy = RequiredNumber(j, "dy", where, "odom");
    odom.dtheta = RequiredNumber(j, "dtheta", where, "odom");
  } else {
    Fail(where, "odom", "must be {v, w, dt}, {dx, dy, dtheta} or null, got an empty object");
  }
  return odom;
}

Detection DetectionFromJson(const json& j, const std::string& where, const std::string& path) {
  if (!j.is_object()) Fail(where, path, "must be an object, got " + JsonTypeName(j));
  Detection d;
  d.id = NonEmptyString(j, "id", where, path);
  d.label = NonEmptyString(j, "label", where, path);
  d.score = RequiredNumber(j, "score", where, path, Bound::kUnitInterval);
  d.range = RequiredNumber(j, "range", where, path, Bound::kNonNegative);
  d.bearing = RequiredNumber(j, "bearing", where, path);
  if (auto it = j.find("z"); it != j.end())
    d.z = NumberValue(*it, where, Join(path, "z"), Bound::kAny);
  if (auto it = j.find("height_px"); it != j.end()) {
    d.height_px = NumberValue(*it, where, Join(path, "height_px"), Bound::kNonNegative);
  }
  for (auto it = j.begin(); it != j.end(); ++it) {
    const std::string& k = it.key();
    if (k != "id" && k != "label" && k != "score" && k != "range" && k != "bearing" && k != "z" &&
        k != "height_px") {
      d.extra[k] = it.value();
    }
  }
  return d;
}

// Keys FrameToJson writes itself; extra must not shadow them.
bool IsKnownFrameKey(const std::string& k) {
  return k == "t" || k == "odom" || k == "detections" || k == "truth";
}

bool IsKnownDetectionKey(const std::string& k) {
  return k == "id" || k == "label" || k == "score" || k == "range" || k == "bearing" || k == "z" ||
         k == "height_px";
}

}  // namespace

Pose2 UnicycleIncrement(double v, double w, double dt) {
  // The arc of a constant (v, w) is a chord of length v*dt*sinc(w*dt/2) at
  // heading w*dt/2; sinc by its series near 0 keeps w -> 0 exact and stable.
  double half = 0.5 * w * dt;
  double sinc = std::abs(half) < 1e-4 ? 1.0 - half * half / 6.0 : std::sin(half) / half;
  double chord = v * dt * sinc;
  return {chord * std::cos(half), chord * std::sin(half), w * dt};
}

Pose2 ComposeIncrements(const Pose2& first, const Pose2& second) {
  double c = std::cos(first.theta), s = std::sin(first.theta);
  return {first.x + c * second.x - s * second.y, first.y + s * second.x + c * second.y,
          first.theta + second.theta};
}

Pose2 Odometry::AsIncrement() const {
  switch (kind) {
    case Kind::kVelocity:
      return UnicycleIncrement(v, this->w, dt);
    case Kind::kIncrement:
      return {dx, dy, dtheta};
    case Kind::kNone:
      break;
  }
  return {};
}

Frame FrameFromJson(const json& j, const std::string& where) {
  if (!j.is_object()) ThrowInput(where + ": a frame must be a JSON object, got " + JsonTypeName(j));
  Frame f;
  f.t = RequiredNumber(j, "t", where, "");
  if (std::abs(f.t) > kMaxLogTime) {
    std::ostringstream what;
    what << "must be within +-" << kMaxLogTime << " s (log times are seconds), got " << f.t;
    Fail(where, "t", what.str());
  }
  auto odom = j.find("odom");
  if (odom == j.end()) {
    Fail(where, "odom", "missing (required; write \"odom\": null when there is no odometry)");
  }
  f.odom = OdometryFromJson(*odom, where);

  auto dets = j.find("detections");
  if (dets == j.end()) Fail(where, "detections", "missing (required; may be [])");
  if (!dets->is_array()) Fail(where, "detections", "must be an array, got " + JsonTypeName(*dets));
  if (dets->size() > kMaxDetectionsPerFrame)
    Fail(where, "detections",
         "holds " + std::to_string(dets->size()) + " detections, more than a frame may (" +
             std::to_string(kMaxDetectionsPerFrame) + ")");
  std::unordered_map<std::string, size_t> first_index;
  for (size_t i = 0; i < dets->size(); ++i) {
    std::string path = "detections[" + std::to_string(i) + "]";
    Detection d = DetectionFromJson((*dets)[i], where, path);
    auto [it, inserted] = first_index.emplace(d.id, i);
    if (!inserted) {
      Fail(where, path + ".id",
           "duplicate id '" + d.id + "' (also detections[" + std::to_string(it->second) + "])");
    }
    f.detections.push_back(std::move(d));
  }

  if (auto truth = j.find("truth"); truth != j.end()) {
    if (!truth->is_object()) {
      Fail(where, "truth", "must be an object {x, y, theta}, got " + JsonTypeName(*truth));
    }
    OnlyFields(*truth, {"x", "y", "theta"}, where, "truth");
    f.truth = Pose2{RequiredNumber(*truth, "x", where, "truth", Bound::kCoordinate),
                    RequiredNumber(*truth, "y", where, "truth", Bound::kCoordinate),
                    RequiredNumber(*truth, "theta", where, "truth")};
  }
  for (auto it = j.begin(); it != j.end(); ++it) {
    if (!IsKnownFrameKey(it.key())) f.extra[it.key()] = it.value();
  }
  return f;
}

json FrameToJson(const Frame& frame) {
  json j = json::object();
  // Unknown fields first so that the known ones always win.
  if (frame.extra.is_object()) {
    for (auto it = frame.extra.begin(); it != frame.extra.end(); ++it) {
      if (!IsKnownFrameKey(it.key())) j[it.key()] = it.value();
    }
  }
  j["t"] = frame.t;
  switch (frame.odom.kind) {
    case Odometry::Kind::kNone:
      j["odom"] = nullptr;
      break;
    case Odometry::Kind::kVelocity:
      j["odom"] = {{"v", frame.odom.v}, {"w", frame.odom.w}, {"dt", frame.odom.dt}};
      break;
    case Odometry::Kind::kIncrement:
      j["odom"] = {{"dx", frame.odom.dx}, {"dy", frame.odom.dy}, {"dtheta", frame.odom.dtheta}};
      break;
  }
  json dets = json::array();
  for (const Detection& d : frame.detections) {
    json dj = json::object();
    if (d.extra.is_object()) {
      for (auto it = d.extra.begin(); it != d.extra.end(); ++it) {
        if (!IsKnownDetectionKey(it.key())) dj[it.key()] = it.value();
      }
    }
    dj["id"] = d.id;
    dj["label"] = d.label;
    dj["score"] = d.score;
    dj["range"] = d.range;
    dj["bearing"] = d.bearing;
    if (d.z) dj["z"] = *d.z;
    if (d.height_px) dj["height_px"] = *d.height_px;
    dets.push_back(std::move(dj));
  }
  j["detections"] = std::move(dets);
  if (frame.truth) {
    j["truth"] = {{"x", frame.truth->x}, {"y", frame.truth->y}, {"theta", frame.truth->theta}};
  }
  // One validator serves reading and writing: what we write must read back.
  // (nlohmann stores NaN/inf as numbers, so the check sees them.)
  try {
    FrameFromJson(j, "frame at t=" + json(frame.t).dump());
  } catch (const Error& e) {
    ThrowRuntime(std::string("cannot write an invalid detection-log frame: ") + e.what());
  }
  return j;
}

void WriteFrame(std::ostream& out, const Frame& frame) { out << FrameToJson(frame).dump() << '\n'; }

struct DetectionLogReader::Impl {
  explicit Impl(const std::string& path) : lines(path, "detection log", "frame") {}
  JsonLinesReader lines;
  bool have_previous = false;
  double previous_t = 0;
  int previous_line = 0;
  std::unordered_map<std::string, int> id_lines;  // id -> line of first use
};

DetectionLogReader::DetectionLogReader(const std::string& path)
    : impl_(std::make_unique<Impl>(path)) {}

DetectionLogReader::~DetectionLogReader() = default;

bool DetectionLogReader::Next(Frame& frame) {
  Impl& s = *impl_;
  json j;
  while (s.lines.Next(j)) {
    const int line = s.lines.line();
    const std::string where = s.lines.where();
    Frame f = FrameFromJson(j, where);
    if (s.have_previous && f.t < s.previous_t) {
      Fail(where, "t",
           json(f.t).dump() + " is before the previous frame's t " + json(s.previous_t).dump() +
               " (line " + std::to_string(s.previous_line) +
               "); frames must be in non-decreasing time order");
    }
    for (size_t i = 0; i < f.detections.size(); ++i) {
      auto [it, inserted] = s.id_lines.emplace(f.detections[i].id, line);
      if (!inserted) {
        Fail(where, "detections[" + std::to_string(i) + "].id",
             "duplicate id '" + f.detections[i].id + "' (first used at line " +
                 std::to_string(it->second) + "); ids must be unique in the log");
      }
    }
    s.have_previous = true;
    s.previous_t = f.t;
    s.previous_line = line;
    f.line = line;
    frame = std::move(f);
    return true;
  }
  return false;
}

std::vector<Frame> ReadDetectionLog(const std::string& path) {
  DetectionLogReader reader(path);
  std::vector<Frame> frames;
  Frame f;
  while (reader.Next(f)) frames.push_back(std::move(f));
  return frames;
}

}  // namespace semloc::log
