#include "cli/progress.h"

#include <unistd.h>

#include <cstdio>
#include <iostream>
#include <utility>

namespace semloc::cli {

ProgressLine::ProgressLine(std::string label, std::string unit)
    : ProgressLine(std::move(label), std::move(unit), std::cerr, isatty(fileno(stderr)) != 0) {}

ProgressLine::ProgressLine(std::string label, std::string unit, std::ostream& out, bool enabled)
    : label_(std::move(label)), unit_(std::move(unit)), out_(out), enabled_(enabled) {}

ProgressLine::~ProgressLine() {
  // Carriage return and "erase to the end of the line".
  if (enabled_ && drawn_) out_ << "\r\033[K" << std::flush;
}

void ProgressLine::operator()(size_t done, size_t total) {
  if (!enabled_ || total == 0) return;
  if (done > total) done = total;
  const int percent = static_cast<int>(100 * done / total);
  if (percent == last_percent_ && done != total) return;
  last_percent_ = percent;
  drawn_ = true;
  constexpr int kWidth = 40;
  const int filled = percent * kWidth / 100;
  out_ << "\r" << label_ << " [" << std::string(filled, '#') << std::string(kWidth - filled, ' ')
       << "] " << percent << "% (" << done << "/" << total << " " << unit_ << ")" << std::flush;
}

}  // namespace semloc::cli
