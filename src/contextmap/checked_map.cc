#include "contextmap/checked_map.h"

#include <set>

#include "common/error.h"
#include "common/text.h"

namespace semloc::contextmap {
namespace {

std::set<std::string> FirstColumn(const ContextualMap& cm, const std::string& rel) {
  std::set<std::string> out;
  for (const auto& row : cm.Rows(rel))
    if (!row.empty()) out.insert(row[0]);
  return out;
}

}  // namespace

std::vector<std::string> OntologyProblems(const map::Map& map, const ContextualMap& cm) {
  const std::set<std::string> known = FirstColumn(cm, "known_class");
  const std::set<std::string> landmark_classes = FirstColumn(cm, "is_landmark_class");
  const std::vector<std::string> known_list(known.begin(), known.end());
  std::vector<std::string> problems;
  // Nothing known at all is the ontology's or the rules' fault, not each
  // landmark's: one problem that names them.
  if (known.empty() && !map.landmarks.empty()) {
    problems.push_back("no landmark class can be checked: the ontology " + cm.ontology_path() +
                       " with the rules of " + cm.rules_dir() +
                       " defines no class at all (known_class of ontology.dl is empty)");
    return problems;
  }
  for (size_t i = 0; i < map.landmarks.size(); ++i) {
    const map::Landmark& l = map.landmarks[i];
    // Landmarks keep the file's order, so i is the index in the file.
    const std::string where = "$.landmarks[" + std::to_string(i) + "].class: class '" + l.cls + "'";
    if (!known.count(l.cls))
      problems.push_back(where + " is not in the ontology" + DidYouMean(l.cls, known_list));
    else if (!landmark_classes.count(l.cls))
      problems.push_back(where + " is no kind of landmark in the ontology");
  }
  for (const auto& row : cm.Rows("inconsistent")) {
    std::string where;
    if (std::optional<int> i = map.FindLandmark(row[0]))
      where = "$.landmarks[" + std::to_string(*i) + "]: ";
    problems.push_back(where + row[0] + " is both " + row[1] + " and " + row[2] +
                       ", which the ontology declares disjoint");
  }
  return problems;
}

void ThrowIfProblems(const map::Map& map, const std::vector<std::string>& problems) {
  if (problems.empty()) return;
  std::string message;
  for (const std::string& p : problems) message += map.source_path + ": " + p + "\n";
  ThrowInput(message + std::to_string(problems.size()) + " error(s)");
}

map::Map LoadCheckedMap(const std::string& path, const std::string& rules_dir) {
  map::Map map = map::LoadMap(path);
  // Only the ontology's rules: the node contexts (context.dl) are not needed
  // to check the classes.
  BuildOptions options;
  options.programs = {"ontology.dl"};
  auto cm = ContextualMap::Build(map, rules_dir.empty() ? DefaultRulesDir() : rules_dir, options);
  ThrowIfProblems(map, OntologyProblems(map, *cm));
  return map;
}

}  // namespace semloc::contextmap
