#include "localize/motion_model.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace semloc::localize {

Pose2 SampleOdometry(const Pose2& pose, const Pose2& increment, const OdometryNoise& noise,
                     std::mt19937_64& rng) {
  std::normal_distribution<double> unit(0.0, 1.0);
  double trans = std::hypot(increment.x, increment.y);
  // Below a millimetre the direction of travel is noise: treat it as a turn
  // on the spot.
  double rot1 = trans < 1e-3 ? 0.0 : std::atan2(increment.y, increment.x);
  double rot2 = AngleDiff(increment.theta, rot1);
  auto fold = [](double a) { return std::min(std::abs(a), std::numbers::pi - std::abs(a)); };
  double r1 = fold(rot1), r2 = fold(rot2);
  double sd_rot1 = std::sqrt(noise.alpha1 * r1 * r1 + noise.alpha2 * trans * trans);
  double sd_rot2 = std::sqrt(noise.alpha1 * r2 * r2 + noise.alpha2 * trans * trans);
  double sd_trans = std::sqrt(noise.alpha3 * trans * trans + noise.alpha4 * (r1 * r1 + r2 * r2));
  double h_rot1 = rot1 - sd_rot1 * unit(rng);
  double h_trans = trans - sd_trans * unit(rng);
  double h_rot2 = rot2 - sd_rot2 * unit(rng);
  double heading = pose.theta + h_rot1;
  return {pose.x + h_trans * std::cos(heading), pose.y + h_trans * std::sin(heading),
          NormalizeAngle(heading + h_rot2)};
}

}  // namespace semloc::localize
