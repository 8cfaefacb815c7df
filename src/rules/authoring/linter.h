// Linter: warnings about rule programs that analyse fine but are likely
// wrong (`semloc rules lint`).
//
//  - a relation declared and never used: no rule or fact derives it, no
//    rule reads it, no .input/.output/.printsize names it;
//  - a rule whose body can never hold: it reads (positively) a relation that
//    nothing fills — no fact or rule derives it and no .input reads it — or
//    one whose every rule can never hold;
//  - singleton variables (the rule analysis' warning, rules/analysis.h);
//  - a rule that duplicates another (the same head and body, up to the
//    names of variables);
//  - an .output relation nothing derives.
//
// Contract: LintPrograms() parses and analyses every file (with its
// includes); a file that does not parse or analyse is Error(kInput) with its
// diagnostics. Warnings are reported only at locations inside the files
// given (not their includes), and uses are counted over all the files given
// together, so that a relation a shared include declares for its includers
// counts as used when one of them reads it. Relations the host program fills
// (semloc's map, ontology and frame facts are inserted without `.input`):
// a program without any `.input` directive is taken to be host-fed, so a
// relation without rules in it counts as filled; `external` names further
// host-filled relations for programs that do use `.input`.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "rules/diagnostics.h"

namespace semloc::rules::authoring {

struct LintResult {
  DiagnosticList diagnostics;                  // warnings only
  std::map<std::string, std::string> sources;  // for DiagnosticList::Render
  size_t warning_count() const { return diagnostics.diagnostics().size(); }
};

LintResult LintPrograms(const std::vector<std::string>& files,
                        const std::vector<std::string>& external = {});

}  // namespace semloc::rules::authoring
