// Fuzz target: a map file (every command's --map), through map::ParseMap's
// validation and, for a map it accepts, the geometry queries the localizer
// and the planner make (which run on the index ParseMap builds).
#include <random>
#include <string>

#include "fuzz_target.h"
#include "map/map.h"

namespace {

void Query(const semloc::map::Map& map) {
  std::mt19937_64 rng(1);
  for (int i = 0; i < 8; ++i) {
    const semloc::Vec2 p = map.SampleFreeSpace(rng);
    const semloc::Vec2 heading{1.0, 0.0};
    (void)map.FreeReach(p, &heading);
    (void)map.CorridorAxis(p, 0.3, 0.7);
    (void)map.DistanceToNearestWall(p);
    (void)map.LandmarksNear(p, 5.0);
    if (!map.nodes.empty()) (void)map.NearestNode(p);
    for (double theta : {0.0, 2.0, -2.5}) (void)map.VisibleLandmarks({p.x, p.y, theta});
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(semloc::fuzz::AsText(data, size));
  semloc::fuzz::ExpectOnlyInputErrors([&] { Query(semloc::map::ParseMap(text, "fuzz.json")); });
  return 0;
}
