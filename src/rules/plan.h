// Plan: a clause compiled once into a nested-loop join program over
// registers, so evaluation never re-reads the AST per tuple.
//
// Contract: CompileClause() turns one analysed clause into one ClausePlan
// with a Version per positive body atom (semi-naive: in version k atom k
// reads the delta rows of its relation and is placed first; atoms before k
// read only rows older than their delta, atoms after k read every row up to
// the iteration's snapshot), or a single version with no delta atom when the
// body has no positive atom. Repeated atoms (same relation, same variables
// and number or string constants) are one premise: scanned once by the
// first copy, which fills the copies' premise slots, and no version puts
// the delta on a later copy (it would derive nothing). The join order is
// greedy: after the delta atom, the atom with the most bound columns next;
// comparisons, negations, assignments and aggregates are placed as soon as
// their variables are bound. Each lookup with bound columns names its ColumnMask so the engine
// can build exactly the indexes the rules need (Relation::EnsureIndex).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "kb/relation.h"
#include "kb/symbol_table.h"
#include "kb/value.h"
#include "rules/analysis.h"
#include "rules/functors.h"

namespace semloc::rules {

// A compiled expression node; children are indices into ClausePlan::exprs.
struct CompiledExpr {
  enum class Op : uint8_t {
    kConst,
    kRegister,
    kNeg,
    kAdd,
    kSub,
    kMul,
    kDiv,
    kMod,
    kPow,
    // Soufflé's integer word operators (numbers only; analysis refuses floats).
    kBitNot,
    kLogicalNot,
    kBitAnd,
    kBitOr,
    kBitXor,
    kShiftLeft,
    kShiftRight,          // arithmetic (the sign kept)
    kShiftRightUnsigned,  // logical (zeros shifted in)
    kLogicalAnd,
    kLogicalOr,
    kLogicalXor,
    kBuiltin,
    kUser,
  };
  Op op = Op::kConst;
  kb::ColumnType type = kb::ColumnType::kNumber;
  kb::Word value = 0;  // kConst
  int reg = -1;        // kRegister
  std::vector<int> args;
  BuiltinFunctor builtin = BuiltinFunctor::kCat;
  const FunctorRegistry::Entry* user = nullptr;
  std::string name;  // functor name, for messages
};

// kMatch .. kNotContains: the string constraints (text_constraint.h), lhs
// the pattern or part, rhs the text.
enum class CompareOp : uint8_t {
  kEq,
  kNe,
  kLt,
  kLe,
  kGt,
  kGe,
  kMatch,
  kNotMatch,
  kContains,
  kNotContains
};

struct PlanOp {
  enum class Kind : uint8_t {
    kScan,
    kNegation,
    kFilter,
    kAssign,
    kAggregate,
    kInsert,
    kAccumulate,
    kRange  // reg takes each value of range(args...) in turn (Soufflé's order)
  };
  Kind kind = Kind::kScan;

  // kScan / kNegation / kInsert
  int relation = -1;
  int atom_position = -1;  // kScan: index among the clause's positive atoms; -1 in aggregates
  kb::ColumnMask mask = 0;
  std::vector<int> key;                     // expr per bound column, column order
  std::vector<std::pair<int, int>> binds;   // (column, register)
  std::vector<std::pair<int, int>> checks;  // (column, expr) compared after binding
  int row_slot = -1;                        // kScan: premise slot of the matched row
  std::vector<int> copy_slots;              // kScan: slots of repeated copies of this atom
  std::vector<int> args;  // kInsert: expr per head column; kRange: from, to[, step]

  // kFilter / kAssign (kRange: compare_type is the values' type)
  CompareOp compare = CompareOp::kEq;
  kb::ColumnType compare_type = kb::ColumnType::kNumber;
  int lhs = -1, rhs = -1;  // exprs; kAssign: rhs into register `reg`
  int reg = -1;            // kAssign / kRange target, kAggregate result

  // kAggregate / kAccumulate
  AggregateOp aggregate = AggregateOp::kCount;
  kb::ColumnType aggregate_type = kb::ColumnType::kNumber;  // of the target
  int aggregate_id = -1;
  int target = -1;           // expr, -1 for count
  std::vector<PlanOp> body;  // ends with kAccumulate
};

struct PlanVersion {
  int delta_position = -1;  // which positive atom reads the delta; -1: none
  std::vector<PlanOp> ops;  // ends with kInsert
  // (relation, mask) pairs this version's lookups need; the engine builds
  // them before the version first runs, so versions that never run (e.g.
  // delta on an input relation once the recursion is under way) cost no
  // index maintenance.
  std::vector<std::pair<int, kb::ColumnMask>> indexes;
};

struct ClausePlan {
  int clause = -1;
  int head = -1;                    // relation id
  std::vector<int> atom_relations;  // relation id of each positive atom, source order
  std::vector<CompiledExpr> exprs;
  int registers = 0;
  int aggregates = 0;
  std::vector<PlanVersion> versions;
};

// Compiles clause `clause_id` of `program`; user functors are resolved in
// `functors` (throws Error(kInput) when one is missing or its signature
// differs from the .functor declaration).
// Symbol constants are interned in `symbols`.
ClausePlan CompileClause(const AnalyzedProgram& program, int clause_id,
                         const FunctorRegistry* functors, kb::SymbolTable& symbols);

}  // namespace semloc::rules
