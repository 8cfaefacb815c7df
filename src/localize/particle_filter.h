// ParticleFilter: Monte Carlo localization (paper section II.B, eqs 12-14)
// on a map, with the machinery AMCL users expect:
//  - prediction with the odometry model (motion_model.h);
//  - importance weights from a MeasurementModel (eq 13, with the negative
//    information of eq 9 when the model has it), times the map prior
//    (outside_free_space_weight for a pose outside the free space),
//    multiplied into the particles' weights and normalised, on every frame
//    the model calls informative() (a frame with no detection is when the
//    model applies negative information);
//  - low-variance (systematic) resampling, only when the effective sample
//    size 1 / sum w^2 falls below ess_threshold * N;
//  - KLD-adaptive particle count (Fox 2003): at each resampling the number of
//    particles is the KLD bound for the number k of occupied histogram bins
//    (bin_xy x bin_xy x bin_theta) of the resampled set, clamped to
//    [min_particles, max_particles];
//  - recovery (AMCL's augmented MCL): running averages w_slow, w_fast of the
//    frame's mean likelihood of its detections (taken per detection, as a
//    geometric mean, so that frames with many detections do not look
//    "worse"; without the negative-information factor, whose size depends
//    on how many landmarks the particles predict in view); at resampling
//    each particle is replaced with probability
//    max(0, 1 - (w_fast + recovery_z sd_fast) / w_slow) by a uniform draw
//    from the map's free space, sd_fast the sampling noise of w_fast (from
//    the running variance of the frame means), so that the ordinary
//    frame-to-frame scatter of a belief that is right injects nothing; and
//    the frame mean leaves out the particles the last resampling injected, whose
//    poor likelihood would otherwise lower w_fast and inject more (a loop
//    that kept a tracking filter injecting for minutes on MRCLAM). Frames
//    with no detection neither update w_slow, w_fast nor inject.
// Entropy (eq 15) is the discrete entropy -sum p log p (nats) of the weights
// on the same histogram (xy cells of bin_xy, theta bins of bin_theta).
// The estimate is the weighted mean of the heaviest cluster: xy cells of
// bin_xy holding particles, grouped into 8-connected components; the top
// clusters are reported as hypotheses.
//
// Deterministic: all randomness comes from the filter's own std::mt19937_64
// seeded by Options::seed.
#pragma once

#include <algorithm>
#include <cstdint>
#include <random>
#include <span>
#include <vector>

#include "common/geometry.h"
#include "localize/measurement_model.h"
#include "localize/motion_model.h"
#include "map/map.h"

namespace semloc::localize {

struct Particle {
  Pose2 pose;
  double weight = 0;
};

// KLD lower bound for a run of `particles` particles when the user gives
// none: a tenth of them, at least 100 (the KLD's useful minimum), and never
// more than the run's upper bound `max_particles`.
inline int DefaultMinParticles(int particles, int max_particles) {
  return std::min(max_particles, std::max(100, particles / 10));
}

struct ParticleFilterOptions {
  int particles = 2000;                              // initial count
  int min_particles = 100;                           // KLD lower bound
  int max_particles = 2000;                          // KLD upper bound
  double ess_threshold = 0.5;                        // resample when ESS < this * N
  double bin_xy = 0.5;                               // metres (KLD, entropy, clusters)
  double bin_theta = 10.0 * 3.14159265358979 / 180;  // radians
  double kld_epsilon = 0.05;                         // KLD error bound
  double kld_z = 2.326;  // upper 1 - delta quantile of N(0,1) (delta = 0.01)
  double alpha_slow = 0.001, alpha_fast = 0.1;
  // Recovery injects only when w_fast lies more than recovery_z standard
  // deviations of its own sampling noise below w_slow (header comment);
  // 2.326 is the one-sided 1% quantile of N(0,1), the KLD's z. 0: AMCL's rule.
  double recovery_z = 2.326;
  // Map prior applied with each measurement update: the weight factor of a
  // particle outside the map's free space (Map::InFreeSpace). Not 0, so that
  // a belief entirely outside (a robot off the mapped corridors) survives.
  double outside_free_space_weight = 0.01;
  OdometryNoise odometry;
  uint64_t seed = 1;
};

struct Hypothesis {
  Pose2 pose;         // weighted mean of the cluster
  double weight = 0;  // total weight of the cluster
  int particles = 0;
};

struct Estimate {
  Pose2 pose;
  std::vector<Hypothesis> hypotheses;  // heaviest first (at most 5)
};

// The estimate of a particle set (the header comment): xy cells of `bin_xy`
// holding particles, grouped into 8-connected components, the heaviest five
// as hypotheses (weighted means, circular for the heading; weights as the
// particles carry them), the heaviest one's mean as the pose.
Estimate EstimateOfParticles(std::span<const Particle> particles, double bin_xy);

struct UpdateResult {
  double mean_likelihood = 0;  // sum_i w_i p(z | x_i) before normalising (all factors)
  double ess = 0;              // after the update, before any resampling
  bool resampled = false;
  int injected = 0;  // random particles injected
};

class ParticleFilter {
 public:
  // Throws Error(kInput) for inconsistent options.
  ParticleFilter(const map::Map& map, ParticleFilterOptions options);

  void InitGlobal();  // uniform over the free space, uniform heading
  void InitAround(const Pose2& pose, double sigma_xy, double sigma_theta);

  // Moves every particle by the odometry `increment` with sampled noise.
  // Throws Error(kInput), leaving the particles and the generator as they
  // were, when the increment is not finite, its translation is
  // longer than the diagonal of the map's bounds (when it has bounds), or a
  // moved pose is not finite.
  void Predict(const Pose2& increment);
  // Weights the particles by `model` for its current frame (a frame the
  // model says is not informative changes nothing) and resamples when the
  // ESS is low.
  UpdateResult Update(MeasurementModel& model);

  double EffectiveSampleSize() const;
  double Entropy() const;
  Estimate ComputeEstimate() const;

  const std::vector<Particle>& particles() const { return particles_; }
  void SetParticles(std::vector<Particle> particles);  // normalises weights
  const ParticleFilterOptions& options() const { return options_; }
  double w_slow() const { return w_slow_; }
  double w_fast() const { return w_fast_; }

  // Systematic resampling to `count` particles with injection probability
  // `inject` (exposed for tests; Update calls it).
  int Resample(int count, double inject);
  // The KLD bound on the particle count for k occupied bins.
  static int KldBound(int k, double epsilon, double z);
  // Number of occupied bins of the particles (xy x theta histogram).
  int OccupiedBins() const;
  // OccupiedBins() of the set Resample(count, 0) would produce, without
  // producing it (draws the same random number from the filter's generator).
  int OccupiedBinsAfterResample(int count);

 private:
  int64_t BinKey(const Pose2& p) const;
  Pose2 RandomPose();
  void Normalize();

  const map::Map& map_;
  ParticleFilterOptions options_;
  std::mt19937_64 rng_;
  StandardNormal unit_normal_;  // motion noise
  std::vector<Particle> particles_;
  std::vector<double> cumulative_;  // scratch for resampling
  std::vector<Particle> scratch_;
  std::vector<int64_t> bin_keys_;  // scratch for OccupiedBinsAfterResample
  // fresh_[i]: particle i was injected by the last resampling (sized like
  // particles_, or empty before any initialisation).
  std::vector<char> fresh_;
  double w_slow_ = 0, w_fast_ = 0;
  double w_var_ = 0;             // running variance of w_avg about w_slow (alpha_slow)
  int64_t recovery_frames_ = 0;  // frames that updated w_slow, w_fast
};

}  // namespace semloc::localize
