// ContextFacts: one frame's detections as the paper's qualitative facts
// (section II.A, Table I): for each detection d, its distance symbol and
// bearing sector relative to the robot, and for each other detection e of the
// frame the o-o relation of e relative to d:
//
//   near(d3, robot).  left_front(d3, robot).  right_near(d3, d5).
//
// Each symbol of the map's definitions is a binary relation
// `<symbol>(subject: symbol, object: symbol)` in the fact store; the robot is
// the constant "robot". The symbol is the map's threshold symbol (the most
// likely one for the metric value); `probability` carries its soft likelihood
// from eqs 6-8 so that printing can show how sure the abstraction is.
#pragma once

#include <span>
#include <string>
#include <vector>

#include "context/symbol_model.h"
#include "kb/database.h"
#include "log/detection_log.h"

namespace semloc::context {

inline constexpr const char* kRobotConstant = "robot";

struct ContextFact {
  std::string relation;    // symbol name, e.g. "near", "left_front", "right_near"
  std::string subject;     // detection id
  std::string object;      // "robot" or another detection id
  double probability = 0;  // p(symbol | o, z) from eqs 6-8
};

// Facts of one frame, in detection order: per detection its distance fact,
// its bearing fact, then its relations to the later and earlier detections
// in frame order.
std::vector<ContextFact> FrameContext(const SymbolModel& model,
                                      std::span<const log::Detection> detections);

// Declares every symbol relation of `model` (symbol, symbol) in `db` — also
// those no fact uses, so queries on them are empty rather than unknown —
// and inserts the facts.
void AssertContext(const SymbolModel& model, const std::vector<ContextFact>& facts,
                   kb::Database& db);

}  // namespace semloc::context
