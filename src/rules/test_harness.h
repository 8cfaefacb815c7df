// Test helper (tests only): parses and analyses a program text, builds an
// Engine on a fresh database, loads facts given as tab-separated text and
// reads relations back as sorted sets of "a,b" strings.
#pragma once

#include <gtest/gtest.h>

#include <memory>
#include <set>
#include <string>

#include "kb/database.h"
#include "rules/analysis.h"
#include "rules/engine.h"
#include "rules/facts_io.h"
#include "rules/parser.h"

namespace semloc::rules::testing {

inline AnalyzedProgram AnalyzeText(const std::string& text, const AnalyzeOptions& options = {}) {
  DiagnosticList d;
  Program p = ParseProgramText(text, "t.dl", d);
  std::map<std::string, std::string> sources = p.sources;
  AnalyzedProgram program = Analyze(std::move(p), d, options);
  EXPECT_FALSE(d.HasErrors()) << d.Render(sources);
  return program;
}

inline std::set<std::string> RowSet(const kb::Database& db, const kb::Relation& rel,
                                    size_t from = 0) {
  std::set<std::string> out;
  for (uint32_t r = static_cast<uint32_t>(from); r < rel.size(); ++r) {
    std::string row;
    std::span<const kb::Word> t = rel.Row(r);
    for (size_t c = 0; c < t.size(); ++c) {
      if (c) row += ',';
      FormatCell(t[c], rel.types()[c], db.symbols(), row);
    }
    out.insert(row);
  }
  return out;
}

class Harness {
 public:
  explicit Harness(const std::string& text, EngineOptions options = {},
                   const FunctorRegistry* functors = nullptr)
      : program_(AnalyzeText(text)) {
    engine_ = std::make_unique<Engine>(program_, db_, options, functors);
  }

  void Facts(const std::string& relation, const std::string& tsv) {
    ParseFacts(tsv, relation + ".facts", *db_.Find(relation), db_.symbols());
  }
  void Run() { engine_->Run(); }
  std::set<std::string> Rows(const std::string& relation) const {
    return RowSet(db_, *db_.Find(relation));
  }
  Engine& engine() { return *engine_; }
  kb::Database& db() { return db_; }
  const AnalyzedProgram& program() const { return program_; }

 private:
  kb::Database db_;
  AnalyzedProgram program_;
  std::unique_ptr<Engine> engine_;
};

}  // namespace semloc::rules::testing
