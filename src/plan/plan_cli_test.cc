// `semloc plan` end to end: table and JSON output, and a bad belief file.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "common/text.h"
#include "support/process.h"

namespace semloc::plan {
namespace {

using semloc::testing::MakeTempDir;
using semloc::testing::RunSemloc;
using semloc::testing::SourcePath;
using semloc::testing::WriteFile;

// Two modes on paper_corridor: the first doorplate corridor's nodes n3 and
// n5, facing north.
std::string TwoModeBelief() {
  nlohmann::json particles = nlohmann::json::array();
  for (int i = 0; i < 20; ++i) {
    particles.push_back({1.0, 4.0625, 1.5708, 1.0});
    particles.push_back({1.0, 7.125, 1.5708, 1.0});
  }
  return nlohmann::json{{"map", "paper_corridor"}, {"t", 0.0}, {"particles", particles}}.dump();
}

// The sensor line names the false-positive rate and its source: the map's
// camera (paper_corridor.json states 0.048), else --false-positives; the
// ranking follows it.
TEST(PlanCliTest, FalsePositiveRateComesFromTheMapUnlessGiven) {
  const std::string dir = MakeTempDir("plan_cli_fp");
  WriteFile(dir + "/belief.json", TwoModeBelief());
  const std::string map = SourcePath("data/maps/paper_corridor.json");
  auto from_map = RunSemloc({"plan", "--map", map, "--belief", dir + "/belief.json"});
  ASSERT_EQ(from_map.exit_code, 0) << from_map.err;
  EXPECT_NE(from_map.out.find("false positives 0.048 a frame (map)"), std::string::npos)
      << from_map.out;
  auto set = RunSemloc(
      {"plan", "--map", map, "--belief", dir + "/belief.json", "--false-positives", "0.5"});
  ASSERT_EQ(set.exit_code, 0) << set.err;
  EXPECT_NE(set.out.find("false positives 0.5 a frame (set)"), std::string::npos) << set.out;
  auto json_of = [&](const char* rate) {
    auto r = RunSemloc({"plan", "--map", map, "--belief", dir + "/belief.json", "--format", "json",
                        "--false-positives", rate});
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return nlohmann::json::parse(r.out)[0]["expected_entropy"].get<double>();
  };
  EXPECT_NE(json_of("0.048"), json_of("0.5"));
}

// The table names how forward moves drive (--forward-mode, plan/actions.h).
TEST(PlanCliTest, TableNamesTheForwardMode) {
  const std::string dir = MakeTempDir("plan_cli_mode");
  WriteFile(dir + "/belief.json", TwoModeBelief());
  const std::string map = SourcePath("data/maps/paper_corridor.json");
  auto straight = RunSemloc({"plan", "--map", map, "--belief", dir + "/belief.json"});
  ASSERT_EQ(straight.exit_code, 0) << straight.err;
  EXPECT_NE(straight.out.find("actions: forward 1..3 x 1 m straight"), std::string::npos)
      << straight.out;
  auto corridor = RunSemloc(
      {"plan", "--map", map, "--belief", dir + "/belief.json", "--forward-mode", "corridor"});
  ASSERT_EQ(corridor.exit_code, 0) << corridor.err;
  EXPECT_NE(corridor.out.find("x 1 m along the corridor"), std::string::npos) << corridor.out;
  // The mode reaches the planner: on a belief whose headings are 17 degrees
  // off the corridors, forward moves score otherwise in the two modes.
  nlohmann::json particles = nlohmann::json::array();
  for (int i = 0; i < 30; ++i) {
    particles.push_back({1.0, 2.5 + 0.5 * i, 1.5708 - 0.3, 1.0});
    particles.push_back({13.0, 24.0 - 0.5 * i, -1.5708 + 0.3, 1.0});
  }
  WriteFile(dir + "/skewed.json",
            nlohmann::json{{"map", "paper_corridor"}, {"t", 0.0}, {"particles", particles}}.dump());
  auto ranking = [&](const char* mode) {
    auto r = RunSemloc({"plan", "--map", map, "--belief", dir + "/skewed.json", "--format", "json",
                        "--forward-mode", mode});
    EXPECT_EQ(r.exit_code, 0) << r.err;
    std::map<std::string, double> entropy;
    for (const nlohmann::json& row : nlohmann::json::parse(r.out))
      entropy[row["action"].get<std::string>()] = row["expected_entropy"].get<double>();
    return entropy;
  };
  std::map<std::string, double> s = ranking("straight"), c = ranking("corridor");
  EXPECT_EQ(s["turn_left"], c["turn_left"]);
  EXPECT_NE(s["forward_3"], c["forward_3"]);
}

TEST(PlanCliTest, PrintsEveryActionBestFirst) {
  const std::string dir = MakeTempDir("plan_cli");
  WriteFile(dir + "/belief.json", TwoModeBelief());
  const std::string map = SourcePath("data/maps/paper_corridor.json");
  auto r = RunSemloc({"plan", "--map", map, "--belief", dir + "/belief.json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* name : {"forward_1", "forward_3", "turn_left", "turn_rear", "turn_right_front",
                           "expected_entropy", "information_gain", "utility"})
    EXPECT_NE(r.out.find(name), std::string::npos) << name << "\n" << r.out;

  r = RunSemloc({"plan", "--map", map, "--belief", dir + "/belief.json", "--format", "json",
                 "--max-forward", "2", "--noise-free-moves"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  nlohmann::json rows = nlohmann::json::parse(r.out);
  ASSERT_TRUE(rows.is_array());
  ASSERT_EQ(rows.size(), 9u);  // forward 1..2 and 7 turns
  for (size_t i = 0; i < rows.size(); ++i) {
    for (const char* key :
         {"action", "expected_entropy", "information_gain", "cost", "utility", "outcomes"})
      EXPECT_TRUE(rows[i].contains(key)) << key;
    EXPECT_EQ(rows[i]["rank"].get<int>(), static_cast<int>(i) + 1);
    EXPECT_NEAR(rows[i]["utility"].get<double>(),
                rows[i]["information_gain"].get<double>() - rows[i]["cost"].get<double>(), 1e-9);
    if (i > 0) {
      EXPECT_GE(rows[i - 1]["utility"].get<double>(), rows[i]["utility"].get<double>());
    }
  }
  // Two equally likely modes moved without noise: no action can gain more
  // than log 2.
  EXPECT_LE(rows[0]["information_gain"].get<double>(), std::log(2.0) + 1e-9);
  EXPECT_GT(rows[0]["information_gain"].get<double>(), 0.0);

  // With the filter's odometry noise (the default) a turn spreads each mode
  // over heading bins: the moved belief holds more than the two modes' log 2,
  // and no gain exceeds the moved belief's entropy (mutual information).
  r = RunSemloc({"plan", "--map", map, "--belief", dir + "/belief.json", "--format", "json",
                 "--odometry-noise", "0.05"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  rows = nlohmann::json::parse(r.out);
  double widest = 0;
  for (const nlohmann::json& row : rows) {
    EXPECT_LE(row["information_gain"].get<double>(), row["moved_entropy"].get<double>() + 1e-9);
    widest = std::max(widest, row["moved_entropy"].get<double>());
  }
  EXPECT_GT(widest, std::log(2.0) + 0.5);

  // --filter-posterior: the posteriors are the localizer's softer update, so
  // the best action promises less than with the sensor model's.
  r = RunSemloc({"plan", "--map", map, "--belief", dir + "/belief.json", "--format", "json",
                 "--odometry-noise", "0.05", "--filter-posterior"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  nlohmann::json soft = nlohmann::json::parse(r.out);
  ASSERT_EQ(soft.size(), rows.size());
  EXPECT_LT(soft[0]["information_gain"].get<double>(), rows[0]["information_gain"].get<double>());
  EXPECT_GT(soft[0]["information_gain"].get<double>(), 0.0);
  for (const char* bad : {"-1", "nan"})
    EXPECT_EQ(
        RunSemloc({"plan", "--map", map, "--belief", dir + "/belief.json", "--odometry-noise", bad})
            .exit_code,
        2)
        << bad;
}

// The recommendation: for a belief split between two distant places (a
// corridor and its point-symmetric twin) the first action of the best route,
// marked in its row with the route; with --no-routes eq 20's best (rank 1).
TEST(PlanCliTest, RecommendsARoutesFirstActionForASplitBelief) {
  const std::string dir = MakeTempDir("plan_cli_routes");
  nlohmann::json particles = nlohmann::json::array();
  for (int i = 0; i < 20; ++i) {
    particles.push_back({1.0, 7.0, 1.5708, 1.0});
    particles.push_back({13.0, 19.5, -1.5708, 1.0});
  }
  WriteFile(dir + "/split.json",
            nlohmann::json{{"map", "paper_corridor"}, {"t", 0.0}, {"particles", particles}}.dump());
  const std::string map = SourcePath("data/maps/paper_corridor.json");
  auto recommended_rows = [](const nlohmann::json& rows) {
    std::vector<nlohmann::json> out;
    for (const nlohmann::json& row : rows)
      if (row["recommended"].get<int>() == 1) out.push_back(row);
    return out;
  };

  auto r = RunSemloc({"plan", "--map", map, "--belief", dir + "/split.json", "--format", "json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::vector<nlohmann::json> take = recommended_rows(nlohmann::json::parse(r.out));
  ASSERT_EQ(take.size(), 1u) << r.out;
  const std::string action = take[0]["action"].get<std::string>();
  const std::string route = take[0]["route"].get<std::string>();
  EXPECT_EQ(route.substr(0, action.size()), action) << route;

  r = RunSemloc({"plan", "--map", map, "--belief", dir + "/split.json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("recommended: " + action + " (the first action of the route"),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find(" m apart)"), std::string::npos) << r.out;

  r = RunSemloc(
      {"plan", "--map", map, "--belief", dir + "/split.json", "--format", "json", "--no-routes"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  take = recommended_rows(nlohmann::json::parse(r.out));
  ASSERT_EQ(take.size(), 1u);
  EXPECT_EQ(take[0]["rank"].get<int>(), 1);
  EXPECT_EQ(take[0]["route"].get<std::string>(), "");
  r = RunSemloc({"plan", "--map", map, "--belief", dir + "/split.json", "--no-routes"});
  EXPECT_NE(r.out.find("(eq 20's best; --no-routes)"), std::string::npos) << r.out;

  // A blocked robot's route starts with a turn.
  r = RunSemloc(
      {"plan", "--map", map, "--belief", dir + "/split.json", "--format", "json", "--blocked"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  take = recommended_rows(nlohmann::json::parse(r.out));
  ASSERT_EQ(take.size(), 1u);
  EXPECT_EQ(take[0]["action"].get<std::string>().rfind("turn_", 0), 0u) << take[0].dump();

  // Eq 20's choice under the sim's rules: no forward move when blocked, no
  // turn to a view already taken (--viewed), whatever the ranking says.
  auto eq20 = [&](std::vector<std::string> extra) {
    std::vector<std::string> args = {
        "plan", "--map", map, "--belief", dir + "/split.json", "--format", "json", "--no-routes"};
    args.insert(args.end(), extra.begin(), extra.end());
    auto p = RunSemloc(args);
    EXPECT_EQ(p.exit_code, 0) << p.err;
    nlohmann::json rows = nlohmann::json::parse(p.out);
    std::vector<nlohmann::json> chosen = recommended_rows(rows);
    EXPECT_EQ(chosen.size(), 1u) << p.out;
    return std::make_pair(rows,
                          chosen.empty() ? std::string() : chosen[0]["action"].get<std::string>());
  };
  // Plain variables, not a structured binding: the lambda below captures
  // them, which clang before 16 (the fuzz preset's) does not allow.
  const auto ranked = eq20({});
  const nlohmann::json& rows = ranked.first;
  const std::string& best = ranked.second;
  ASSERT_EQ(rows.size(), 10u);
  EXPECT_EQ(best, rows[0]["action"].get<std::string>());
  // The first row of the ranking that is neither a forward move (when
  // blocked) nor one of `viewed`.
  auto first_allowed = [&](const std::vector<std::string>& viewed, bool blocked) {
    for (const nlohmann::json& row : rows) {
      const std::string name = row["action"].get<std::string>();
      if (blocked && name.rfind("forward_", 0) == 0) continue;
      if (std::find(viewed.begin(), viewed.end(), name) != viewed.end()) continue;
      return name;
    }
    return std::string();
  };
  // Leave out the turns ranked above the best forward move (at least three):
  // a forward move is left first, and a blocked robot takes the next turn
  // instead.
  std::vector<std::string> top_turns;
  bool forward_seen = false;
  for (const nlohmann::json& row : rows) {
    const std::string name = row["action"].get<std::string>();
    forward_seen = forward_seen || name.rfind("forward_", 0) == 0;
    if (name.rfind("turn_", 0) == 0 && (!forward_seen || top_turns.size() < 3))
      top_turns.push_back(name);
  }
  ASSERT_GE(top_turns.size(), 3u);
  ASSERT_LT(top_turns.size(), 7u);  // a turn is left for the blocked robot
  std::string viewed;
  for (const std::string& t : top_turns) viewed += (viewed.empty() ? "" : ",") + t;
  const std::string unblocked = eq20({"--viewed", viewed}).second;
  EXPECT_EQ(unblocked, first_allowed(top_turns, false));
  EXPECT_EQ(unblocked.rfind("forward_", 0), 0u) << unblocked;
  const std::string blocked = eq20({"--viewed", viewed, "--blocked"}).second;
  EXPECT_EQ(blocked, first_allowed(top_turns, true));
  EXPECT_EQ(blocked.rfind("turn_", 0), 0u) << blocked;
  EXPECT_EQ(eq20({"--viewed", top_turns[0]}).second, first_allowed({top_turns[0]}, false));
  auto wrong =
      RunSemloc({"plan", "--map", map, "--belief", dir + "/split.json", "--viewed", "turn_lft"});
  EXPECT_EQ(wrong.exit_code, 2);
  EXPECT_NE(wrong.err.find("--viewed: no turn 'turn_lft' (did you mean 'turn_left'?)"),
            std::string::npos)
      << wrong.err;

  const std::vector<std::pair<std::string, std::string>> bad = {{"--route-depth", "0"},
                                                                {"--route-depth", "9"},
                                                                {"--route-max-ratio", "1"},
                                                                {"--route-max-ratio", "nan"},
                                                                {"--route-max-ratio", "2e6"}};
  for (const auto& [option, value] : bad) {
    auto b = RunSemloc({"plan", "--map", map, "--belief", dir + "/split.json", option, value});
    EXPECT_EQ(b.exit_code, 2) << option << " " << value;
    EXPECT_EQ(b.err.rfind(option + ":", 0), 0u) << b.err;
  }
}

// The table's sensor line says where p_detect came from and whether an
// empty frame is evidence; a map that knows p_detect changes the gains.
TEST(PlanCliTest, PDetectComesFromTheMapUnlessGiven) {
  const std::string dir = MakeTempDir("plan_cli_pdetect");
  WriteFile(dir + "/belief.json", TwoModeBelief());
  // Copies of paper_corridor.json without and with the camera's p_detect.
  nlohmann::json doc = nlohmann::json::parse(ReadFile(SourcePath("data/maps/paper_corridor.json")));
  doc.erase("$schema");
  doc["camera"].erase("p_detect_near");
  doc["camera"].erase("p_detect_far");
  WriteFile(dir + "/plain.json", doc.dump());
  doc["camera"]["p_detect_near"] = 0.95;
  doc["camera"]["p_detect_far"] = 0.5;
  WriteFile(dir + "/known.json", doc.dump());
  const std::string plain = dir + "/plain.json", known = dir + "/known.json";
  auto run = [&](const std::string& map, std::vector<std::string> extra) {
    std::vector<std::string> args = {"plan", "--map", map, "--belief", dir + "/belief.json"};
    args.insert(args.end(), extra.begin(), extra.end());
    return RunSemloc(args);
  };
  auto r = run(plain, {});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("p_detect (default) nearby 0.9"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("leaves the belief unchanged"), std::string::npos) << r.out;
  r = run(known, {});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("p_detect (map)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("is evidence"), std::string::npos) << r.out;
  r = run(known, {"--p-detect", "0.9"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("p_detect (set) nearby 0.9 near 0.9 far 0.9"), std::string::npos) << r.out;

  // Same p_detect (0.9) on both maps: only the empty outcome's treatment
  // differs. The belief has two bins, so every posterior's entropy is at
  // most the moved belief's: the Bayes update can only add information.
  auto gains = [&](const std::string& map) {
    auto res = run(map, {"--p-detect", "0.9", "--format", "json"});
    EXPECT_EQ(res.exit_code, 0) << res.err;
    std::map<std::string, double> out;
    for (const auto& row : nlohmann::json::parse(res.out))
      out[row["action"].get<std::string>()] = row["information_gain"].get<double>();
    return out;
  };
  auto without = gains(plain), with = gains(known);
  ASSERT_EQ(without.size(), with.size());
  bool some_larger = false;
  for (const auto& [action, g] : without) {
    EXPECT_GE(with[action], g - 1e-9) << action;
    some_larger = some_larger || with[action] > g + 1e-6;
  }
  EXPECT_TRUE(some_larger);
}

TEST(PlanCliTest, BadInputExitsTwoWithTheFieldPath) {
  const std::string dir = MakeTempDir("plan_cli_bad");
  const std::string map = SourcePath("data/maps/paper_corridor.json");
  WriteFile(dir + "/bad.json",
            R"({"map": "paper_corridor", "particles": [[1, 4, 0, 1], [1, 5, 0, -2]]})");
  auto r = RunSemloc({"plan", "--map", map, "--belief", dir + "/bad.json"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("particles[1]"), std::string::npos) << r.err;
  EXPECT_TRUE(r.out.empty());

  WriteFile(dir + "/syntax.json", "{\"particles\": [[1, 4, 0, 1],\n  oops]}");
  r = RunSemloc({"plan", "--map", map, "--belief", dir + "/syntax.json"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("syntax.json"), std::string::npos) << r.err;

  WriteFile(dir + "/good.json", TwoModeBelief());
  r = RunSemloc({"plan", "--map", map, "--belief", dir + "/good.json", "--max-forward", "0"});
  EXPECT_EQ(r.exit_code, 2);
  r = RunSemloc({"plan", "--map", map, "--belief", dir + "/good.json", "--p-detect", "2"});
  EXPECT_EQ(r.exit_code, 2);
  for (const char* bad : {"-1", "nan"}) {
    r = RunSemloc({"plan", "--map", map, "--belief", dir + "/good.json", "--false-positives", bad});
    EXPECT_EQ(r.exit_code, 2) << bad;
    EXPECT_NE(r.err.find("--false-positives"), std::string::npos) << r.err;
  }
  r = RunSemloc({"plan", "--map", map, "--belief", dir + "/missing.json"});
  EXPECT_EQ(r.exit_code, 2);
}

}  // namespace
}  // namespace semloc::plan
