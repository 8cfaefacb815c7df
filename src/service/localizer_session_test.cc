#include "service/localizer_session.h"

#include <gtest/gtest.h>

#include <memory>
#include <vector>

#include "filter/plausibility_filter.h"
#include "support/process.h"

namespace semloc::service {
namespace {

using semloc::testing::SourcePath;

localize::RunOptions SmallRun() {
  localize::RunOptions o;
  o.filter.particles = 300;
  o.filter.min_particles = 100;
  o.filter.max_particles = 300;
  o.filter.seed = 5;
  return o;
}

class LocalizerSessionTest : public ::testing::Test {
 protected:
  void SetUp() override {
    map_ = std::make_unique<map::Map>(map::LoadMap(SourcePath("data/maps/mrclam.json")));
    frames_ = log::ReadDetectionLog(SourcePath("data/logs/mrclam6_robot1_60s.jsonl"));
    frames_.resize(40);
  }
  std::unique_ptr<map::Map> map_;
  std::vector<log::Frame> frames_;
};

TEST_F(LocalizerSessionTest, StepsLikeTheRunnerAndIsDeterministic) {
  LocalizerSession a(*map_, SmallRun(), nullptr);
  LocalizerSession b(*map_, SmallRun(), nullptr);
  double first_entropy = a.filter().Entropy();
  for (const log::Frame& f : frames_) {
    localize::FrameOutcome sa = a.Step(f);
    localize::FrameOutcome sb = b.Step(f);
    EXPECT_EQ(sa.filtered.accepted.size(), f.detections.size());
    EXPECT_EQ(sa.matched, sb.matched);
  }
  EXPECT_EQ(a.frames(), frames_.size());
  EXPECT_EQ(a.Summary(), b.Summary());
  // Forty frames of landmark sightings concentrate a global belief.
  EXPECT_LT(a.filter().Entropy(), first_entropy);
  nlohmann::json s = a.Summary();
  EXPECT_DOUBLE_EQ(s["t"].get<double>(), frames_.back().t);
  EXPECT_TRUE(s["location"]["node"].is_string());
  EXPECT_FALSE(s["hypotheses"].empty());
  localize::BeliefFile belief = a.Belief();
  EXPECT_EQ(belief.map, map_->name);
  EXPECT_EQ(belief.particles.size(), a.filter().particles().size());
}

TEST_F(LocalizerSessionTest, FilterRejectionsAreReportedAndNotUsed) {
  auto filter = std::make_unique<filter::PlausibilityFilter>(*map_);
  LocalizerSession s(*map_, SmallRun(), std::move(filter));
  log::Frame f = frames_[1];
  log::Detection bogus;
  bogus.id = "bogus1";
  bogus.label = "no_such_class";
  bogus.range = 2;
  f.detections.push_back(bogus);
  localize::FrameOutcome step = s.Step(f);
  nlohmann::json j = FrameStepJson(step);
  bool rejected = false;
  for (const auto& r : j["rejected"]) rejected = rejected || r["id"] == "bogus1";
  EXPECT_TRUE(rejected) << j.dump();
  for (const auto& id : j["accepted"]) EXPECT_NE(id, "bogus1");
}

TEST_F(LocalizerSessionTest, ResetAroundAPose) {
  LocalizerSession s(*map_, SmallRun(), nullptr);
  s.Step(frames_[0]);
  s.InitAround(*frames_[0].truth, 0.1, 0.05);
  EXPECT_EQ(s.frames(), 0u);
  nlohmann::json sum = s.Summary();
  EXPECT_NEAR(sum["estimate"]["x"].get<double>(), frames_[0].truth->x, 0.2);
  EXPECT_NEAR(sum["estimate"]["y"].get<double>(), frames_[0].truth->y, 0.2);
}

}  // namespace
}  // namespace semloc::service
