// Query: evaluates any rule body (query syntax: `near(X, robot),
// class(X, doorplate_a)`) against the relations of a database, optionally
// together with rules, and returns one row per distinct binding.
//
// Contract: the query's variables become the columns, in order of first
// appearance (`_` is not a column). The query is analysed like a rule body
// (unknown relations with did-you-mean, arity and type mismatches,
// ungrounded variables), so a bad query throws Error(kInput) whose message
// renders each diagnostic with the query text and a caret under the
// offending column. A query without variables returns one empty row when it
// holds and no row when it does not.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "kb/database.h"
#include "rules/ast.h"
#include "rules/engine.h"

namespace semloc::rules {

struct QueryResult {
  std::vector<std::string> columns;
  std::vector<kb::ColumnType> types;
  std::vector<std::vector<kb::Word>> rows;
  // The text of the result's symbols that only the query made (constants,
  // cat(...)) when the query ran on a KnowledgeBase, which forgets them
  // afterwards so that a long-running reader does not grow with them.
  std::map<uint32_t, std::string> query_symbols;

  // The text of symbol cell `w`: query_symbols, else `symbols` (the
  // database the query ran on, or KnowledgeBase::facts()).
  std::string_view SymbolText(const kb::SymbolTable& symbols, kb::Word w) const {
    auto it = query_symbols.find(kb::ToSymbol(w));
    return it != query_symbols.end() ? std::string_view(it->second) : symbols.Text(kb::ToSymbol(w));
  }
};

// `rules` may be null (facts only) or a parsed program whose relations are
// evaluated first; every relation already in `db` is visible to the query.
QueryResult RunQuery(kb::Database& db, std::string_view query, const Program* rules = nullptr,
                     EngineOptions options = {}, const FunctorRegistry* functors = nullptr);

// Adds a .decl to `program` for every relation of `db` it does not declare,
// so that rules and queries can read the database's relations.
void DeclareDatabaseRelations(const kb::Database& db, Program& program);

// Name of the relation the query's bindings are collected in.
inline constexpr std::string_view kQueryRelation = "__query";

}  // namespace semloc::rules
