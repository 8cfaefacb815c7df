// Output of row-shaped results in the three formats every printing command
// accepts through --format: an aligned text table for people, JSON (an array
// of objects keyed by column) and CSV (RFC 4180 quoting) for programs.
#pragma once

#include <CLI/CLI.hpp>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <ostream>
#include <string>
#include <variant>
#include <vector>

namespace semloc::cli {

enum class OutputFormat { kTable, kJson, kCsv };

// A cell keeps its type so that JSON output writes numbers as numbers.
using Cell = std::variant<std::string, int64_t, uint64_t, double, bool>;

struct Table {
  std::vector<std::string> columns;
  std::vector<std::vector<Cell>> rows;
};

// Adds `--format table|json|csv` (default table) to a subcommand.
void AddFormatOption(CLI::App* command, OutputFormat* format);

void PrintTable(const Table& table, OutputFormat format, std::ostream& out);

// The JSON form PrintTable writes: an array of objects keyed by column
// (numbers stay numbers), for commands that embed rows in a larger document.
nlohmann::json TableJson(const Table& table);

// A cell as display text (floats in shortest round-trip form).
std::string CellText(const Cell& cell);

}  // namespace semloc::cli
