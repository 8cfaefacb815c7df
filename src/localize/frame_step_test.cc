#include "localize/frame_step.h"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>

#include "localize/synthetic.h"

namespace semloc::localize {
namespace {

struct Fixture {
  ArenaSpec spec;
  map::Map map;
  std::vector<log::Frame> frames;
  ParticleFilterOptions filter;

  Fixture() {
    spec.landmarks = 12;
    spec.classes = 12;
    map = MakeArena(spec);
    frames = SimulateLog(map, RectangleLoop(spec, 1.5, 0.5, 0.2, 1), {});
    frames.resize(60);
    filter.particles = filter.max_particles = 400;
    filter.min_particles = 100;
    filter.seed = 9;
  }
};

void ExpectSameParticles(const ParticleFilter& a, const ParticleFilter& b) {
  ASSERT_EQ(a.particles().size(), b.particles().size());
  for (size_t i = 0; i < a.particles().size(); ++i) {
    EXPECT_EQ(a.particles()[i].pose.x, b.particles()[i].pose.x) << i;
    EXPECT_EQ(a.particles()[i].pose.y, b.particles()[i].pose.y) << i;
    EXPECT_EQ(a.particles()[i].pose.theta, b.particles()[i].pose.theta) << i;
    EXPECT_EQ(a.particles()[i].weight, b.particles()[i].weight) << i;
  }
}

// StepFrame is the sequence predict, BeginFrame, Update, estimate: a twin
// filter driven by those calls by hand ends in the same state, frame by frame.
TEST(FrameStepTest, IsPredictWeightResampleThenEstimate) {
  Fixture f;
  for (const char* name : {"contextual", "metric"}) {
    auto model_a = MakeMeasurementModel(name, f.map, {});
    auto model_b = MakeMeasurementModel(name, f.map, {});
    ParticleFilter a(f.map, f.filter), b(f.map, f.filter);
    a.InitGlobal();
    b.InitGlobal();
    bool resampled = false;
    for (const log::Frame& frame : f.frames) {
      FrameOutcome out = StepFrame(f.map, frame, nullptr, *model_a, a);
      b.Predict(frame.odom.AsIncrement());
      int matched = model_b->BeginFrame(frame.detections);
      UpdateResult u = b.Update(*model_b);
      Estimate est = b.ComputeEstimate();
      EXPECT_EQ(out.filtered.accepted.size(), frame.detections.size());
      EXPECT_TRUE(out.filtered.rejected.empty());
      EXPECT_EQ(out.matched, matched);
      EXPECT_EQ(out.unmatched(), 0);
      EXPECT_EQ(out.update.resampled, u.resampled);
      EXPECT_EQ(out.update.ess, u.ess);
      EXPECT_EQ(out.estimate.pose.x, est.pose.x);
      EXPECT_EQ(out.estimate.pose.y, est.pose.y);
      EXPECT_EQ(out.estimate.hypotheses.size(), est.hypotheses.size());
      EXPECT_GE(out.update_ms, 0);
      resampled = resampled || u.resampled;
    }
    ExpectSameParticles(a, b);
    EXPECT_TRUE(resampled) << name << ": the test should exercise resampling";
    // Sixty frames of sightings concentrate the global belief near the truth.
    FrameOutcome last = StepFrame(f.map, f.frames.back(), nullptr, *model_a, a);
    EXPECT_LT((last.estimate.pose.position() - f.frames.back().truth->position()).Norm(), 1.0)
        << name;
  }
}

// Rejects every detection of the frame.
class RejectAll : public filter::DetectionFilter {
 public:
  filter::FilterResult Filter(const log::Frame& frame) override {
    filter::FilterResult r;
    for (const log::Detection& d : frame.detections) r.rejected.push_back({d.id, "test"});
    return r;
  }
};

// Rejected detections never reach the model: the belief moves as if the
// frames had no detections at all.
TEST(FrameStepTest, RejectedDetectionsDoNotWeight) {
  Fixture f;
  auto model_a = MakeMeasurementModel("contextual", f.map, {});
  auto model_b = MakeMeasurementModel("contextual", f.map, {});
  ParticleFilter a(f.map, f.filter), b(f.map, f.filter);
  a.InitGlobal();
  b.InitGlobal();
  RejectAll reject;
  size_t rejected = 0, detections = 0;
  for (const log::Frame& frame : f.frames) {
    FrameOutcome out = StepFrame(f.map, frame, &reject, *model_a, a);
    log::Frame blind = frame;
    blind.detections.clear();
    FrameOutcome ref = StepFrame(f.map, blind, nullptr, *model_b, b);
    EXPECT_TRUE(out.filtered.accepted.empty());
    EXPECT_EQ(out.matched, 0);
    EXPECT_EQ(out.estimate.pose.x, ref.estimate.pose.x);
    rejected += out.filtered.rejected.size();
    detections += frame.detections.size();
  }
  EXPECT_GT(detections, 0u);
  EXPECT_EQ(rejected, detections);
  ExpectSameParticles(a, b);
}

TEST(FrameStepTest, LabelsOutsideTheMapAreUnmatched) {
  Fixture f;
  auto model = MakeMeasurementModel("contextual", f.map, {});
  ParticleFilter pf(f.map, f.filter);
  pf.InitGlobal();
  log::Frame frame = f.frames[5];
  ASSERT_FALSE(frame.detections.empty());
  log::Detection stranger;
  stranger.id = "x1";
  stranger.label = "unicorn";
  stranger.range = 2;
  frame.detections.push_back(stranger);
  FrameOutcome out = StepFrame(f.map, frame, nullptr, *model, pf);
  EXPECT_EQ(out.unmatched(), 1);
  EXPECT_EQ(out.matched, static_cast<int>(frame.detections.size()) - 1);
}

TEST(FrameStepTest, LocateEstimateOnAnEdgeAndWithoutEdges) {
  Fixture f;
  // The first edge's midpoint, heading along the edge plus 0.3 rad.
  ASSERT_FALSE(f.map.edges.empty());
  const map::Edge& e = f.map.edges[0];
  Vec2 from{f.map.nodes[e.from].x, f.map.nodes[e.from].y};
  Vec2 to{f.map.nodes[e.to].x, f.map.nodes[e.to].y};
  double direction = std::atan2(to.y - from.y, to.x - from.x);
  Pose2 pose{(from.x + to.x) / 2, (from.y + to.y) / 2, direction + 0.3};
  EstimateLocation loc = LocateEstimate(f.map, pose);
  ASSERT_GE(loc.topo.edge, 0);
  EXPECT_NEAR(loc.theta_edge, 0.3, 1e-9);
  EXPECT_NEAR(loc.topo.rho, EdgeLength(f.map, loc.topo.edge) / 2, 1e-9);
  EXPECT_GE(loc.nearest_node, 0);

  map::Map no_edges = f.map;
  no_edges.edges.clear();
  no_edges.BuildIndex();
  EstimateLocation bare = LocateEstimate(no_edges, pose);
  EXPECT_EQ(bare.topo.edge, -1);
  EXPECT_DOUBLE_EQ(bare.theta_edge, pose.theta);
  EXPECT_EQ(bare.nearest_node, f.map.NearestNode(pose.position()));
}

}  // namespace
}  // namespace semloc::localize
