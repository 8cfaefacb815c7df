#include "plan/planner.h"

#include <algorithm>
#include <atomic>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <mutex>
#include <numbers>
#include <optional>
#include <string>
#include <unordered_map>
#include <utility>

#include "common/counter_random.h"
#include "common/error.h"
#include "common/text.h"

namespace semloc::plan {

struct Planner::Moved {
  int64_t key = 0;  // histogram bin of the moved pose
  int observation = 0;
  bool blocked = false;
  // The particle is the index in its vector (the Rank call's particle order).
};

// Per-particle numbers of one Rank / Score call, shared by every action.
struct Planner::Weights {
  std::vector<double> w;      // normalised weights
  std::vector<double> wlogw;  // w log w (w > 0); empty: computed per bin
};

// p(o | o') and its log for every pair of observation ids, computed on first
// use and kept for the Planner's life (see the header comment). Rows (one per
// observed id) are allocated under a mutex the first time they are needed;
// entries are atomics written with the value every thread would compute, so
// a race only computes a value twice.
class Planner::LikelihoodMemo {
 public:
  LikelihoodMemo(const ConfusionModel& model, int observation_count)
      : model_(model),
        count_(observation_count),
        rows_(std::make_unique<std::atomic<Entry*>[]>(observation_count)),
        owned_(observation_count) {
    for (int o = 0; o < count_; ++o) rows_[o].store(nullptr, std::memory_order_relaxed);
  }
  double Get(int observed, int predicted) {
    std::atomic<double>& v = Row(observed)[predicted].value;
    double value = v.load(std::memory_order_relaxed);
    if (value < 0) {
      value = model_.Likelihood(observed, predicted);
      v.store(value, std::memory_order_relaxed);
    }
    return value;
  }
  double Log(int observed, int predicted) {
    std::atomic<double>& l = Row(observed)[predicted].log;
    double log = l.load(std::memory_order_relaxed);
    if (std::isnan(log)) {
      log = std::log(Get(observed, predicted));
      l.store(log, std::memory_order_relaxed);
    }
    return log;
  }

 private:
  struct Entry {
    std::atomic<double> value{-1.0};                                    // < 0: not computed
    std::atomic<double> log{std::numeric_limits<double>::quiet_NaN()};  // NaN: not computed
  };
  Entry* Row(int observed) {
    Entry* row = rows_[observed].load(std::memory_order_acquire);
    if (row != nullptr) return row;
    std::lock_guard<std::mutex> lock(mutex_);
    row = rows_[observed].load(std::memory_order_relaxed);
    if (row == nullptr) {
      owned_[observed] = std::make_unique<Entry[]>(count_);
      row = owned_[observed].get();
      rows_[observed].store(row, std::memory_order_release);
    }
    return row;
  }

  const ConfusionModel model_;  // a copy: copies of the Planner share the memo
  int count_;
  std::unique_ptr<std::atomic<Entry*>[]> rows_;
  std::mutex mutex_;                             // guards owned_
  std::vector<std::unique_ptr<Entry[]>> owned_;  // by observed id
};

// p(o | o') and log p(o | o') for the observations of one Rank call (the log
// only when asked for: eq 15's q log q): read from the Planner's memo when it
// has one, else computed once per pair of the call.
class Planner::LikelihoodCache {
 public:
  LikelihoodCache(const ConfusionModel& model, int observation_count, const std::vector<int>& ids,
                  bool cache_logs, LikelihoodMemo* memo)
      : model_(model), memo_(memo), cache_logs_(cache_logs) {
    if (memo_ != nullptr) return;
    compact_.assign(observation_count, -1);
    size_ = static_cast<int>(ids.size());
    for (int i = 0; i < size_; ++i) compact_[ids[i]] = i;
    values_.assign(static_cast<size_t>(size_) * size_, {-1.0, 0.0});
  }
  // By observation ids (of the call's `ids`).
  double Get(int observed, int predicted) {
    if (memo_ != nullptr) return memo_->Get(observed, predicted);
    return Entry(observed, predicted).value;
  }
  double Log(int observed, int predicted) {
    if (memo_ != nullptr) return memo_->Log(observed, predicted);
    if (!cache_logs_) return std::log(Get(observed, predicted));
    Value& v = Entry(observed, predicted);
    if (!v.has_log) v.log = std::log(v.value), v.has_log = true;
    return v.log;
  }

 private:
  struct Value {
    double value, log;
    bool has_log = false;
  };
  Value& Entry(int observed, int predicted) {
    Value& v = values_[static_cast<size_t>(compact_[observed]) * size_ + compact_[predicted]];
    if (v.value < 0) v.value = model_.Likelihood(observed, predicted);
    return v;
  }

  const ConfusionModel& model_;
  LikelihoodMemo* memo_;
  std::vector<int> compact_;
  int size_ = 0;
  bool cache_logs_;
  std::vector<Value> values_;
};

// Evaluate's buffers, allocated once per Rank call and left empty by each
// Evaluate for the next action (every action moves the same particles).
struct Planner::EvaluateScratch {
  // Cells (bin, outcome) -> mass, in an open-addressing table keyed by bin;
  // a bin's further outcomes chain into `extra` (bins holding particles of
  // several outcomes are rare: they straddle a node or sector boundary).
  struct Slot {
    int64_t key = -1;  // bin keys are >= 0
    int outcome = 0;
    int first = -1;  // the bin's particle while it holds only one, else -1
    double mass = 0;
    int extra = -1;  // first further cell of the bin in `extra`
  };
  struct Extra {
    int outcome;
    double mass;
    int next;
  };
  struct Cell {
    int outcome;
    double mass;
  };
  std::vector<Slot> table;
  std::vector<Extra> extra;
  std::vector<int> local;  // observation id -> local outcome (-1: none)
  std::vector<Cell> mixed;
  std::vector<size_t> mixed_bounds;

  // Sized for `particles` moved particles and `count` observation ids.
  void Prepare(size_t particles, int count) {
    size_t capacity = 16;
    while (capacity < 2 * particles) capacity *= 2;
    if (table.size() != capacity) table.assign(capacity, Slot{});
    if (local.size() != static_cast<size_t>(count)) local.assign(count, -1);
  }
};

namespace {

// Total weight, after checking the set (see Rank's contract).
double CheckedTotal(std::span<const localize::Particle> particles) {
  if (particles.empty()) ThrowInput("planner: the belief has no particles");
  double total = 0;
  for (size_t i = 0; i < particles.size(); ++i) {
    const localize::Particle& p = particles[i];
    if (!std::isfinite(p.pose.x) || !std::isfinite(p.pose.y) || !std::isfinite(p.pose.theta))
      ThrowInput("planner: particles[" + std::to_string(i) + "]: the pose is not finite");
    if (!std::isfinite(p.weight) || p.weight < 0)
      ThrowInput("planner: particles[" + std::to_string(i) +
                 "]: the weight must be finite and >= 0");
    total += p.weight;
  }
  if (!(total > 0) || !std::isfinite(total))
    ThrowInput("planner: the particle weights sum to 0 (or overflow)");
  return total;
}

}  // namespace

Planner::Planner(const ObservationPredictor& predictor, PlannerOptions options)
    : predictor_(predictor),
      options_(options),
      actions_(MakeActions(predictor.map(), options.actions)),
      confusion_(predictor, options.confusion),
      motion_(predictor.map(), options.actions.max_forward_steps, options.actions.along_corridor) {
  if (!std::isfinite(options.alpha) || options.alpha < 0)
    ThrowInput("planner: alpha must be a finite number >= 0");
  if (!std::isfinite(options.bin_xy) || options.bin_xy <= 0 || !std::isfinite(options.bin_theta) ||
      options.bin_theta <= 0)
    ThrowInput("planner: the histogram bin sizes must be finite and > 0");
  if (options.lookahead != 1 && options.lookahead != 2)
    ThrowInput("planner: the lookahead must be 1 or 2 steps");
  for (const Action& a : actions_) heading_sd_.push_back(HeadingSd(a));
  // A view pose per observation id: every id is some node view's.
  const map::Map& m = predictor_.map();
  view_pose_.assign(predictor_.observation_count(), Pose2{});
  std::vector<char> has_view(view_pose_.size(), 0);
  for (size_t n = 0; n < m.nodes.size(); ++n)
    for (int sector = 0; sector < 8; ++sector) {
      const int id = predictor_.PredictAt(static_cast<int>(n), sector);
      if (has_view[id]) continue;
      has_view[id] = 1;
      view_pose_[id] = {m.nodes[n].x, m.nodes[n].y, TurnedHeading(0.0, sector)};
    }
  if (options_.share_work && predictor_.observation_count() <= kMaxMemoObservations)
    memo_ = std::make_shared<LikelihoodMemo>(confusion_, predictor_.observation_count());
}

std::vector<log::Detection> Planner::ObservationFrame(int id) const {
  const map::Map& m = predictor_.map();
  std::vector<log::Detection> frame;
  for (const PredictedSighting& s : predictor_.observation(id).sightings) {
    log::Detection d;
    d.id = "planned" + std::to_string(frame.size());
    d.label = predictor_.classes()[s.cls];
    d.range = m.symbols.distance[s.distance].reference;
    d.bearing = TurnedHeading(0.0, s.bearing);
    frame.push_back(std::move(d));
  }
  return frame;
}

// Eq 18's measurement terms for a posterior (PlannerOptions::filter_posterior):
// the filter's likelihood of observation o's frame at observation g's view
// pose, computed once per pair of one Rank or Score call; its own
// ContextualModel, so calls on several threads share nothing.
class Planner::FilterLikelihood {
 public:
  FilterLikelihood(const Planner& planner, const localize::MeasurementOptions& options)
      : planner_(planner), model_(planner.predictor_.map(), options) {}
  double Get(int observed, int view) {
    const int64_t key = static_cast<int64_t>(observed) << 32 | view;
    auto it = values_.find(key);
    if (it != values_.end()) return it->second;
    if (observed != prepared_) {
      const std::vector<log::Detection> frame = planner_.ObservationFrame(observed);
      model_.BeginFrame(frame);
      prepared_ = observed;
    }
    const double value = model_.Likelihood(planner_.ViewPose(view));
    values_.emplace(key, value);
    return value;
  }

 private:
  const Planner& planner_;
  localize::ContextualModel model_;
  int prepared_ = -1;
  std::unordered_map<int64_t, double> values_;
};

double Planner::HeadingDraw(size_t particle, int frame) const {
  if (!options_.motion_noise) return 0;
  return StandardNormalAt(MixBits(options_.noise_seed + kMixIncrement * (2 * particle + frame)));
}

double Planner::HeadingSd(const Action& action) const {
  if (!options_.motion_noise) return 0;
  return HeadingNoiseSd(action, predictor_.map().step_length, *options_.motion_noise);
}

double Planner::NoisyHeading(double theta, double draw, double sd) {
  if (!(sd > 0)) return theta;
  // NormalizeAngle is the identity on (-pi, pi] (std::remainder is exact
  // there): skip it for the usual small draw.
  const double a = theta + sd * draw;
  return a > -std::numbers::pi && a <= std::numbers::pi ? a : NormalizeAngle(a);
}

ActionOutcome Planner::MovedPose(const Pose2& pose, size_t particle, const Action& action,
                                 int frame) const {
  return MovedPoseWithSd(pose, particle, action, frame, HeadingSd(action));
}

ActionOutcome Planner::MovedPoseWithSd(const Pose2& pose, size_t particle, const Action& action,
                                       int frame, double heading_sd) const {
  ActionOutcome out = motion_.Apply(pose, action);
  out.pose.theta = NoisyHeading(out.pose.theta, HeadingDraw(particle, frame), heading_sd);
  return out;
}

double Planner::Entropy(std::span<const localize::Particle> particles) const {
  return localize::HistogramEntropy(particles, bins());
}

// The likelihoods Evaluate needs for one step: p(o | o') of the cache; the
// posterior after an empty observation is the moved belief when the filter
// takes nothing from an empty frame (see the header comment).
class Planner::StepLikelihood {
 public:
  StepLikelihood(const Planner& planner, LikelihoodCache& cache, FilterLikelihood* filter)
      : planner_(planner), cache_(cache), filter_(filter) {}
  int count() const { return planner_.predictor_.observation_count(); }
  double Prob(int o, int g) { return cache_.Get(o, g); }
  double LogProb(int o, int g) { return cache_.Log(o, g); }
  // Whether the posterior after o is the Bayes update with Prob (else: the
  // factor Post: the filter's likelihood with filter_posterior, else 1, the
  // moved belief).
  bool BayesPosterior(int o) const { return !filter_ && planner_.Informs(o); }
  double Post(int o, int g) { return filter_ ? filter_->Get(o, g) : 1.0; }
  double LogPost(int o, int g) { return filter_ ? std::log(filter_->Get(o, g)) : 0.0; }

 private:
  const Planner& planner_;
  LikelihoodCache& cache_;
  FilterLikelihood* filter_;
};

// Two steps (lookahead 2): a joint observation (o1, o2) is a pair of
// observation ids; the sensor's outcomes of the two frames are independent
// given the poses, so p((o1, o2) | (g1, g2)) = p(o1 | g1) p(o2 | g2), and eq
// 19 is applied to both frames at once.
class Planner::PairLikelihood {
 public:
  PairLikelihood(const Planner& planner, LikelihoodCache& cache,
                 const std::vector<std::pair<int, int>>& pairs, FilterLikelihood* filter)
      : planner_(planner), cache_(cache), pairs_(pairs), filter_(filter) {}
  int count() const { return static_cast<int>(pairs_.size()); }
  double Prob(int o, int g) { return Factor(o, g, 0, true) * Factor(o, g, 1, true); }
  double LogProb(int o, int g) { return LogFactor(o, g, 0, true) + LogFactor(o, g, 1, true); }
  bool BayesPosterior(int o) const {
    return !filter_ && planner_.Informs(pairs_[o].first) && planner_.Informs(pairs_[o].second);
  }
  // An empty frame the filter ignores contributes no factor.
  double Post(int o, int g) { return Factor(o, g, 0, false) * Factor(o, g, 1, false); }
  double LogPost(int o, int g) { return LogFactor(o, g, 0, false) + LogFactor(o, g, 1, false); }

 private:
  int Part(int id, int k) const { return k == 0 ? pairs_[id].first : pairs_[id].second; }
  // always: p(o | g) of the sensor model; else the posterior's factor (the
  // filter's likelihood with filter_posterior; an empty frame the filter
  // ignores contributes none).
  double Factor(int o, int g, int k, bool always) {
    if (!always && filter_) return filter_->Get(Part(o, k), Part(g, k));
    if (!always && !planner_.Informs(Part(o, k))) return 1.0;
    return cache_.Get(Part(o, k), Part(g, k));
  }
  double LogFactor(int o, int g, int k, bool always) {
    if (!always && filter_) return std::log(filter_->Get(Part(o, k), Part(g, k)));
    if (!always && !planner_.Informs(Part(o, k))) return 0.0;
    return cache_.Log(Part(o, k), Part(g, k));
  }

  const Planner& planner_;
  LikelihoodCache& cache_;
  const std::vector<std::pair<int, int>>& pairs_;
  FilterLikelihood* filter_;
};

bool Planner::Informs(int observation) const {
  return confusion_.EmptyObservationInforms() ||
         !predictor_.observation(observation).sightings.empty();
}

template <typename Likelihood>
ActionScore Planner::Evaluate(const Action& action, std::span<const Moved> moved,
                              const Weights& weights, Likelihood& likelihood,
                              EvaluateScratch& scratch) const {
  using Slot = EvaluateScratch::Slot;
  ActionScore score;
  score.action = action;
  scratch.Prepare(moved.size(), likelihood.count());
  // Local outcome ids in order of first appearance (deterministic).
  std::vector<int>& local = scratch.local;
  std::vector<int> outcome_ids;  // local outcome -> observation id
  std::vector<double> outcome_mass;
  std::vector<Slot>& table = scratch.table;
  std::vector<EvaluateScratch::Extra>& extra = scratch.extra;
  extra.clear();
  const size_t capacity = table.size();
  const int shift = 64 - std::countr_zero(capacity);
  for (size_t i = 0; i < moved.size(); ++i) {
    const Moved& m = moved[i];
    const int particle = static_cast<int>(i);
    const double w = weights.w[particle];
    if (m.blocked) score.blocked_weight += w;
    int& o = local[m.observation];
    if (o < 0) {
      o = static_cast<int>(outcome_ids.size());
      outcome_ids.push_back(m.observation);
      outcome_mass.push_back(0);
    }
    outcome_mass[o] += w;
    size_t h = static_cast<size_t>((static_cast<uint64_t>(m.key) * 0x9E3779B97F4A7C15ull) >> shift);
    while (table[h].key != -1 && table[h].key != m.key) h = (h + 1) & (capacity - 1);
    Slot& slot = table[h];
    if (slot.key == -1) {
      slot.key = m.key;
      slot.outcome = o;
      slot.first = particle;
      slot.mass = w;
      continue;
    }
    slot.first = -1;
    if (slot.outcome == o) {
      slot.mass += w;
    } else {
      int* link = &slot.extra;
      while (*link >= 0 && extra[*link].outcome != o) link = &extra[*link].next;
      if (*link >= 0) {
        extra[*link].mass += w;
      } else {
        *link = static_cast<int>(extra.size());
        extra.push_back({o, w, -1});
      }
    }
  }
  for (int id : outcome_ids) local[id] = -1;  // left empty for the next action
  const int groups = static_cast<int>(outcome_ids.size());
  std::vector<double> pure_mass(groups, 0.0), pure_mlogm(groups, 0.0);
  // Cells of bins holding several outcomes, and the start of each such bin.
  std::vector<EvaluateScratch::Cell>& mixed = scratch.mixed;
  std::vector<size_t>& mixed_bounds = scratch.mixed_bounds;
  mixed.clear();
  mixed_bounds.clear();
  double moved_entropy = 0;
  for (Slot& slot : table) {
    if (slot.key == -1) continue;
    if (slot.extra < 0) {
      if (slot.mass > 0) {
        // A bin of one particle: its w log w, computed once for all actions.
        const double mlogm = slot.first >= 0 && !weights.wlogw.empty()
                                 ? weights.wlogw[slot.first]
                                 : slot.mass * std::log(slot.mass);
        moved_entropy -= mlogm;
        pure_mass[slot.outcome] += slot.mass;
        pure_mlogm[slot.outcome] += mlogm;
      }
      slot = Slot{};  // left empty for the next action
      continue;
    }
    mixed_bounds.push_back(mixed.size());
    double bin_mass = slot.mass;
    mixed.push_back({slot.outcome, slot.mass});
    for (int e = slot.extra; e >= 0; e = extra[e].next) {
      mixed.push_back({extra[e].outcome, extra[e].mass});
      bin_mass += extra[e].mass;
    }
    if (bin_mass > 0) moved_entropy -= bin_mass * std::log(bin_mass);
    slot = Slot{};
  }
  mixed_bounds.push_back(mixed.size());

  // Likelihood rows: L[o][g] = p(o | g) for the listed outcomes, then the
  // lumped rest 1 - sum_o p(o | g).
  std::vector<double> rest(groups, 1.0);
  std::vector<double> row(groups);
  // With q_b = sum_{cells of b} L[o][g] M: Z = sum_b q_b and
  // Z * H = Z log Z - sum_b q_b log q_b (eq 15 of the posterior). A pure bin
  // of outcome g contributes L M log(L M); summed over g's pure bins:
  // L (sum M log M + m_g log L).
  auto posterior = [&](const std::vector<double>& factors, auto&& log_factor, double* z_out) {
    double z = 0, qlogq = 0;
    for (int g = 0; g < groups; ++g) {
      const double l = factors[g];
      if (l <= 0 || pure_mass[g] <= 0) continue;
      const double log_l = log_factor(g, l);
      z += l * pure_mass[g];
      qlogq += l * (pure_mlogm[g] + pure_mass[g] * log_l);
    }
    for (size_t b = 0; b + 1 < mixed_bounds.size(); ++b) {
      double q = 0;
      for (size_t c = mixed_bounds[b]; c < mixed_bounds[b + 1]; ++c)
        q += factors[mixed[c].outcome] * mixed[c].mass;
      if (q > 0) {
        z += q;
        qlogq += q * std::log(q);
      }
    }
    *z_out = z;
    return qlogq;
  };
  std::vector<double> post(groups);
  double expected = 0;
  for (int o = 0; o <= groups; ++o) {  // the listed outcomes, then the lumped rest
    for (int g = 0; g < groups; ++g) {
      if (o < groups) {
        row[g] = likelihood.Prob(outcome_ids[o], outcome_ids[g]);
        rest[g] -= row[g];
      } else {
        row[g] = std::max(0.0, rest[g]);
      }
    }
    double z = 0;
    const double qlogq = posterior(
        row,
        [&](int g, double l) {
          return o < groups ? likelihood.LogProb(outcome_ids[o], outcome_ids[g]) : std::log(l);
        },
        &z);
    if (z <= 0) continue;
    if (o < groups && !likelihood.BayesPosterior(outcome_ids[o])) {
      // A frame the filter takes nothing from (seeing nothing, on a map that
      // does not know p_detect: no negative information,
      // localize/measurement_model.h): p(o) as above, but the posterior
      // leaves that frame out. Counting the missed sightings as evidence
      // would promise a gain the filter never takes, and a greedy robot
      // would turn back and forth forever. When the map knows p_detect the
      // filter weights an empty frame by the misses, and so does the Bayes
      // update (sensor_confusion.h).
      for (int g = 0; g < groups; ++g) post[g] = likelihood.Post(outcome_ids[o], outcome_ids[g]);
      double zp = 0;
      const double qlogq_post = posterior(
          post, [&](int g, double) { return likelihood.LogPost(outcome_ids[o], outcome_ids[g]); },
          &zp);
      if (zp > 0) expected += z * (std::log(zp) - qlogq_post / zp);
    } else {
      expected += z * std::log(z) - qlogq;
    }
  }
  score.expected_entropy = expected;
  score.moved_entropy = moved_entropy;
  score.information_gain = moved_entropy - expected;
  score.utility = options_.alpha * score.information_gain - action.cost;
  score.outcomes = groups;
  if (groups > 0)
    score.likely_observation =
        outcome_ids[std::max_element(outcome_mass.begin(), outcome_mass.end()) -
                    outcome_mass.begin()];
  return score;
}

Planner::Weights Planner::MakeWeights(std::span<const localize::Particle> particles) const {
  const double total = CheckedTotal(particles);
  Weights weights;
  weights.w.reserve(particles.size());
  for (const localize::Particle& p : particles) weights.w.push_back(p.weight / total);
  if (options_.share_work) {
    weights.wlogw.reserve(particles.size());
    for (double w : weights.w) weights.wlogw.push_back(w > 0 ? w * std::log(w) : 0.0);
  }
  return weights;
}

std::vector<ActionScore> Planner::Rank(std::span<const localize::Particle> particles) const {
  const Weights weights = MakeWeights(particles);
  const localize::PoseBins b = bins();
  const bool share = options_.share_work;

  // Every particle moved by every action: one forward walk serves 1..K, and
  // the nearest node is found once per distinct position (turns stay put).
  // moved[a * n + i]: particle i after action a, in one buffer.
  const size_t n = particles.size();
  std::vector<Moved> moved(actions_.size() * n);
  std::vector<ActionOutcome> walk;
  for (size_t i = 0; i < particles.size(); ++i) {
    const Pose2& pose = particles[i].pose;
    const double draw = HeadingDraw(i, 0);
    motion_.ForwardWalk(pose, walk);
    const int here = predictor_.NearestNode(pose);
    // A turn keeps the position: its xy bin is the start's (shared work).
    const int64_t here_xy = localize::PoseXYKey(pose.position(), b);
    Vec2 last_position = pose.position();
    int last_node = here;
    for (size_t a = 0; a < actions_.size(); ++a) {
      const Action& action = actions_[a];
      if (action.kind == Action::Kind::kForward) {
        ActionOutcome out = walk[action.steps - 1];
        out.pose.theta = NoisyHeading(out.pose.theta, draw, heading_sd_[a]);
        if (out.pose.x != last_position.x || out.pose.y != last_position.y) {
          last_position = out.pose.position();
          last_node = predictor_.NearestNode(out.pose);
        }
        moved[a * n + i] = {
            localize::PoseBinKey(out.pose, b),
            predictor_.PredictAt(last_node, ObservationPredictor::NearestSector(out.pose.theta)),
            out.blocked};
      } else if (share) {
        const double theta =
            NoisyHeading(TurnedHeading(pose.theta, action.sector), draw, heading_sd_[a]);
        moved[a * n + i] = {here_xy | localize::PoseThetaKey(theta, b),
                            predictor_.PredictAt(here, ObservationPredictor::NearestSector(theta)),
                            false};
      } else {
        ActionOutcome out = ApplyAction(predictor_.map(), pose, action);
        out.pose.theta = NoisyHeading(out.pose.theta, draw, heading_sd_[a]);
        moved[a * n + i] = {
            localize::PoseBinKey(out.pose, b),
            predictor_.PredictAt(here, ObservationPredictor::NearestSector(out.pose.theta)),
            out.blocked};
      }
    }
  }
  std::vector<char> seen(predictor_.observation_count(), 0);
  std::vector<int> ids;
  for (const Moved& x : moved)
    if (!seen[x.observation]) seen[x.observation] = 1, ids.push_back(x.observation);
  LikelihoodCache cache(confusion_, predictor_.observation_count(), ids, share, memo_.get());

  std::optional<FilterLikelihood> filter;
  if (options_.filter_posterior) filter.emplace(*this, *options_.filter_posterior);
  StepLikelihood step(*this, cache, filter ? &*filter : nullptr);
  std::vector<ActionScore> scores;
  scores.reserve(actions_.size());
  EvaluateScratch scratch;
  for (size_t a = 0; a < actions_.size(); ++a)
    scores.push_back(Evaluate(actions_[a], std::span<const Moved>(moved).subspan(a * n, n), weights,
                              step, scratch));
  if (options_.lookahead == 2)
    LookAhead(particles, moved, weights, filter ? &*filter : nullptr, scores);
  std::stable_sort(scores.begin(), scores.end(), [](const ActionScore& x, const ActionScore& y) {
    return x.utility > y.utility;
  });
  return scores;
}

ActionScore Planner::Score(std::span<const localize::Particle> particles,
                           const Action& action) const {
  const Weights weights = MakeWeights(particles);
  const localize::PoseBins b = bins();
  std::vector<Moved> moved;
  moved.reserve(particles.size());
  std::vector<char> seen(predictor_.observation_count(), 0);
  std::vector<int> ids;
  const double heading_sd = HeadingSd(action);
  for (size_t i = 0; i < particles.size(); ++i) {
    const ActionOutcome out = MovedPoseWithSd(particles[i].pose, i, action, 0, heading_sd);
    Moved m{localize::PoseBinKey(out.pose, b), predictor_.Predict(out.pose), out.blocked};
    if (!seen[m.observation]) seen[m.observation] = 1, ids.push_back(m.observation);
    moved.push_back(m);
  }
  LikelihoodCache cache(confusion_, predictor_.observation_count(), ids, options_.share_work,
                        memo_.get());
  std::optional<FilterLikelihood> filter;
  if (options_.filter_posterior) filter.emplace(*this, *options_.filter_posterior);
  StepLikelihood step(*this, cache, filter ? &*filter : nullptr);
  EvaluateScratch scratch;
  return Evaluate(action, moved, weights, step, scratch);
}

// Lookahead 2 (see the header): every action followed by forward 1..K. The
// second step starts from the pose the first left each particle at; its
// frame is predicted there, and the pair of frames is one joint outcome.
void Planner::LookAhead(std::span<const localize::Particle> particles, std::span<const Moved> first,
                        const Weights& weights, FilterLikelihood* filter,
                        std::vector<ActionScore>& scores) const {
  const localize::PoseBins b = bins();
  const size_t n = particles.size();  // first[a * n + i]: particle i after action a
  std::vector<const Action*> forwards;
  std::vector<size_t> forward_index;  // index in actions_
  for (size_t a = 0; a < actions_.size(); ++a)
    if (actions_[a].kind == Action::Kind::kForward) {
      forwards.push_back(&actions_[a]);
      forward_index.push_back(a);
    }
  // Second steps of every sequence, [first action][forward k - 1].
  std::vector<std::vector<std::vector<Moved>>> second(
      actions_.size(), std::vector<std::vector<Moved>>(forwards.size()));
  for (auto& per_action : second)
    for (auto& m : per_action) m.reserve(particles.size());
  std::vector<ActionOutcome> walk, walk2;
  for (size_t i = 0; i < particles.size(); ++i) {
    const Pose2& pose = particles[i].pose;
    const double draw = HeadingDraw(i, 0), draw2 = HeadingDraw(i, 1);
    motion_.ForwardWalk(pose, walk);
    for (size_t a = 0; a < actions_.size(); ++a) {
      const Action& action = actions_[a];
      Pose2 after = action.kind == Action::Kind::kForward
                        ? walk[action.steps - 1].pose
                        : Pose2{pose.x, pose.y, TurnedHeading(pose.theta, action.sector)};
      after.theta = NoisyHeading(after.theta, draw, heading_sd_[a]);
      motion_.ForwardWalk(after, walk2);
      Vec2 last_position = after.position();
      int last_node = predictor_.NearestNode(after);
      for (size_t f = 0; f < forwards.size(); ++f) {
        ActionOutcome out = walk2[forwards[f]->steps - 1];
        out.pose.theta = NoisyHeading(out.pose.theta, draw2, heading_sd_[forward_index[f]]);
        if (out.pose.x != last_position.x || out.pose.y != last_position.y) {
          last_position = out.pose.position();
          last_node = predictor_.NearestNode(out.pose);
        }
        second[a][f].push_back(
            {localize::PoseBinKey(out.pose, b),
             predictor_.PredictAt(last_node, ObservationPredictor::NearestSector(out.pose.theta)),
             first[a * n + i].blocked});
      }
    }
  }
  // Joint outcomes (o1, o2), interned; the likelihood cache over every
  // observation id either step predicts.
  std::vector<std::pair<int, int>> pairs;
  std::unordered_map<int64_t, int> pair_ids;
  std::vector<char> seen(predictor_.observation_count(), 0);
  std::vector<int> ids;
  auto note = [&](int id) {
    if (!seen[id]) seen[id] = 1, ids.push_back(id);
  };
  for (size_t a = 0; a < actions_.size(); ++a)
    for (size_t f = 0; f < forwards.size(); ++f)
      for (size_t i = 0; i < second[a][f].size(); ++i) {
        Moved& m = second[a][f][i];
        const int o1 = first[a * n + i].observation;
        note(o1);
        note(m.observation);
        const int64_t key = static_cast<int64_t>(o1) << 32 | m.observation;
        auto [it, fresh] = pair_ids.try_emplace(key, static_cast<int>(pairs.size()));
        if (fresh) pairs.push_back({o1, m.observation});
        m.observation = it->second;
      }
  LikelihoodCache cache(confusion_, predictor_.observation_count(), ids, options_.share_work,
                        memo_.get());
  PairLikelihood joint(*this, cache, pairs, filter);
  EvaluateScratch scratch;
  for (size_t a = 0; a < scores.size(); ++a) {
    ActionScore& score = scores[a];  // still in action order
    for (size_t f = 0; f < forwards.size(); ++f) {
      ActionScore two = Evaluate(score.action, second[a][f], weights, joint, scratch);
      two.utility = options_.alpha * two.information_gain - score.action.cost - forwards[f]->cost;
      if (two.utility > score.utility) {
        score.expected_entropy = two.expected_entropy;
        score.information_gain = two.information_gain;
        score.utility = two.utility;
        score.outcomes = two.outcomes;
        score.moved_entropy = two.moved_entropy;
        score.then = forwards[f]->name;
      }
    }
  }
}

bool TurnsToViewed(const Action& action, ViewedSectors viewed) {
  return action.kind == Action::Kind::kTurn && (viewed >> action.sector & 1u);
}

const ActionScore* BestAllowed(std::span<const ActionScore> ranked, bool blocked,
                               ViewedSectors viewed) {
  for (const ActionScore& s : ranked) {
    if (blocked && s.action.kind == Action::Kind::kForward) continue;
    if (TurnsToViewed(s.action, viewed)) continue;
    return &s;
  }
  // Every view of this spot taken and forward blocked: the best turn.
  for (const ActionScore& s : ranked)
    if (s.action.kind == Action::Kind::kTurn) return &s;
  return nullptr;
}

std::optional<int> TurnSector(std::span<const Action> actions, const std::string& name) {
  for (const Action& a : actions)
    if (a.kind == Action::Kind::kTurn && a.name == name) return a.sector;
  return std::nullopt;
}

std::string NoSuchTurn(std::span<const Action> actions, const std::string& name) {
  std::vector<std::string> turns;
  for (const Action& a : actions)
    if (a.kind == Action::Kind::kTurn) turns.push_back(a.name);
  return "no turn '" + name + "'" + DidYouMean(name, turns) + " (the turns are " +
         JoinStrings(turns, ", ") + ")";
}

}  // namespace semloc::plan
