#include "localize/belief_file.h"

#include <algorithm>
#include <cmath>

#include "common/error.h"
#include "common/json_document.h"
#include "common/json_text.h"
#include "common/output_file.h"
#include "common/text.h"
#include "map/map.h"

namespace semloc::localize {
namespace {

[[noreturn]] void Fail(const std::string& source, const std::string& where,
                       const std::string& what) {
  ThrowInput(source + ": " + where + ": " + what);
}

}  // namespace

nlohmann::json BeliefToJson(const BeliefFile& belief) {
  nlohmann::json particles = nlohmann::json::array();
  for (const Particle& p : belief.particles) {
    particles.push_back({p.pose.x, p.pose.y, p.pose.theta, p.weight});
  }
  return {{"map", belief.map}, {"t", belief.t}, {"particles", std::move(particles)}};
}

BeliefFile BeliefFromJson(const nlohmann::json& json, const std::string& source) {
  if (!json.is_object())
    Fail(source, "(top level)", "must be an object, not " + JsonTypeName(json));
  BeliefFile belief;
  for (const auto& [key, value] : json.items()) {
    if (key == "map") {
      if (!value.is_string()) Fail(source, "map", "must be a string, not " + JsonTypeName(value));
      belief.map = value.get<std::string>();
    } else if (key == "t") {
      if (!value.is_number() || !std::isfinite(value.get<double>())) {
        Fail(source, "t", "must be a finite number");
      }
      belief.t = value.get<double>();
    } else if (key == "particles") {
      if (!value.is_array())
        Fail(source, "particles", "must be an array, not " + JsonTypeName(value));
      double total = 0, largest = 0;
      for (size_t i = 0; i < value.size(); ++i) {
        const auto& row = value[i];
        const std::string where = "particles[" + std::to_string(i) + "]";
        if (!row.is_array() || row.size() != 4)
          Fail(source, where, "must be [x, y, theta, weight]");
        double v[4];
        for (int k = 0; k < 4; ++k) {
          if (!row[k].is_number() || !std::isfinite(row[k].get<double>())) {
            Fail(source, where + "[" + std::to_string(k) + "]", "must be a finite number");
          }
          v[k] = row[k].get<double>();
        }
        // A particle is a pose on a map: beyond the coordinates any map may
        // have (map::kMaxCoordinate) it is a broken file, not a belief.
        for (int k = 0; k < 2; ++k) {
          if (std::abs(v[k]) > map::kMaxCoordinate)
            Fail(source, where + "[" + std::to_string(k) + "]",
                 "must be a coordinate within +-1e+07 m");
        }
        if (v[3] < 0) Fail(source, where + "[3]", "weight must be >= 0");
        total += v[3];
        largest = std::max(largest, v[3]);
        belief.particles.push_back({Pose2{v[0], v[1], v[2]}, v[3]});
      }
      if (belief.particles.empty()) Fail(source, "particles", "must hold at least one particle");
      if (!(total > 0)) Fail(source, "particles", "weights must not all be 0");
      // Weights are relative: divided by the largest when it exceeds 1, they
      // are the same belief, and neither their sum (1e308 each overflowed it)
      // nor a weight times a coordinate (the estimate's mean) can overflow.
      if (largest > 1)
        for (Particle& p : belief.particles) p.weight /= largest;
    } else if (key != "$schema") {
      Fail(source, key, "unknown field (expected map, t, particles)");
    }
  }
  if (!json.contains("particles")) Fail(source, "particles", "missing");
  return belief;
}

BeliefFile ParseBeliefFile(const std::string& text, const std::string& source) {
  return BeliefFromJson(
      ParseJsonDocument(
          text, source,
          "a belief file is {\"map\", \"t\", \"particles\": [[x, y, theta, w], ...]}"),
      source);
}

BeliefFile ReadBeliefFile(const std::string& path) { return ParseBeliefFile(ReadFile(path), path); }

void WriteBeliefFile(const std::string& path, const BeliefFile& belief) {
  WriteOutputFile(path, BeliefToJson(belief).dump() + "\n");
}

}  // namespace semloc::localize
