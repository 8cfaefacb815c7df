// The paper's scene (figs 5 and 6, issue 7 item 6) on a map such as
// data/maps/paper_corridor.json, replayed with the simulator in noise-free
// mode, the particle filter (contextual model, eq 13) and the planner:
//
//  1. The robot stands at a node view (node + heading sector) from which it
//     sees exactly one landmark, of class `first_class` (the Type A
//     doorplate). Unless a view is given, the first such view in the map's
//     node order is used. The filter starts global and takes `observations`
//     frames standing still: the belief has one mode per landmark of that
//     class that looks the same (fig 5).
//  2. The planner ranks the actions on that belief (eqs 15-20); the robot
//     executes the active policy's recommendation (eq 20's best unless the
//     belief is split between two distant hypotheses, plan::Recommend) and
//     observes again `observations` times: when
//     the action brings a distinctive landmark (the fire plug) into view, the
//     belief collapses to one mode (fig 6).
//
// Modes are counted, not assumed: xy cells of mode_cell metres holding more
// than the average weight of an occupied cell, grouped into 8-connected
// components; a component with at
// least mode_min_weight of the total weight is a mode. The expected count is
// the number of landmarks of `first_class` that some node view of the
// contextual map (rules/context.dl `sees`) shows alone, read through the
// planner's ObservationPredictor.
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "common/geometry.h"
#include "localize/measurement_model.h"
#include "localize/particle_filter.h"
#include "map/map.h"
#include "plan/planner.h"

namespace semloc::sim {

struct PaperSceneOptions {
  std::string first_class = "doorplate_a";
  std::optional<std::string> node;  // the start view; default: the first
  std::optional<int> heading;       // fitting view (heading sector 0..7)
  // Global start: ~2 particles per node view at 2000 on paper_corridor, and
  // the truth's view can then fall below the other modes (seed 1 of the
  // demo at 2000: not one of fig 5's 9 modes); 5000 keeps it in every seed
  // tested (docs/simulator.md).
  int particles = 5000;
  int observations = 3;  // frames taken standing still at each view
  double mode_cell = 1.0;
  double mode_min_weight = 0.02;
  uint64_t seed = 1;
  std::string rules_dir;  // empty: contextmap::DefaultRulesDir()
  std::string out_dir;    // empty: no pictures; else fig5_belief.png, fig6_belief.png
  plan::PlannerOptions planner;
  localize::MeasurementOptions measurement;  // the contextual model's
  // The filter's odometry noise; unset: what the closed loop gives a filter
  // for this (noise-free) robot, FilterOdometryNoise (closed_loop.h). The
  // localizer's default (0.2) spreads a turn of pi/2 by 0.7 m and 40
  // degrees: the resampled duplicates diffuse and the entropy rises by ~2
  // nats although the view was informative (docs/simulator.md).
  std::optional<localize::OdometryNoise> filter_odometry;
};

struct SceneMode {
  Vec2 mean;
  double weight = 0;  // share of the total
};

struct PaperSceneResult {
  std::string start_node;
  int start_heading = 0;
  std::string start_heading_name;
  Pose2 start_pose;
  std::vector<std::string> first_view;          // landmark ids seen at the start view
  std::vector<std::string> expected_landmarks;  // first_class landmarks seen alone from a node
  int expected_modes = 0;
  int modes_before = 0;
  std::vector<SceneMode> before;
  std::vector<plan::ActionScore> ranking;  // the planner's scores, best first
  // What the active policy of `semloc sim` (and `semloc plan`) recommends on
  // the fig 5 belief, and the robot executes: eq 20's best, or the first
  // action of a route when the belief is split between two distant
  // hypotheses (plan::Recommend), as text.
  std::string chosen_action;
  std::string chosen_route;              // plan::RouteText of the route; empty when eq 20 chose
  std::string chosen_why;                // plan::WhyRecommended
  std::vector<std::string> second_view;  // landmark ids seen after the action
  int modes_after = 0;
  std::vector<SceneMode> after;
  double entropy_before = 0, entropy_after = 0;       // eq 15, nats
  double expected_entropy = 0, information_gain = 0;  // of the chosen action
  double error_before = 0, error_after = 0;           // estimate vs truth, metres
  std::string before_png, after_png;                  // empty without out_dir

  nlohmann::json ToJson() const;
};

// Throws Error(kInput) when the map has no fitting view, the given view does
// not exist, or the options are out of range.
PaperSceneResult RunPaperScene(const map::Map& map, const PaperSceneOptions& options = {});

// The modes of a particle set (see the header comment), heaviest first.
std::vector<SceneMode> CountModes(const std::vector<localize::Particle>& particles, double cell,
                                  double min_weight);

}  // namespace semloc::sim
