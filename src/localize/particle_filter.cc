#include "localize/particle_filter.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>
#include <string>
#include <unordered_map>

#include "common/error.h"
#include "localize/pose_histogram.h"

namespace semloc::localize {

ParticleFilter::ParticleFilter(const map::Map& map, ParticleFilterOptions options)
    : map_(map), options_(options), rng_(options.seed) {
  const auto& o = options_;
  if (o.min_particles < 1 || o.max_particles < o.min_particles)
    ThrowInput("particle filter: need 1 <= min_particles <= max_particles (got " +
               std::to_string(o.min_particles) + ", " + std::to_string(o.max_particles) + ")");
  if (o.particles < o.min_particles || o.particles > o.max_particles)
    ThrowInput("particle filter: particles (" + std::to_string(o.particles) +
               ") must lie in [min_particles, max_particles] = [" +
               std::to_string(o.min_particles) + ", " + std::to_string(o.max_particles) + "]");
  if (!(o.ess_threshold >= 0 && o.ess_threshold <= 1))
    ThrowInput("particle filter: ess_threshold must lie in [0, 1]");
  if (!(o.bin_xy > 0) || !(o.bin_theta > 0) || !(o.kld_epsilon > 0) || !(o.kld_z > 0))
    ThrowInput("particle filter: bin sizes and KLD parameters must be positive");
  if (!(o.alpha_slow >= 0 && o.alpha_slow < o.alpha_fast && o.alpha_fast <= 1))
    ThrowInput("particle filter: need 0 <= alpha_slow < alpha_fast <= 1");
  if (!(o.recovery_z >= 0)) ThrowInput("particle filter: recovery_z must be >= 0");
}

Pose2 ParticleFilter::RandomPose() {
  Vec2 p = map_.SampleFreeSpace(rng_);
  std::uniform_real_distribution<double> heading(-std::numbers::pi, std::numbers::pi);
  return {p.x, p.y, heading(rng_)};
}

void ParticleFilter::InitGlobal() {
  particles_.resize(options_.particles);
  for (Particle& p : particles_) p = {RandomPose(), 1.0 / options_.particles};
  fresh_.assign(particles_.size(), 0);
  w_slow_ = w_fast_ = w_var_ = 0;
  recovery_frames_ = 0;
}

void ParticleFilter::InitAround(const Pose2& pose, double sigma_xy, double sigma_theta) {
  std::normal_distribution<double> unit(0.0, 1.0);
  particles_.resize(options_.particles);
  for (Particle& p : particles_) {
    p.pose = {pose.x + sigma_xy * unit(rng_), pose.y + sigma_xy * unit(rng_),
              NormalizeAngle(pose.theta + sigma_theta * unit(rng_))};
    p.weight = 1.0 / options_.particles;
  }
  fresh_.assign(particles_.size(), 0);
  w_slow_ = w_fast_ = w_var_ = 0;
  recovery_frames_ = 0;
}

void ParticleFilter::SetParticles(std::vector<Particle> particles) {
  particles_ = std::move(particles);
  fresh_.assign(particles_.size(), 0);
  Normalize();
}

void ParticleFilter::Predict(const Pose2& increment) {
  if (increment.x == 0 && increment.y == 0 && increment.theta == 0) return;
  // Bad input must not turn the belief into NaN (the noise of a move of
  // 1e160 m overflows): a move longer than the map cannot happen between two
  // frames of a robot on it, and the sampled poses must stay finite.
  auto describe = [&] {
    std::ostringstream s;
    s << "odometry increment (dx " << increment.x << ", dy " << increment.y << ", dtheta "
      << increment.theta << ")";
    return s.str();
  };
  if (!std::isfinite(increment.x) || !std::isfinite(increment.y) || !std::isfinite(increment.theta))
    ThrowInput(describe() + " is not finite");
  // (A map built in code without bounds has no extent to compare with.)
  const bool bounded = map_.max.x > map_.min.x && map_.max.y > map_.min.y;
  const double extent = (map_.max - map_.min).Norm();
  const double length = std::hypot(increment.x, increment.y);
  if (bounded && length > extent) {
    std::ostringstream s;
    s << describe() << ": a move of " << length << " m is longer than the map's bounds (" << extent
      << " m diagonal)";
    ThrowInput(s.str());
  }
  OdometryStep step = MakeOdometryStep(increment, options_.odometry);
  // Moved into scratch_ with copies of the generator and swapped in only
  // when every pose is finite, so that a refused increment leaves the belief
  // and the random stream as they were (a run that goes on after the error
  // draws what it would have drawn without the bad frame).
  scratch_ = particles_;
  std::mt19937_64 rng = rng_;
  StandardNormal unit_normal = unit_normal_;
  for (Particle& p : scratch_) {
    p.pose = SampleOdometry(p.pose, step, rng, unit_normal);
    if (!std::isfinite(p.pose.x) || !std::isfinite(p.pose.y) || !std::isfinite(p.pose.theta))
      ThrowInput(describe() + ": a moved pose is not finite (a particle far off the map?)");
  }
  particles_.swap(scratch_);
  rng_ = rng;
  unit_normal_ = unit_normal;
}

void ParticleFilter::Normalize() {
  double total = 0;
  for (const Particle& p : particles_) total += p.weight;
  if (!(total > 0) || !std::isfinite(total)) {
    // Every particle was ruled out (cannot happen with the models' outlier
    // floor, but a user model might): fall back to uniform weights.
    for (Particle& p : particles_) p.weight = 1.0 / particles_.size();
    return;
  }
  for (Particle& p : particles_) p.weight /= total;
}

double ParticleFilter::EffectiveSampleSize() const {
  double s = 0;
  for (const Particle& p : particles_) s += p.weight * p.weight;
  return s > 0 ? 1.0 / s : 0.0;
}

UpdateResult ParticleFilter::Update(MeasurementModel& model) {
  UpdateResult r;
  int n_det = model.matched();
  if (!model.informative() || particles_.empty()) {
    r.ess = EffectiveSampleSize();
    return r;
  }
  double mean = 0, mean_detections = 0;
  // The recovery statistic's mean over the particles that were not injected
  // by the last resampling (see the header comment), renormalised.
  double settled_weight = 0, settled_detections = 0;
  const bool has_fresh = fresh_.size() == particles_.size();
  for (size_t i = 0; i < particles_.size(); ++i) {
    Particle& p = particles_[i];
    // p(z | x, m) times the map prior: a particle the odometry carried out of
    // the free space (through a wall, off the corridors) is not a place the
    // robot can be.
    LikelihoodTerms t = model.Terms(p.pose);
    double l = t.detections;
    if (options_.outside_free_space_weight < 1 && !map_.InFreeSpace(p.pose.position()))
      l *= options_.outside_free_space_weight;
    mean_detections += p.weight * l;
    if (!(has_fresh && fresh_[i])) {
      settled_weight += p.weight;
      settled_detections += p.weight * l;
    }
    l *= t.negative;
    mean += p.weight * l;
    p.weight *= l;
  }
  r.mean_likelihood = mean;
  Normalize();
  // Recovery statistics from the detections only: per detection, as a
  // geometric mean, so that w_slow / w_fast compare frames with different
  // numbers of detections on one scale. The negative-information factor
  // stays out: its size depends on how many landmarks the particles predict
  // in view, not on how well the belief explains the frame, and a robot
  // turning towards a blank wall must not look kidnapped. A frame with no
  // detection (only negative information) leaves w_slow, w_fast alone and
  // injects no random particle when it resamples.
  double inject = 0;
  if (n_det > 0) {
    double recovery_mean =
        settled_weight > 0 ? settled_detections / settled_weight : mean_detections;
    double w_avg = std::pow(recovery_mean, 1.0 / n_det);
    // AMCL's averages (both start at the first frame's value). The scatter
    // of the frame means about w_slow is a running variance (the n-th frame
    // enters with weight max(alpha_slow, 1/n), so it is known after a few
    // frames, not after 1 / alpha_slow), taken before this frame and fed
    // only by frames that do not trigger injection: a collapse must not
    // widen the test that is to detect it.
    ++recovery_frames_;
    double inv_n = 1.0 / static_cast<double>(recovery_frames_);
    double d = w_avg - w_slow_;
    if (recovery_frames_ == 1) {
      w_slow_ = w_fast_ = w_avg;
      w_var_ = 0;
    } else {
      w_slow_ += options_.alpha_slow * d;
      w_fast_ += options_.alpha_fast * (w_avg - w_fast_);
    }
    // Only a drop of w_fast that its own noise does not explain: an
    // exponential average with weight a of independent samples of variance
    // v has variance v a / (2 - a); the drop must exceed recovery_z of its sd.
    double a = options_.alpha_fast;
    double sd_fast = std::sqrt(w_var_ * a / (2 - a));
    double level = w_fast_ + options_.recovery_z * sd_fast;
    inject = w_slow_ > 0 ? std::max(0.0, 1.0 - level / w_slow_) : 0.0;
    if (inject == 0 && recovery_frames_ > 1)
      w_var_ += std::max(options_.alpha_slow, inv_n) * ((1 - inv_n) * d * d - w_var_);
  }
  r.ess = EffectiveSampleSize();
  if (r.ess < options_.ess_threshold * particles_.size()) {
    // KLD: size the new set from the bins a same-size resample occupies.
    int k = OccupiedBinsAfterResample(static_cast<int>(particles_.size()));
    int target = std::clamp(KldBound(k, options_.kld_epsilon, options_.kld_z),
                            options_.min_particles, options_.max_particles);
    r.injected = Resample(target, inject);
    r.resampled = true;
  }
  return r;
}

int ParticleFilter::Resample(int count, double inject) {
  size_t n = particles_.size();
  cumulative_.resize(n);
  double acc = 0;
  for (size_t i = 0; i < n; ++i) cumulative_[i] = acc += particles_[i].weight;
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  double step = acc / count;
  double u = u01(rng_) * step;
  scratch_.resize(count);
  fresh_.assign(count, 0);
  size_t i = 0;
  int injected = 0;
  for (int m = 0; m < count; ++m, u += step) {
    while (i + 1 < n && cumulative_[i] < u) ++i;
    if (inject > 0 && u01(rng_) < inject) {
      scratch_[m] = {RandomPose(), 1.0 / count};
      fresh_[m] = 1;
      ++injected;
    } else {
      scratch_[m] = {particles_[i].pose, 1.0 / count};
    }
  }
  particles_.swap(scratch_);
  return injected;
}

int ParticleFilter::OccupiedBinsAfterResample(int count) {
  // The same pass as Resample(count, 0) (and the same draw from rng_), but
  // only the bins of the particles it would pick are collected.
  size_t n = particles_.size();
  cumulative_.resize(n);
  double acc = 0;
  for (size_t i = 0; i < n; ++i) cumulative_[i] = acc += particles_[i].weight;
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  double step = acc / count;
  double u = u01(rng_) * step;
  bin_keys_.clear();
  size_t i = 0, last = n;
  for (int m = 0; m < count; ++m, u += step) {
    while (i + 1 < n && cumulative_[i] < u) ++i;
    if (i != last) bin_keys_.push_back(BinKey(particles_[i].pose));
    last = i;
  }
  std::sort(bin_keys_.begin(), bin_keys_.end());
  return static_cast<int>(std::unique(bin_keys_.begin(), bin_keys_.end()) - bin_keys_.begin());
}

int ParticleFilter::KldBound(int k, double epsilon, double z) {
  if (k <= 1) return 1;
  // n = (k - 1) / (2 eps) * (1 - 2/(9(k-1)) + sqrt(2/(9(k-1))) z)^3
  double a = 2.0 / (9.0 * (k - 1));
  double b = 1 - a + std::sqrt(a) * z;
  double n = (k - 1) / (2 * epsilon) * b * b * b;
  return n > 1e9 ? 1000000000 : static_cast<int>(std::ceil(n));
}

int64_t ParticleFilter::BinKey(const Pose2& p) const {
  return PoseBinKey(p, {options_.bin_xy, options_.bin_theta});
}

int ParticleFilter::OccupiedBins() const {
  std::vector<int64_t> keys;
  keys.reserve(particles_.size());
  for (const Particle& p : particles_) keys.push_back(BinKey(p.pose));
  std::sort(keys.begin(), keys.end());
  return static_cast<int>(std::unique(keys.begin(), keys.end()) - keys.begin());
}

double ParticleFilter::Entropy() const {
  return HistogramEntropy(particles_, {options_.bin_xy, options_.bin_theta});
}

Estimate ParticleFilter::ComputeEstimate() const {
  return EstimateOfParticles(particles_, options_.bin_xy);
}

Estimate EstimateOfParticles(std::span<const Particle> particles, double bin_xy) {
  Estimate est;
  if (particles.empty()) return est;
  // Cells of bin_xy holding particles, then 8-connected components.
  auto cell_of = [&](const Pose2& p) {
    return std::pair<int64_t, int64_t>{static_cast<int64_t>(std::floor(p.x / bin_xy)),
                                       static_cast<int64_t>(std::floor(p.y / bin_xy))};
  };
  auto key = [](int64_t cx, int64_t cy) { return (cx << 32) ^ (cy & 0xffffffff); };
  std::unordered_map<int64_t, int> cell_index;
  std::vector<std::pair<int64_t, int64_t>> cells;
  std::vector<int> particle_cell(particles.size());
  for (size_t i = 0; i < particles.size(); ++i) {
    auto c = cell_of(particles[i].pose);
    auto [it, added] =
        cell_index.try_emplace(key(c.first, c.second), static_cast<int>(cells.size()));
    if (added) cells.push_back(c);
    particle_cell[i] = it->second;
  }
  std::vector<int> component(cells.size(), -1);
  int n_comp = 0;
  std::vector<int> stack;
  for (size_t s = 0; s < cells.size(); ++s) {
    if (component[s] >= 0) continue;
    component[s] = n_comp;
    stack.assign(1, static_cast<int>(s));
    while (!stack.empty()) {
      int c = stack.back();
      stack.pop_back();
      for (int dx = -1; dx <= 1; ++dx)
        for (int dy = -1; dy <= 1; ++dy) {
          auto it = cell_index.find(key(cells[c].first + dx, cells[c].second + dy));
          if (it == cell_index.end() || component[it->second] >= 0) continue;
          component[it->second] = n_comp;
          stack.push_back(it->second);
        }
    }
    ++n_comp;
  }
  struct Acc {
    double w = 0, x = 0, y = 0, s = 0, c = 0;
    int n = 0;
  };
  std::vector<Acc> acc(n_comp);
  for (size_t i = 0; i < particles.size(); ++i) {
    const Particle& p = particles[i];
    Acc& a = acc[component[particle_cell[i]]];
    a.w += p.weight;
    a.x += p.weight * p.pose.x;
    a.y += p.weight * p.pose.y;
    a.s += p.weight * std::sin(p.pose.theta);
    a.c += p.weight * std::cos(p.pose.theta);
    ++a.n;
  }
  for (const Acc& a : acc) {
    if (a.w <= 0) continue;
    est.hypotheses.push_back({{a.x / a.w, a.y / a.w, std::atan2(a.s, a.c)}, a.w, a.n});
  }
  std::sort(est.hypotheses.begin(), est.hypotheses.end(),
            [](const Hypothesis& a, const Hypothesis& b) { return a.weight > b.weight; });
  if (est.hypotheses.size() > 5) est.hypotheses.resize(5);
  if (!est.hypotheses.empty()) est.pose = est.hypotheses.front().pose;
  return est;
}

}  // namespace semloc::localize
