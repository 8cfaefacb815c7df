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
//
// Contract: a proof is cut (its premises left out, with a marker: "..." in
// text, "truncated": true in JSON) below `max_depth` levels, and never
// deeper than kMaxDepth whatever `max_depth` asks for; then the marker says
// so ("cut at 256 levels, the most a proof prints", JSON "note"). A proof
// also stops growing after kMaxSteps tuples (a tuple may support many
// others, so a tree of modest depth can still have exponentially many
// nodes); the tuples left out are marked alike. Both bounds keep the
// output, the time and the recursion (one stack frame a level) small: a
// chain proof kMaxDepth deep is well under 1 MiB of text or JSON.
class ProofPrinter {
 public:
  static constexpr int kMaxDepth = 256;
  static constexpr int kMaxSteps = 10000;

  ProofPrinter(const AnalyzedProgram& program, const kb::Database& db,
               const std::vector<const kb::Relation*>& relations, const Provenance& provenance)
      : program_(program), db_(db), relations_(relations), provenance_(provenance) {}

  // Text: one tuple a line, premises indented under it, each with the rule
  // (file:line and text) that derived it; stops at `max_depth` levels.
  std::string Text(uint32_t relation, uint32_t row, int max_depth) const;
  nlohmann::json Json(uint32_t relation, uint32_t row, int max_depth) const;
  std::string TupleText(uint32_t relation, uint32_t row) const;

 private:
  // A proof under way: its depth limit (clamped), whether it was clamped,
  // and the tuples printed so far.
  struct Walk {
    int max_depth;
    bool clamped;
    int steps = 0;
  };
  static Walk Start(int max_depth);
  static std::string CutNote(const Walk& walk, bool by_depth);
  void TextRec(uint32_t relation, uint32_t row, int depth, Walk& walk, std::string& out) const;
  nlohmann::json JsonRec(uint32_t relation, uint32_t row, int depth, Walk& walk) const;

  const AnalyzedProgram& program_;
  const kb::Database& db_;
  const std::vector<const kb::Relation*>& relations_;
  const Provenance& provenance_;
};

}  // namespace semloc::rules
