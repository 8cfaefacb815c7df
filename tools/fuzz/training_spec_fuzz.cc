// Fuzz target: a training sidecar (`semloc vision train`, the JSON beside a
// training image: label, reference distance, optional bbox and mask).
#include <string>

#include "fuzz_target.h"
#include "vision/object_model.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const semloc::fuzz::ScratchDir dir;
  const std::string path = dir.Write("spec.json", semloc::fuzz::AsText(data, size));
  semloc::fuzz::ExpectOnlyInputErrors([&] { (void)semloc::vision::LoadTrainingSpec(path); });
  return 0;
}
