#include "localize/motion_model.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace semloc::localize {

OdometryStep MakeOdometryStep(const Pose2& increment, const OdometryNoise& noise) {
  OdometryStep s;
  s.trans = std::hypot(increment.x, increment.y);
  // Below a millimetre the direction of travel is noise: treat it as a turn
  // on the spot.
  s.rot1 = s.trans < 1e-3 ? 0.0 : std::atan2(increment.y, increment.x);
  s.rot2 = AngleDiff(increment.theta, s.rot1);
  // AMCL folds both rotations into [0, pi/2] (min(|a|, pi - |a|)) so that
  // driving backwards (rot1 ~ pi, rot2 ~ -pi) is not taken for two half
  // turns. The fold belongs to backward travel only: applied to a turn on the
  // spot it gave a half turn no rotation noise at all and a 135-degree turn
  // that of a 45-degree one, in the filter and in the simulator alike.
  const bool backward = s.trans >= 1e-3 && std::abs(s.rot1) > std::numbers::pi / 2;
  auto size = [backward](double a) {
    return backward ? std::min(std::abs(a), std::numbers::pi - std::abs(a)) : std::abs(a);
  };
  s.rot1_size = size(s.rot1);
  s.rot2_size = size(s.rot2);
  double r1 = s.rot1_size, r2 = s.rot2_size, t2 = s.trans * s.trans;
  s.sd_rot1 = std::sqrt(noise.alpha1 * r1 * r1 + noise.alpha2 * t2);
  s.sd_rot2 = std::sqrt(noise.alpha1 * r2 * r2 + noise.alpha2 * t2);
  s.sd_trans = std::sqrt(noise.alpha3 * t2 + noise.alpha4 * (r1 * r1 + r2 * r2));
  return s;
}

double StandardNormal::operator()(std::mt19937_64& rng) {
  if (has_spare_) {
    has_spare_ = false;
    return spare_;
  }
  auto uniform = [&rng] { return static_cast<double>(rng() >> 11) * 0x1.0p-53; };  // [0, 1)
  double u, v, s;
  do {
    u = 2 * uniform() - 1;
    v = 2 * uniform() - 1;
    s = u * u + v * v;
  } while (s >= 1 || s == 0);
  double f = std::sqrt(-2 * std::log(s) / s);
  spare_ = v * f;
  has_spare_ = true;
  return u * f;
}

Pose2 SampleOdometry(const Pose2& pose, const OdometryStep& step, std::mt19937_64& rng,
                     StandardNormal& unit) {
  double h_rot1 = step.rot1 - step.sd_rot1 * unit(rng);
  double h_trans = step.trans - step.sd_trans * unit(rng);
  double h_rot2 = step.rot2 - step.sd_rot2 * unit(rng);
  double heading = pose.theta + h_rot1;
  // NormalizeAngle returns an angle already in (-pi, pi] unchanged; most
  // headings are, and its std::remainder was a fifth of the prediction's
  // cost, so it runs only for the others (the same value either way).
  double theta = heading + h_rot2;
  if (!(theta > -std::numbers::pi && theta <= std::numbers::pi)) theta = NormalizeAngle(theta);
  return {pose.x + h_trans * std::cos(heading), pose.y + h_trans * std::sin(heading), theta};
}

Pose2 SampleOdometry(const Pose2& pose, const Pose2& increment, const OdometryNoise& noise,
                     std::mt19937_64& rng) {
  StandardNormal unit;
  return SampleOdometry(pose, MakeOdometryStep(increment, noise), rng, unit);
}

}  // namespace semloc::localize
