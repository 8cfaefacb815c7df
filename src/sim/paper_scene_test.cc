#include "sim/paper_scene.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "common/error.h"
#include "map/map.h"
#include "support/process.h"

namespace semloc::sim {
namespace {

using testing::MakeTempDir;
using testing::SourcePath;
using testing::WriteFile;

TEST(PaperSceneTest, TypeADoorplateLeavesSeveralModesAndTheActionCollapsesThem) {
  map::Map m = map::LoadMap(SourcePath("data/maps/paper_corridor.json"));
  PaperSceneOptions o;
  o.rules_dir = SourcePath("rules");
  o.out_dir = MakeTempDir("paper_scene");
  PaperSceneResult r = RunPaperScene(m, o);
  // The first view shows one Type A doorplate.
  ASSERT_EQ(r.first_view.size(), 1u);
  EXPECT_EQ(r.first_view[0].substr(0, 2), "da");
  // Expected modes: the map's Type A doorplates that some node view shows
  // alone. The belief is ambiguous, with several modes; the paper's "one
  // mode per doorplate" counts node views, while the filter's continuous
  // poses see most doorplates alike from either side along the corridor (7
  // to 13 modes over seeds 1-3, with or without negative information:
  // docs/simulator.md, "Known gaps"), so the ambiguity is asserted, and that
  // every mode is a place a Type A doorplate can be seen from.
  EXPECT_GT(r.expected_modes, 1);
  EXPECT_GT(r.modes_before, 1);
  for (const SceneMode& mode : r.before) {
    double nearest = 1e9;
    for (const map::Landmark& l : m.landmarks)
      if (l.cls == "doorplate_a")
        nearest = std::min(nearest, std::hypot(l.x - mode.mean.x, l.y - mode.mean.y));
    EXPECT_LT(nearest, m.camera.max_range) << mode.mean.x << ", " << mode.mean.y;
  }
  // The planner's choice reveals another landmark and the belief collapses.
  // The robot acts as the closed-loop active policy would: the
  // recommendation, here eq 20's best (ten look-alike modes are no split
  // between two hypotheses).
  EXPECT_FALSE(r.chosen_action.empty());
  EXPECT_EQ(r.chosen_route, "");
  EXPECT_EQ(r.chosen_why, "eq 20's best; the belief is not split between two distant hypotheses");
  EXPECT_EQ(r.chosen_action, r.ranking.front().action.name);
  EXPECT_EQ(r.ToJson()["recommended_by"], "eq20");
  EXPECT_GT(r.information_gain, 0);
  EXPECT_EQ(r.modes_after, 1);
  EXPECT_LT(r.entropy_after, r.entropy_before);
  EXPECT_LT(r.error_after, 1.0);
  EXPECT_TRUE(std::filesystem::file_size(r.before_png) > 1000);
  EXPECT_TRUE(std::filesystem::file_size(r.after_png) > 1000);
}

// Figs 5/6 over several seeds at the scene's default particle count (the
// demo's stage 3): the chosen action brings a landmark of another class into
// view and the belief collapses to one mode within 1 m of the truth.
TEST(PaperSceneTest, ThePlannersActionCollapsesTheBeliefForEverySeed) {
  map::Map m = map::LoadMap(SourcePath("data/maps/paper_corridor.json"));
  for (uint64_t seed = 1; seed <= 5; ++seed) {
    PaperSceneOptions o;
    o.rules_dir = SourcePath("rules");
    o.seed = seed;
    PaperSceneResult r = RunPaperScene(m, o);
    EXPECT_GT(r.modes_before, 1) << "seed " << seed;
    bool distinctive = false;
    for (const std::string& id : r.second_view)
      for (const map::Landmark& l : m.landmarks)
        if (l.id == id && l.cls != o.first_class) distinctive = true;
    EXPECT_TRUE(distinctive) << "seed " << seed << ": " << r.chosen_action;
    EXPECT_EQ(r.modes_after, 1) << "seed " << seed;
    EXPECT_LT(r.error_after, 1.0) << "seed " << seed;
    EXPECT_LT(r.entropy_after, r.entropy_before - 1.0) << "seed " << seed;
  }
}

TEST(PaperSceneTest, ModesAreConnectedWeightedRegions) {
  std::vector<localize::Particle> ps;
  for (int i = 0; i < 10; ++i) ps.push_back({{1.0 + 0.05 * i, 1.0, 0}, 1.0});
  for (int i = 0; i < 10; ++i) ps.push_back({{9.0, 9.0 + 0.05 * i, 0}, 0.6});
  ps.push_back({{20.0, 20.0, 0}, 0.01});  // a light cell: below the average
  std::vector<SceneMode> modes = CountModes(ps, 1.0, 0.02);
  ASSERT_EQ(modes.size(), 2u);
  EXPECT_NEAR(modes[0].weight, 10.0 / 16.01, 1e-9);
  EXPECT_NEAR(modes[0].mean.x, 1.225, 1e-9);
  EXPECT_NEAR(modes[1].mean.x, 9.0, 1e-9);
}

TEST(PaperSceneTest, UnknownClassOrNodeIsAnInputError) {
  map::Map m = map::LoadMap(SourcePath("data/maps/paper_corridor.json"));
  PaperSceneOptions o;
  o.rules_dir = SourcePath("rules");
  o.particles = 200;
  o.first_class = "unicorn";
  EXPECT_THROW(RunPaperScene(m, o), Error);
  o.first_class = "doorplate_a";
  o.node = "n999";
  EXPECT_THROW(RunPaperScene(m, o), Error);
}

}  // namespace
}  // namespace semloc::sim
