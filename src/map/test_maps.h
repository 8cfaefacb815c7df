// Helpers shared by the map stage's tests: the path of a shipped map and a
// small valid map document to mutate.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

namespace semloc::map::testing {

inline std::string ShippedMap(const std::string& name) {
  return std::string(SEMLOC_SOURCE_DIR) + "/data/maps/" + name;
}

// A 10 m x 6 m room with one wall stub, two nodes joined by an edge and two
// landmarks; valid as it stands.
inline nlohmann::json SmallMapJson() {
  return nlohmann::json::parse(R"({
    "name": "small",
    "bounds": {"min": [0, 0], "max": [10, 6]},
    "landmarks": [
      {"id": "d1", "class": "doorplate_a", "x": 5, "y": 6, "z": 1.5, "facing": -1.5708,
       "width": 0.3, "height": 0.15},
      {"id": "t1", "class": "barcode_tube", "x": 8, "y": 3, "z": 0.3, "width": 0.1,
       "height": 0.3}
    ],
    "walls": [[[0, 0], [10, 0]], [[4, 3], [4, 6]]],
    "nodes": [{"id": "n1", "x": 1, "y": 1}, {"id": "n2", "x": 9, "y": 1}],
    "edges": [{"from": "n1", "to": "n2", "width": 1.5}]
  })");
}

}  // namespace semloc::map::testing
