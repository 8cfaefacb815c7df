// Cross-stage consistency of the simulator with the other stages:
//  - issue 7 item 2: the planner's prediction through the store
//    (plan::ObservationPredictor over rules/context.dl) equals what the
//    noise-free simulator reports at every (node, heading sector) of the
//    paper map, symbolised by context::SymbolModel;
//  - the simulator's implausible false positives are exactly the kinds
//    rules/plausibility.dl rejects, and its noise-free true detections pass.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <numbers>
#include <sstream>

#include "context/symbol_model.h"
#include "contextmap/contextual_map.h"
#include "filter/plausibility_filter.h"
#include "map/map.h"
#include "plan/observation_predictor.h"
#include "sim/simulator.h"
#include "support/process.h"

namespace semloc::sim {
namespace {

using testing::MakeTempDir;
using testing::SourcePath;
using testing::WriteFile;

struct Sighting {
  std::string cls, distance, bearing;
  bool operator==(const Sighting&) const = default;
};

std::string Text(const Sighting& s) { return s.cls + "/" + s.distance + "/" + s.bearing; }

// Identifies a noise-free detection with the visible landmark at exactly its
// range and bearing (detections carry classes, not landmark ids).
std::string LandmarkOf(const map::Map& m, const Pose2& pose, const log::Detection& d) {
  for (int i : m.VisibleLandmarks(pose)) {
    Vec2 p{m.landmarks[i].x, m.landmarks[i].y};
    if (std::abs((p - pose.position()).Norm() - d.range) < 1e-9 &&
        std::abs(AngleDiff(BearingTo(pose, p), d.bearing)) < 1e-9)
      return m.landmarks[i].id;
  }
  return "?";
}

TEST(ConsistencyTest, StorePredictionEqualsNoiseFreeSimulatorAtEveryNodeView) {
  map::Map m = map::LoadMap(SourcePath("data/maps/paper_corridor.json"));
  auto cm = contextmap::ContextualMap::Build(m, SourcePath("rules"));
  plan::ObservationPredictor predictor(*cm);
  context::SymbolModel symbols(m.symbols);
  Simulator sim(m, SimulatorOptions::NoiseFree(), 1);
  int views = 0, sightings = 0, relations = 0;
  std::ostringstream mismatches;
  for (int n = 0; n < static_cast<int>(m.nodes.size()); ++n)
    for (int k = 0; k < 8; ++k) {
      Pose2 pose{m.nodes[n].x, m.nodes[n].y, k * std::numbers::pi / 4};
      std::string where = m.nodes[n].id + " heading " + m.symbols.bearing[k];
      // The store's prediction, keyed by landmark.
      const plan::PredictedObservation& obs = predictor.ViewAt(n, k);
      std::map<std::string, Sighting> predicted;
      std::map<std::pair<std::string, std::string>, std::string> predicted_rel;
      for (size_t i = 0; i < obs.sightings.size(); ++i) {
        const plan::PredictedSighting& s = obs.sightings[i];
        predicted[s.landmark] = {predictor.classes()[s.cls], symbols.DistanceName(s.distance),
                                 symbols.BearingName(s.bearing)};
      }
      size_t idx = 0;
      for (size_t i = 0; i < obs.sightings.size(); ++i)
        for (size_t j = i + 1; j < obs.sightings.size(); ++j, ++idx)
          predicted_rel[{obs.sightings[i].landmark, obs.sightings[j].landmark}] =
              obs.relations[idx] < 0 ? "none" : symbols.RelationName(obs.relations[idx]);
      // The simulator's report, symbolised by the SymbolModel.
      sim.Reset(pose);
      log::Frame f = sim.Observe();
      std::map<std::string, Sighting> simulated;
      std::vector<std::string> ids;
      for (const log::Detection& d : f.detections) {
        std::string id = LandmarkOf(m, pose, d);
        ids.push_back(id);
        simulated[id] = {d.label, symbols.DistanceName(symbols.DistanceSymbol(d.range)),
                         symbols.BearingName(context::SymbolModel::BearingSector(d.bearing))};
      }
      if (predicted != simulated) {
        mismatches << where << ": store {";
        for (const auto& [id, s] : predicted) mismatches << " " << id << "=" << Text(s);
        mismatches << " } simulator {";
        for (const auto& [id, s] : simulated) mismatches << " " << id << "=" << Text(s);
        mismatches << " }\n";
        continue;
      }
      for (size_t a = 0; a < f.detections.size(); ++a)
        for (size_t b = 0; b < f.detections.size(); ++b) {
          if (a == b) continue;
          auto it = predicted_rel.find({ids[a], ids[b]});
          if (it == predicted_rel.end()) continue;  // the pair the other way round
          const log::Detection &da = f.detections[a], &db = f.detections[b];
          std::string rel = symbols.RelationName(symbols.RelationSymbol(
              db.bearing - da.bearing,
              context::DetectionDistance(da.range, da.bearing, db.range, db.bearing)));
          if (rel != it->second)
            mismatches << where << ": relation(" << ids[a] << ", " << ids[b] << ") store "
                       << it->second << " simulator " << rel << "\n";
          ++relations;
        }
      sightings += static_cast<int>(simulated.size());
      ++views;
    }
  EXPECT_EQ(mismatches.str(), "");
  // The map is not empty of views: the comparison compared something.
  EXPECT_EQ(views, static_cast<int>(m.nodes.size()) * 8);
  EXPECT_GT(sightings, 100);
  EXPECT_GT(relations, 10);
}

TEST(ConsistencyTest, ImplausibleDetectionsAreRejectedAndTrueOnesPass) {
  map::Map m = map::LoadMap(SourcePath("data/maps/paper_corridor.json"));
  filter::PlausibilityFilter::Options fo;
  fo.rules_dir = SourcePath("rules");
  filter::PlausibilityFilter plausibility(m, fo);
  SimulatorOptions o = SimulatorOptions::NoiseFree();
  o.p_implausible = 1.0;
  Simulator sim(m, o, 21);
  int implausible = 0, rejected = 0, accepted_true = 0;
  for (int i = 0; i < 60; ++i) {
    int n = (i * 7) % static_cast<int>(m.nodes.size());
    Pose2 pose{m.nodes[n].x, m.nodes[n].y, (i % 8) * std::numbers::pi / 4};
    sim.Reset(pose);
    log::Frame f = sim.Observe();
    filter::FilterResult r = plausibility.Filter(f);
    int true_ones = static_cast<int>(m.VisibleLandmarks(pose).size());
    ++implausible;
    // Exactly the one implausible detection is rejected.
    EXPECT_EQ(r.rejected.size(), 1u) << "frame " << i;
    EXPECT_EQ(static_cast<int>(r.accepted.size()), true_ones) << "frame " << i;
    rejected += static_cast<int>(r.rejected.size());
    accepted_true += static_cast<int>(r.accepted.size());
  }
  EXPECT_EQ(rejected, implausible);
  EXPECT_GT(accepted_true, 20);
}

}  // namespace
}  // namespace semloc::sim
