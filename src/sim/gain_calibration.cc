#include "sim/gain_calibration.h"

#include <random>

#include "common/error.h"
#include "localize/measurement_model.h"

namespace semloc::sim {
namespace {

std::vector<double> Weights(const std::vector<localize::Particle>& particles) {
  std::vector<double> w;
  w.reserve(particles.size());
  for (const localize::Particle& p : particles) w.push_back(p.weight);
  return w;
}

void Accumulate(GainCalibration::Means& m, const ActionCalibration& row) {
  ++m.actions;
  m.expected += row.expected_gain;
  m.realised_filter += row.realised_filter;
  m.realised_bayes += row.realised_bayes;
}

void Finish(GainCalibration::Means& m) {
  if (m.actions == 0) return;
  m.expected /= m.actions;
  m.realised_filter /= m.actions;
  m.realised_bayes /= m.actions;
}

}  // namespace

GainCalibration CalibrateGains(const map::Map& map, const plan::ObservationPredictor& predictor,
                               const ClosedLoopOptions& o, const GainCalibrationOptions& c) {
  if (c.beliefs < 1) ThrowInput("sim calibrate: --beliefs must be at least 1");
  if (c.draws < 1) ThrowInput("sim calibrate: --draws must be at least 1");
  if (c.max_warmup < 1) ThrowInput("sim calibrate: --max-warmup must be at least 1");
  const plan::Planner planner(predictor, ClosedLoopPlanner(o));
  const std::vector<plan::Action>& actions = planner.actions();
  const std::unique_ptr<filter::PlausibilityFilter> plausibility = MakePlausibilityFilter(map, o);
  auto take = [&](localize::ParticleFilter& pf, localize::ContextualModel& model,
                  const log::Frame& frame) {
    return TakeFrame(frame, plausibility.get(), pf, model, true).gain;
  };
  GainCalibration result;
  for (int b = 0; b < c.beliefs; ++b) {
    // The belief: a global start, the first frame, 1..max_warmup random actions.
    Simulator robot(map, o.simulator, TrialSeed(c.seed, b, 0));
    robot.Reset(robot.RandomStart());
    localize::ParticleFilter filter(map, ClosedLoopFilterOptions(o, TrialSeed(c.seed, b, 1)));
    filter.InitGlobal();
    localize::ContextualModel model(map, o.measurement);
    take(filter, model, robot.Observe());
    std::mt19937_64 rng(TrialSeed(c.seed, b, 2));
    const int warmup = 1 + static_cast<int>(rng() % static_cast<uint64_t>(c.max_warmup));
    for (int k = 0; k < warmup; ++k)
      take(filter, model, robot.Execute(actions[rng() % actions.size()]).frame);

    const std::vector<localize::Particle>& belief = filter.particles();
    const std::vector<double> w = Weights(belief);
    std::discrete_distribution<size_t> draw_particle(w.begin(), w.end());
    const double entropy = filter.Entropy();
    // Each draw's simulators: seeds from (belief, draw) alone, distinct for
    // every pair (draw_index runs on across the belief's actions).
    const uint64_t draws_seed = TrialSeed(c.seed, b, 3);
    int draw_index = 0;
    for (const plan::ActionScore& score : planner.Rank(belief)) {
      ActionCalibration row;
      row.belief = b;
      row.action = score.action.name;
      row.turn = score.action.kind == plan::Action::Kind::kTurn;
      row.belief_entropy = entropy;
      row.expected_gain = score.information_gain;
      // The planner's moved belief, for the Bayes comparison.
      std::vector<localize::Particle> moved = belief;
      for (size_t i = 0; i < moved.size(); ++i)
        moved[i].pose = planner.MovedPose(belief[i].pose, i, score.action).pose;
      localize::ParticleFilter moved_filter = filter;
      moved_filter.SetParticles(moved);
      const double moved_entropy = moved_filter.Entropy();
      for (int d = 0; d < c.draws; ++d, ++draw_index) {
        // Filter: the simulator executes the action from a truth drawn from
        // the belief; a copy of the filter takes the frame.
        const size_t truth = draw_particle(rng);
        Simulator world(map, o.simulator, TrialSeed(draws_seed, draw_index, 0));
        world.Reset(belief[truth].pose);
        localize::ParticleFilter copy = filter;
        row.realised_filter += take(copy, model, world.Execute(score.action).frame);
        // Bayes: a frame at a planner-moved particle weights the moved set.
        const size_t at = draw_particle(rng);
        Simulator still(map, o.simulator, TrialSeed(draws_seed, draw_index, 1));
        still.Reset(moved[at].pose);
        const log::Frame seen = still.Observe();
        model.BeginFrame(plausibility ? plausibility->Filter(seen).accepted : seen.detections);
        std::vector<localize::Particle> weighted = moved;
        for (localize::Particle& p : weighted) p.weight *= model.Likelihood(p.pose);
        moved_filter.SetParticles(weighted);
        row.realised_bayes += moved_entropy - moved_filter.Entropy();
      }
      row.realised_filter /= c.draws;
      row.realised_bayes /= c.draws;
      Accumulate(row.turn ? result.turn : result.forward, row);
      result.rows.push_back(row);
    }
  }
  Finish(result.forward);
  Finish(result.turn);
  return result;
}

}  // namespace semloc::sim
