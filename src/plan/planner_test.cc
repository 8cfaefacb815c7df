#include "plan/planner.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <map>
#include <numbers>
#include <optional>
#include <random>
#include <thread>

#include "common/error.h"
#include "localize/measurement_model.h"
#include "localize/motion_model.h"
#include "localize/pose_histogram.h"
#include "map/map.h"

namespace semloc::plan {
namespace {

constexpr double kPi = std::numbers::pi;

std::string Source(const std::string& relative) {
  return std::string(SEMLOC_SOURCE_DIR) + "/" + relative;
}

// paper_corridor.json; p_near, p_far > 0 give its camera a known detection
// probability (map::Camera::p_detect_near/far), as a map file could.
map::Map PaperMap(double p_near, double p_far) {
  map::Map m = map::LoadMap(Source("data/maps/paper_corridor.json"));
  m.camera.p_detect_near = p_near;
  m.camera.p_detect_far = p_far;
  m.camera.false_positive_rate = -1;  // the tests below state the rate they assume
  return m;
}

struct Paper {
  explicit Paper(double p_near = 0, double p_far = 0)
      : map(PaperMap(p_near, p_far)),
        cm(contextmap::ContextualMap::Build(map, Source("rules"))),
        predictor(*cm) {}
  map::Map map;
  std::unique_ptr<contextmap::ContextualMap> cm;
  ObservationPredictor predictor;
};

std::vector<localize::Particle> RandomParticles(const map::Map& m, int count, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> theta(-kPi, kPi), weight(0.1, 1.0);
  std::vector<localize::Particle> out;
  for (int i = 0; i < count; ++i) {
    Vec2 p = m.SampleFreeSpace(rng);
    out.push_back({{p.x, p.y, theta(rng)}, weight(rng)});
  }
  return out;
}

// Particles in a small box straddling the midpoint of two nodes and a sector
// boundary: many histogram bins hold particles predicting different
// observations.
std::vector<localize::Particle> Straddling(const map::Map& m, int a, int b, int count,
                                           uint64_t seed) {
  std::mt19937_64 rng(seed);
  const Vec2 mid{(m.nodes[a].x + m.nodes[b].x) / 2, (m.nodes[a].y + m.nodes[b].y) / 2};
  std::uniform_real_distribution<double> off(-0.4, 0.4), theta(kPi / 8 - 0.3, kPi / 8 + 0.3),
      weight(0.0, 1.0);
  std::vector<localize::Particle> out;
  for (int i = 0; i < count; ++i)
    out.push_back({{mid.x + off(rng), mid.y + off(rng), theta(rng)}, weight(rng)});
  return out;
}

void ExpectSameScores(const std::vector<ActionScore>& a, const std::vector<ActionScore>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].action.name, b[i].action.name) << i;
    EXPECT_EQ(a[i].expected_entropy, b[i].expected_entropy) << a[i].action.name;
    EXPECT_EQ(a[i].information_gain, b[i].information_gain) << a[i].action.name;
    EXPECT_EQ(a[i].moved_entropy, b[i].moved_entropy) << a[i].action.name;
    EXPECT_EQ(a[i].outcomes, b[i].outcomes) << a[i].action.name;
    EXPECT_EQ(a[i].then, b[i].then) << a[i].action.name;
  }
}

// The p(o | o') memo a Planner keeps across calls: a plan is the same bit
// for bit whatever the planner planned before and however many threads fill
// the memo at once (each value is computed from its pair alone), and the
// same to 1e-12 as a planner without it (share_work off: per-call caches).
TEST(PlannerTest, LikelihoodMemoKeepsEveryPlanTheSame) {
  Paper p(0.9, 0.6);
  for (int lookahead : {1, 2}) {
    PlannerOptions o;
    o.actions.max_forward_steps = 3;
    o.lookahead = lookahead;
    o.motion_noise = localize::OdometryNoise{0.05, 0.02, 0.05, 0.02};
    PlannerOptions unshared = o;
    unshared.share_work = false;
    const std::vector<std::vector<localize::Particle>> sets = {RandomParticles(p.map, 600, 31),
                                                               Straddling(p.map, 4, 5, 400, 32),
                                                               RandomParticles(p.map, 300, 33)};
    std::vector<std::vector<ActionScore>> fresh;
    for (const auto& particles : sets) fresh.push_back(Planner(p.predictor, o).Rank(particles));
    // One planner, the sets in reverse order: its memo warm from the others.
    const Planner warm(p.predictor, o);
    for (size_t k = sets.size(); k-- > 0;) ExpectSameScores(warm.Rank(sets[k]), fresh[k]);
    for (size_t k = 0; k < sets.size(); ++k) ExpectSameScores(warm.Rank(sets[k]), fresh[k]);
    // Threads filling one cold memo at once.
    const Planner shared(p.predictor, o);
    std::vector<std::vector<ActionScore>> threaded(sets.size());
    std::vector<std::thread> threads;
    for (size_t k = 0; k < sets.size(); ++k)
      threads.emplace_back([&, k] { threaded[k] = shared.Rank(sets[k]); });
    for (std::thread& t : threads) t.join();
    for (size_t k = 0; k < sets.size(); ++k) ExpectSameScores(threaded[k], fresh[k]);
    // A copy shares the memo and outlives the planner it was copied from.
    std::optional<Planner> original(std::in_place, p.predictor, o);
    ExpectSameScores(original->Rank(sets[0]), fresh[0]);
    const Planner copy = *original;
    original.reset();
    ExpectSameScores(copy.Rank(sets[1]), fresh[1]);
    const Planner without(p.predictor, unshared);
    for (size_t k = 0; k < sets.size(); ++k) {
      const std::vector<ActionScore> b = without.Rank(sets[k]);
      ASSERT_EQ(b.size(), fresh[k].size());
      for (size_t i = 0; i < b.size(); ++i)
        EXPECT_NEAR(b[i].expected_entropy, fresh[k][i].expected_entropy, 1e-12);
    }
  }
}

TEST(PlannerTest, EntropyIsTheParticleFilterHistogramEntropy) {
  Paper p;
  Planner planner(p.predictor);
  localize::ParticleFilterOptions fo;
  localize::ParticleFilter filter(p.map, fo);
  for (uint64_t seed : {1, 2, 3}) {
    auto particles = RandomParticles(p.map, 400, seed);
    // Clump some so that bins hold several particles.
    for (size_t i = 0; i < particles.size(); i += 3) particles[i].pose = particles[0].pose;
    filter.SetParticles(particles);
    EXPECT_NEAR(planner.Entropy(particles), filter.Entropy(), 1e-12);
  }
}

// Eq 19 the slow way, over the particles `moved` (the poses after the
// action, unnormalised weights): for each of `listed` outcomes o and then
// the lumped rest, p(o) = sum_i w_i likelihood(o, i) and the posterior
// weights w_i factor(o, i) (the rest: factor = likelihood = 1 - the listed
// ones), whose histogram entropy comes from the particle filter.
double BruteForceExpectation(const map::Map& map, const Planner& planner,
                             const std::vector<localize::Particle>& moved, size_t listed,
                             const std::function<double(size_t, size_t)>& likelihood,
                             const std::function<double(size_t, size_t)>& factor) {
  double total = 0;
  for (const localize::Particle& x : moved) total += x.weight;
  localize::ParticleFilterOptions fo;
  fo.bin_xy = planner.options().bin_xy;
  fo.bin_theta = planner.options().bin_theta;
  localize::ParticleFilter filter(map, fo);
  double expected = 0;
  for (size_t o = 0; o <= listed; ++o) {
    std::vector<localize::Particle> posterior = moved;
    double p_o = 0;
    for (size_t i = 0; i < moved.size(); ++i) {
      double l, post;
      if (o < listed) {
        l = likelihood(o, i);
        post = factor(o, i);
      } else {
        l = 1;
        for (size_t q = 0; q < listed; ++q) l -= likelihood(q, i);
        post = l = std::max(0.0, l);
      }
      p_o += moved[i].weight / total * l;
      posterior[i].weight = moved[i].weight / total * post;
    }
    if (p_o <= 0) continue;
    filter.SetParticles(posterior);
    expected += p_o * filter.Entropy();
  }
  return expected;
}

// Eq 19 for one action: every particle moved by the planner's MovedPose
// (ApplyAction without motion noise; plus its heading draw with it), every
// outcome a moved particle predicts at its exact pose; without negative
// information an empty observation leaves the filter's belief unchanged
// (factor 1).
double BruteForceExpectedEntropy(const Paper& p, const Planner& planner,
                                 std::span<const localize::Particle> particles,
                                 const Action& action) {
  std::vector<localize::Particle> moved;
  std::vector<int> predicted, outcomes;
  for (size_t i = 0; i < particles.size(); ++i) {
    const localize::Particle& x = particles[i];
    Pose2 pose = planner.MovedPose(x.pose, i, action).pose;
    moved.push_back({pose, x.weight});
    predicted.push_back(p.predictor.Predict(pose));
    if (std::find(outcomes.begin(), outcomes.end(), predicted.back()) == outcomes.end())
      outcomes.push_back(predicted.back());
  }
  const ConfusionModel& c = planner.confusion();
  auto likelihood = [&](size_t o, size_t i) { return c.Likelihood(outcomes[o], predicted[i]); };
  auto factor = [&](size_t o, size_t i) {
    const bool ignored =
        !c.EmptyObservationInforms() && p.predictor.observation(outcomes[o]).sightings.empty();
    return ignored ? 1.0 : likelihood(o, i);
  };
  return BruteForceExpectation(p.map, planner, moved, outcomes.size(), likelihood, factor);
}

// The filter's odometry noise of the closed loop's simulated robot
// (sim/simulator.h), for planners that move particles with motion noise.
const localize::OdometryNoise kRobotNoise{0.05, 0.02, 0.05, 0.02};

// The forward mode reaches the planner's moves: on random particles some
// forward action scores otherwise along the corridor than straight, and no
// turn does (turns do not depend on it).
TEST(PlannerTest, ForwardModeChangesTheForwardScoresOnly) {
  Paper p(0.95, 0.5);
  PlannerOptions straight, corridor;
  corridor.actions.along_corridor = true;
  const std::vector<localize::Particle> particles = RandomParticles(p.map, 500, 31);
  std::vector<ActionScore> a = Planner(p.predictor, straight).Rank(particles),
                           b = Planner(p.predictor, corridor).Rank(particles);
  int forward_changed = 0;
  for (const ActionScore& x : a)
    for (const ActionScore& y : b)
      if (x.action.name == y.action.name) {
        if (x.action.kind == Action::Kind::kTurn)
          EXPECT_EQ(x.expected_entropy, y.expected_entropy) << x.action.name;
        else
          forward_changed += x.expected_entropy != y.expected_entropy ? 1 : 0;
      }
  EXPECT_EQ(forward_changed, 3);  // forward_1..3
}

TEST(PlannerTest, GroupingEqualsTheBruteForceExpectation) {
  for (bool noise : {false, true})
    for (double p_far : {0.0, 0.5})                // p_detect unknown / known to the map
      for (bool along_corridor : {false, true}) {  // forward modes (plan/actions.h)
        Paper p(p_far > 0 ? 0.95 : 0.0, p_far);
        PlannerOptions o;
        if (noise) o.motion_noise = kRobotNoise;
        o.actions.along_corridor = along_corridor;
        Planner planner(p.predictor, o);
        ASSERT_EQ(planner.confusion().EmptyObservationInforms(), p_far > 0);
        std::vector<std::vector<localize::Particle>> sets = {RandomParticles(p.map, 300, 7),
                                                             Straddling(p.map, 2, 3, 300, 8),
                                                             Straddling(p.map, 20, 21, 300, 9)};
        for (const auto& particles : sets) {
          std::vector<ActionScore> ranked = planner.Rank(particles);
          ASSERT_EQ(ranked.size(), planner.actions().size());
          for (const ActionScore& s : ranked) {
            double brute = BruteForceExpectedEntropy(p, planner, particles, s.action);
            EXPECT_NEAR(s.expected_entropy, brute, 1e-9) << s.action.name;
            ActionScore one = planner.Score(particles, s.action);
            EXPECT_NEAR(one.expected_entropy, s.expected_entropy, 1e-12);
            EXPECT_NEAR(one.information_gain, s.information_gain, 1e-12);
            EXPECT_GE(s.information_gain, -1e-9) << s.action.name;  // mutual information
          }
        }
      }
}

// Eq 19 applied to two frames, the slow way: every particle moved by
// `first` then `second` (MovedPose twice: frames 0 and 1), each frame predicted where it is
// taken, every joint outcome (o1, o2) with p((o1, o2) | x) = p(o1 | x1)
// p(o2 | x2), plus one lumped rest. Without negative information an empty
// frame adds no factor to the posterior (the filter ignores it).
double BruteForceTwoSteps(const Paper& p, const Planner& planner,
                          std::span<const localize::Particle> particles, const Action& first,
                          const Action& second) {
  std::vector<localize::Particle> moved;
  std::vector<std::pair<int, int>> predicted, outcomes;
  for (size_t i = 0; i < particles.size(); ++i) {
    const localize::Particle& x = particles[i];
    Pose2 one = planner.MovedPose(x.pose, i, first, 0).pose;
    Pose2 two = planner.MovedPose(one, i, second, 1).pose;
    moved.push_back({two, x.weight});
    predicted.push_back({p.predictor.Predict(one), p.predictor.Predict(two)});
    if (std::find(outcomes.begin(), outcomes.end(), predicted.back()) == outcomes.end())
      outcomes.push_back(predicted.back());
  }
  const ConfusionModel& c = planner.confusion();
  auto informs = [&](int id) {
    return c.EmptyObservationInforms() || !p.predictor.observation(id).sightings.empty();
  };
  auto likelihood = [&](size_t o, size_t i) {
    return c.Likelihood(outcomes[o].first, predicted[i].first) *
           c.Likelihood(outcomes[o].second, predicted[i].second);
  };
  auto factor = [&](size_t o, size_t i) {
    return (informs(outcomes[o].first) ? c.Likelihood(outcomes[o].first, predicted[i].first)
                                       : 1.0) *
           (informs(outcomes[o].second) ? c.Likelihood(outcomes[o].second, predicted[i].second)
                                        : 1.0);
  };
  return BruteForceExpectation(p.map, planner, moved, outcomes.size(), likelihood, factor);
}

// Lookahead 2 scores each action by its best sequence "action, then forward
// k" (or the action alone): the sequence's expected entropy equals the
// brute-force two-frame update, its utility counts both costs, and no action
// scores less than it does alone.
TEST(PlannerTest, LookaheadScoresTheBestTwoStepSequenceByEq19OnBothFrames) {
  for (bool noise : {false, true})
    for (double p_far : {0.0, 0.5}) {
      Paper p(p_far > 0 ? 0.95 : 0.0, p_far);
      PlannerOptions o;
      if (noise) o.motion_noise = kRobotNoise;
      // Free forward moves: a second frame never lowers the expected gain
      // (more observations, more mutual information), so sequences win.
      o.actions.forward_cost = 0;
      Planner greedy(p.predictor, o);
      o.lookahead = 2;
      Planner planner(p.predictor, o);
      std::vector<std::vector<localize::Particle>> sets = {RandomParticles(p.map, 200, 17),
                                                           Straddling(p.map, 2, 3, 200, 18)};
      int sequences = 0;
      for (const auto& particles : sets) {
        std::vector<ActionScore> one = greedy.Rank(particles);
        std::vector<ActionScore> two = planner.Rank(particles);
        ASSERT_EQ(two.size(), one.size());
        for (size_t i = 1; i < two.size(); ++i) EXPECT_GE(two[i - 1].utility, two[i].utility);
        for (const ActionScore& s : two) {
          const ActionScore alone = greedy.Score(particles, s.action);
          EXPECT_GE(s.utility, alone.utility - 1e-12) << s.action.name;
          if (s.then.empty()) {
            EXPECT_NEAR(s.expected_entropy, alone.expected_entropy, 1e-12);
            continue;
          }
          const Action* follow = nullptr;
          for (const Action& a : planner.actions())
            if (a.name == s.then) follow = &a;
          ASSERT_NE(follow, nullptr) << s.then;
          ASSERT_EQ(follow->kind, Action::Kind::kForward);
          ++sequences;
          EXPECT_NEAR(s.expected_entropy,
                      BruteForceTwoSteps(p, planner, particles, s.action, *follow), 1e-9)
              << s.action.name << " then " << s.then;
          EXPECT_NEAR(s.utility, s.information_gain - s.action.cost - follow->cost, 1e-12);
          EXPECT_GE(s.information_gain, -1e-9);
        }
      }
      EXPECT_GT(sequences, 0);  // the test exercised two-step sequences
    }
}

// The shared per-call work (cached log-likelihoods, per-particle w log w,
// turns from the start's bin) changes no result: the same ranking and the
// same numbers to 1e-12 as recomputing everything per action, on a uniform
// and a clustered belief, with p_detect unknown and known.
TEST(PlannerTest, SharedWorkGivesTheSameRanking) {
  for (bool noise : {false, true})
    for (double p_far : {0.0, 0.6}) {
      Paper p(p_far > 0 ? 0.9 : 0.0, p_far);
      PlannerOptions fast, slow;
      if (noise) fast.motion_noise = slow.motion_noise = kRobotNoise;
      fast.actions.max_forward_steps = slow.actions.max_forward_steps = 5;
      slow.share_work = false;
      Planner with(p.predictor, fast), without(p.predictor, slow);
      auto uniform = RandomParticles(p.map, 2000, 21);
      for (auto& x : uniform) x.weight = 1.0;  // many equal w log w
      std::vector<std::vector<localize::Particle>> sets = {
          uniform, RandomParticles(p.map, 1500, 22), Straddling(p.map, 2, 3, 800, 23)};
      // Headings outside (-pi, pi] take the general path.
      for (auto& x : sets[1]) x.pose.theta += 2 * kPi;
      for (const auto& particles : sets) {
        std::vector<ActionScore> a = with.Rank(particles), b = without.Rank(particles);
        ASSERT_EQ(a.size(), b.size());
        for (size_t i = 0; i < a.size(); ++i) {
          EXPECT_EQ(a[i].action.name, b[i].action.name) << i;
          EXPECT_NEAR(a[i].expected_entropy, b[i].expected_entropy, 1e-12) << a[i].action.name;
          EXPECT_NEAR(a[i].information_gain, b[i].information_gain, 1e-12) << a[i].action.name;
          EXPECT_NEAR(a[i].moved_entropy, b[i].moved_entropy, 1e-12) << a[i].action.name;
          EXPECT_NEAR(a[i].utility, b[i].utility, 1e-12) << a[i].action.name;
          EXPECT_EQ(a[i].outcomes, b[i].outcomes);
          EXPECT_EQ(a[i].likely_observation, b[i].likely_observation);
          EXPECT_EQ(a[i].blocked_weight, b[i].blocked_weight);
        }
      }
    }
}

// Filter posterior (planner.h): every outcome's posterior weights the moved
// particles by the filter's contextual likelihood of the outcome's frame at
// the view pose of the observation they predict; p(o) stays the sensor
// model's. The grouped computation equals that update done particle by
// particle, and every view pose predicts its own observation.
TEST(PlannerTest, FilterPosteriorEqualsTheBruteForceUpdateWithTheFiltersLikelihood) {
  for (double p_far : {0.0, 0.5}) {
    Paper p(p_far > 0 ? 0.95 : 0.0, p_far);
    PlannerOptions o;
    o.motion_noise = kRobotNoise;
    o.filter_posterior = localize::MeasurementOptions{};
    Planner planner(p.predictor, o);
    localize::ContextualModel model(p.map, *o.filter_posterior);
    for (const auto& particles :
         {RandomParticles(p.map, 200, 31), Straddling(p.map, 2, 3, 200, 32)})
      for (const ActionScore& s : planner.Rank(particles)) {
        std::vector<localize::Particle> moved;
        std::vector<int> predicted, outcomes;
        for (size_t i = 0; i < particles.size(); ++i) {
          const Pose2 pose = planner.MovedPose(particles[i].pose, i, s.action).pose;
          moved.push_back({pose, particles[i].weight});
          predicted.push_back(p.predictor.Predict(pose));
          if (std::find(outcomes.begin(), outcomes.end(), predicted.back()) == outcomes.end())
            outcomes.push_back(predicted.back());
        }
        const ConfusionModel& c = planner.confusion();
        auto likelihood = [&](size_t k, size_t i) {
          return c.Likelihood(outcomes[k], predicted[i]);
        };
        auto factor = [&](size_t k, size_t i) {
          model.BeginFrame(planner.ObservationFrame(outcomes[k]));
          return model.Likelihood(planner.ViewPose(predicted[i]));
        };
        EXPECT_NEAR(
            s.expected_entropy,
            BruteForceExpectation(p.map, planner, moved, outcomes.size(), likelihood, factor), 1e-9)
            << s.action.name;
        EXPECT_NEAR(planner.Score(particles, s.action).expected_entropy, s.expected_entropy, 1e-12);
      }
    for (int id = 0; id < p.predictor.observation_count(); ++id) {
      EXPECT_EQ(p.predictor.Predict(planner.ViewPose(id)), id);
      const std::vector<log::Detection> frame = planner.ObservationFrame(id);
      ASSERT_EQ(frame.size(), p.predictor.observation(id).sightings.size());
      for (size_t k = 0; k < frame.size(); ++k) {
        const PredictedSighting& sighting = p.predictor.observation(id).sightings[k];
        EXPECT_EQ(frame[k].label, p.predictor.classes()[sighting.cls]);
        EXPECT_EQ(frame[k].range, p.map.symbols.distance[sighting.distance].reference);
        EXPECT_EQ(ObservationPredictor::NearestSector(frame[k].bearing), sighting.bearing);
      }
    }
  }
}

// Motion noise (planner.h): the heading a particle is scored at after an
// action spreads as the filter's odometry prediction spreads it (the same
// standard deviation as localize::SampleOdometry's heading, within sampling
// error), centred on the noise-free move, the same draw in Rank and Score;
// unset, the move is ApplyAction's exactly.
TEST(PlannerTest, MovedHeadingsSpreadAsTheFiltersOdometryPrediction) {
  Paper p;
  PlannerOptions o;
  o.motion_noise = kRobotNoise;
  Planner noisy(p.predictor, o), exact(p.predictor);
  const Pose2 start{p.map.nodes[4].x, p.map.nodes[4].y, 0.3};
  std::mt19937_64 rng(5);
  for (const Action& action : noisy.actions()) {
    const Pose2 mean = ApplyAction(p.map, start, action).pose;
    const Pose2 increment = action.kind == Action::Kind::kTurn
                                ? Pose2{0, 0, NormalizeAngle(action.sector * kPi / 4)}
                                : Pose2{p.map.step_length * action.steps, 0, 0};
    const int n = 20000;
    double sum = 0, sum2 = 0, filter2 = 0;
    for (int i = 0; i < n; ++i) {
      const double d = AngleDiff(noisy.MovedPose(start, i, action).pose.theta, mean.theta);
      sum += d;
      sum2 += d * d;
      const Pose2 sampled = localize::SampleOdometry(start, increment, kRobotNoise, rng);
      const double e = AngleDiff(sampled.theta, NormalizeAngle(start.theta + increment.theta));
      filter2 += e * e;
    }
    const double sd = std::sqrt(sum2 / n), filter_sd = std::sqrt(filter2 / n);
    EXPECT_NEAR(sd, HeadingNoiseSd(action, p.map.step_length, kRobotNoise), 0.02 * sd + 1e-12)
        << action.name;
    EXPECT_NEAR(sd, filter_sd, 0.04 * filter_sd + 1e-12) << action.name;
    EXPECT_NEAR(sum / n, 0, 0.03 * sd + 1e-12) << action.name;
    EXPECT_EQ(exact.MovedPose(start, 7, action).pose.theta, mean.theta) << action.name;
  }
  // A quarter turn under alphas (0.05, 0.02): sqrt(0.05) * pi / 2 = 0.351 rad.
  Action left;
  for (const Action& a : noisy.actions())
    if (a.kind == Action::Kind::kTurn && a.sector == 2) left = a;
  EXPECT_NEAR(HeadingNoiseSd(left, p.map.step_length, kRobotNoise), std::sqrt(0.05) * kPi / 2,
              1e-12);
  // Identical particles: the noise-free turn leaves them in one bin (no
  // entropy), the noisy one spreads them over heading bins.
  std::vector<localize::Particle> same(500, {start, 1.0});
  EXPECT_NEAR(exact.Score(same, left).moved_entropy, 0, 1e-12);
  EXPECT_GT(noisy.Score(same, left).moved_entropy, 1.0);
  for (const ActionScore& s : noisy.Rank(same))
    if (s.action.name == left.name) {
      EXPECT_EQ(s.moved_entropy, noisy.Score(same, left).moved_entropy);
      EXPECT_EQ(s.expected_entropy, noisy.Score(same, left).expected_entropy);
    }
}

TEST(PlannerTest, RankIsBestFirstByUtility) {
  Paper p;
  PlannerOptions o;
  o.alpha = 2.0;
  Planner planner(p.predictor, o);
  auto particles = RandomParticles(p.map, 500, 11);
  std::vector<ActionScore> ranked = planner.Rank(particles);
  for (size_t i = 0; i < ranked.size(); ++i) {
    EXPECT_NEAR(ranked[i].utility, 2.0 * ranked[i].information_gain - ranked[i].action.cost, 1e-12);
    if (i > 0) {
      EXPECT_GE(ranked[i - 1].utility, ranked[i].utility);
    }
  }
  // Deterministic.
  std::vector<ActionScore> again = planner.Rank(particles);
  for (size_t i = 0; i < ranked.size(); ++i) {
    EXPECT_EQ(again[i].action.name, ranked[i].action.name);
    EXPECT_EQ(again[i].expected_entropy, ranked[i].expected_entropy);
  }
}

// The active policy's rules over a ranking (BestAllowed): no forward move
// after a blocked one, no turn to a heading already viewed; when every
// action breaks one, the best turn.
TEST(PlannerTest, BestAllowedLeavesOutBlockedMovesAndViewedHeadings) {
  auto score = [](const std::string& name, Action::Kind kind, int sector_or_steps) {
    ActionScore s;
    s.action.name = name;
    s.action.kind = kind;
    (kind == Action::Kind::kTurn ? s.action.sector : s.action.steps) = sector_or_steps;
    return s;
  };
  const std::vector<ActionScore> ranked = {
      score("forward_2", Action::Kind::kForward, 2), score("turn_left", Action::Kind::kTurn, 2),
      score("turn_rear", Action::Kind::kTurn, 4), score("forward_1", Action::Kind::kForward, 1)};
  EXPECT_EQ(BestAllowed(ranked, false, 0)->action.name, "forward_2");
  EXPECT_EQ(BestAllowed(ranked, true, 0)->action.name, "turn_left");
  EXPECT_EQ(BestAllowed(ranked, true, 1u << 2)->action.name, "turn_rear");
  EXPECT_EQ(BestAllowed(ranked, false, 1u << 2 | 1u << 4)->action.name, "forward_2");
  // Blocked and both views taken: the best turn all the same.
  EXPECT_EQ(BestAllowed(ranked, true, 1u << 2 | 1u << 4)->action.name, "turn_left");
  EXPECT_EQ(BestAllowed(std::span<const ActionScore>(ranked.data(), 1), true, 0), nullptr);
  EXPECT_EQ(BestAllowed({}, false, 0), nullptr);

  Paper p;
  Planner planner(p.predictor, PlannerOptions{});
  EXPECT_EQ(TurnSector(planner.actions(), "turn_left"), 2);
  EXPECT_EQ(TurnSector(planner.actions(), "turn_right_front"), 7);
  EXPECT_FALSE(TurnSector(planner.actions(), "forward_1").has_value());
  EXPECT_FALSE(TurnSector(planner.actions(), "turn_up").has_value());
  EXPECT_EQ(NoSuchTurn(planner.actions(), "turn_lft"),
            "no turn 'turn_lft' (did you mean 'turn_left'?) (the turns are turn_left_front, "
            "turn_left, turn_left_rear, turn_rear, turn_right_rear, turn_right, turn_right_front)");
}

TEST(PlannerTest, AConcentratedBeliefHasNoGain) {
  Paper p;
  Planner planner(p.predictor);
  std::vector<localize::Particle> particles(200, {{p.map.nodes[4].x, p.map.nodes[4].y, 0.0}, 1.0});
  EXPECT_NEAR(planner.Entropy(particles), 0, 1e-12);
  for (const ActionScore& s : planner.Rank(particles)) {
    EXPECT_NEAR(s.information_gain, 0, 1e-9) << s.action.name;
    EXPECT_NEAR(s.expected_entropy, 0, 1e-9) << s.action.name;
    EXPECT_EQ(s.outcomes, 1);
  }
}

// Two modes that see the same now: an action after which they predict
// different observations gains information; one after which they still
// agree gains none.
TEST(PlannerTest, AnActionThatSeparatesTwoModesGainsMoreThanOneThatDoesNot) {
  Paper p;
  Planner planner(p.predictor);
  const auto& actions = planner.actions();
  int cases = 0;
  for (size_t a = 0; a < p.map.nodes.size() && cases < 5; ++a)
    for (size_t b = a + 1; b < p.map.nodes.size() && cases < 5; ++b)
      for (int k = 0; k < 8 && cases < 5; ++k) {
        const int now = p.predictor.PredictAt(static_cast<int>(a), k);
        if (now == 0 || now != p.predictor.PredictAt(static_cast<int>(b), k)) continue;
        Pose2 pa{p.map.nodes[a].x, p.map.nodes[a].y, k * kPi / 4};
        Pose2 pb{p.map.nodes[b].x, p.map.nodes[b].y, k * kPi / 4};
        const Action* separating = nullptr;
        const Action* same = nullptr;
        for (const Action& act : actions) {
          if (act.kind != Action::Kind::kTurn) continue;
          int oa = p.predictor.Predict(ApplyAction(p.map, pa, act).pose);
          int ob = p.predictor.Predict(ApplyAction(p.map, pb, act).pose);
          if (oa != ob && !separating) separating = &act;
          if (oa == ob && !same) same = &act;
        }
        if (!separating || !same) continue;
        std::vector<localize::Particle> particles;
        for (int i = 0; i < 50; ++i) particles.push_back({pa, 1.0});
        for (int i = 0; i < 50; ++i) particles.push_back({pb, 1.0});
        EXPECT_NEAR(planner.Entropy(particles), std::log(2.0), 1e-12);
        ActionScore s = planner.Score(particles, *separating);
        ActionScore n = planner.Score(particles, *same);
        EXPECT_GT(s.information_gain, 0.1) << separating->name;
        EXPECT_NEAR(n.information_gain, 0, 1e-9) << same->name;
        EXPECT_GT(s.information_gain, n.information_gain);
        EXPECT_EQ(s.outcomes, 2);
        ++cases;
      }
  EXPECT_GT(cases, 0);
}

TEST(PlannerTest, ConfusionIsADistributionAndExactWithoutNoise) {
  Paper p;
  ConfusionModel noisy(p.predictor, {});
  ConfusionModel exact(p.predictor, {1.0, 1.0, 0.0});
  const int n = p.predictor.observation_count();
  for (int g = 0; g < n; ++g) {
    double sum = 0;
    for (int o = 0; o < n; ++o) {
      double l = noisy.Likelihood(o, g);
      EXPECT_GE(l, 0);
      sum += l;
      EXPECT_DOUBLE_EQ(exact.Likelihood(o, g), o == g ? 1.0 : 0.0) << o << " " << g;
    }
    EXPECT_LE(sum, 1 + 1e-9) << g;
    EXPECT_GT(sum, 0) << g;
  }
  // Nothing seen when one sighting is predicted: the miss, no false positive.
  for (int g = 1; g < n; ++g)
    if (p.predictor.observation(g).sightings.size() == 1) {
      EXPECT_NEAR(noisy.Likelihood(0, g), std::exp(-0.05) * (1 - 0.9), 1e-12);
      break;
    }
}

// Two hypotheses A, B (one pose each, weight 1/2) and a turn after which A
// predicts one landmark and B nothing. With an exact symbol model and no
// false positives: p(seen | A) = pd, p(nothing | A) = 1 - pd, p(nothing | B)
// = 1. Seeing the landmark leaves A (entropy 0) either way; "nothing seen"
// leaves the moved belief (log 2) when the filter ignores empty frames, and
// the Bayes posterior (1 - pd, 1) / (2 - pd) when it uses negative information.
TEST(PlannerTest, AnEmptyObservationInformsExactlyWhenTheMapKnowsPDetect) {
  Paper unknown;
  Paper known(0.95, 0.5);
  // A copy: the planner that lists the actions goes out of scope below.
  std::optional<Action> turn;
  Pose2 pa, pb;
  int sighting_distance = -1;
  {
    Planner planner(unknown.predictor);
    for (size_t a = 0; a < unknown.map.nodes.size() && !turn; ++a)
      for (size_t b = 0; b < unknown.map.nodes.size() && !turn; ++b)
        for (const Action& act : planner.actions()) {
          if (act.kind != Action::Kind::kTurn) continue;
          const int oa = unknown.predictor.PredictAt(static_cast<int>(a), act.sector);
          const int ob = unknown.predictor.PredictAt(static_cast<int>(b), act.sector);
          if (unknown.predictor.observation(oa).sightings.size() != 1 || ob != 0) continue;
          turn = act;
          pa = {unknown.map.nodes[a].x, unknown.map.nodes[a].y, 0.0};
          pb = {unknown.map.nodes[b].x, unknown.map.nodes[b].y, 0.0};
          sighting_distance = unknown.predictor.observation(oa).sightings[0].distance;
          break;
        }
  }
  ASSERT_TRUE(turn.has_value());
  const Action action = *turn;
  std::vector<localize::Particle> particles;
  for (int i = 0; i < 10; ++i) particles.push_back({pa, 1.0}), particles.push_back({pb, 1.0});

  auto gain = [&](const Paper& p, std::optional<double> p_detect, bool negative) {
    PlannerOptions o;
    o.confusion.p_detect = p_detect;
    o.confusion.p_symbol_correct = 1.0;
    o.confusion.p_false_positive = 0.0;
    o.confusion.negative_information = negative;
    Planner planner(p.predictor, o);
    ActionScore s = planner.Score(particles, action);
    EXPECT_NEAR(s.moved_entropy, std::log(2.0), 1e-12);
    EXPECT_EQ(s.outcomes, 2);
    return std::pair{s.information_gain, planner.confusion().DetectProbability(sighting_distance)};
  };
  auto old_gain = [](double pd) { return pd / 2 * std::log(2.0); };
  auto bayes_gain = [](double pd) {
    const double p_nothing = 1 - pd / 2, a = (1 - pd) / (2 - pd), b = 1 / (2 - pd);
    return std::log(2.0) - p_nothing * -(a * std::log(a) + b * std::log(b));
  };

  // Unknown p_detect: the old answer, with the default p_detect.
  auto [g_unknown, pd_unknown] = gain(unknown, std::nullopt, true);
  EXPECT_EQ(pd_unknown, kDefaultPDetect);
  EXPECT_NEAR(g_unknown, old_gain(kDefaultPDetect), 1e-12);
  // Known: p_detect from the camera at the symbol's reference distance, and
  // "nothing seen" carries information too.
  auto [g_known, pd_known] = gain(known, std::nullopt, true);
  EXPECT_DOUBLE_EQ(pd_known, known.map.camera.DetectionProbability(
                                 known.map.symbols.distance[sighting_distance].reference));
  EXPECT_NEAR(g_known, bayes_gain(pd_known), 1e-12);
  EXPECT_GT(g_known, old_gain(pd_known) + 1e-3);
  // --p-detect overrides the map's value; the filter still uses misses.
  auto [g_set, pd_set] = gain(known, 0.7, true);
  EXPECT_EQ(pd_set, 0.7);
  EXPECT_NEAR(g_set, bayes_gain(0.7), 1e-12);
  // The filter told not to use negative information: the old answer.
  auto [g_off, pd_off] = gain(known, std::nullopt, false);
  EXPECT_NEAR(g_off, old_gain(pd_off), 1e-12);
}

TEST(PlannerTest, FalsePositiveRateIsSetElseTheMapsCameraElseTheDefault) {
  Paper p;
  ConfusionModel plain(p.predictor, {});
  EXPECT_STREQ(plain.FalsePositiveSource(), "default");
  EXPECT_EQ(plain.FalsePositiveRate(), kDefaultFalsePositiveRate);
  p.map.camera.false_positive_rate = 0.3;  // the predictor reads the map it was built on
  ConfusionModel from_map(p.predictor, {});
  EXPECT_STREQ(from_map.FalsePositiveSource(), "map");
  EXPECT_EQ(from_map.FalsePositiveRate(), 0.3);
  // Nothing seen where nothing is predicted: no false positive, exp(-lambda).
  EXPECT_NEAR(from_map.Likelihood(0, 0), std::exp(-0.3), 1e-12);
  SensorConfusion set;
  set.p_false_positive = 0.01;
  ConfusionModel given(p.predictor, set);
  EXPECT_STREQ(given.FalsePositiveSource(), "set");
  EXPECT_NEAR(given.Likelihood(0, 0), std::exp(-0.01), 1e-12);
  set.p_false_positive = -1;
  EXPECT_THROW(ConfusionModel(p.predictor, set), Error);
}

TEST(PlannerTest, DetectProbabilityComesFromTheMapsCameraBySymbol) {
  Paper known(0.95, 0.5);
  ConfusionModel from_map(known.predictor, {});
  EXPECT_STREQ(from_map.DetectSource(), "map");
  EXPECT_TRUE(from_map.EmptyObservationInforms());
  double previous = 2;
  for (size_t d = 0; d < known.map.symbols.distance.size(); ++d) {
    const double pd = from_map.DetectProbability(static_cast<int>(d));
    EXPECT_DOUBLE_EQ(
        pd, known.map.camera.DetectionProbability(known.map.symbols.distance[d].reference));
    EXPECT_LT(pd, previous);  // farther symbols are detected less often
    previous = pd;
  }
  // A single predicted sighting missed: 1 - p_detect of its symbol.
  for (int g = 1; g < known.predictor.observation_count(); ++g) {
    const PredictedObservation& o = known.predictor.observation(g);
    if (o.sightings.size() != 1) continue;
    EXPECT_NEAR(from_map.Likelihood(0, g),
                std::exp(-0.05) * (1 - from_map.DetectProbability(o.sightings[0].distance)), 1e-12);
  }
  SensorConfusion p_detect_set;
  p_detect_set.p_detect = 0.6;
  ConfusionModel set(known.predictor, p_detect_set);
  EXPECT_STREQ(set.DetectSource(), "set");
  EXPECT_EQ(set.DetectProbability(0), 0.6);
  Paper unknown;
  ConfusionModel fallback(unknown.predictor, {});
  EXPECT_STREQ(fallback.DetectSource(), "default");
  EXPECT_FALSE(fallback.EmptyObservationInforms());
}

TEST(PlannerTest, BadInputIsAnInputError) {
  Paper p;
  Planner planner(p.predictor);
  std::vector<localize::Particle> none;
  EXPECT_THROW(planner.Rank(none), Error);
  std::vector<localize::Particle> zero(3, {{1, 1, 0}, 0.0});
  EXPECT_THROW(planner.Rank(zero), Error);
  std::vector<localize::Particle> nan(1, {{std::nan(""), 1, 0}, 1.0});
  EXPECT_THROW(planner.Rank(nan), Error);
  PlannerOptions o;
  o.confusion.p_detect = 1.5;
  EXPECT_THROW(Planner(p.predictor, o), Error);
  o = {};
  o.bin_xy = 0;
  EXPECT_THROW(Planner(p.predictor, o), Error);
}

}  // namespace
}  // namespace semloc::plan
