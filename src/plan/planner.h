// Planner: greedy information-gain action selection (paper section III,
// eqs 15-20). For each action a, every particle is moved by ApplyAction and
// predicts an observation id (ObservationPredictor); particles are grouped by
// that id, so the cost is O(particles log particles + groups^2) per action
// instead of the 3^N x 8^N x 6^N outcomes.
//
// Expected posterior entropy (eq 19): the outcomes o are the observations the
// moved particles predict plus one lumped "anything else" outcome (the
// sensor's remaining probability mass). p(o) = sum_i w_i p(o | o_i) with
// p(o | o') of ConfusionModel (missed detections, symbol noise, false
// positives); the posterior after o has weights w_i p(o | o_i), and its
// entropy is the histogram entropy of eq 15 over the moved poses (the same
// histogram as localize::ParticleFilter::Entropy). E[H] = sum_o p(o) H(o).
// Every outcome's posterior, "nothing seen" included, is that Bayes update
// p(x' | o) = p(o | o'(x')) w(x') / p(o) when the map's camera knows p_detect: the
// filter then uses negative information (a pose predicting a visible
// landmark the frame did not report is weighted by 1 - p_detect(range)), an
// empty frame included. On a map that does not know p_detect the filter
// ignores empty frames, and the planner does too: the empty observation's
// posterior is the moved belief (ConfusionModel::EmptyObservationInforms);
// were missed sightings counted as evidence there, the planner would expect
// a gain the filter never realises, and a greedy robot would turn back and
// forth.
// The outcomes no moved particle predicts exactly (a view with a sighting
// missed, a symbol off, a false positive) are lumped into one "anything
// else" outcome. Lumping can only raise E[H] (a coarser observation carries
// less information), so the gain is a lower bound.
//
// Information gain (eqs 16-17): H(x' | a) - E[H(x' | o, a)], where H(x' | a)
// is eq 15 on the moved particles before any observation. That is eq 17 with
// H_p evaluated on the belief the observation will update, so that motion
// alone (particles piling up against a wall, bins splitting on a turn) is not
// counted as information; it is the mutual information of x' and o, >= 0.
// Choice (eq 20): the largest utility alpha * gain - cost.
//
// Motion noise (PlannerOptions::motion_noise): eq 18 predicts the pose after
// an action with the motion model, and the filter moves its particles with
// the odometry model's noise (a quarter turn under alphas 0.05 lands some 20
// degrees off). With the noise set, each moved particle's heading gets one
// draw of the action's heading noise (HeadingNoiseSd), so the moved belief,
// its predicted observations and eq 19's posteriors are those of the noisy
// move. The draw is a function of (noise_seed, particle index, frame) only:
// Rank, Score and every thread see the same one. Position noise is left out
// (it hardly changes which node view a particle predicts). Measured: it does
// not change the closed loop's success or the over-promised turn gains
// (docs/planner.md "Session 6"; those come from the sensor model's posterior
// being sharper than the filter's, see `semloc sim calibrate`).
//
// Filter posterior (PlannerOptions::filter_posterior): the confusion model
// makes the posterior after a view far sharper than the filter's contextual
// model does (`semloc sim calibrate`: on paper_corridor the filter takes a
// third to a fifth of the gain the confusion posterior promises). With it
// set, the outcome's probability still comes from the sensor model, but its
// posterior is the filter's update: each group (predicted view g) is
// weighted by ContextualModel's likelihood of ObservationFrame(o) at
// ViewPose(g), as eq 18 writes p(o | x') p(s | x', o) with the measurement
// model's terms. Groups stand for their view, as in the grouping above.
//
// The Planner keeps references to the predictor (and through it the map);
// both must outlive it. Rank and Score are const and safe to call from many
// threads: the only state they share is the memo of p(o | o') and its log
// (share_work on, maps of at most kMaxMemoObservations ids), filled on first
// use with atomic stores. p(o | o') is a pure function of the pair, so a
// value is the same whichever call or thread computes it, and the memo
// saves recomputing the sensor model's assignment sums on every plan (most
// of a plan's time on maps of many alike landmarks, e.g. mrclam_semantic).
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "localize/measurement_model.h"
#include "localize/particle_filter.h"
#include "localize/pose_histogram.h"
#include "log/detection_log.h"
#include "plan/actions.h"
#include "plan/observation_predictor.h"
#include "plan/sensor_confusion.h"

namespace semloc::plan {

struct PlannerOptions {
  ActionOptions actions;
  SensorConfusion confusion;
  double alpha = 1.0;  // eq 20 weight of the information gain
  // Histogram of the entropy (eq 15); same meaning as the filter's bins.
  double bin_xy = 0.5, bin_theta = 10.0 * 3.14159265358979 / 180;
  // Share per-call work across the actions: log p(o | o') cached with
  // p(o | o'), each particle's w log w computed once (bins of one particle),
  // a turn's bin and heading from the start pose's. The results are the same
  // (tested to 1e-12); false recomputes them per action as the first planner
  // did, kept as plan_bench's baseline.
  bool share_work = true;
  // 1: greedy, one action (eq 20). 2: every action is scored by the best
  // two-step sequence it starts, the action then forward 1..K (or the action
  // alone): eq 19 applied to both frames (joint outcome (o1, o2), the second
  // predicted from the pose after the first), utility alpha * gain minus
  // both costs. The caller executes the first action and plans again
  // (receding horizon). About (1 + 12 K / 12) times the work of 1.
  int lookahead = 1;
  // The filter's odometry noise (see the header comment); unset: noise-free
  // moves. The CLI, the simulator and the service set it to the filter's.
  std::optional<localize::OdometryNoise> motion_noise;
  uint64_t noise_seed = 0;
  // Eq 18's p(o | x') p(s | x', o) for the posterior of each outcome (see
  // "Filter posterior" in the header comment): set, the posterior after
  // outcome o weights each predicted view g by the filter's contextual
  // likelihood (eq 13, localize::ContextualModel with these options) of o's
  // frame at g's view pose; unset, by the confusion model's p(o | g). p(o)
  // comes from the confusion model either way.
  std::optional<localize::MeasurementOptions> filter_posterior;
};

struct ActionScore {
  Action action;
  double expected_entropy = 0;  // eq 19, nats
  double information_gain = 0;  // eq 17 (see the header comment)
  double utility = 0;           // alpha * gain - cost (eq 20)
  int outcomes = 0;             // distinct predicted observations
  double moved_entropy = 0;     // H(x' | a): eq 15 of the moved particles
  double blocked_weight = 0;    // weight of the particles whose forward move was blocked
  int likely_observation = 0;   // id of the heaviest predicted observation
  // Lookahead 2: the forward action of the best sequence this action starts
  // (empty: the action alone scored best); the numbers above are then the
  // sequence's (outcomes: distinct joint observations).
  std::string then;
};

class Planner {
 public:
  // The p(o | o') memo covers every pair of a map of at most this many
  // observation ids (16 bytes a pair, rows allocated as observations occur);
  // larger maps cache per call.
  static constexpr int kMaxMemoObservations = 1024;

  // Throws Error(kInput) for bad options (see MakeActions, ConfusionModel;
  // alpha, bin sizes must be finite and > 0, alpha >= 0).
  Planner(const ObservationPredictor& predictor, PlannerOptions options = {});

  // Every action scored, best (highest utility) first; ties keep action order.
  // Particles need not be normalised. Deterministic. Throws Error(kInput) for
  // an empty set, non-finite poses or weights, negative weights or a zero total.
  std::vector<ActionScore> Rank(std::span<const localize::Particle> particles) const;
  // One action scored (the same numbers Rank gives it).
  ActionScore Score(std::span<const localize::Particle> particles, const Action& action) const;
  double Entropy(std::span<const localize::Particle> particles) const;  // eq 15
  // The frame a noise-free camera reports for observation `id`: one
  // detection per sighting, at its distance symbol's reference range and its
  // bearing sector's centre, score 1 (filter_posterior's input).
  std::vector<log::Detection> ObservationFrame(int id) const;
  // A pose whose view is observation `id`: the first node (by index) and
  // heading sector (sector centre) that predicts it.
  Pose2 ViewPose(int id) const { return view_pose_[id]; }
  // The pose Rank and Score score particle number `particle` at after
  // `action` (frame 0; lookahead's second step: frame 1): ActionModel's move,
  // then the heading noise draw when motion_noise is set.
  ActionOutcome MovedPose(const Pose2& pose, size_t particle, const Action& action,
                          int frame = 0) const;

  const std::vector<Action>& actions() const { return actions_; }
  const ConfusionModel& confusion() const { return confusion_; }
  const ObservationPredictor& predictor() const { return predictor_; }
  const PlannerOptions& options() const { return options_; }
  localize::PoseBins bins() const { return {options_.bin_xy, options_.bin_theta}; }

 private:
  struct Moved;  // one particle after an action
  struct Weights;
  struct EvaluateScratch;
  class LikelihoodMemo;
  class LikelihoodCache;
  class StepLikelihood;
  class PairLikelihood;
  class FilterLikelihood;
  Weights MakeWeights(std::span<const localize::Particle> particles) const;
  template <typename Likelihood>
  ActionScore Evaluate(const Action& action, std::span<const Moved> moved, const Weights& weights,
                       Likelihood& likelihood, EvaluateScratch& scratch) const;
  void LookAhead(std::span<const localize::Particle> particles, std::span<const Moved> first,
                 const Weights& weights, FilterLikelihood* filter,
                 std::vector<ActionScore>& scores) const;
  // The heading noise draw of a particle (standard normal; 0 without noise).
  double HeadingDraw(size_t particle, int frame) const;
  // HeadingNoiseSd of the action under motion_noise (0 when unset).
  double HeadingSd(const Action& action) const;
  // theta + sd * draw, normalised (theta itself when sd is 0).
  static double NoisyHeading(double theta, double draw, double sd);
  // MovedPose with the action's heading sd already computed.
  ActionOutcome MovedPoseWithSd(const Pose2& pose, size_t particle, const Action& action, int frame,
                                double heading_sd) const;
  // Whether the filter takes anything from a frame with this observation.
  bool Informs(int observation) const;

  const ObservationPredictor& predictor_;
  PlannerOptions options_;
  std::vector<Action> actions_;
  ConfusionModel confusion_;
  ActionModel motion_;
  std::vector<double> heading_sd_;  // HeadingSd of each action
  std::vector<Pose2> view_pose_;    // ViewPose by observation id
  // p(o | o') across calls (see the header comment); null: per call only.
  std::shared_ptr<LikelihoodMemo> memo_;
};

// The views the robot has taken from the spot it stands on (it has turned
// there since it last moved): bit k set when the heading k sectors
// counter-clockwise of the current one (k = 1..7, a turn's Action::sector)
// has been viewed. Bit 0, the current heading, is always viewed.
using ViewedSectors = unsigned;

// Eq 20's choice under the active policy's two rules (`semloc sim`,
// docs/simulator.md): no forward move right after a blocked one, and no turn
// to a heading already viewed from this spot. The best of `ranked` (best
// first, Planner::Rank) that breaks neither; when every action breaks one,
// the best turn; null when there is neither.
const ActionScore* BestAllowed(std::span<const ActionScore> ranked, bool blocked,
                               ViewedSectors viewed);
// Whether `action` is a turn to a heading in `viewed` (the view rule of
// BestAllowed, which RoutePlanner::Choose applies to a route's first action).
bool TurnsToViewed(const Action& action, ViewedSectors viewed);

// The Action::sector of the turn named `name` among `actions` (nullopt when
// no turn has that name): how `semloc plan --viewed` and POST /plan's
// "viewed" name the views taken, by the turns that would face them.
std::optional<int> TurnSector(std::span<const Action> actions, const std::string& name);
// "no turn 'turn_lft' (did you mean 'turn_left'?) (the turns are ...)": the
// message for a name TurnSector does not know.
std::string NoSuchTurn(std::span<const Action> actions, const std::string& name);

}  // namespace semloc::plan
