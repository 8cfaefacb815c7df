#include "common/diagnostic.h"

#include <algorithm>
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

namespace {
// Characters of a source line a diagnostic shows at most (see Render).
constexpr int kMaxExcerpt = 160;
}  // namespace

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
    // A very long line (a generated program, a one-line JSON document) is
    // shown as a window around the column, cut with "...", so that the
    // message stays readable; short lines are shown whole.
    int column = location.column;
    std::string prefix, suffix;
    if (static_cast<int>(text.size()) > kMaxExcerpt) {
      const int start =
          std::clamp(column - kMaxExcerpt / 2, 0, static_cast<int>(text.size()) - kMaxExcerpt);
      if (start > 0) prefix = "...";
      if (start + kMaxExcerpt < static_cast<int>(text.size())) suffix = "...";
      text = text.substr(start, kMaxExcerpt);
      if (column > 0) column = column - start + static_cast<int>(prefix.size());
    }
    // Control characters (a NUL, a carriage return, an escape sequence in a
    // query sent to the service) are shown as \xNN, so that they neither cut
    // the excerpt nor act on the reader's terminal; the caret line is padded
    // by what each character shows as. Tabs are kept so the caret lines up.
    const int before = column - 1 - static_cast<int>(prefix.size());  // of text, left of it
    std::string shown, pad(prefix.size(), ' ');
    for (int i = 0; i < static_cast<int>(text.size()); ++i) {
      const unsigned char c = static_cast<unsigned char>(text[i]);
      std::string piece(1, static_cast<char>(c));
      if ((c < 0x20 && c != '\t') || c == 0x7f) {
        static constexpr char kHex[] = "0123456789ABCDEF";
        piece = {'\\', 'x', kHex[c >> 4], kHex[c & 15]};
      }
      shown += piece;
      if (i < before) pad += c == '\t' ? std::string("\t") : std::string(piece.size(), ' ');
    }
    out += " " + number + " | " + prefix + shown + suffix + "\n";
    if (column > 0) out += " " + gutter + " | " + pad + "^\n";
  }
  if (!help.empty()) out += "help: " + help + "\n";
  return out;
}

}  // namespace semloc
