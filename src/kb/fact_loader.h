// Fact loaders: add facts from files to a Database, all or nothing.
//
// Formats:
//  - JSON Lines (.jsonl, .ndjson, .json): one fact per line,
//      {"relation": "near", "args": ["o2", "robot"]}
//    a string is a symbol, an integer a number, any other number a float;
//    blank lines are skipped.
//  - Souffle-style facts (<relation>.facts): one tuple per line, columns
//    separated by tabs, the relation named by the file stem; empty lines are
//    skipped and a trailing "\r" is dropped.
//  - A directory: every *.facts file in it, in name order.
//
// Types: a relation already declared in the Database keeps its declaration
// and each value must fit it (an integer fits a float column). A relation
// seen for the first time is declared from the whole input: per column, all
// integers -> number, all numbers -> float, all strings (JSON) / anything
// else (facts files) -> symbol; a JSON column mixing strings and numbers is
// an error. Errors name file:line (and :column where there is one) and
// throw Error(kInput); the Database is then rolled back to what it held
// before the call, so one bad line loads nothing.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "kb/database.h"

namespace semloc::kb {

struct LoadReport {
  struct Entry {
    std::string relation;
    size_t new_tuples = 0;
    size_t duplicates = 0;  // already present, or repeated in the input
  };
  std::vector<Entry> relations;    // in the order first met
  std::vector<std::string> files;  // files read, in order

  size_t new_tuples() const;
  size_t duplicates() const;
};

// Loads every input (files or directories) into `db`; all or nothing.
LoadReport LoadFactFiles(Database& db, const std::vector<std::string>& inputs);

// Loads JSON Lines `text` whose name for errors is `file`; all or nothing.
LoadReport LoadJsonLines(Database& db, const std::string& file, std::string_view text);

// Loads tab-separated facts `text` of `relation` (errors name `file`); all
// or nothing.
LoadReport LoadTsvFacts(Database& db, const std::string& file, const std::string& relation,
                        std::string_view text);

}  // namespace semloc::kb
