// Provenance: for each derived tuple, the clause that first derived it and
// the rows of its positive premises, so that any tuple can be explained as
// a proof tree.
//
// Contract: records are kept per relation, parallel to its rows; a row with
// no record (loaded from a file, inserted by the caller) is an input fact.
// Because semi-naive evaluation records a tuple only when it is new, every
// premise row was present before the tuple it supports, so proof trees are
// finite. Truncate() follows kb::Relation::Truncate for frame-scoped use.
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <span>
#include <string>
#include <vector>

#include "kb/database.h"
#include "rules/analysis.h"

namespace semloc::rules {

struct PremiseRef {
  uint32_t relation;
  uint32_t row;
};

class Provenance {
 public:
  static constexpr int32_t kInputFact = -1;

  struct Derivation {
    int32_t clause = kInputFact;
    std::span<const PremiseRef> premises;
  };

  void Resize(size_t relations) { records_.resize(relations); }
  void Record(uint32_t relation, uint32_t row, int32_t clause,
              std::span<const PremiseRef> premises);
  Derivation Get(uint32_t relation, uint32_t row) const;
  void Truncate(uint32_t relation, size_t rows);
  size_t Bytes() const;

 private:
  struct Entry {
    int32_t clause;
    uint32_t premise_begin;
  };
  struct PerRelation {
    std::vector<Entry> entries;  // by row; rows past the end are input facts
    std::vector<PremiseRef> premises;
  };
  std::vector<PerRelation> records_;
};

// Renders proof trees of tuples of `program` evaluated into `db`.
class ProofPrinter {
 public:
  ProofPrinter(const AnalyzedProgram& program, const kb::Database& db,
               const std::vector<const kb::Relation*>& relations, const Provenance& provenance)
      : program_(program), db_(db), relations_(relations), provenance_(provenance) {}

  // Text: one tuple a line, premises indented under it, each with the rule
  // (file:line and text) that derived it; stops at `max_depth` levels.
  std::string Text(uint32_t relation, uint32_t row, int max_depth) const;
  nlohmann::json Json(uint32_t relation, uint32_t row, int max_depth) const;
  std::string TupleText(uint32_t relation, uint32_t row) const;

 private:
  void TextRec(uint32_t relation, uint32_t row, int depth, int max_depth, std::string& out) const;

  const AnalyzedProgram& program_;
  const kb::Database& db_;
  const std::vector<const kb::Relation*>& relations_;
  const Provenance& provenance_;
};

}  // namespace semloc::rules
