// Facts I/O in Soufflé's file formats: `<Rel>.facts` in (one tuple a line,
// columns separated by a tab or another single-character delimiter) and
// `<Rel>.csv` out in the same shape.
//
// Contract: cells are read by the column's type — symbols verbatim (any
// bytes but the delimiter and newline), numbers as decimal int64, floats as
// decimal or scientific doubles. A malformed line (wrong number of columns,
// a bad number) throws Error(kInput) naming `file:line:col`, and nothing of
// that file is inserted (all or nothing). Empty lines are skipped; a final
// line without newline and CRLF line ends are accepted. Writing prints rows
// in the relation's insertion order; floats as Soufflé writes them (C++
// stream default format with 17 significant digits: 0.1 -> 0.10000000000000001).
#pragma once

#include <cstdio>
#include <optional>
#include <string>

#include "kb/relation.h"
#include "kb/symbol_table.h"
#include "rules/ast.h"

namespace semloc::rules {

// Parses `text` (the contents of `file_name`) into `relation`; returns the
// number of lines read.
size_t ParseFacts(std::string_view text, const std::string& file_name, kb::Relation& relation,
                  kb::SymbolTable& symbols, char delimiter = '\t');
size_t LoadFactsFile(const std::string& path, kb::Relation& relation, kb::SymbolTable& symbols,
                     char delimiter = '\t');

// Appends the relation's rows to `out`, one a line (a nullary relation that
// holds its one row writes "()", as Soufflé).
void FormatFacts(const kb::Relation& relation, const kb::SymbolTable& symbols, std::string& out,
                 char delimiter = '\t');
// Appends one cell.
void FormatCell(kb::Word cell, kb::ColumnType type, const kb::SymbolTable& symbols,
                std::string& out);

// The cell a numeric literal (Expr kNumber or kFloat) gives a column of
// `type`: an integer in a number column (not one from 2^63 up), an unsigned
// column (not a negative one) or a float column; a float in a float column.
// nullopt otherwise (a symbol column, a literal the column cannot hold).
std::optional<kb::Word> NumericLiteralCell(const Expr& literal, kb::ColumnType type);

}  // namespace semloc::rules
