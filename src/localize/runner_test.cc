#include "localize/runner.h"

#include <gtest/gtest.h>

#include <sstream>

#include "common/error.h"
#include "localize/synthetic.h"

namespace semloc::localize {
namespace {

struct Scenario {
  ArenaSpec spec;
  map::Map map;
  std::vector<log::Frame> frames;
};

// 10 x 8 m arena, 12 landmarks of 12 classes, two laps of a loop 1.5 m inside
// the walls at 0.5 m/s (about 100 s of log), detections with 0.1 m / 0.03 rad
// noise.
Scenario MakeScenario(int classes) {
  Scenario s;
  s.spec.landmarks = 12;
  s.spec.classes = classes;
  s.map = MakeArena(s.spec);
  s.frames = SimulateLog(s.map, RectangleLoop(s.spec, 1.5, 0.5, 0.2, 2), {});
  return s;
}

RunOptions Options(const std::string& model, InitMode init) {
  RunOptions o;
  o.model = model;
  o.init = init;
  o.filter.particles = o.filter.max_particles = 1500;
  o.filter.seed = 3;
  return o;
}

TEST(RunnerTest, GlobalInitConvergesToTheRightNodeBothModels) {
  Scenario s = MakeScenario(12);
  for (const char* model : {"contextual", "metric"}) {
    RunMetrics m =
        RunLocalization(s.map, s.frames, "synthetic", Options(model, InitMode::kGlobal), nullptr);
    EXPECT_TRUE(m.converged) << model;
    ASSERT_TRUE(m.time_to_converge_s.has_value()) << model;
    EXPECT_LT(*m.time_to_converge_s, 30.0) << model;
    EXPECT_LT(*m.ate_rmse_converged_m, 0.6) << model;
    ASSERT_TRUE(m.node_accuracy.has_value()) << model;
    EXPECT_GT(*m.node_accuracy, 0.7) << model;
    EXPECT_EQ(m.frames, static_cast<int>(s.frames.size()));
    EXPECT_EQ(m.detections_unmatched, 0);
  }
}

TEST(RunnerTest, TruthInitTracks) {
  Scenario s = MakeScenario(12);
  RunMetrics m =
      RunLocalization(s.map, s.frames, "synthetic", Options("metric", InitMode::kTruth), nullptr);
  EXPECT_TRUE(m.converged);
  EXPECT_DOUBLE_EQ(*m.time_to_converge_s, 0.0);
  ASSERT_TRUE(m.ate_rmse_m.has_value());
  EXPECT_LT(*m.ate_rmse_m, 0.3);
}

TEST(RunnerTest, SameSeedSameTrajectory) {
  Scenario s = MakeScenario(4);
  std::ostringstream a, b, c;
  RunOptions o = Options("contextual", InitMode::kGlobal);
  RunLocalization(s.map, s.frames, "synthetic", o, nullptr, &a);
  RunLocalization(s.map, s.frames, "synthetic", o, nullptr, &b);
  o.filter.seed = 4;
  RunLocalization(s.map, s.frames, "synthetic", o, nullptr, &c);
  EXPECT_EQ(a.str(), b.str());
  EXPECT_NE(a.str(), c.str());
  EXPECT_EQ(a.str().rfind("t,x,y,theta,node,edge,rho,theta_edge,entropy,n_particles,truth_x,", 0),
            0u);
}

// Rejects every other detection, to check the runner's bookkeeping.
class EveryOther : public filter::DetectionFilter {
 public:
  filter::FilterResult Filter(const log::Frame& frame) override {
    filter::FilterResult r;
    for (const log::Detection& d : frame.detections) {
      if (n_++ % 2)
        r.rejected.push_back({d.id, "test"});
      else
        r.accepted.push_back(d);
    }
    return r;
  }

 private:
  int n_ = 0;
};

TEST(RunnerTest, RejectedDetectionsAreCountedAndUnknownLabelsUnmatched) {
  Scenario s = MakeScenario(12);
  s.frames.resize(50);
  int total = 0;
  for (log::Frame& f : s.frames) {
    log::Detection robot;
    robot.id = "r" + std::to_string(f.t);
    robot.label = "robot";
    robot.range = 2;
    f.detections.push_back(robot);
    total += static_cast<int>(f.detections.size());
  }
  EveryOther filter;
  RunMetrics m = RunLocalization(s.map, s.frames, "synthetic",
                                 Options("contextual", InitMode::kTruth), &filter);
  EXPECT_EQ(m.detections_in, total);
  EXPECT_EQ(m.detections_rejected, total / 2);
  EXPECT_GT(m.detections_unmatched, 0);
  RunMetrics unfiltered = RunLocalization(s.map, s.frames, "synthetic",
                                          Options("contextual", InitMode::kTruth), nullptr);
  EXPECT_EQ(unfiltered.detections_rejected, 0);
  EXPECT_EQ(unfiltered.detections_unmatched, 50);
}

TEST(RunnerTest, TruthInitWithoutTruthIsAnInputError) {
  Scenario s = MakeScenario(12);
  for (log::Frame& f : s.frames) f.truth.reset();
  EXPECT_THROW(
      RunLocalization(s.map, s.frames, "x.jsonl", Options("metric", InitMode::kTruth), nullptr),
      Error);
}

}  // namespace
}  // namespace semloc::localize
