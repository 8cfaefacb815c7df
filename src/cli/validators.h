// Checks of floating-point command-line values. CLI11's Range,
// PositiveNumber and NonNegativeNumber test with < and >, and every
// comparison with NaN is false, so they accept "nan" (and Range accepts
// nothing else wrong, but "inf" passes the one-sided checks): a NaN option
// then flows into the models unnoticed. These validators parse the value as
// a double and reject NaN, infinities and values outside the bounds; CLI11
// reports the failure as "--option: <message>" and semloc exits 2.
#pragma once

#include <CLI/CLI.hpp>

namespace semloc::cli {

// A finite number in [min, max].
CLI::Validator FiniteRange(double min, double max);
// A finite number >= 0.
CLI::Validator FiniteNonNegative();
// A finite number > 0.
CLI::Validator FinitePositive();
// A finite number in (0, max].
CLI::Validator FinitePositiveAtMost(double max);

}  // namespace semloc::cli
