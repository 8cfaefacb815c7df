// semloc rules run | check | explain: the rule engine on the command line,
// Soufflé-compatible for `run` (rules/runner.h); semloc rules test | fmt |
// lint: the authoring tools for rule writers (rules/authoring/, rules/README.md).
#include <iostream>
#include <memory>

#include "cli/commands.h"
#include "cli/validators.h"
#include "common/error.h"
#include "common/output_file.h"
#include "common/text.h"
#include "kb/database.h"
#include "rules/analysis.h"
#include "rules/authoring/formatter.h"
#include "rules/authoring/linter.h"
#include "rules/authoring/test_file.h"
#include "rules/authoring/test_runner.h"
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
      ->check(AtLeastOne());
  command
      ->add_option("--max-iterations", limits->max_iterations,
                   "Stop with exit code 3 after this many fixpoint iterations")
      ->capture_default_str()
      ->check(AtLeastOne());
  command
      ->add_option("--timeout", limits->timeout,
                   "Stop with exit code 3 after this many seconds of evaluation")
      ->capture_default_str()
      ->check(FinitePositive());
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
      ->check(AtLeastOne());
  command->add_option("--limit", options->limit, "Explain at most this many matching tuples")
      ->capture_default_str()
      ->check(AtLeastOne());
  command->add_option("--format", options->format, "Output format: text or json")
      ->capture_default_str()
      ->check(CLI::IsMember({"text", "json"}));
}

void RegisterTestCommand(CLI::App* rules) {
  struct TestArgs {
    std::vector<std::string> paths = {"rules/"};
    std::string run;
    std::string format = "text";
    std::string junit;
    bool coverage = false;
    double threshold = -1;
    int depth = 8;
    LimitOptions limits;
  };
  auto args = std::make_shared<TestArgs>();
  CLI::App* test = rules->add_subcommand(
      "test",
      "Run the rule tests (.test files: named cases of facts and expectations, rules/README.md)\n"
      "and report failures with the proof tree of each unexpected tuple. Exit code 1 when a\n"
      "case fails (or coverage is below --threshold), 2 when a test file is malformed");
  test->add_option("PATH", args->paths, "Test files or folders searched for *.test")
      ->capture_default_str();
  test->add_option("--run", args->run, "Run only the cases whose name matches this regex");
  test->add_option("--format", args->format, "Report format: text or json")
      ->capture_default_str()
      ->check(CLI::IsMember({"text", "json"}));
  test->add_option("--junit", args->junit, "Also write a JUnit XML report to this file");
  test->add_flag("--coverage", args->coverage,
                 "Report for each rule how many cases made it fire, and the rules never fired");
  test->add_option("--threshold", args->threshold,
                   "Fail when less than this percentage of the rules fired (implies --coverage)")
      ->check(FiniteRange(0.0, 100.0));
  test->add_option("--depth", args->depth, "Levels of the proof trees in failure reports")
      ->capture_default_str()
      ->check(AtLeastOne());
  AddLimitOptions(test, &args->limits);
  test->callback([args] {
    // Every file is parsed before any case runs: a malformed file stops the
    // run (exit 2) with all its diagnostics, so no case is skipped silently.
    std::vector<rules::authoring::TestFile> files;
    std::string errors;
    for (const std::string& path : rules::authoring::FindTestFiles(args->paths)) {
      try {
        files.push_back(rules::authoring::ParseTestFile(path));
      } catch (const Error& e) {
        if (e.kind() != Error::Kind::kInput) throw;
        errors += e.what();
      }
    }
    if (!errors.empty()) ThrowInput(errors + "malformed test file: no case was run");
    rules::authoring::TestRunOptions options;
    options.name_filter = args->run;
    options.proof_depth = args->depth;
    options.engine = ToEngineOptions(args->limits, true);
    rules::authoring::TestRunner runner(options);
    rules::authoring::TestReport report = runner.Run(files);
    bool coverage = args->coverage || args->threshold >= 0;
    if (args->format == "json") {
      std::cout << rules::authoring::FormatReportJson(report, coverage).dump(2) << "\n";
    } else {
      std::cout << rules::authoring::FormatReportText(report, coverage);
    }
    std::cout.flush();
    if (!args->junit.empty()) {
      WriteOutputFile(args->junit, rules::authoring::FormatReportJunit(report));
    }
    if (report.cases.empty()) ThrowInput("no case matches --run '" + args->run + "'");
    if (report.failed > 0) {
      ThrowRuntime(std::to_string(report.failed) + " of " + std::to_string(report.cases.size()) +
                   " test cases failed");
    }
    if (args->threshold >= 0 && report.CoveragePercent() < args->threshold) {
      char message[128];
      std::snprintf(message, sizeof message,
                    "rule coverage %.1f%% is below the threshold %.1f%% (see 'rules never fired')",
                    report.CoveragePercent(), args->threshold);
      ThrowRuntime(message);
    }
  });
}

void RegisterFmtCommand(CLI::App* rules) {
  struct FmtArgs {
    std::vector<std::string> files;
    bool check = false;
  };
  auto args = std::make_shared<FmtArgs>();
  CLI::App* fmt = rules->add_subcommand(
      "fmt",
      "Rewrite rule programs in the canonical layout (comments kept). With --check, change\n"
      "nothing: print the diff of each file that is not formatted and exit with code 1");
  fmt->add_option("FILE", args->files, "The .dl programs")->required();
  fmt->add_flag("--check", args->check, "Only check; exit 1 and show the diff when not formatted");
  fmt->callback([args] {
    size_t unformatted = 0;
    for (const std::string& file : args->files) {
      std::string text = ReadFile(file);
      if (auto at = rules::authoring::FirstPreprocessorLine(text)) {
        // Left as it is; the other files are still formatted (or checked).
        std::cerr << "semloc: " << file << ":" << at->first << ":" << at->second
                  << ": not formatted: rules fmt leaves programs with preprocessor lines "
                     "('#...') as they are\n";
        continue;
      }
      std::string formatted = rules::authoring::FormatProgram(text, file);
      if (formatted == text) continue;
      ++unformatted;
      if (args->check) {
        std::cout << rules::authoring::UnifiedDiff(text, formatted, file);
        continue;
      }
      // Whole or not at all, keeping the file's permissions (common/output_file.h).
      WriteOutputFile(file, formatted);
      std::cerr << "formatted " << file << "\n";
    }
    if (args->check && unformatted > 0) {
      std::cout.flush();
      ThrowRuntime(std::to_string(unformatted) + " of " + std::to_string(args->files.size()) +
                   " files are not formatted (run `semloc rules fmt FILE...`)");
    }
  });
}

void RegisterLintCommand(CLI::App* rules) {
  struct LintArgs {
    std::vector<std::string> files;
    std::vector<std::string> external;
  };
  auto args = std::make_shared<LintArgs>();
  CLI::App* lint = rules->add_subcommand(
      "lint",
      "Warn about likely mistakes in rule programs: relations declared and never used, rules\n"
      "that can never fire, singleton variables, duplicated rules, .output relations nothing\n"
      "derives. Files given together count uses together. Exit code 1 when there are warnings");
  lint->add_option("FILE", args->files, "The .dl programs")->required();
  lint->add_option("--external", args->external,
                   "A relation the host program fills without .input (repeatable); programs\n"
                   "without any .input are taken to be filled by the host entirely");
  lint->callback([args] {
    rules::authoring::LintResult result =
        rules::authoring::LintPrograms(args->files, args->external);
    std::cout << result.diagnostics.Render(result.sources);
    size_t n = result.warning_count();
    std::cout << n << " warning" << (n == 1 ? "" : "s") << " in " << args->files.size() << " file"
              << (args->files.size() == 1 ? "" : "s") << "\n";
    std::cout.flush();
    if (n > 0) ThrowRuntime("lint found " + std::to_string(n) + " problem" + (n == 1 ? "" : "s"));
  });
}

}  // namespace

void RegisterRulesCommands(CLI::App& app) {
  CLI::App* rules = app.add_subcommand(
      "rules", "Run, check and explain rule programs (.dl); test, format and lint them");
  rules->require_subcommand(1);
  RegisterTestCommand(rules);
  RegisterFmtCommand(rules);
  RegisterLintCommand(rules);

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
