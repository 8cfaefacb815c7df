// A map checked against the ontology: map::LoadMap (the file's syntax,
// fields and geometry; docs/maps.md "Validation"), then the map against the
// ontology of the rules folder, the rule every command that takes a map,
// `semloc map check` and the service (service/server.h) apply:
//
//   - every landmark's class is a class of the ontology (known_class of
//     rules/ontology.dl) and a kind of landmark (is_landmark_class);
//   - no landmark is typed with two classes the ontology declares disjoint
//     (inconsistent).
//
// A class the ontology lacks (`unicorn`) would reach the plausibility rules,
// which reject every detection of it, and the planner, which predicts views
// of it: a map that names one is refused before the work, Error(kInput) with
// one line per problem, "map.json: $.landmarks[3].class: class 'unicorn' is
// not in the ontology (did you mean ...)".
#pragma once

#include <string>
#include <vector>

#include "contextmap/contextual_map.h"
#include "map/map.h"

namespace semloc::contextmap {

// LoadMap(path) checked against the ontology of `rules_dir` (empty: the
// default rules folder) and its ../ontology/semloc.ttl, as above.
map::Map LoadCheckedMap(const std::string& path, const std::string& rules_dir = "");

// The problems above, one message a problem (without the file name), for a
// map and a contextual map built from it whose program includes
// rules/ontology.dl; empty when there are none.
std::vector<std::string> OntologyProblems(const map::Map& map, const ContextualMap& cm);

// Throws Error(kInput) naming `map.source_path` on each line when
// `problems` is not empty.
void ThrowIfProblems(const map::Map& map, const std::vector<std::string>& problems);

}  // namespace semloc::contextmap
