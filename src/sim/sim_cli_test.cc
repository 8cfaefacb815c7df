// `semloc sim` end to end: closed-loop trials, a recorded log that `semloc
// localize` replays, the paper's scene, and bad input.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "common/text.h"
#include "log/detection_log.h"
#include "support/process.h"

namespace semloc::sim {
namespace {

using testing::MakeTempDir;
using testing::RunSemloc;
using testing::SourcePath;

TEST(SimCliTest, TrialsPrintTheIssuesFields) {
  for (const char* policy : {"forward", "oracle"}) {
    testing::ProcessResult r =
        RunSemloc({"sim", "--map", SourcePath("data/maps/paper_corridor.json"), "--policy", policy,
                   "--trials", "2", "--max-steps", "5", "--particles", "200", "--seed", "3",
                   "--oracle-samples", "1", "--no-filter", "--json"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    nlohmann::json j = nlohmann::json::parse(r.out);
    for (const char* key :
         {"success_rate", "median_steps", "mean_steps", "p90_steps", "mean_plan_ms"})
      EXPECT_TRUE(j.contains(key)) << key;
    EXPECT_EQ(j["policy"], policy);
    EXPECT_GE(j["success_rate"].get<double>(), 0.0);
    EXPECT_LE(j["p90_steps"].get<double>(), 5.0);
  }
}

// A building that nothing was tuned on (data/maps/office_t.json, a T-shaped
// office floor): over the same 200 trials the active policy succeeds more
// often than the passive ones and needs fewer steps. (40 trials, 2 s, were
// too few: with the turns' rotation noise in proportion to their size the
// medians of 40 trials were 12 against forward's 11.5; 200 give 10 against
// 15 and 17 in about 10 s.)
TEST(SimCliTest, TheActivePolicyBeatsThePassiveOnesOnAnotherBuilding) {
  testing::ProcessResult r = RunSemloc({"sim", "--map", SourcePath("data/maps/office_t.json"),
                                        "--policy", "all", "--trials", "200", "--max-steps", "30",
                                        "--seed", "1", "--threads", "2", "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  nlohmann::json j = nlohmann::json::parse(r.out);
  std::map<std::string, nlohmann::json> by_policy;
  for (const nlohmann::json& p : j) by_policy[p["policy"]] = p;
  ASSERT_EQ(by_policy.size(), 3u) << r.out;
  const nlohmann::json& active = by_policy["active"];
  for (const char* passive : {"forward", "random"}) {
    EXPECT_GT(active["success_rate"].get<double>(),
              by_policy[passive]["success_rate"].get<double>())
        << passive;
    EXPECT_LT(active["median_steps"].get<double>(),
              by_policy[passive]["median_steps"].get<double>())
        << passive;
  }
}

TEST(SimCliTest, RecordedLogReplaysWithLocalize) {
  std::string dir = MakeTempDir("sim_cli");
  std::string log_path = dir + "/run.jsonl";
  testing::ProcessResult r =
      RunSemloc({"sim", "--map", SourcePath("data/maps/paper_corridor.json"), "--policy", "random",
                 "--steps", "15", "--out", log_path, "--particles", "200"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(log::ReadDetectionLog(log_path).size(), 16u);
  testing::ProcessResult l =
      RunSemloc({"localize", "--map", SourcePath("data/maps/paper_corridor.json"), "--log",
                 log_path, "--out", dir + "/result.json", "--particles", "300"});
  ASSERT_EQ(l.exit_code, 0) << l.err;
  nlohmann::json j = nlohmann::json::parse(l.out);
  EXPECT_EQ(j["frames"], 16);
}

// --trace writes one CSV row per frame of the recorded run, whose last row
// agrees with the run's outcome; the same command writes the same trace.
TEST(SimCliTest, TraceWritesTheBeliefOfEveryFrame) {
  std::string dir = MakeTempDir("sim_cli_trace");
  std::string map = SourcePath("data/maps/paper_corridor.json");
  auto run = [&](const std::string& trace) {
    return RunSemloc({"sim", "--map", map, "--policy", "active", "--steps", "12", "--out",
                      dir + "/run.jsonl", "--trace", trace, "--trial", "3", "--particles", "300"});
  };
  testing::ProcessResult r = run(dir + "/a.csv");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["trace"], dir + "/a.csv");
  const std::string failure = j["failure"];
  EXPECT_EQ(failure == "none", j["localized"].get<bool>()) << failure;
  std::ifstream in(dir + "/a.csv");
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  ASSERT_EQ(lines.size(), 14u);  // header + 13 frames
  auto fields = [](const std::string& line) {
    std::vector<std::string> f;
    std::stringstream ss(line);
    for (std::string x; std::getline(ss, x, ',');) f.push_back(x);
    if (!line.empty() && line.back() == ',') f.push_back("");
    return f;
  };
  const std::vector<std::string> header = fields(lines[0]);
  ASSERT_EQ(header.size(), 28u);
  EXPECT_EQ(header[0], "step");
  EXPECT_EQ(header[11], "weight_near_truth");
  EXPECT_EQ(header[27], "cluster3_error_m");
  for (size_t i = 1; i < lines.size(); ++i) {
    const std::vector<std::string> f = fields(lines[i]);
    ASSERT_EQ(f.size(), header.size()) << lines[i];
    EXPECT_EQ(std::stoi(f[0]), static_cast<int>(i) - 1);
    EXPECT_EQ(f[1].empty(), i == 1) << lines[i];
    const double near = std::stod(f[11]);
    EXPECT_GE(near, 0);
    EXPECT_LE(near, 1.0);
  }
  // A run that failed ends on a frame that is not localized; one that
  // succeeded has three localized frames in a row from its step on.
  const std::vector<std::string> last = fields(lines.back());
  if (!j["localized"].get<bool>()) {
    EXPECT_EQ(last[12], "0") << lines.back();
  } else {
    const int at = j["localized_at_step"];
    for (int k = at; k < at + 3; ++k) EXPECT_EQ(fields(lines[k + 1])[12], "1") << lines[k + 1];
  }
  // The first frame is the log's first truth.
  std::vector<log::Frame> frames = log::ReadDetectionLog(dir + "/run.jsonl");
  ASSERT_EQ(frames.size(), 13u);
  EXPECT_NEAR(std::stod(fields(lines[1])[3]), frames[0].truth->x, 1e-4);
  ASSERT_EQ(run(dir + "/b.csv").exit_code, 0);
  std::ifstream a(dir + "/a.csv"), b(dir + "/b.csv");
  std::string ta((std::istreambuf_iterator<char>(a)), {}),
      tb((std::istreambuf_iterator<char>(b)), {});
  EXPECT_EQ(ta, tb);
  // --trace without --out is an error, as --trial is.
  testing::ProcessResult bad = RunSemloc({"sim", "--map", map, "--trace", dir + "/c.csv"});
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("--trace goes with --out"), std::string::npos) << bad.err;
  // One path for both files (the log replaced the trace): refused, even
  // spelled another way.
  testing::ProcessResult same =
      RunSemloc({"sim", "--map", map, "--policy", "random", "--steps", "3", "--out",
                 dir + "/x.jsonl", "--trace", dir + "/./x.jsonl", "--particles", "100"});
  EXPECT_EQ(same.exit_code, 2);
  EXPECT_NE(same.err.find("--trace and --out name the same file"), std::string::npos) << same.err;
  testing::ProcessResult unwritable = run(dir + "/no/such/dir/t.csv");
  EXPECT_EQ(unwritable.exit_code, 2);
  EXPECT_NE(unwritable.err.find("cannot create"), std::string::npos) << unwritable.err;
}

TEST(SimCliTest, SceneWritesBothPictures) {
  std::string dir = MakeTempDir("sim_scene");
  testing::ProcessResult r =
      RunSemloc({"sim", "scene", "--map", SourcePath("data/maps/paper_corridor.json"), "--out-dir",
                 dir, "--particles", "1000"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_TRUE(j.contains("modes_before"));
  // The robot takes the recommendation; a route's first action when a route
  // chose (at 1000 particles the fig 5 belief is split in two).
  EXPECT_EQ(j["recommended_action"], j["chosen_action"]);
  if (j["recommended_by"] == "route") {
    const std::string route = j["recommended_route"];
    EXPECT_EQ(route.rfind(j["chosen_action"].get<std::string>(), 0), 0u) << route;
  } else {
    EXPECT_EQ(j["recommended_by"], "eq20");
    EXPECT_TRUE(j["recommended_route"].is_null());
  }
  EXPECT_TRUE(std::filesystem::exists(dir + "/fig5_belief.png"));
  EXPECT_TRUE(std::filesystem::exists(dir + "/fig6_belief.png"));
  // --z-rand replaces the floor the map's camera implies: another belief.
  testing::ProcessResult set =
      RunSemloc({"sim", "scene", "--map", SourcePath("data/maps/paper_corridor.json"), "--out-dir",
                 dir, "--particles", "1000", "--z-rand", "0.05"});
  ASSERT_EQ(set.exit_code, 0) << set.err;
  EXPECT_NE(nlohmann::json::parse(set.out)["entropy_before"], j["entropy_before"]);
}

TEST(SimCliTest, BadInputExitsWithTwo) {
  std::string map = SourcePath("data/maps/paper_corridor.json");
  EXPECT_EQ(RunSemloc({"sim", "--map", map, "--trials", "0"}).exit_code, 2);
  EXPECT_EQ(RunSemloc({"sim", "--map", map, "--out", "/tmp/x.jsonl"}).exit_code, 2);
  EXPECT_EQ(RunSemloc({"sim", "--map", "/nonexistent.json", "--trials", "1"}).exit_code, 2);
  EXPECT_EQ(RunSemloc({"sim", "scene", "--map", map, "--class", "unicorn"}).exit_code, 2);
  for (const char* option : {"--plan-bin-xy", "--plan-bin-theta"})
    for (const char* bad : {"0", "-1", "nan"}) {
      testing::ProcessResult r = RunSemloc({"sim", "--map", map, "--trials", "1", option, bad});
      EXPECT_EQ(r.exit_code, 2) << option << " " << bad;
      EXPECT_NE(r.err.find(option), std::string::npos) << r.err;
    }
  for (const char* option :
       {"--plan-turn-cost", "--plan-forward-cost", "--plan-alpha", "--odometry-noise"})
    for (const char* bad : {"-1", "nan"}) {
      testing::ProcessResult r = RunSemloc({"sim", "--map", map, "--trials", "1", option, bad});
      EXPECT_EQ(r.exit_code, 2) << option << " " << bad;
      EXPECT_NE(r.err.find(option), std::string::npos) << r.err;
    }
  for (const char* option :
       {"--p-misclass", "--false-positive-rate", "--p-implausible", "--symbol-noise-scale"})
    EXPECT_EQ(RunSemloc({"sim", "--map", map, "--trials", "1", option, "nan"}).exit_code, 2)
        << option;
  EXPECT_EQ(RunSemloc({"sim", "--map", map, "--trials", "1", "--p-misclass", "1.5"}).exit_code, 2);
  EXPECT_EQ(RunSemloc({"sim", "--map", map, "--trials", "1", "--trial", "2"}).exit_code, 2);
  EXPECT_EQ(
      RunSemloc({"sim", "--map", map, "--steps", "2", "--out", "/tmp/x.jsonl", "--trial", "-1"})
          .exit_code,
      2);
  // Counts are checked when parsed, with the option named (not deep in the
  // planner or the trial loop).
  for (const char* option :
       {"--trials", "--max-steps", "--particles", "--forward-steps", "--oracle-samples"}) {
    testing::ProcessResult c = RunSemloc({"sim", "--map", map, option, "0"});
    EXPECT_EQ(c.exit_code, 2) << option;
    EXPECT_EQ(c.err.rfind(std::string(option) + ":", 0), 0u) << c.err;
  }
  EXPECT_EQ(RunSemloc({"sim", "--map", map, "--forward-steps", "101"}).exit_code, 2);
  for (const char* option : {"--particles", "--observations"})
    EXPECT_EQ(RunSemloc({"sim", "scene", "--map", map, option, "0"}).exit_code, 2) << option;
  testing::ProcessResult r = RunSemloc({"sim", "calibrate", "--map", map, "--beliefs", "0"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--beliefs: must be a whole number >= 1 (got '0')"), std::string::npos)
      << r.err;
  EXPECT_LT(r.err.size(), 200u) << r.err;  // not CLI11's range up to DBL_MAX
  // A false-positive rate no frame could hold (it hung the simulator).
  testing::ProcessResult fp =
      RunSemloc({"sim", "--map", map, "--trials", "1", "--false-positive-rate", "1e300"});
  EXPECT_EQ(fp.exit_code, 2);
  EXPECT_NE(fp.err.find("[0, 100]"), std::string::npos) << fp.err;
  EXPECT_EQ(RunSemloc({"sim", "calibrate", "--map", "/nonexistent.json"}).exit_code, 2);
  for (const char* command : {"scene", "calibrate"}) {
    testing::ProcessResult z = RunSemloc({"sim", command, "--map", map, "--z-rand", "0"});
    EXPECT_EQ(z.exit_code, 2) << command;
    EXPECT_NE(z.err.find("--z-rand"), std::string::npos) << z.err;
  }
}

// The simulated robot's noise is set from the command line and echoed in the
// JSON; with none of it (every source off, p_detect 1) the recorded log's
// detections are exact: ranges and bearings of the map's landmarks seen from
// the truth, so the log changes with the options.
TEST(SimCliTest, NoiseOptionsReachTheSimulatorAndAreEchoed) {
  std::string map = SourcePath("data/maps/paper_corridor.json");
  testing::ProcessResult r = RunSemloc({"sim",     "--map",
                                        map,       "--policy",
                                        "forward", "--trials",
                                        "1",       "--max-steps",
                                        "2",       "--particles",
                                        "100",     "--p-misclass",
                                        "0.2",     "--false-positive-rate",
                                        "0.5",     "--p-implausible",
                                        "0",       "--symbol-noise-scale",
                                        "2",       "--odometry-noise",
                                        "0.1",     "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_DOUBLE_EQ(j["simulator"]["p_misclass"].get<double>(), 0.2);
  EXPECT_DOUBLE_EQ(j["simulator"]["false_positive_rate"].get<double>(), 0.5);
  EXPECT_DOUBLE_EQ(j["simulator"]["p_implausible"].get<double>(), 0.0);
  EXPECT_DOUBLE_EQ(j["simulator"]["range_noise_scale"].get<double>(), 2.0);
  EXPECT_DOUBLE_EQ(j["simulator"]["bearing_noise_scale"].get<double>(), 2.0);
  EXPECT_EQ(j["simulator"]["odometry"], nlohmann::json({0.1, 0.1, 0.1, 0.1}));

  // Many false positives a frame: the recorded log holds more detections than
  // the same run without them.
  std::string dir = MakeTempDir("sim_noise");
  auto detections = [&](const char* rate) {
    std::string path = dir + "/run_" + rate + ".jsonl";
    testing::ProcessResult w =
        RunSemloc({"sim", "--map", map, "--policy", "forward", "--steps", "10", "--out", path,
                   "--particles", "100", "--false-positive-rate", rate, "--p-implausible", "0"});
    EXPECT_EQ(w.exit_code, 0) << w.err;
    size_t n = 0;
    for (const log::Frame& f : log::ReadDetectionLog(path)) n += f.detections.size();
    return n;
  };
  EXPECT_GT(detections("5"), detections("0") + 20);
}

// Three short trials of the forward policy with `option value`: the one-policy
// JSON summary and the --trials-csv text.
struct ForwardTrials {
  nlohmann::json summary;
  std::string csv;
};
ForwardTrials RunForwardTrials(const std::string& map, const std::string& dir,
                               const std::string& option, const std::string& value) {
  const std::string csv = dir + "/trials_" + value + ".csv";
  testing::ProcessResult r =
      RunSemloc({"sim", "--map", map, "--policy", "forward", "--trials", "3", "--max-steps", "8",
                 "--particles", "300", option, value, "--json", "--trials-csv", csv});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  if (r.exit_code != 0) return {};
  return {nlohmann::json::parse(r.out), ReadFile(csv)};
}

// --z-rand is the filter's outlier floor: echoed, and the trials' beliefs
// (final errors of the per-trial CSV) change with it; out of (0, 1] is a usage
// error.
TEST(SimCliTest, ZRandReachesTheFilterAndIsEchoed) {
  std::string map = SourcePath("data/maps/paper_corridor.json");
  std::string dir = MakeTempDir("sim_zrand");
  auto run = [&](const char* z) {
    ForwardTrials t = RunForwardTrials(map, dir, "--z-rand", z);
    EXPECT_DOUBLE_EQ(t.summary["z_rand"].get<double>(), std::stod(z));
    return t.csv;
  };
  EXPECT_NE(run("0.05"), run("0.5"));
  // Unset: the floor paper_corridor.json's camera implies (its
  // false_positive_rate, measurement_model.h).
  testing::ProcessResult unset =
      RunSemloc({"sim", "--map", map, "--policy", "forward", "--trials", "1", "--max-steps", "2",
                 "--particles", "100", "--json"});
  ASSERT_EQ(unset.exit_code, 0) << unset.err;
  nlohmann::json j = nlohmann::json::parse(unset.out);
  EXPECT_EQ(j["z_rand_source"], "map");
  EXPECT_GT(j["z_rand"].get<double>(), 0);
  EXPECT_LT(j["z_rand"].get<double>(), 0.05);
  for (const char* bad : {"0", "2", "nan"}) {
    testing::ProcessResult r = RunSemloc({"sim", "--map", map, "--trials", "1", "--z-rand", bad});
    EXPECT_EQ(r.exit_code, 2) << bad;
    EXPECT_NE(r.err.find("--z-rand"), std::string::npos) << r.err;
  }
}

// --forward-mode corridor reaches the robot and the planner (plan/actions.h):
// the same trials drive other paths; any other mode is a usage error on
// every command that has the option.
TEST(SimCliTest, ForwardModeChangesTheTrialsAndIsChecked) {
  std::string map = SourcePath("data/maps/paper_corridor.json");
  std::string dir = MakeTempDir("sim_forward_mode");
  auto run = [&](const char* mode) {
    ForwardTrials t = RunForwardTrials(map, dir, "--forward-mode", mode);
    EXPECT_EQ(t.summary["forward_mode"], mode);
    return t.csv;
  };
  EXPECT_NE(run("straight"), run("corridor"));
  for (std::vector<std::string> args :
       {std::vector<std::string>{"sim", "--map", map, "--trials", "1"},
        std::vector<std::string>{"sim", "scene", "--map", map},
        std::vector<std::string>{"sim", "calibrate", "--map", map},
        std::vector<std::string>{"plan", "--map", map, "--belief", dir + "/none.json"}}) {
    args.insert(args.end(), {"--forward-mode", "diagonal"});
    testing::ProcessResult r = RunSemloc(args);
    EXPECT_EQ(r.exit_code, 2) << args[1];
    // The option's own check, not "arguments were not expected".
    EXPECT_NE(r.err.find("--forward-mode: diagonal not in {straight,corridor}"), std::string::npos)
        << r.err;
  }
}

// `sim --out --trial I` records trial I: its first truth is trial I's start
// in --trials-csv.
TEST(SimCliTest, TrialOptionRecordsThatTrial) {
  std::string map = SourcePath("data/maps/paper_corridor.json");
  std::string dir = MakeTempDir("sim_trial");
  testing::ProcessResult t =
      RunSemloc({"sim", "--map", map, "--policy", "random", "--trials", "3", "--max-steps", "3",
                 "--particles", "100", "--trials-csv", dir + "/trials.csv"});
  ASSERT_EQ(t.exit_code, 0) << t.err;
  testing::ProcessResult w =
      RunSemloc({"sim", "--map", map, "--policy", "random", "--steps", "3", "--trial", "2", "--out",
                 dir + "/t2.jsonl", "--particles", "100"});
  ASSERT_EQ(w.exit_code, 0) << w.err;
  EXPECT_EQ(nlohmann::json::parse(w.out)["trial"], 2);
  std::ifstream csv(dir + "/trials.csv");
  std::string line, row;
  while (std::getline(csv, line))
    if (line.rfind("random,2,", 0) == 0) row = line;
  ASSERT_FALSE(row.empty());
  std::vector<std::string> cells;
  std::stringstream cs(row);
  for (std::string c; std::getline(cs, c, ',');) cells.push_back(c);
  std::vector<log::Frame> frames = log::ReadDetectionLog(dir + "/t2.jsonl");
  ASSERT_TRUE(frames[0].truth.has_value());
  EXPECT_NEAR(frames[0].truth->x, std::stod(cells[7]), 1e-3);  // start_x (CSV precision)
  EXPECT_NEAR(frames[0].truth->y, std::stod(cells[8]), 1e-3);
}

// The active policy's costs reach the planner (eq 20): with forward moves
// priced out it turns through the views of its spot, with turns priced out
// it drives.
TEST(SimCliTest, PlannerCostOptionsSteerTheActivePolicy) {
  std::string map = SourcePath("data/maps/paper_corridor.json");
  std::string dir = MakeTempDir("sim_costs");
  // Executed forward moves and turns of all trials (columns of --trials-csv).
  auto moves = [&](const char* option, const char* value) {
    std::string csv_path = dir + "/" + std::string(option + 2) + ".csv";
    testing::ProcessResult r =
        RunSemloc({"sim", "--map", map, "--policy", "active", "--trials", "3", "--max-steps", "6",
                   "--particles", "300", "--no-filter", "--no-routes", option, value,
                   "--trials-csv", csv_path});
    EXPECT_EQ(r.exit_code, 0) << r.err;
    std::ifstream csv(csv_path);
    std::string line;
    std::getline(csv, line);
    std::pair<int, int> forward_turns{0, 0};
    while (std::getline(csv, line)) {
      std::vector<std::string> cells;
      std::stringstream cs(line);
      for (std::string c; std::getline(cs, c, ',');) cells.push_back(c);
      forward_turns.first += std::stoi(cells[12]);   // forward_moves
      forward_turns.second += std::stoi(cells[20]);  // turns
    }
    return forward_turns;
  };
  auto [forward_a, turns_a] = moves("--plan-forward-cost", "100");
  EXPECT_EQ(forward_a, 0);
  EXPECT_EQ(turns_a, 18);
  auto [forward_b, turns_b] = moves("--plan-turn-cost", "100");
  EXPECT_GT(forward_b, turns_b);
}

// The route planner (plan/route_planner.h) is on by default; its decisions
// are counted in the trials CSV, --no-routes leaves them out, and a depth out
// of range is refused.
TEST(SimCliTest, SplitBeliefsAreRoutedUnlessRoutesAreOff) {
  std::string map = SourcePath("data/maps/paper_corridor.json");
  std::string dir = MakeTempDir("sim_routes");
  auto routed = [&](bool off) {
    std::string csv_path = dir + (off ? "/off.csv" : "/on.csv");
    std::vector<std::string> args = {
        "sim",         "--map", map,           "--policy", "active",       "--trials", "6",
        "--max-steps", "12",    "--particles", "500",      "--trials-csv", csv_path};
    if (off) args.push_back("--no-routes");
    testing::ProcessResult r = RunSemloc(args);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    std::ifstream csv(csv_path);
    std::string line;
    std::getline(csv, line);
    EXPECT_EQ(line.substr(line.rfind(',') + 1), "routed");
    int total = 0;
    while (std::getline(csv, line)) total += std::stoi(line.substr(line.rfind(',') + 1));
    return total;
  };
  EXPECT_GT(routed(false), 0);
  EXPECT_EQ(routed(true), 0);
  testing::ProcessResult bad = RunSemloc({"sim", "--map", map, "--route-depth", "0"});
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("--route-depth"), std::string::npos) << bad.err;
}

// `sim calibrate`: one row per belief and action, the means by kind in JSON.
TEST(SimCliTest, CalibratePrintsExpectedAndRealisedGains) {
  // Two beliefs: the one of seed 1 alone draws frames without a detection,
  // on which the outlier floor below changes nothing.
  testing::ProcessResult r =
      RunSemloc({"sim", "calibrate", "--map", SourcePath("data/maps/paper_corridor.json"),
                 "--beliefs", "2", "--draws", "2", "--particles", "200", "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  nlohmann::json j = nlohmann::json::parse(r.out);
  ASSERT_TRUE(j["rows"].is_array());
  EXPECT_EQ(j["rows"].size(), 20u);  // per belief: forward 1..3 and 7 turns
  EXPECT_EQ(j["forward"]["actions"].get<int>() + j["turn"]["actions"].get<int>(), 20);
  for (const char* key : {"expected_gain", "realised_filter", "realised_bayes"}) {
    EXPECT_TRUE(j["turn"].contains(key)) << key;
    EXPECT_TRUE(j["rows"][0].contains(key)) << key;
  }
  // --z-rand reaches the filter whose realised gains are measured.
  testing::ProcessResult set = RunSemloc(
      {"sim", "calibrate", "--map", SourcePath("data/maps/paper_corridor.json"), "--beliefs", "2",
       "--draws", "2", "--particles", "200", "--json", "--z-rand", "0.5"});
  ASSERT_EQ(set.exit_code, 0) << set.err;
  EXPECT_NE(nlohmann::json::parse(set.out)["turn"]["realised_filter"],
            j["turn"]["realised_filter"]);
}

}  // namespace
}  // namespace semloc::sim
