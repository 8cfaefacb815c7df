#include "common/diagnostic.h"

#include <string>

namespace semloc {

std::string SourceLocation::ToString() const {
  std::string out = file;
  if (line > 0) {
    if (!out.empty()) out += ':';
    out += std::to_string(line);
    if (column > 0) out += ':' + std::to_string(column);
  }
  return out;
}

std::string_view LineOf(std::string_view text, int line) {
  if (line < 1) return {};
  size_t start = 0;
  for (int i = 1; i < line; ++i) {
    size_t nl = text.find('\n', start);
    if (nl == std::string_view::npos) return {};
    start = nl + 1;
  }
  size_t end = text.find('\n', start);
  if (end == std::string_view::npos) end = text.size();
  std::string_view out = text.substr(start, end - start);
  if (!out.empty() && out.back() == '\r') out.remove_suffix(1);
  return out;
}

std::string Diagnostic::Render(std::string_view source) const {
  static constexpr const char* kNames[] = {"error", "warning", "note"};
  std::string out;
  std::string where = location.ToString();
  if (!where.empty()) out += where + ": ";
  out += kNames[static_cast<int>(severity)];
  out += ": " + message + "\n";
  std::string_view text = LineOf(source, location.line);
  if (location.line > 0 && !source.empty()) {
    std::string number = std::to_string(location.line);
    std::string gutter(number.size(), ' ');
    out += " " + number + " | " + std::string(text) + "\n";
    if (location.column > 0) {
      std::string pad;
      // Keep tabs so that the caret lines up under the same character.
      for (int i = 0; i + 1 < location.column && i < static_cast<int>(text.size()); ++i)
        pad += text[i] == '\t' ? '\t' : ' ';
      out += " " + gutter + " | " + pad + "^\n";
    }
  }
  if (!help.empty()) out += "help: " + help + "\n";
  return out;
}

}  // namespace semloc
