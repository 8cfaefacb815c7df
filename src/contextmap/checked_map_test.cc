#include "contextmap/checked_map.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <string>

#include "common/error.h"
#include "common/text.h"
#include "support/process.h"

namespace semloc::contextmap {
namespace {

std::string Source(const std::string& relative) {
  return std::string(SEMLOC_SOURCE_DIR) + "/" + relative;
}

// The paper map with landmark 2's class replaced.
map::Map PaperMapWithClass(const std::string& cls) {
  nlohmann::json doc = nlohmann::json::parse(ReadFile(Source("data/maps/paper_corridor.json")));
  doc["landmarks"][2]["class"] = cls;
  return map::ParseMap(doc.dump(), "edited.json");
}

std::vector<std::string> Problems(const map::Map& map) {
  BuildOptions options;
  options.programs = {"ontology.dl"};
  return OntologyProblems(map, *ContextualMap::Build(map, Source("rules"), options));
}

TEST(CheckedMapTest, TheBundledMapsHaveNoProblems) {
  for (const char* name : {"paper_corridor", "office_t", "mrclam_semantic"}) {
    const map::Map map = LoadCheckedMap(Source(std::string("data/maps/") + name + ".json"));
    EXPECT_TRUE(Problems(map).empty()) << name;
  }
}

TEST(CheckedMapTest, AClassTheOntologyLacksOrThatIsNoLandmarkIsAProblemNamingTheField) {
  const std::vector<std::string> unicorn = Problems(PaperMapWithClass("unicorn"));
  ASSERT_EQ(unicorn.size(), 1u);
  EXPECT_EQ(unicorn[0].rfind("$.landmarks[2].class: class 'unicorn' is not in the ontology", 0), 0u)
      << unicorn[0];
  const std::vector<std::string> wall = Problems(PaperMapWithClass("wall"));
  ASSERT_EQ(wall.size(), 1u);
  EXPECT_EQ(wall[0], "$.landmarks[2].class: class 'wall' is no kind of landmark in the ontology");
  // Thrown, each line names the file, and the count ends the message.
  const map::Map bad = PaperMapWithClass("unicorn");
  try {
    ThrowIfProblems(bad, Problems(bad));
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), Error::Kind::kInput);
    const std::string what = e.what();
    EXPECT_EQ(what.rfind("edited.json: $.landmarks[2].class: class 'unicorn'", 0), 0u) << what;
    EXPECT_NE(what.find("\n1 error(s)"), std::string::npos) << what;
  }
  EXPECT_NO_THROW(ThrowIfProblems(bad, {}));
}

// An empty ontology (or rules that no longer derive known_class) is one
// problem that names the ontology, not one "not in the ontology" per landmark.
TEST(CheckedMapTest, AnOntologyThatKnowsNoClassIsOneProblemNamingIt) {
  const map::Map map = PaperMapWithClass("doorplate_a");
  const std::string ontology = testing::MakeTempDir("semloc-ontology") + "/empty.ttl";
  testing::WriteFile(ontology, "");
  BuildOptions options;
  options.programs = {"ontology.dl"};
  options.ontology_path = ontology;
  const std::vector<std::string> problems =
      OntologyProblems(map, *ContextualMap::Build(map, Source("rules"), options));
  ASSERT_EQ(problems.size(), 1u);
  EXPECT_NE(problems[0].find("no landmark class can be checked: the ontology " + ontology),
            std::string::npos)
      << problems[0];
}

}  // namespace
}  // namespace semloc::contextmap
