// Fuzz target: an RDF Turtle file (`semloc kb load`, the ontology of every
// command) read by serd into the fact store; a refused file inserts nothing
// (ontology/turtle_loader.h).
#include "fuzz_target.h"
#include "kb/database.h"
#include "ontology/turtle_loader.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(semloc::fuzz::AsText(data, size));
  semloc::kb::Database db;
  bool loaded = false;
  semloc::fuzz::ExpectOnlyInputErrors([&] {
    semloc::ontology::ParseTurtle(text, "fuzz.ttl", db);
    loaded = true;
  });
  if (loaded) return 0;
  for (const std::string& name : db.RelationNames()) {
    if (db.Find(name)->size() != 0) semloc::fuzz::Fail("a refused Turtle file left facts behind");
  }
  return 0;
}
