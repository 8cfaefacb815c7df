#include "log/detection_log.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <numbers>
#include <sstream>

#include "common/error.h"

namespace semloc::log {
namespace {

using nlohmann::json;

// A fresh file under the test temp dir holding `text`.
std::string WriteTemp(const std::string& name, const std::string& text) {
  // One folder per process: ctest runs the cases of this binary in parallel.
  auto dir =
      std::filesystem::temp_directory_path() / ("semloc_log_test_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  std::string path = (dir / name).string();
  std::ofstream(path, std::ios::binary) << text;
  return path;
}

const char* kGoodFrame =
    R"({"t": 12.3, "odom": {"v": 0.2, "w": 0.1, "dt": 0.2}, "detections": [{"id": "d17",)"
    R"( "label": "doorplate_a", "score": 0.92, "range": 2.4, "bearing": -0.31, "z": 1.5}],)"
    R"( "truth": {"x": 3.1, "y": 7.0, "theta": 1.57}})";

// The message of the Error(kInput) that reading `text` as a one-line log
// throws ("" when it reads fine).
std::string ReadError(const std::string& text) {
  std::string path = WriteTemp("bad.jsonl", text);
  try {
    ReadDetectionLog(path);
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), Error::Kind::kInput) << e.what();
    std::string m = e.what();
    // Every message starts with the path and a line number.
    EXPECT_EQ(m.rfind(path + ":", 0), 0u) << m;
    return m.substr(path.size());
  }
  return "";
}

// `good` with the detection's field `key` set to `value` (JSON text).
std::string WithDetectionField(const std::string& key, const std::string& value) {
  json j = json::parse(kGoodFrame);
  j["detections"][0][key] = json::parse(value);
  return j.dump();
}

TEST(DetectionLog, ParsesTheDesignExample) {
  Frame f = FrameFromJson(json::parse(kGoodFrame), "x:1");
  EXPECT_DOUBLE_EQ(f.t, 12.3);
  EXPECT_EQ(f.odom.kind, Odometry::Kind::kVelocity);
  EXPECT_DOUBLE_EQ(f.odom.v, 0.2);
  EXPECT_DOUBLE_EQ(f.odom.w, 0.1);
  EXPECT_DOUBLE_EQ(f.odom.dt, 0.2);
  ASSERT_EQ(f.detections.size(), 1u);
  EXPECT_EQ(f.detections[0].id, "d17");
  EXPECT_EQ(f.detections[0].label, "doorplate_a");
  EXPECT_DOUBLE_EQ(f.detections[0].score, 0.92);
  EXPECT_DOUBLE_EQ(f.detections[0].range, 2.4);
  EXPECT_DOUBLE_EQ(f.detections[0].bearing, -0.31);
  ASSERT_TRUE(f.detections[0].z.has_value());
  EXPECT_DOUBLE_EQ(*f.detections[0].z, 1.5);
  EXPECT_FALSE(f.detections[0].height_px.has_value());
  EXPECT_TRUE(f.detections[0].extra.empty());
  ASSERT_TRUE(f.truth.has_value());
  EXPECT_DOUBLE_EQ(f.truth->theta, 1.57);
}

TEST(DetectionLog, IncrementAndNullOdometry) {
  Frame f = FrameFromJson(
      json::parse(R"({"t":0,"odom":{"dx":0.1,"dy":-0.2,"dtheta":0.3},"detections":[]})"), "x");
  EXPECT_EQ(f.odom.kind, Odometry::Kind::kIncrement);
  Pose2 inc = f.odom.AsIncrement();
  EXPECT_EQ(inc.x, 0.1);
  EXPECT_EQ(inc.y, -0.2);
  EXPECT_EQ(inc.theta, 0.3);
  Frame g = FrameFromJson(json::parse(R"({"t":0,"odom":null,"detections":[]})"), "x");
  EXPECT_EQ(g.odom.kind, Odometry::Kind::kNone);
  EXPECT_EQ(g.odom.AsIncrement().x, 0.0);
  EXPECT_FALSE(g.truth.has_value());
  EXPECT_TRUE(FrameToJson(g)["odom"].is_null());
}

TEST(DetectionLog, UnicycleIncrementIsExact) {
  // Quarter circle of radius 1 (arc length pi/2 in 1 s) ends at (1, 1, pi/2).
  Pose2 p = UnicycleIncrement(std::numbers::pi / 2, std::numbers::pi / 2, 1.0);
  EXPECT_NEAR(p.x, 1.0, 1e-12);
  EXPECT_NEAR(p.y, 1.0, 1e-12);
  EXPECT_NEAR(p.theta, std::numbers::pi / 2, 1e-12);
  // Straight line, and the w -> 0 limit agrees with it.
  Pose2 s = UnicycleIncrement(0.5, 0.0, 2.0);
  EXPECT_DOUBLE_EQ(s.x, 1.0);
  EXPECT_DOUBLE_EQ(s.y, 0.0);
  Pose2 t = UnicycleIncrement(0.5, 1e-9, 2.0);
  EXPECT_NEAR(t.x, 1.0, 1e-12);
  EXPECT_NEAR(t.y, 0.5 * 2.0 * 1e-9 * 2.0 / 2.0, 1e-15);
  // Splitting an arc in two and composing gives the same arc.
  Pose2 whole = UnicycleIncrement(0.3, -0.7, 1.5);
  Pose2 halves =
      ComposeIncrements(UnicycleIncrement(0.3, -0.7, 0.5), UnicycleIncrement(0.3, -0.7, 1.0));
  EXPECT_NEAR(whole.x, halves.x, 1e-12);
  EXPECT_NEAR(whole.y, halves.y, 1e-12);
  EXPECT_NEAR(whole.theta, halves.theta, 1e-12);
  Odometry o{Odometry::Kind::kVelocity, 0.3, -0.7, 1.5};
  EXPECT_EQ(o.AsIncrement().x, whole.x);
}

TEST(DetectionLog, RoundTripKeepsEveryFieldAndEveryDouble) {
  Frame f;
  f.t = 1248444189.599;
  f.odom.kind = Odometry::Kind::kIncrement;
  f.odom.dx = 0.1 + 0.2;  // 0.30000000000000004
  f.odom.dy = -1.0 / 3.0;
  f.odom.dtheta = std::numbers::pi;
  Detection d;
  d.id = "r1_7";
  d.label = "barcode_tube_6";
  d.score = 0.123456789012345678;
  d.range = 6.758;
  d.bearing = -std::nextafter(0.005, 1.0);
  d.z = 5e-324;  // the smallest subnormal
  d.height_px = 123.0;
  d.extra = json::parse(R"({"subject": 6, "barcode": 63, "meta": {"a": [1, "x", null]}})");
  f.detections.push_back(d);
  f.truth = Pose2{1.41277290, -3.89107760, -2.26960000};
  f.extra = json::parse(R"({"robot": 1, "note": "kept"})");

  std::ostringstream out;
  WriteFrame(out, f);
  std::string line = out.str();
  ASSERT_FALSE(line.empty());
  EXPECT_EQ(line.back(), '\n');
  EXPECT_EQ(line.find('\n'), line.size() - 1);  // exactly one line

  std::string path = WriteTemp("roundtrip.jsonl", line + line.substr(0, 0));
  std::vector<Frame> back = ReadDetectionLog(path);
  ASSERT_EQ(back.size(), 1u);
  const Frame& g = back[0];
  EXPECT_EQ(g.line, 1);
  EXPECT_EQ(g.t, f.t);
  EXPECT_EQ(g.odom.kind, f.odom.kind);
  EXPECT_EQ(g.odom.dx, f.odom.dx);
  EXPECT_EQ(g.odom.dy, f.odom.dy);
  EXPECT_EQ(g.odom.dtheta, f.odom.dtheta);
  ASSERT_EQ(g.detections.size(), 1u);
  const Detection& e = g.detections[0];
  EXPECT_EQ(e.id, d.id);
  EXPECT_EQ(e.label, d.label);
  EXPECT_EQ(e.score, d.score);
  EXPECT_EQ(e.range, d.range);
  EXPECT_EQ(e.bearing, d.bearing);
  EXPECT_EQ(e.z, d.z);
  EXPECT_EQ(e.height_px, d.height_px);
  EXPECT_EQ(e.extra, d.extra);
  ASSERT_TRUE(g.truth.has_value());
  EXPECT_EQ(g.truth->x, f.truth->x);
  EXPECT_EQ(g.truth->y, f.truth->y);
  EXPECT_EQ(g.truth->theta, f.truth->theta);
  EXPECT_EQ(g.extra, f.extra);
  // Writing what was read gives the same bytes.
  std::ostringstream again;
  WriteFrame(again, g);
  EXPECT_EQ(again.str(), line);
}

TEST(DetectionLog, UnknownFieldsArePreservedVerbatimThroughReadWrite) {
  std::string text =
      R"({"t":1,"odom":null,"robot":"r2","detections":[{"id":"a","label":"x","score":1,)"
      R"("range":0,"bearing":0,"bbox":[1,2,3,4],"why":{"k":true}}]})";
  std::string path = WriteTemp("extra.jsonl", text + "\n");
  auto frames = ReadDetectionLog(path);
  ASSERT_EQ(frames.size(), 1u);
  EXPECT_EQ(frames[0].extra, json::parse(R"({"robot":"r2"})"));
  EXPECT_EQ(frames[0].detections[0].extra, json::parse(R"({"bbox":[1,2,3,4],"why":{"k":true}})"));
  EXPECT_EQ(FrameToJson(frames[0]), json::parse(text));
}

TEST(DetectionLog, StreamingReaderSkipsBlankLinesAndCountsLines) {
  std::string text = std::string(R"({"t":1,"odom":null,"detections":[]})") + "\n\n   \r\n" +
                     R"({"t":1,"odom":{"v":0,"w":0,"dt":0},"detections":[]})" + "\r\n" +
                     R"({"t":2.5,"odom":{"v":0,"w":0,"dt":1.5},"detections":[]})";
  std::string path = WriteTemp("stream.jsonl", text);
  DetectionLogReader reader(path);
  Frame f;
  std::vector<int> lines;
  std::vector<double> ts;
  while (reader.Next(f)) {
    lines.push_back(f.line);
    ts.push_back(f.t);
  }
  EXPECT_EQ(lines, (std::vector<int>{1, 4, 5}));
  EXPECT_EQ(ts, (std::vector<double>{1, 1, 2.5}));
  EXPECT_FALSE(reader.Next(f));
  EXPECT_TRUE(ReadDetectionLog(WriteTemp("empty.jsonl", "")).empty());
}

TEST(DetectionLog, MissingFileIsInputError) {
  try {
    ReadDetectionLog("/nonexistent/dir/log.jsonl");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), Error::Kind::kInput);
    EXPECT_NE(std::string(e.what()).find("/nonexistent/dir/log.jsonl"), std::string::npos);
  }
}

struct BadCase {
  const char* name;
  std::string text;      // the log (one or more lines)
  std::string expected;  // substring of the message after the path
};

class BadInput : public ::testing::TestWithParam<BadCase> {};

TEST_P(BadInput, IsRejectedWithLineAndFieldPath) {
  const BadCase& c = GetParam();
  std::string m = ReadError(c.text);
  ASSERT_FALSE(m.empty()) << c.name << ": no error for " << c.text;
  EXPECT_NE(m.find(c.expected), std::string::npos) << c.name << ": got '" << m << "'";
}

std::string Good(double t, const std::string& id) {
  json j = json::parse(kGoodFrame);
  j["t"] = t;
  j["detections"][0]["id"] = id;
  return j.dump();
}

std::string Without(const std::string& key) {
  json j = json::parse(kGoodFrame);
  j.erase(key);
  return j.dump();
}

std::string WithField(const std::string& key, const std::string& value) {
  json j = json::parse(kGoodFrame);
  j[key] = json::parse(value);
  return j.dump();
}

std::string WithoutDetectionField(const std::string& key) {
  json j = json::parse(kGoodFrame);
  j["detections"][0].erase(key);
  return j.dump();
}

INSTANTIATE_TEST_SUITE_P(
    DetectionLog, BadInput,
    ::testing::Values(
        BadCase{"not_json", R"({"t": 1, "odom": null,, "detections": []})",
                ":1:23: error: invalid JSON"},
        BadCase{"truncated", R"({"t": 1)", ":1:8: error: invalid JSON"},
        BadCase{"not_object", "[1, 2]", ":1: a frame must be a JSON object, got an array"},
        BadCase{"bad_second_line", Good(1, "a") + "\nnope\n", ":2:2: error: invalid JSON"},
        BadCase{"missing_t", Without("t"), ":1: t: missing"},
        BadCase{"t_string", WithField("t", R"("12")"),
                ":1: t: must be a finite number, got a string"},
        BadCase{"t_bool", WithField("t", "true"), ":1: t: must be a finite number, got a boolean"},
        BadCase{"t_huge", R"({"t": 1e400, "odom": null, "detections": []})",
                ":1:11: error: invalid JSON: number overflow"},
        BadCase{"t_beyond_any_clock", WithField("t", "1e308"),
                ":1: t: must be within +-1e+12 s (log times are seconds), got 1e+308"},
        BadCase{"t_beyond_any_clock_negative", WithField("t", "-1.5e12"),
                ":1: t: must be within +-1e+12 s (log times are seconds), got -1.5e+12"},
        BadCase{"t_decreasing", Good(5, "a") + "\n" + Good(4.5, "b"),
                ":2: t: 4.5 is before the previous frame's t 5.0 (line 1)"},
        BadCase{"missing_odom", Without("odom"),
                ":1: odom: missing (required; write \"odom\": null"},
        BadCase{"odom_number", WithField("odom", "3"),
                ":1: odom: must be {v, w, dt}, {dx, dy, dtheta} or null, got a number"},
        BadCase{"odom_empty", WithField("odom", "{}"),
                ":1: odom: must be {v, w, dt}, {dx, dy, dtheta} or null, got an empty object"},
        BadCase{"odom_mixed", WithField("odom", R"({"v":1,"w":0,"dt":1,"dx":0})"),
                ":1: odom: mixes velocity"},
        BadCase{"odom_partial_velocity", WithField("odom", R"({"v":1,"w":0})"),
                ":1: odom.dt: missing"},
        BadCase{"odom_partial_increment", WithField("odom", R"({"dx":1,"dtheta":0})"),
                ":1: odom.dy: missing"},
        BadCase{"odom_unknown_field", WithField("odom", R"({"v":1,"w":0,"dt":1,"vx":2})"),
                ":1: odom.vx: unknown field"},
        BadCase{"odom_negative_dt", WithField("odom", R"({"v":1,"w":0,"dt":-0.1})"),
                ":1: odom.dt: must be a finite number >= 0, got -0.1"},
        BadCase{"odom_string_w", WithField("odom", R"({"v":1,"w":"0","dt":1})"),
                ":1: odom.w: must be a finite number, got a string"},
        BadCase{"missing_detections", Without("detections"), ":1: detections: missing"},
        BadCase{"detections_object", WithField("detections", "{}"),
                ":1: detections: must be an array, got an object"},
        BadCase{"detection_not_object", WithField("detections", "[1]"),
                ":1: detections[0]: must be an object, got a number"},
        BadCase{"missing_id", WithoutDetectionField("id"), ":1: detections[0].id: missing"},
        BadCase{"empty_id", WithDetectionField("id", R"("")"),
                ":1: detections[0].id: must be a non-empty string"},
        BadCase{"numeric_id", WithDetectionField("id", "17"),
                ":1: detections[0].id: must be a non-empty string, got a number"},
        BadCase{
            "duplicate_id_in_frame",
            WithField("detections", R"([{"id":"a","label":"x","score":1,"range":1,"bearing":0},)"
                                    R"({"id":"a","label":"y","score":1,"range":1,"bearing":0}])"),
            ":1: detections[1].id: duplicate id 'a' (also detections[0])"},
        BadCase{"duplicate_id_across_log", Good(1, "a") + "\n" + Good(2, "b") + "\n" + Good(3, "a"),
                ":3: detections[0].id: duplicate id 'a' (first used at line 1)"},
        BadCase{"missing_label", WithoutDetectionField("label"),
                ":1: detections[0].label: missing"},
        BadCase{"empty_label", WithDetectionField("label", R"("")"),
                ":1: detections[0].label: must be a non-empty string"},
        BadCase{"missing_score", WithoutDetectionField("score"),
                ":1: detections[0].score: missing"},
        BadCase{"score_above_one", WithDetectionField("score", "1.01"),
                ":1: detections[0].score: must be a number in [0, 1], got 1.01"},
        BadCase{"score_negative", WithDetectionField("score", "-0.5"),
                ":1: detections[0].score: must be a number in [0, 1], got -0.5"},
        BadCase{"score_string", WithDetectionField("score", R"("high")"),
                ":1: detections[0].score: must be a number in [0, 1], got a string"},
        BadCase{"missing_range", WithoutDetectionField("range"),
                ":1: detections[0].range: missing"},
        BadCase{"negative_range", WithDetectionField("range", "-1"),
                ":1: detections[0].range: must be a finite number >= 0, got -1"},
        BadCase{"bool_range", WithDetectionField("range", "false"),
                ":1: detections[0].range: must be a finite number >= 0, got a boolean"},
        BadCase{"null_range", WithDetectionField("range", "null"),
                ":1: detections[0].range: must be a finite number >= 0, got null"},
        BadCase{"missing_bearing", WithoutDetectionField("bearing"),
                ":1: detections[0].bearing: missing"},
        BadCase{"null_bearing", WithDetectionField("bearing", "null"),
                ":1: detections[0].bearing: must be a finite number, got null"},
        BadCase{"bearing_array", WithDetectionField("bearing", "[0]"),
                ":1: detections[0].bearing: must be a finite number, got an array"},
        BadCase{"z_string", WithDetectionField("z", R"("1.5")"),
                ":1: detections[0].z: must be a finite number, got a string"},
        BadCase{"height_px_negative", WithDetectionField("height_px", "-3"),
                ":1: detections[0].height_px: must be a finite number >= 0"},
        BadCase{"truth_array", WithField("truth", "[1,2,3]"),
                ":1: truth: must be an object {x, y, theta}, got an array"},
        BadCase{"truth_missing_theta", WithField("truth", R"({"x":1,"y":2})"),
                ":1: truth.theta: missing"},
        BadCase{"truth_missing_x", WithField("truth", R"({"y":2,"theta":0})"),
                ":1: truth.x: missing"},
        BadCase{"truth_unknown_field", WithField("truth", R"({"x":1,"y":2,"theta":0,"z":0})"),
                ":1: truth.z: unknown field"},
        BadCase{"truth_string", WithField("truth", R"({"x":1,"y":"1","theta":0})"),
                ":1: truth.y: must be a coordinate within +-1e+07 m, got a string"},
        BadCase{"too_many_detections",
                [] {
                  std::string dets;
                  for (size_t i = 0; i <= kMaxDetectionsPerFrame; ++i)
                    dets += std::string(i ? "," : "") + R"({"id":"d)" + std::to_string(i) +
                            R"(","label":"x","score":1,"range":1,"bearing":0})";
                  return R"({"t":0,"odom":null,"detections":[)" + dets + "]}";
                }(),
                ":1: detections: holds 257 detections, more than a frame may (256)"},
        BadCase{"truth_far_off", WithField("truth", R"({"x":1e300,"y":1,"theta":0})"),
                ":1: truth.x: must be a coordinate within +-1e+07 m, got 1e+300"}),
    [](const ::testing::TestParamInfo<BadCase>& info) { return std::string(info.param.name); });

// JSON text cannot spell NaN or infinity (1e999 overflows, see BadInput), but
// a json value built in memory can hold them: FrameFromJson rejects them too.
TEST(DetectionLog, NonFiniteNumbersInMemoryAreRejected) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  struct Case {
    std::function<void(json&)> edit;
    std::string expected;
  };
  std::vector<Case> cases = {
      {[&](json& j) { j["t"] = nan; }, "w: t: must be a finite number, got nan"},
      {[&](json& j) { j["detections"][0]["range"] = nan; },
       "w: detections[0].range: must be a finite number >= 0, got nan"},
      {[&](json& j) { j["detections"][0]["range"] = inf; },
       "w: detections[0].range: must be a finite number >= 0, got inf"},
      {[&](json& j) { j["detections"][0]["bearing"] = -inf; },
       "w: detections[0].bearing: must be a finite number, got -inf"},
      {[&](json& j) { j["detections"][0]["score"] = nan; },
       "w: detections[0].score: must be a number in [0, 1], got nan"},
      {[&](json& j) { j["odom"]["dt"] = inf; },
       "w: odom.dt: must be a finite number >= 0, got inf"},
      {[&](json& j) { j["truth"]["theta"] = nan; },
       "w: truth.theta: must be a finite number, got nan"},
  };
  for (const Case& c : cases) {
    json j = json::parse(kGoodFrame);
    c.edit(j);
    try {
      FrameFromJson(j, "w");
      ADD_FAILURE() << "no error for " << c.expected;
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), Error::Kind::kInput);
      EXPECT_EQ(std::string(e.what()), c.expected);
    }
  }
}

TEST(DetectionLog, WritingAnInvalidFrameThrowsInsteadOfWritingIt) {
  Frame f;
  f.odom.kind = Odometry::Kind::kNone;
  Detection d;
  d.id = "a";
  d.label = "x";
  d.range = std::numeric_limits<double>::quiet_NaN();
  f.detections.push_back(d);
  std::ostringstream out;
  try {
    WriteFrame(out, f);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), Error::Kind::kRuntime);
    EXPECT_NE(std::string(e.what()).find("detections[0].range"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(out.str().empty());
  f.detections[0].range = 1;
  f.detections[0].label = "";
  EXPECT_THROW(FrameToJson(f), Error);
}

TEST(DetectionLog, ExtraCannotShadowKnownFields) {
  Frame f;
  f.t = 2;
  f.extra = json::parse(R"({"t": "bogus", "keep": 1})");
  Detection d;
  d.id = "a";
  d.label = "x";
  d.extra = json::parse(R"({"range": -5, "keep": 2})");
  f.detections.push_back(d);
  json j = FrameToJson(f);
  EXPECT_EQ(j["t"], 2);
  EXPECT_EQ(j["keep"], 1);
  EXPECT_EQ(j["detections"][0]["range"], 0);
  EXPECT_EQ(j["detections"][0]["keep"], 2);
}

}  // namespace
}  // namespace semloc::log
