#include "sim/simulator.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <numbers>
#include <set>
#include <sstream>

#include "common/error.h"
#include "log/detection_log.h"
#include "map/map.h"
#include "support/process.h"

namespace semloc::sim {
namespace {

using testing::MakeTempDir;
using testing::SourcePath;
using testing::WriteFile;

map::Map PaperMap() { return map::LoadMap(SourcePath("data/maps/paper_corridor.json")); }

plan::Action Forward(int steps) {
  plan::Action a;
  a.kind = plan::Action::Kind::kForward;
  a.steps = steps;
  a.name = "forward_" + std::to_string(steps);
  return a;
}
plan::Action Turn(int sector) {
  plan::Action a;
  a.kind = plan::Action::Kind::kTurn;
  a.sector = sector;
  a.name = "turn_" + std::to_string(sector);
  return a;
}

TEST(SimulatorTest, NoiseFreeReportsExactlyTheVisibleLandmarks) {
  map::Map m = PaperMap();
  Simulator sim(m, SimulatorOptions::NoiseFree(), 3);
  int checked = 0;
  for (int n = 0; n < static_cast<int>(m.nodes.size()); n += 3)
    for (int k = 0; k < 8; ++k) {
      Pose2 pose{m.nodes[n].x, m.nodes[n].y, k * std::numbers::pi / 4};
      sim.Reset(pose);
      log::Frame f = sim.Observe();
      std::vector<int> visible = m.VisibleLandmarks(pose);
      ASSERT_EQ(f.detections.size(), visible.size());
      for (const log::Detection& d : f.detections) {
        bool found = false;
        for (int i : visible) {
          const map::Landmark& l = m.landmarks[i];
          Vec2 p{l.x, l.y};
          if (std::abs((p - pose.position()).Norm() - d.range) < 1e-9 &&
              std::abs(AngleDiff(BearingTo(pose, p), d.bearing)) < 1e-9) {
            EXPECT_EQ(d.label, l.cls);
            ASSERT_TRUE(d.z.has_value());
            EXPECT_DOUBLE_EQ(*d.z, l.z);
            found = true;
          }
        }
        EXPECT_TRUE(found) << d.label << " at " << d.range;
        ++checked;
      }
      ASSERT_TRUE(f.truth.has_value());
      EXPECT_DOUBLE_EQ(f.truth->x, pose.x);
    }
  EXPECT_GT(checked, 10);
  EXPECT_EQ(sim.false_positives() + sim.implausible() + sim.misclassified(), 0);
}

TEST(SimulatorTest, NoiseFreeMotionIsExactAndStopsAtWalls) {
  map::Map m = PaperMap();
  Simulator sim(m, SimulatorOptions::NoiseFree(), 1);
  // West corridor (x = 1), facing north: 3 steps are free.
  sim.Reset({1.0, 4.0, std::numbers::pi / 2});
  StepResult s = sim.Execute(Forward(3));
  EXPECT_FALSE(s.blocked);
  EXPECT_NEAR(sim.pose().x, 1.0, 1e-9);
  EXPECT_NEAR(sim.pose().y, 7.0, 1e-9);
  EXPECT_EQ(s.frame.odom.kind, log::Odometry::Kind::kIncrement);
  EXPECT_NEAR(s.frame.odom.dx, 3.0, 1e-9);
  // Turn right (sector 6 = -pi/2): facing east, towards the inner wall at x = 2.
  s = sim.Execute(Turn(6));
  EXPECT_NEAR(AngleDiff(sim.pose().theta, 0.0), 0.0, 1e-9);
  EXPECT_NEAR(s.frame.odom.dtheta, NormalizeAngle(6 * std::numbers::pi / 4), 1e-9);
  s = sim.Execute(Forward(2));
  EXPECT_TRUE(s.blocked);
  EXPECT_LT(sim.pose().x, 2.0);
  EXPECT_GT(sim.pose().x, 1.0);
  EXPECT_TRUE(m.InFreeSpace(sim.pose().position()));
  // The odometry says how far the wheels went, not the command.
  EXPECT_NEAR(s.frame.odom.dx, sim.pose().x - 1.0, 1e-9);
  EXPECT_GT(s.frame.t, 0);
}

// Corridor mode: the robot turns onto the corridor's axis, then drives; the
// odometry holds both (an increment whose direction and rotation are the turn).
TEST(SimulatorTest, ForwardAlongTheCorridorTurnsOntoItsAxisAndSaysSo) {
  map::Map m = PaperMap();
  Simulator sim(m, SimulatorOptions::NoiseFree(), 1);
  sim.Reset({1.0, 4.0, std::numbers::pi / 2 - 0.3});  // west corridor, 17 degrees off north
  plan::Action forward = Forward(3);
  forward.along_corridor = true;
  StepResult s = sim.Execute(forward);
  EXPECT_FALSE(s.blocked);
  EXPECT_NEAR(sim.pose().x, 1.0, 1e-9);
  EXPECT_NEAR(sim.pose().y, 7.0, 1e-9);
  EXPECT_NEAR(sim.pose().theta, std::numbers::pi / 2, 1e-9);
  EXPECT_NEAR(s.frame.odom.dtheta, 0.3, 1e-9);
  EXPECT_NEAR(s.frame.odom.dx, 3 * std::cos(0.3), 1e-9);
  EXPECT_NEAR(s.frame.odom.dy, 3 * std::sin(0.3), 1e-9);
  // Blocked at the corridor's north end: the turn is made, the drive is cut short.
  sim.Reset({1.0, 24.0, std::numbers::pi / 2 + 0.2});
  s = sim.Execute(forward);
  EXPECT_TRUE(s.blocked);
  EXPECT_NEAR(sim.pose().theta, std::numbers::pi / 2, 1e-9);
  EXPECT_NEAR(s.frame.odom.dtheta, -0.2, 1e-9);
  EXPECT_LT(sim.pose().y, 26.5);
  EXPECT_NEAR(std::hypot(s.frame.odom.dx, s.frame.odom.dy), sim.pose().y - 24.0, 1e-9);
  EXPECT_NEAR(sim.pose().x, 1.0, 1e-9);
}

TEST(SimulatorTest, NoisyRobotNeverLeavesTheFreeSpace) {
  map::Map m = PaperMap();
  SimulatorOptions o;
  o.odometry = {0.3, 0.3, 0.3, 0.3};
  Simulator sim(m, o, 9);
  sim.Reset(sim.RandomStart());
  for (int i = 0; i < 200; ++i) {
    sim.Execute(i % 4 == 3 ? Turn(1 + i % 7) : Forward(1 + i % 3));
    ASSERT_TRUE(m.InFreeSpace(sim.pose().position())) << i;
  }
}

std::string Dump(Simulator& sim, int steps) {
  std::ostringstream out;
  sim.Reset(sim.RandomStart());
  log::WriteFrame(out, sim.Observe());
  for (int i = 0; i < steps; ++i)
    log::WriteFrame(out, sim.Execute(i % 3 ? Forward(1) : Turn(2)).frame);
  return out.str();
}

TEST(SimulatorTest, SameSeedSameLogOtherSeedOtherLog) {
  map::Map m = PaperMap();
  Simulator a(m, {}, 5), b(m, {}, 5), c(m, {}, 6);
  std::string da = Dump(a, 20);
  EXPECT_EQ(da, Dump(b, 20));
  EXPECT_NE(da, Dump(c, 20));
}

// The oracle policy's outcomes: a copy draws what the original draws, a
// reseeded copy draws other noise, the same for the same seed.
TEST(SimulatorTest, ACopyRepeatsTheOriginalUntilReseeded) {
  map::Map m = PaperMap();
  Simulator original(m, {}, 5);
  original.Reset(original.RandomStart());
  Simulator copy = original, reseeded = original, reseeded_too = original;
  reseeded.Reseed(11);
  reseeded_too.Reseed(11);
  auto run = [](Simulator& sim) {
    std::ostringstream out;
    for (int i = 0; i < 20; ++i)
      log::WriteFrame(out, sim.Execute(i % 3 ? Forward(1) : Turn(2)).frame);
    return out.str();
  };
  const std::string drawn = run(original);
  EXPECT_EQ(drawn, run(copy));
  const std::string fresh = run(reseeded);
  EXPECT_NE(drawn, fresh);
  EXPECT_EQ(fresh, run(reseeded_too));
}

TEST(SimulatorTest, WrittenLogReadsBackWithTruth) {
  map::Map m = PaperMap();
  Simulator sim(m, {}, 2);
  std::string dir = MakeTempDir("sim_log");
  std::string path = dir + "/log.jsonl";
  WriteFile(path, Dump(sim, 30));
  std::vector<log::Frame> frames = log::ReadDetectionLog(path);
  ASSERT_EQ(frames.size(), 31u);
  EXPECT_EQ(frames[0].odom.kind, log::Odometry::Kind::kNone);
  std::set<std::string> ids;
  for (const log::Frame& f : frames) {
    ASSERT_TRUE(f.truth.has_value());
    for (const log::Detection& d : f.detections) EXPECT_TRUE(ids.insert(d.id).second) << d.id;
  }
  EXPECT_GT(ids.size(), 10u);
}

TEST(SimulatorTest, MisclassificationAlwaysNamesAnotherClassOfTheMap) {
  map::Map m = PaperMap();
  SimulatorOptions o = SimulatorOptions::NoiseFree();
  o.p_misclass = 1.0;
  Simulator sim(m, o, 4);
  Pose2 pose{1.0, 4.0625, 0.0};  // n3 facing east: the Type A doorplate da1
  sim.Reset(pose);
  log::Frame f = sim.Observe();
  ASSERT_FALSE(f.detections.empty());
  for (const log::Detection& d : f.detections) {
    EXPECT_NE(d.label, "doorplate_a");
    bool of_map = false;
    for (const map::Landmark& l : m.landmarks) of_map |= l.cls == d.label;
    EXPECT_TRUE(of_map) << d.label;
  }
  EXPECT_EQ(sim.misclassified(), static_cast<int>(f.detections.size()));
}

TEST(SimulatorTest, DetectionProbabilityFallsWithRange) {
  map::Map m = PaperMap();
  SimulatorOptions o = SimulatorOptions::NoiseFree();
  o.p_detect_near = 1.0;
  o.p_detect_far = 0.0;
  Simulator sim(m, o, 8);
  // Count how often a near and a far landmark are reported.
  int near_hits = 0, far_hits = 0, near_seen = 0, far_seen = 0;
  for (int n = 0; n < static_cast<int>(m.nodes.size()); ++n)
    for (int k = 0; k < 8; ++k) {
      Pose2 pose{m.nodes[n].x, m.nodes[n].y, k * std::numbers::pi / 4};
      for (int i : m.VisibleLandmarks(pose)) {
        double r = (Vec2{m.landmarks[i].x, m.landmarks[i].y} - pose.position()).Norm();
        (r < 3 ? near_seen : far_seen) += 20;
      }
      sim.Reset(pose);
      for (int rep = 0; rep < 20; ++rep)
        for (const log::Detection& d : sim.Observe().detections)
          (d.range < 3 ? near_hits : far_hits)++;
    }
  ASSERT_GT(near_seen, 0);
  ASSERT_GT(far_seen, 0);
  EXPECT_GT(static_cast<double>(near_hits) / near_seen, static_cast<double>(far_hits) / far_seen);
}

TEST(SimulatorTest, DetectionProbabilityComesFromTheMapUnlessOverridden) {
  map::Map m = PaperMap();
  m.camera.p_detect_near = 0.8;
  m.camera.p_detect_far = 0.3;
  Simulator from_map(m, {}, 1);
  EXPECT_DOUBLE_EQ(from_map.sensor().p_detect_near, 0.8);
  EXPECT_DOUBLE_EQ(from_map.sensor().p_detect_far, 0.3);
  SimulatorOptions o;
  o.p_detect_near = 1.0;  // an option overrides the map, field by field
  Simulator overridden(m, o, 1);
  EXPECT_DOUBLE_EQ(overridden.sensor().p_detect_near, 1.0);
  EXPECT_DOUBLE_EQ(overridden.sensor().p_detect_far, 0.3);
  map::Map unknown = m;
  unknown.camera.p_detect_near = unknown.camera.p_detect_far = 0;
  Simulator defaults(unknown, {}, 1);
  EXPECT_DOUBLE_EQ(defaults.sensor().p_detect_near, kDefaultPDetectNear);
  EXPECT_DOUBLE_EQ(defaults.sensor().p_detect_far, kDefaultPDetectFar);
  // Noise-free mode sets both to 1 explicitly: it detects everything on any map.
  Simulator exact(m, SimulatorOptions::NoiseFree(), 1);
  EXPECT_DOUBLE_EQ(exact.sensor().p_detect_far, 1.0);
  o.p_detect_far = 1.5;
  EXPECT_THROW(Simulator(m, o, 1), Error);
}

TEST(SimulatorTest, DetectsWithTheMapsProbability) {
  // The map says 0.3 at every range; an otherwise noise-free camera reports
  // about 30% of the landmarks in view.
  map::Map m = PaperMap();
  m.camera.p_detect_near = m.camera.p_detect_far = 0.3;
  SimulatorOptions o = SimulatorOptions::NoiseFree();
  o.p_detect_near.reset();
  o.p_detect_far.reset();
  Simulator sim(m, o, 9);
  int seen = 0, reported = 0;
  for (int n = 0; n < static_cast<int>(m.nodes.size()); ++n)
    for (int k = 0; k < 8; ++k) {
      Pose2 pose{m.nodes[n].x, m.nodes[n].y, k * std::numbers::pi / 4};
      sim.Reset(pose);
      for (int rep = 0; rep < 10; ++rep) {
        seen += static_cast<int>(m.VisibleLandmarks(pose).size());
        reported += static_cast<int>(sim.Observe().detections.size());
      }
    }
  ASSERT_GT(seen, 1000);
  EXPECT_NEAR(static_cast<double>(reported) / seen, 0.3, 0.04);
}

TEST(SimulatorTest, EveryImplausibleKindIsProduced) {
  map::Map m = PaperMap();
  SimulatorOptions o = SimulatorOptions::NoiseFree();
  o.p_implausible = 1.0;
  Simulator sim(m, o, 12);
  sim.Reset({1.0, 1.0, 0.0});
  bool unknown = false, moving = false, floating = false, fov = false, range = false, size = false;
  for (int i = 0; i < 200; ++i) {
    log::Frame f = sim.Observe();
    for (const log::Detection& d : f.detections) {
      unknown |= d.label == "unidentified_object";
      moving |= d.label == "robot";
      floating |= d.z && (*d.z < 0 || *d.z > 3.5);
      fov |= std::abs(d.bearing) > m.camera.fov / 2 + 0.2;
      range |= d.range > m.camera.max_range * 1.5;
      size |= d.height_px.has_value();
    }
  }
  EXPECT_TRUE(unknown && moving && floating && fov && range && size);
  EXPECT_EQ(sim.implausible(), 200);
}

TEST(SimulatorTest, RejectsBadOptions) {
  map::Map m = PaperMap();
  SimulatorOptions o;
  o.p_misclass = 1.5;
  EXPECT_THROW(Simulator(m, o, 1), Error);
  o = {};
  o.false_positive_rate = -1;
  EXPECT_THROW(Simulator(m, o, 1), Error);
  o.false_positive_rate = 1e300;  // hung the simulator (Poisson mean beyond int)
  EXPECT_THROW(Simulator(m, o, 1), Error);
  o.false_positive_rate = kMaxFalsePositiveRate;
  EXPECT_NO_THROW(Simulator(m, o, 1));
  map::Map empty = m;
  empty.landmarks.clear();
  EXPECT_THROW(Simulator(empty, {}, 1), Error);
}

}  // namespace
}  // namespace semloc::sim
