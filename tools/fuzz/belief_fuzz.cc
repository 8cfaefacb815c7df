// Fuzz target: a belief file (`semloc plan --belief`, the service's beliefs).
#include <string>

#include "fuzz_target.h"
#include "localize/belief_file.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(semloc::fuzz::AsText(data, size));
  semloc::fuzz::ExpectOnlyInputErrors(
      [&] { (void)semloc::localize::ParseBeliefFile(text, "fuzz.json"); });
  return 0;
}
