#include "rules/diagnostics.h"

#include "common/error.h"

namespace semloc::rules {

bool DiagnosticList::Fresh(Diagnostic::Severity severity, const SourceLocation& where,
                           const std::string& message) {
  return seen_
      .insert(std::to_string(static_cast<int>(severity)) + "\n" + where.ToString() + "\n" + message)
      .second;
}

void DiagnosticList::AddError(SourceLocation where, std::string message, std::string help) {
  if (!Fresh(Diagnostic::Severity::kError, where, message)) return;
  diagnostics_.push_back(
      {Diagnostic::Severity::kError, std::move(where), std::move(message), std::move(help)});
  ++errors_;
}

void DiagnosticList::AddWarning(SourceLocation where, std::string message, std::string help) {
  if (!Fresh(Diagnostic::Severity::kWarning, where, message)) return;
  diagnostics_.push_back(
      {Diagnostic::Severity::kWarning, std::move(where), std::move(message), std::move(help)});
}

std::string DiagnosticList::Render(const std::map<std::string, std::string>& sources) const {
  std::string out;
  for (const Diagnostic& d : diagnostics_) {
    auto it = sources.find(d.location.file);
    out += d.Render(it == sources.end() ? std::string_view() : std::string_view(it->second));
  }
  return out;
}

void DiagnosticList::ThrowIfErrors(const std::map<std::string, std::string>& sources) const {
  if (HasErrors()) ThrowInput(Render(sources));
}

}  // namespace semloc::rules
