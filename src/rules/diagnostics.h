// DiagnosticList: the errors and warnings one run of the parser and the
// analysis collects, so that a file reports all its problems at once rather
// than stopping at the first (each is a common/diagnostic.h Diagnostic).
// A diagnostic equal to one already added (severity, place and message) is
// dropped: the instances of a component share their body's locations.
#pragma once

#include <map>
#include <set>
#include <string>
#include <vector>

#include "common/diagnostic.h"

namespace semloc::rules {

class DiagnosticList {
 public:
  void AddError(SourceLocation where, std::string message, std::string help = "");
  void AddWarning(SourceLocation where, std::string message, std::string help = "");

  bool HasErrors() const { return errors_ > 0; }
  size_t error_count() const { return errors_; }
  const std::vector<Diagnostic>& diagnostics() const { return diagnostics_; }

  // All diagnostics rendered with their source lines; `sources` maps
  // SourceLocation::file to the file's text.
  std::string Render(const std::map<std::string, std::string>& sources) const;
  // Throws Error(kInput) carrying Render() when there is an error.
  void ThrowIfErrors(const std::map<std::string, std::string>& sources) const;

 private:
  // Whether the diagnostic is new (and then remembers it).
  bool Fresh(Diagnostic::Severity severity, const SourceLocation& where,
             const std::string& message);

  std::vector<Diagnostic> diagnostics_;
  std::set<std::string> seen_;  // of Fresh
  size_t errors_ = 0;
};

}  // namespace semloc::rules
