// Belief files: a particle set saved as JSON (schema/belief.schema.json), the
// hand-over between `semloc localize --belief-out` and `semloc plan --belief`
// (and the service's GET /belief):
//
//   {"map": "paper_corridor", "t": 12.3,
//    "particles": [[x, y, theta, weight], ...]}
//
// Weights need not be normalised but must be finite, >= 0 and not all 0;
// poses finite. ReadBeliefFile throws Error(kInput) "file: particles[i]: ..."
// (or file:line:col for JSON syntax) and never returns a partial belief.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "localize/particle_filter.h"

namespace semloc::localize {

struct BeliefFile {
  std::string map;  // the map's name (informative; "" when unknown)
  double t = 0;     // log time of the belief
  std::vector<Particle> particles;
};

nlohmann::json BeliefToJson(const BeliefFile& belief);
// `source` names the text in errors.
BeliefFile BeliefFromJson(const nlohmann::json& json, const std::string& source);
BeliefFile ParseBeliefFile(const std::string& text, const std::string& source);
BeliefFile ReadBeliefFile(const std::string& path);
void WriteBeliefFile(const std::string& path, const BeliefFile& belief);

}  // namespace semloc::localize
