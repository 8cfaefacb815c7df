// Functors: the built-in ones (cat, strlen, substr, to_string, to_number,
// to_float, ord, min, max, abs, sqrt, sin, cos, atan2, floor, ceil, ...) and
// the registry of user-defined ones that a program declares with `.functor`
// and calls as `@name(...)`.
//
// Contract:
//  - FunctorRegistry is a plain object the caller fills and hands to the
//    engine (no global state). A registered functor has a name, parameter
//    types and a result type; a program's `.functor` declaration must match
//    them exactly (checked when the engine is built).
//  - A functor gets its arguments as kb::Word cells (decode with
//    kb::ToNumber/ToFloat/ToSymbol) and the database's SymbolTable (to read
//    or intern symbols); it returns the result cell, or std::nullopt when it
//    is undefined for these arguments — then the rule simply does not fire
//    for this binding.
//  - Functors must be pure (same arguments, same result): evaluation order
//    and the number of calls are unspecified.
#pragma once

#include <functional>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "kb/symbol_table.h"
#include "kb/value.h"

namespace semloc::rules {

// ---- built-in functors -------------------------------------------------------

enum class BuiltinFunctor {
  kCat,
  kStrlen,
  kSubstr,
  kToString,
  kToNumber,
  kToFloat,
  kToUnsigned,
  kOrd,
  kItof,
  kFtoi,
  // Soufflé's conversions with unsigned: itou/utoi keep the bits, ftou
  // truncates (no value when out of range), utof rounds to nearest.
  kItou,
  kUtoi,
  kFtou,
  kUtof,
  kMin,
  kMax,
  kAbs,
  kSqrt,
  kSin,
  kCos,
  kTan,
  kAsin,
  kAcos,
  kAtan,
  kAtan2,
  kExp,
  kLog,
  kFloor,
  kCeil,
  kRound,
  // range(from, to[, step]): many results, so never evaluated as a value;
  // the parser binds each call to a variable and the plan generates it
  // (PlanOp::kRange).
  kRange,
  // autoinc(): 0, 1, 2, ... one per call in the engine's run (Soufflé's
  // counter); not pure, so analysis refuses it in recursive rules.
  kAutoinc,
};

// How a built-in's arguments are typed.
enum class BuiltinArgs {
  kSymbols,     // every argument a symbol
  kNumeric,     // every argument the same numeric type (number, unsigned, float); result that type
  kOrdered,     // every argument the same type, symbols too (min, max); result that type
  kAny,         // one argument of any type (to_number, to_float, ord)
  kAnyNumeric,  // one argument, number, unsigned or float
  kFloats,      // every argument a float
  kFixed,       // `fixed` lists the argument types
};

struct BuiltinInfo {
  BuiltinFunctor id;
  std::string_view name;
  int min_args;
  int max_args;  // -1: any number
  BuiltinArgs args;
  std::vector<kb::ColumnType> fixed;
  std::optional<kb::ColumnType> result;  // empty: same as the arguments (kNumeric)
};

const BuiltinInfo* FindBuiltin(std::string_view name);

// ---- user-defined functors ---------------------------------------------------

class FunctorRegistry {
 public:
  using Function =
      std::function<std::optional<kb::Word>(std::span<const kb::Word>, kb::SymbolTable&)>;

  struct Entry {
    std::vector<kb::ColumnType> parameters;
    kb::ColumnType result;
    Function function;
  };

  // Registers (or replaces) functor `name`.
  void Register(std::string name, std::vector<kb::ColumnType> parameters, kb::ColumnType result,
                Function function);
  // Convenience for the common case of float arguments and a float result.
  void RegisterFloat(std::string name, size_t arity,
                     std::function<std::optional<double>(std::span<const double>)> function);

  const Entry* Find(std::string_view name) const;
  std::vector<std::string> Names() const;

 private:
  std::map<std::string, Entry, std::less<>> entries_;
};

}  // namespace semloc::rules
