// Fuzz target: an object model file (`--models`, an OpenCV FileStorage YAML
// file, schema/object_model.schema.json). A model that loads has as many
// descriptors as keypoints, which the detector relies on.
#include <string>

#include "fuzz_target.h"
#include "vision/object_model.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const semloc::fuzz::ScratchDir dir;
  const std::string path = dir.Write("model.yml", semloc::fuzz::AsText(data, size));
  semloc::fuzz::ExpectOnlyInputErrors([&] {
    const semloc::vision::ObjectModel model = semloc::vision::ObjectModel::Load(path);
    if (model.descriptors.rows != static_cast<int>(model.keypoints.size()))
      semloc::fuzz::Fail("a loaded model's descriptors do not match its keypoints");
  });
  return 0;
}
