#include "kb/database.h"

#include <algorithm>
#include <charconv>

#include "common/error.h"

namespace semloc::kb {
namespace {

std::string Signature(const std::string& name, const std::vector<ColumnType>& types,
                      const std::vector<std::string>& attribute_names) {
  std::string s = name + "(";
  for (size_t i = 0; i < types.size(); ++i) {
    if (i > 0) s += ", ";
    if (i < attribute_names.size()) s += attribute_names[i] + ": ";
    s += ColumnTypeName(types[i]);
  }
  return s + ")";
}

}  // namespace

Relation& Database::Declare(const std::string& name, std::vector<ColumnType> types,
                            std::vector<std::string> attribute_names) {
  if (Relation* existing = Find(name)) {
    if (existing->types() != types) {
      ThrowInput("relation '" + name + "' is declared as " +
                 Signature(name, existing->types(), existing->attribute_names()) +
                 "; it cannot also be " + Signature(name, types, attribute_names));
    }
    return *existing;
  }
  if (name.empty()) ThrowInput("a relation needs a non-empty name");
  auto relation = std::make_unique<Relation>(name, std::move(types), std::move(attribute_names));
  Relation* r = relation.get();
  relations_.push_back(std::move(relation));
  by_name_.emplace(name, r);
  return *r;
}

Relation* Database::Find(const std::string& name) {
  auto it = by_name_.find(name);
  return it == by_name_.end() ? nullptr : it->second;
}

const Relation* Database::Find(const std::string& name) const {
  auto it = by_name_.find(name);
  return it == by_name_.end() ? nullptr : it->second;
}

std::vector<std::string> Database::RelationNames() const {
  std::vector<std::string> names;
  names.reserve(relations_.size());
  for (const auto& r : relations_) names.push_back(r->name());
  return names;
}

void Database::Drop(const std::string& name) {
  auto it = by_name_.find(name);
  if (it == by_name_.end()) return;
  Relation* r = it->second;
  by_name_.erase(it);
  relations_.erase(std::find_if(relations_.begin(), relations_.end(),
                                [r](const auto& p) { return p.get() == r; }));
}

Database::Checkpoint Database::MakeCheckpoint() const {
  Checkpoint c;
  for (const auto& r : relations_) c.sizes.emplace_back(r->name(), r->size());
  return c;
}

void Database::Rollback(const Checkpoint& checkpoint) {
  std::map<std::string, size_t, std::less<>> sizes(checkpoint.sizes.begin(),
                                                   checkpoint.sizes.end());
  for (const std::string& name : RelationNames()) {
    auto it = sizes.find(name);
    if (it == sizes.end()) {
      Drop(name);
    } else {
      Find(name)->Truncate(it->second);
    }
  }
}

std::vector<std::vector<std::string>> Database::FormattedRows(const std::string& name) const {
  std::vector<std::vector<std::string>> out;
  const Relation* rel = Find(name);
  if (rel == nullptr) return out;
  for (uint32_t r = 0; r < rel->size(); ++r) {
    auto row = rel->Row(r);
    std::vector<std::string> cells;
    for (size_t c = 0; c < rel->arity(); ++c) cells.push_back(Format(row[c], rel->types()[c]));
    out.push_back(std::move(cells));
  }
  return out;
}

std::string Database::Format(Word w, ColumnType type) const {
  switch (type) {
    case ColumnType::kSymbol: {
      const uint32_t id = ToSymbol(w);
      if (id >= symbols_.size()) return "#" + std::to_string(id);  // not from this table
      return std::string(symbols_.Text(id));
    }
    case ColumnType::kNumber:
      return std::to_string(ToNumber(w));
    case ColumnType::kUnsigned:
      return std::to_string(ToUnsigned(w));
    case ColumnType::kFloat: {
      char buf[64];
      auto [end, ec] = std::to_chars(buf, buf + sizeof buf, ToFloat(w));
      (void)ec;  // 64 chars always hold the shortest form of a double
      return std::string(buf, end);
    }
  }
  return {};
}

}  // namespace semloc::kb
