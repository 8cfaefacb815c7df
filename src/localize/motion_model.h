// Odometry motion model for logs: Probabilistic Robotics' (Thrun, Burgard,
// Fox, table 5.6) sample_motion_model_odometry, as AMCL's "diff" model. The
// robot-frame increment (dx, dy, dtheta) — log velocities are integrated to
// one by log::Odometry::AsIncrement — is decomposed into rot1, trans, rot2,
// each perturbed by zero-mean Gaussian noise whose variance is
//   rot1, rot2: alpha1 * rot^2 + alpha2 * trans^2
//   trans:      alpha3 * trans^2 + alpha4 * (rot1^2 + rot2^2)
// Backward motion is not penalised as a half turn: the rotation noise uses
// min(|rot|, pi - |rot|), as AMCL does.
#pragma once

#include <random>

#include "common/geometry.h"

namespace semloc::localize {

struct OdometryNoise {
  double alpha1 = 0.2;  // rotation noise from rotation
  double alpha2 = 0.2;  // rotation noise from translation
  double alpha3 = 0.2;  // translation noise from translation
  double alpha4 = 0.2;  // translation noise from rotation
};

// One sample of the pose after moving by `increment` (robot frame) from `pose`.
Pose2 SampleOdometry(const Pose2& pose, const Pose2& increment, const OdometryNoise& noise,
                     std::mt19937_64& rng);
// The decomposition and noise of one increment, the same for every particle:
// computed once per prediction by MakeOdometryStep.
struct OdometryStep {
  double rot1 = 0, trans = 0, rot2 = 0;
  // The rotations' sizes the noise grows with: |rot1|, |rot2|, except for
  // backward travel, where both are folded (min(|a|, pi - |a|)) so that
  // reversing is not two half turns.
  double rot1_size = 0, rot2_size = 0;
  double sd_rot1 = 0, sd_trans = 0, sd_rot2 = 0;
};
OdometryStep MakeOdometryStep(const Pose2& increment, const OdometryNoise& noise);

// Standard normal draws (Marsaglia's polar method on 53-bit uniforms taken
// straight from the generator's bits); keeps the pair's second value for the
// next call. Deterministic for a given generator state. Cheaper than
// std::normal_distribution with std::generate_canonical, which is most of the
// prediction's cost at 10,000 particles.
class StandardNormal {
 public:
  double operator()(std::mt19937_64& rng);

 private:
  double spare_ = 0;
  bool has_spare_ = false;
};

// One sample for a prepared step.
Pose2 SampleOdometry(const Pose2& pose, const OdometryStep& step, std::mt19937_64& rng,
                     StandardNormal& unit);

}  // namespace semloc::localize
