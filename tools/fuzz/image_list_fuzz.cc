// Fuzz target: an image list (`--images LIST.jsonl`, vision/image_sequence.h)
// in a folder that holds the bundled sequence's image names (empty files:
// the list is read and checked before any image is decoded).
#include <string>

#include "fuzz_target.h"
#include "vision/image_sequence.h"

namespace {

const semloc::fuzz::ScratchDir& Folder() {
  static const semloc::fuzz::ScratchDir dir;
  static const bool images = [] {
    for (int i = 0; i < 5; ++i) dir.Write("frame_" + std::to_string(i) + ".jpg", "");
    return true;
  }();
  (void)images;
  return dir;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = Folder().Write("images.jsonl", semloc::fuzz::AsText(data, size));
  semloc::fuzz::ExpectOnlyInputErrors([&] { (void)semloc::vision::ReadImageList(path, 0.2); });
  return 0;
}
