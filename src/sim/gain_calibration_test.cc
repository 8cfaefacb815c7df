#include "sim/gain_calibration.h"

#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "common/error.h"
#include "contextmap/contextual_map.h"
#include "support/process.h"

namespace semloc::sim {
namespace {

class GainCalibrationTest : public ::testing::Test {
 protected:
  void SetUp() override {
    map_ = map::LoadMap(testing::SourcePath("data/maps/paper_corridor.json"));
    cm_ = contextmap::ContextualMap::Build(map_, testing::SourcePath("rules"));
    predictor_ = std::make_unique<plan::ObservationPredictor>(*cm_);
    options_.rules_dir = testing::SourcePath("rules");
    options_.filter.particles = options_.filter.max_particles = 300;
    options_.filter.min_particles = 100;
    calibration_.beliefs = 2;
    calibration_.draws = 3;
  }
  map::Map map_;
  std::unique_ptr<contextmap::ContextualMap> cm_;
  std::unique_ptr<plan::ObservationPredictor> predictor_;
  ClosedLoopOptions options_;
  GainCalibrationOptions calibration_;
};

TEST_F(GainCalibrationTest, ScoresEveryActionOfEveryBeliefAndAveragesByKind) {
  const GainCalibration c = CalibrateGains(map_, *predictor_, options_, calibration_);
  const size_t actions = plan::MakeActions(map_, options_.planner.actions).size();
  ASSERT_EQ(c.rows.size(), 2 * actions);
  double forward_expected = 0, turn_bayes = 0;
  int forwards = 0, turns = 0;
  for (int b = 0; b < 2; ++b) {
    std::set<std::string> names;
    for (size_t i = 0; i < actions; ++i) {
      const ActionCalibration& row = c.rows[b * actions + i];
      EXPECT_EQ(row.belief, b);
      names.insert(row.action);
      EXPECT_GE(row.expected_gain, -1e-9) << row.action;  // mutual information
      EXPECT_TRUE(std::isfinite(row.realised_filter) && std::isfinite(row.realised_bayes));
      EXPECT_GT(row.belief_entropy, 0);
      if (row.turn) {
        ++turns;
        turn_bayes += row.realised_bayes;
      } else {
        ++forwards;
        forward_expected += row.expected_gain;
      }
    }
    EXPECT_EQ(names.size(), actions);  // each action once per belief
  }
  EXPECT_EQ(c.forward.actions, forwards);
  EXPECT_EQ(c.turn.actions, turns);
  EXPECT_NEAR(c.forward.expected, forward_expected / forwards, 1e-12);
  EXPECT_NEAR(c.turn.realised_bayes, turn_bayes / turns, 1e-12);
}

TEST_F(GainCalibrationTest, IsDeterministicForASeedAndDependsOnIt) {
  const GainCalibration a = CalibrateGains(map_, *predictor_, options_, calibration_);
  const GainCalibration b = CalibrateGains(map_, *predictor_, options_, calibration_);
  ASSERT_EQ(a.rows.size(), b.rows.size());
  for (size_t i = 0; i < a.rows.size(); ++i) {
    EXPECT_EQ(a.rows[i].action, b.rows[i].action);
    EXPECT_EQ(a.rows[i].expected_gain, b.rows[i].expected_gain);
    EXPECT_EQ(a.rows[i].realised_filter, b.rows[i].realised_filter);
    EXPECT_EQ(a.rows[i].realised_bayes, b.rows[i].realised_bayes);
  }
  calibration_.seed = 2;
  const GainCalibration c = CalibrateGains(map_, *predictor_, options_, calibration_);
  EXPECT_NE(a.rows[0].belief_entropy + a.turn.realised_filter,
            c.rows[0].belief_entropy + c.turn.realised_filter);
}

TEST_F(GainCalibrationTest, BadOptionsAreInputErrors) {
  for (int GainCalibrationOptions::*field :
       {&GainCalibrationOptions::beliefs, &GainCalibrationOptions::draws,
        &GainCalibrationOptions::max_warmup}) {
    GainCalibrationOptions bad = calibration_;
    bad.*field = 0;
    EXPECT_THROW(CalibrateGains(map_, *predictor_, options_, bad), Error);
  }
}

}  // namespace
}  // namespace semloc::sim
