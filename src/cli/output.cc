#include "cli/output.h"

#include <algorithm>
#include <charconv>
#include <map>
#include <nlohmann/json.hpp>

namespace semloc::cli {

void AddFormatOption(CLI::App* command, OutputFormat* format) {
  static const std::map<std::string, OutputFormat> kNames = {
      {"table", OutputFormat::kTable}, {"json", OutputFormat::kJson}, {"csv", OutputFormat::kCsv}};
  command->add_option("--format", *format, "Output format: table, json or csv")
      ->transform(CLI::CheckedTransformer(kNames, CLI::ignore_case))
      ->default_str("table");
}

std::string CellText(const Cell& cell) {
  struct Visitor {
    std::string operator()(const std::string& s) const { return s; }
    std::string operator()(int64_t v) const { return std::to_string(v); }
    std::string operator()(uint64_t v) const { return std::to_string(v); }
    std::string operator()(bool v) const { return v ? "true" : "false"; }
    std::string operator()(double v) const {
      char buffer[64];
      auto result = std::to_chars(buffer, buffer + sizeof buffer, v);
      return std::string(buffer, result.ptr);
    }
  };
  return std::visit(Visitor{}, cell);
}

namespace {

nlohmann::json CellJson(const Cell& cell) {
  return std::visit([](const auto& v) { return nlohmann::json(v); }, cell);
}

std::string CsvField(const std::string& text) {
  if (text.find_first_of(",\"\n\r") == std::string::npos) return text;
  std::string out = "\"";
  for (char c : text) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + "\"";
}

// Display width of UTF-8 text: counts code points, not bytes.
size_t DisplayWidth(const std::string& text) {
  return static_cast<size_t>(
      std::count_if(text.begin(), text.end(), [](char c) { return (c & 0xC0) != 0x80; }));
}

}  // namespace

nlohmann::json TableJson(const Table& table) {
  nlohmann::json rows = nlohmann::json::array();
  for (const auto& row : table.rows) {
    nlohmann::json object = nlohmann::json::object();
    for (size_t i = 0; i < table.columns.size() && i < row.size(); ++i)
      object[table.columns[i]] = CellJson(row[i]);
    rows.push_back(std::move(object));
  }
  return rows;
}

void PrintTable(const Table& table, OutputFormat format, std::ostream& out) {
  switch (format) {
    case OutputFormat::kJson:
      // Symbols from .facts files given to `rules`/`query` may hold any bytes
      // (Soufflé takes them as they are): not UTF-8, they print as U+FFFD
      // rather than failing the output.
      out << TableJson(table).dump(2, ' ', false, nlohmann::json::error_handler_t::replace) << "\n";
      return;
    case OutputFormat::kCsv: {
      for (size_t i = 0; i < table.columns.size(); ++i)
        out << (i ? "," : "") << CsvField(table.columns[i]);
      out << "\n";
      for (const auto& row : table.rows) {
        for (size_t i = 0; i < row.size(); ++i) out << (i ? "," : "") << CsvField(CellText(row[i]));
        out << "\n";
      }
      return;
    }
    case OutputFormat::kTable: {
      std::vector<size_t> widths;
      for (const auto& c : table.columns) widths.push_back(DisplayWidth(c));
      std::vector<std::vector<std::string>> texts;
      for (const auto& row : table.rows) {
        auto& line = texts.emplace_back();
        for (size_t i = 0; i < row.size(); ++i) {
          line.push_back(CellText(row[i]));
          if (i < widths.size()) widths[i] = std::max(widths[i], DisplayWidth(line.back()));
        }
      }
      auto print_line = [&](const std::vector<std::string>& cells) {
        for (size_t i = 0; i < cells.size(); ++i) {
          out << (i ? "  " : "") << cells[i];
          if (i + 1 < cells.size() && i < widths.size())
            out << std::string(widths[i] - DisplayWidth(cells[i]), ' ');
        }
        out << "\n";
      };
      print_line(table.columns);
      for (const auto& line : texts) print_line(line);
      out << "(" << table.rows.size() << (table.rows.size() == 1 ? " row" : " rows") << ")\n";
      return;
    }
  }
}

}  // namespace semloc::cli
