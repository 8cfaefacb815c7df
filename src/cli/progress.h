// ProgressLine: the progress of a long command (`semloc localize`, `semloc
// sim`) as one line on standard error, "<label> [####      ] 40% (80/200
// <unit>)", redrawn when the percentage changes and erased when the
// ProgressLine is destroyed. Drawn only when standard error is a terminal,
// so that scripts and CI logs get no control characters. Not thread-safe:
// callers serialise calls (sim/closed_loop.h's progress callback is).
#pragma once

#include <cstddef>
#include <ostream>
#include <string>

namespace semloc::cli {

class ProgressLine {
 public:
  // On standard error when it is a terminal, else silent.
  ProgressLine(std::string label, std::string unit);
  // On `out` when `enabled` (tests).
  ProgressLine(std::string label, std::string unit, std::ostream& out, bool enabled);
  ~ProgressLine();
  ProgressLine(const ProgressLine&) = delete;
  ProgressLine& operator=(const ProgressLine&) = delete;

  void operator()(size_t done, size_t total);

 private:
  std::string label_, unit_;
  std::ostream& out_;
  bool enabled_;
  bool drawn_ = false;
  int last_percent_ = -1;
};

}  // namespace semloc::cli
