// Fuzz target: a rule test file (`semloc rules test`, rules/tests/*.test).
#include <string>

#include "fuzz_target.h"
#include "rules/authoring/test_file.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(semloc::fuzz::AsText(data, size));
  semloc::fuzz::ExpectOnlyInputErrors(
      [&] { (void)semloc::rules::authoring::ParseTestText(text, "fuzz.test"); });
  return 0;
}
