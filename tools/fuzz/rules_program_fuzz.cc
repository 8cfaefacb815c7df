// Fuzz target: a rule program, through every pass `semloc rules run` takes —
// parse, analyse, compile, evaluate (small limits) — and through `semloc
// rules fmt`, whose output must parse to the same program (the formatter
// checks that itself and throws Error(kRuntime) if not) and be a fixed point.
#include <string>

#include "fuzz_target.h"
#include "kb/database.h"
#include "rules/analysis.h"
#include "rules/authoring/formatter.h"
#include "rules/engine.h"
#include "rules/parser.h"

namespace {

constexpr const char* kFileName = "fuzz.dl";

void Evaluate(semloc::rules::Program program) {
  using namespace semloc::rules;
  DiagnosticList diagnostics;
  AnalyzedProgram analyzed = Analyze(std::move(program), diagnostics);
  if (diagnostics.HasErrors()) return;
  semloc::kb::Database db;
  EngineOptions options;
  options.provenance = true;
  options.max_tuples = 20'000;
  options.max_iterations = 1'000;
  options.timeout_seconds = 2;
  Engine engine(analyzed, db, options);
  engine.Run();
}

void CheckFormatter(const std::string& text) {
  // An .include would be read from the working folder: outside the input.
  if (text.find(".include") != std::string::npos) return;
  const std::string once = semloc::rules::authoring::FormatProgram(text, kFileName);
  const std::string twice = semloc::rules::authoring::FormatProgram(once, kFileName);
  if (once != twice) semloc::fuzz::Fail("rules fmt is not idempotent");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(semloc::fuzz::AsText(data, size));
  semloc::rules::DiagnosticList diagnostics;
  const std::map<std::string, std::string> no_includes;
  semloc::rules::Program program =
      semloc::rules::ParseProgramText(text, kFileName, diagnostics, &no_includes);
  if (diagnostics.HasErrors()) return 0;
  semloc::fuzz::ExpectOnlyInputErrors([&] { Evaluate(std::move(program)); });
  semloc::fuzz::ExpectOnlyInputErrors([&] { CheckFormatter(text); });
  return 0;
}
