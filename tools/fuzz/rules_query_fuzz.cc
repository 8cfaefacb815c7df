// Fuzz target: a query (`semloc query`, POST /query) against a small fact
// store of the shape the context rules write, with a few rules.
#include <string>

#include "fuzz_target.h"
#include "kb/database.h"
#include "rules/parser.h"
#include "rules/query.h"

namespace {

constexpr const char* kRules = R"(
.decl near(o: symbol, r: symbol)
.decl class(o: symbol, c: symbol)
.decl distance(o: symbol, m: float)
.decl seen(o: symbol, n: number)
.decl pair(a: symbol, b: symbol)
near("d1", "robot"). near("d2", "robot").
class("d1", "doorplate_a"). class("d2", "fire_plug"). class("d3", "doorplate_a").
distance("d1", 1.5). distance("d2", 7.25). distance("d3", 3.0).
seen("d1", 3). seen("d2", -1). seen("d3", 9223372036854775807).
pair(A, B) :- class(A, C), class(B, C), A != B.
)";

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view query = semloc::fuzz::AsText(data, size);
  semloc::fuzz::ExpectOnlyInputErrors([&] {
    semloc::rules::DiagnosticList diagnostics;
    const std::map<std::string, std::string> no_includes;
    const semloc::rules::Program rules =
        semloc::rules::ParseProgramText(kRules, "facts.dl", diagnostics, &no_includes);
    if (diagnostics.HasErrors()) semloc::fuzz::Fail("the target's own rules do not parse");
    semloc::kb::Database db;
    semloc::rules::EngineOptions options;
    options.max_tuples = 20'000;
    options.timeout_seconds = 2;
    semloc::rules::RunQuery(db, query, &rules, options);
  });
  return 0;
}
