#include "kb/value.h"

namespace semloc::kb {

std::string_view ColumnTypeName(ColumnType type) {
  switch (type) {
    case ColumnType::kSymbol:
      return "symbol";
    case ColumnType::kNumber:
      return "number";
    case ColumnType::kFloat:
      return "float";
    case ColumnType::kUnsigned:
      return "unsigned";
  }
  return "unknown";
}

std::string ColumnTypeWithArticle(ColumnType type) {
  return (type == ColumnType::kUnsigned ? "an " : "a ") + std::string(ColumnTypeName(type));
}

std::string ColumnTypeNames(const std::vector<ColumnType>& types) {
  std::string text;
  for (ColumnType t : types) text += (text.empty() ? "" : ", ") + std::string(ColumnTypeName(t));
  return text;
}

std::optional<ColumnType> ParseColumnType(std::string_view name) {
  if (name == "symbol") return ColumnType::kSymbol;
  if (name == "number") return ColumnType::kNumber;
  if (name == "float") return ColumnType::kFloat;
  if (name == "unsigned") return ColumnType::kUnsigned;
  return std::nullopt;
}

}  // namespace semloc::kb
