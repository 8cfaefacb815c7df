#include "cli/validators.h"

#include <charconv>
#include <cmath>
#include <sstream>
#include <string>

#include "cli/output.h"
#include "plan/actions.h"

namespace semloc::cli {
namespace {

// The check shared by the three validators: `text` parses as a finite
// double v with v >= min (v > min when `strict`) and v <= max; else the
// message naming the requirement.
std::string CheckFinite(const std::string& text, double min, bool strict, double max,
                        const std::string& requirement) {
  double v = 0;
  std::istringstream in(text);
  in >> v;
  char rest = 0;
  const bool parsed = !in.fail() && !(in >> rest);
  if (!parsed || !std::isfinite(v) || v < min || (strict && v == min) || v > max)
    return "must be " + requirement + " (got '" + text + "')";
  return {};
}

// The check of AtLeast: `text` is a whole number
// (decimal digits only: no sign, no point) >= min. CLI11 then converts it to
// the option's integer type and reports values beyond that type; its own
// conversion (strtoull) would take "-1" for an unsigned option as
// 18446744073709551615.
std::string CheckWhole(const std::string& text, unsigned long long min) {
  unsigned long long v = 0;
  const char* end = text.data() + text.size();
  const auto [stop, error] = std::from_chars(text.data(), end, v);
  if (error == std::errc::result_out_of_range) return "is too large (got '" + text + "')";
  if (error != std::errc() || stop != end || v < min)
    return "must be a whole number >= " + std::to_string(min) + " (got '" + text + "')";
  return {};
}

}  // namespace

CLI::Validator FiniteRange(double min, double max) {
  const std::string requirement =
      "a finite number in [" + CellText(min) + ", " + CellText(max) + "]";
  return CLI::Validator(
      [=](std::string& text) { return CheckFinite(text, min, false, max, requirement); },
      "FLOAT in [" + CellText(min) + " - " + CellText(max) + "]");
}

CLI::Validator FiniteNonNegative() {
  return CLI::Validator(
      [](std::string& text) {
        return CheckFinite(text, 0, false, HUGE_VAL, "a finite number >= 0");
      },
      "FLOAT >= 0");
}

CLI::Validator FinitePositive() {
  return CLI::Validator(
      [](std::string& text) { return CheckFinite(text, 0, true, HUGE_VAL, "a finite number > 0"); },
      "FLOAT > 0");
}

CLI::Validator AtLeast(unsigned long long min) {
  return CLI::Validator([min](std::string& text) { return CheckWhole(text, min); },
                        "INT >= " + std::to_string(min));
}

CLI::Validator AtLeastOne() { return AtLeast(1); }

CLI::Validator AtLeastZero() { return AtLeast(0); }

CLI::Validator FinitePositiveAtMost(double max) {
  const std::string requirement = "a finite number in (0, " + CellText(max) + "]";
  return CLI::Validator(
      [=](std::string& text) { return CheckFinite(text, 0, true, max, requirement); },
      "FLOAT in (0 - " + CellText(max) + "]");
}

CLI::Option* AddZRandOption(CLI::App* cmd, std::optional<double>* z_rand) {
  return cmd
      ->add_option("--z-rand", *z_rand,
                   "the filter's outlier floor of each detection's likelihood, as AMCL's z_rand "
                   "(both models; default: derived from the map camera's false_positive_rate "
                   "when the map gives it, else 0.05; docs/localizer.md)")
      ->check(FinitePositiveAtMost(1.0));
}

CLI::Option* AddForwardModeOption(CLI::App* cmd, bool* along_corridor) {
  return cmd
      ->add_option_function<std::string>(
          "--forward-mode",
          [along_corridor](const std::string& mode) {
            *along_corridor = plan::ParseForwardMode(mode);
          },
          "how forward_k drives: straight along the heading, or corridor: first turn "
          "onto the axis of the map's edge corridor nearest the heading (within 40 "
          "degrees), then drive (plan/actions.h)")
      ->check(CLI::IsMember({plan::ForwardModeName(false), plan::ForwardModeName(true)}))
      ->default_str(plan::ForwardModeName(*along_corridor));
}

void AddRouteOptions(CLI::App* cmd, bool* no_routes, plan::RouteOptions* routes,
                     const std::string& prefix) {
  cmd->add_flag("--no-routes", *no_routes,
                prefix +
                    "eq 20's greedy choice even when the belief is split between two distant "
                    "hypotheses (default: the first action of the best route of up to "
                    "--route-depth actions, plan/route_planner.h)");
  cmd->add_option("--route-depth", routes->depth, prefix + "actions per route for a split belief")
      ->check(CLI::Range(plan::kMinRouteDepth, plan::kMaxRouteDepth))
      ->capture_default_str();
  cmd->add_option("--route-max-ratio", routes->max_ratio,
                  prefix +
                      "the most one predicted frame may change a route's odds between the two "
                      "hypotheses (a likelihood ratio)")
      ->check(FiniteRange(plan::kMinRouteMaxRatio, plan::kMaxRouteMaxRatio))
      ->capture_default_str();
}

}  // namespace semloc::cli
