// Fuzz target: a MRCLAM dataset (`semloc import mrclam`). The input's first
// byte picks which of the five files of robot 1 it replaces in a copy of the
// tiny dataset (data/logs/mrclam_tiny), the rest is that file's text; the
// importer then reads the whole dataset against the dataset's map.
#include <array>
#include <filesystem>
#include <string>

#include "fuzz_target.h"
#include "log/mrclam_importer.h"
#include "map/map.h"

namespace {

constexpr std::array<const char*, 5> kFiles = {"Barcodes.dat", "Landmark_Groundtruth.dat",
                                               "Robot1_Groundtruth.dat", "Robot1_Measurement.dat",
                                               "Robot1_Odometry.dat"};

class TinyDataset {
 public:
  TinyDataset() : map_(semloc::map::LoadMap(Source() + "/map.json")) {
    for (const char* file : kFiles) {
      std::filesystem::copy_file(Source() + "/" + file, scratch_.path() + "/" + file,
                                 std::filesystem::copy_options::overwrite_existing);
    }
  }
  const semloc::fuzz::ScratchDir& dir() const { return scratch_; }
  const semloc::map::Map& map() const { return map_; }
  // Puts the original of file `i` back.
  void Restore(size_t i) const {
    std::filesystem::copy_file(Source() + "/" + kFiles[i], scratch_.path() + "/" + kFiles[i],
                               std::filesystem::copy_options::overwrite_existing);
  }

 private:
  static std::string Source() { return std::string(SEMLOC_SOURCE_DIR) + "/data/logs/mrclam_tiny"; }
  semloc::fuzz::ScratchDir scratch_;
  semloc::map::Map map_;
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const TinyDataset dataset;
  if (size == 0) return 0;
  const size_t file = data[0] % kFiles.size();
  dataset.dir().Write(kFiles[file], semloc::fuzz::AsText(data + 1, size - 1));
  semloc::fuzz::ExpectOnlyInputErrors([&] {
    semloc::log::MrclamOptions options;
    options.dataset_dir = dataset.dir().path();
    semloc::log::MrclamSummary summary;
    (void)semloc::log::ImportMrclam(options, dataset.map(), &summary);
  });
  dataset.Restore(file);
  return 0;
}
