// Checks of floating-point command-line values. CLI11's Range,
// PositiveNumber and NonNegativeNumber test with < and >, and every
// comparison with NaN is false, so they accept "nan" (and Range accepts
// nothing else wrong, but "inf" passes the one-sided checks): a NaN option
// then flows into the models unnoticed. These validators parse the value as
// a double and reject NaN, infinities and values outside the bounds; CLI11
// reports the failure as "--option: <message>" and semloc exits 2.
#pragma once

#include <CLI/CLI.hpp>
#include <optional>
#include <string>

#include "plan/route_planner.h"

namespace semloc::cli {

// A finite number in [min, max].
CLI::Validator FiniteRange(double min, double max);
// A finite number >= 0.
CLI::Validator FiniteNonNegative();
// A finite number > 0.
CLI::Validator FinitePositive();
// A finite number in (0, max].
CLI::Validator FinitePositiveAtMost(double max);
// A whole number >= 1 (counts, depths, limits): CLI::PositiveNumber's message
// spells out its range up to DBL_MAX in 300 digits.
CLI::Validator AtLeastOne();
// A whole number >= min.
CLI::Validator AtLeast(unsigned long long min);
// A whole number >= 0 (seeds): "-1" is refused, not taken as 2^64 - 1.
CLI::Validator AtLeastZero();

// --z-rand, the measurement models' outlier floor, in (0, 1]; unset leaves
// the floor to the map's camera (localize/measurement_model.h). One help
// text and one check for every command that runs the filter.
CLI::Option* AddZRandOption(CLI::App* cmd, std::optional<double>* z_rand);

// --forward-mode straight|corridor: how a forward action drives
// (plan::ActionOptions::along_corridor, plan/actions.h). One help text for
// every command that moves or predicts with the planner's actions.
CLI::Option* AddForwardModeOption(CLI::App* cmd, bool* along_corridor);

// --no-routes, --route-depth and --route-max-ratio: whether and how the
// active policy plans routes for a split belief (plan/route_planner.h). One
// help text and one check for `semloc sim` and `semloc plan`; `prefix` starts
// each help text ("active policy: " for sim).
void AddRouteOptions(CLI::App* cmd, bool* no_routes, plan::RouteOptions* routes,
                     const std::string& prefix);

}  // namespace semloc::cli
