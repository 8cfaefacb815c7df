// Fuzz target: a Soufflé .facts file (`.input` relations, `semloc rules run
// -F`) read into a relation of every column type; all or nothing (facts_io.h).
#include "fuzz_target.h"
#include "kb/relation.h"
#include "kb/symbol_table.h"
#include "rules/facts_io.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using semloc::kb::ColumnType;
  const std::string_view text = semloc::fuzz::AsText(data, size);
  for (char delimiter : {'\t', ','}) {
    semloc::kb::SymbolTable symbols;
    semloc::kb::Relation relation("r",
                                  {ColumnType::kSymbol, ColumnType::kNumber, ColumnType::kFloat});
    bool parsed = false;
    semloc::fuzz::ExpectOnlyInputErrors([&] {
      semloc::rules::ParseFacts(text, "r.facts", relation, symbols, delimiter);
      parsed = true;
    });
    if (!parsed && relation.size() != 0) semloc::fuzz::Fail("a refused file left rows behind");
  }
  return 0;
}
