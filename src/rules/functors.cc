#include "rules/functors.h"

namespace semloc::rules {

using kb::ColumnType;

const BuiltinInfo* FindBuiltin(std::string_view name) {
  using B = BuiltinFunctor;
  using A = BuiltinArgs;
  static const BuiltinInfo kTable[] = {
      {B::kCat, "cat", 1, -1, A::kSymbols, {}, ColumnType::kSymbol},
      {B::kStrlen, "strlen", 1, 1, A::kSymbols, {}, ColumnType::kNumber},
      {B::kSubstr,
       "substr",
       3,
       3,
       A::kFixed,
       {ColumnType::kSymbol, ColumnType::kNumber, ColumnType::kNumber},
       ColumnType::kSymbol},
      {B::kToString, "to_string", 1, 1, A::kAnyNumeric, {}, ColumnType::kSymbol},
      // As Soufflé's overloads: a symbol is parsed, a number or float converted.
      {B::kToNumber, "to_number", 1, 1, A::kAny, {}, ColumnType::kNumber},
      {B::kToFloat, "to_float", 1, 1, A::kAny, {}, ColumnType::kFloat},
      {B::kToUnsigned, "to_unsigned", 1, 1, A::kAny, {}, ColumnType::kUnsigned},
      // Soufflé's ord: the value's internal word (a symbol's table id).
      {B::kOrd, "ord", 1, 1, A::kAny, {}, ColumnType::kNumber},
      {B::kItof, "itof", 1, 1, A::kFixed, {ColumnType::kNumber}, ColumnType::kFloat},
      {B::kFtoi, "ftoi", 1, 1, A::kFixed, {ColumnType::kFloat}, ColumnType::kNumber},
      {B::kItou, "itou", 1, 1, A::kFixed, {ColumnType::kNumber}, ColumnType::kUnsigned},
      {B::kUtoi, "utoi", 1, 1, A::kFixed, {ColumnType::kUnsigned}, ColumnType::kNumber},
      {B::kFtou, "ftou", 1, 1, A::kFixed, {ColumnType::kFloat}, ColumnType::kUnsigned},
      {B::kUtof, "utof", 1, 1, A::kFixed, {ColumnType::kUnsigned}, ColumnType::kFloat},
      {B::kMin, "min", 1, -1, A::kOrdered, {}, std::nullopt},
      {B::kMax, "max", 1, -1, A::kOrdered, {}, std::nullopt},
      {B::kAbs, "abs", 1, 1, A::kNumeric, {}, std::nullopt},
      {B::kSqrt, "sqrt", 1, 1, A::kFloats, {}, ColumnType::kFloat},
      {B::kSin, "sin", 1, 1, A::kFloats, {}, ColumnType::kFloat},
      {B::kCos, "cos", 1, 1, A::kFloats, {}, ColumnType::kFloat},
      {B::kTan, "tan", 1, 1, A::kFloats, {}, ColumnType::kFloat},
      {B::kAsin, "asin", 1, 1, A::kFloats, {}, ColumnType::kFloat},
      {B::kAcos, "acos", 1, 1, A::kFloats, {}, ColumnType::kFloat},
      {B::kAtan, "atan", 1, 1, A::kFloats, {}, ColumnType::kFloat},
      {B::kAtan2, "atan2", 2, 2, A::kFloats, {}, ColumnType::kFloat},
      {B::kExp, "exp", 1, 1, A::kFloats, {}, ColumnType::kFloat},
      {B::kLog, "log", 1, 1, A::kFloats, {}, ColumnType::kFloat},
      {B::kFloor, "floor", 1, 1, A::kFloats, {}, ColumnType::kFloat},
      {B::kCeil, "ceil", 1, 1, A::kFloats, {}, ColumnType::kFloat},
      {B::kRound, "round", 1, 1, A::kFloats, {}, ColumnType::kFloat},
      {B::kRange, "range", 2, 3, A::kNumeric, {}, std::nullopt},
      {B::kAutoinc, "autoinc", 0, 0, A::kFixed, {}, ColumnType::kNumber},
  };
  for (const BuiltinInfo& info : kTable) {
    if (info.name == name) return &info;
  }
  return nullptr;
}

void FunctorRegistry::Register(std::string name, std::vector<ColumnType> parameters,
                               ColumnType result, Function function) {
  entries_[std::move(name)] = Entry{std::move(parameters), result, std::move(function)};
}

void FunctorRegistry::RegisterFloat(
    std::string name, size_t arity,
    std::function<std::optional<double>(std::span<const double>)> function) {
  std::vector<ColumnType> parameters(arity, ColumnType::kFloat);
  Register(std::move(name), std::move(parameters), ColumnType::kFloat,
           [function = std::move(function), arity](std::span<const kb::Word> args,
                                                   kb::SymbolTable&) -> std::optional<kb::Word> {
             double values[16];
             std::vector<double> big;
             double* data = values;
             if (arity > 16) {
               big.resize(arity);
               data = big.data();
             }
             for (size_t i = 0; i < arity; ++i) data[i] = kb::ToFloat(args[i]);
             std::optional<double> r = function(std::span<const double>(data, arity));
             if (!r) return std::nullopt;
             return kb::FromFloat(*r);
           });
}

const FunctorRegistry::Entry* FunctorRegistry::Find(std::string_view name) const {
  auto it = entries_.find(name);
  return it == entries_.end() ? nullptr : &it->second;
}

std::vector<std::string> FunctorRegistry::Names() const {
  std::vector<std::string> out;
  for (const auto& [name, entry] : entries_) out.push_back(name);
  return out;
}

}  // namespace semloc::rules
