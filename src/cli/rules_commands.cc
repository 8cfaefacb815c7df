// semloc rules run | check | explain: the rule engine on the command line,
// Soufflé-compatible for `run` (rules/runner.h).
#include <iostream>
#include <memory>

#include "cli/commands.h"
#include "common/error.h"
#include "kb/database.h"
#include "rules/analysis.h"
#include "rules/engine.h"
#include "rules/parser.h"
#include "rules/runner.h"

namespace semloc::cli {
namespace {

struct LimitOptions {
  uint64_t max_tuples = 10'000'000;
  uint64_t max_iterations = 1'000'000;
  double timeout = 60;
};

void AddLimitOptions(CLI::App* command, LimitOptions* limits) {
  command
      ->add_option("--max-tuples", limits->max_tuples,
                   "Stop with exit code 3 after deriving this many tuples")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  command
      ->add_option("--max-iterations", limits->max_iterations,
                   "Stop with exit code 3 after this many fixpoint iterations")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  command
      ->add_option("--timeout", limits->timeout,
                   "Stop with exit code 3 after this many seconds of evaluation")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
}

rules::EngineOptions ToEngineOptions(const LimitOptions& limits, bool provenance) {
  rules::EngineOptions options;
  options.max_tuples = limits.max_tuples;
  options.max_iterations = limits.max_iterations;
  options.timeout_seconds = limits.timeout;
  options.provenance = provenance;
  return options;
}

rules::AnalyzedProgram LoadWithWarnings(const std::string& path) {
  std::string warnings;
  rules::AnalyzedProgram program = rules::LoadProgram(path, &warnings);
  std::cerr << warnings;
  return program;
}

struct ExplainOptions {
  std::string goal;
  int depth = 32;
  size_t limit = 10;
  std::string format = "text";
};

void AddExplainOptions(CLI::App* command, ExplainOptions* options) {
  command
      ->add_option("GOAL", options->goal,
                   "The tuple to explain, e.g. 'path(1, 3)'; variables and _ match any value")
      ->required();
  command->add_option("--depth", options->depth, "Levels of the proof tree to print")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  command->add_option("--limit", options->limit, "Explain at most this many matching tuples")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  command->add_option("--format", options->format, "Output format: text or json")
      ->capture_default_str()
      ->check(CLI::IsMember({"text", "json"}));
}

}  // namespace

void RegisterRulesCommands(CLI::App& app) {
  CLI::App* rules = app.add_subcommand("rules", "Run, check and explain rule programs (.dl)");
  rules->require_subcommand(1);

  // ---- run -----------------------------------------------------------------
  struct RunArgs {
    std::string program;
    std::string fact_dir = ".";
    std::string output_dir = ".";
    bool provenance = false;
    bool no_provenance = false;
    LimitOptions limits;
  };
  auto run_args = std::make_shared<RunArgs>();
  CLI::App* run = rules->add_subcommand(
      "run",
      "Evaluate a program like Soufflé: reads <Rel>.facts (tab-separated) from the fact\n"
      "directory for each .input, writes <Rel>.csv to the output directory for each .output");
  run->add_option("PROGRAM", run_args->program, "The .dl program")->required();
  run->add_option("-F,--fact-dir", run_args->fact_dir, "Directory of the input .facts files")
      ->capture_default_str();
  run->add_option("-D,--output-dir", run_args->output_dir,
                  "Directory for the output .csv files; '-' prints them to stdout")
      ->capture_default_str();
  run->add_flag("--provenance", run_args->provenance,
                "Record why each tuple holds (slower; see `rules explain`)");
  run->add_flag("--no-provenance", run_args->no_provenance, "Do not record provenance (default)");
  AddLimitOptions(run, &run_args->limits);
  run->callback([run_args] {
    rules::AnalyzedProgram program = LoadWithWarnings(run_args->program);
    kb::Database db;
    rules::Engine engine(
        program, db,
        ToEngineOptions(run_args->limits, run_args->provenance && !run_args->no_provenance));
    std::string warnings;
    rules::LoadInputs(engine, run_args->fact_dir, &warnings);
    std::cerr << warnings;
    engine.Run();
    rules::WriteOutputs(engine, run_args->output_dir, std::cout);
  });

  // ---- check ---------------------------------------------------------------
  auto check_files = std::make_shared<std::vector<std::string>>();
  CLI::App* check = rules->add_subcommand(
      "check", "Analyse programs without running them: print errors and warnings");
  check->add_option("FILE", *check_files, "The .dl programs")->required();
  check->callback([check_files] {
    size_t errors = 0;
    for (const std::string& file : *check_files) {
      rules::DiagnosticList diagnostics;
      rules::Program parsed = rules::ParseProgramFile(file, diagnostics);
      std::map<std::string, std::string> sources = parsed.sources;
      rules::AnalyzedProgram program;
      if (!diagnostics.HasErrors()) program = rules::Analyze(std::move(parsed), diagnostics);
      std::cerr << diagnostics.Render(sources);
      if (diagnostics.HasErrors()) {
        errors += diagnostics.error_count();
        continue;
      }
      std::cout << file << ": ok (" << program.relations.size() << " relations, "
                << program.program.clauses.size() << " clauses, " << program.strata.size()
                << " strata)\n";
    }
    if (errors > 0) {
      ThrowInput(std::to_string(errors) + " error" + (errors == 1 ? "" : "s") +
                 " in the checked programs");
    }
  });

  // ---- explain -------------------------------------------------------------
  struct ExplainArgs {
    std::string program;
    std::string fact_dir = ".";
    ExplainOptions explain;
    LimitOptions limits;
  };
  auto explain_args = std::make_shared<ExplainArgs>();
  CLI::App* explain = rules->add_subcommand(
      "explain", "Print the proof tree of a derived tuple: the rule (file:line) and its premises");
  explain->add_option("PROGRAM", explain_args->program, "The .dl program")->required();
  explain
      ->add_option("-F,--fact-dir", explain_args->fact_dir, "Directory of the input .facts files")
      ->capture_default_str();
  AddExplainOptions(explain, &explain_args->explain);
  AddLimitOptions(explain, &explain_args->limits);
  explain->callback([explain_args] {
    rules::AnalyzedProgram program = LoadWithWarnings(explain_args->program);
    kb::Database db;
    rules::Engine engine(program, db, ToEngineOptions(explain_args->limits, true));
    std::string warnings;
    rules::LoadInputs(engine, explain_args->fact_dir, &warnings);
    std::cerr << warnings;
    engine.Run();
    const ExplainOptions& e = explain_args->explain;
    std::cout << rules::ExplainGoal(engine, e.goal, e.depth, e.limit, e.format == "json");
  });
}

}  // namespace semloc::cli
