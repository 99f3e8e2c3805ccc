// libFuzzer harness: the reachability map reader and what a loaded map serves, as `bigrasp reach
// info`, `reach slice` and the planner's reachability filter use it: ReachMap::Load -> Count,
// CountNear, Value, IsReachable, CountFreeXY at a few poses -> CellsPerPlane and Slice of the
// fullest plane on each axis.
// Input: a map file WITHOUT its 64-hex SHA-256 trailer; the harness appends the right checksum so
// that mutations reach the header and payload parsers (a wrong checksum is tested in
// tests/reach/reach_map_io_test.cc). A bigrasp::Error is a clean rejection; anything else is a finding.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <string>

#include "core/error.h"
#include "core/hash.h"
#include "fuzz/fuzz_util.h"
#include "reach/reach_map.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::string file(reinterpret_cast<const char*>(data), size);
  file += bigrasp::Sha256Hex(file);
  const std::string path = bigrasp::fuzz::ScratchDir("reach_map") + "/input.bgrmap";
  bigrasp::fuzz::WriteFileOrDie(path, file);
  try {
    const bigrasp::ReachMap map = bigrasp::ReachMap::Load(path);
    (void)map.memory_bytes();
    const bigrasp::ReachGrid& g = map.grid();
    bigrasp::Pose X_AB = bigrasp::Pose::Identity();
    for (const bigrasp::Vec3& p : {bigrasp::Vec3::Zero().eval(), (0.5 * (g.lower + g.upper)).eval(), g.lower,
                                   (g.upper - bigrasp::Vec3::Constant(1e-9)).eval()}) {
      X_AB.translation() = p;
      (void)map.Count(X_AB);
      (void)map.CountNear(X_AB);
      (void)map.Value(X_AB);
      (void)map.IsReachable(X_AB);
      (void)map.CountFreeXY(X_AB);
    }
    for (int axis = 0; axis < 3; ++axis) {
      const std::vector<uint64_t> planes = map.CellsPerPlane(axis);
      const auto best = std::max_element(planes.begin(), planes.end()) - planes.begin();
      (void)map.Slice(axis, g.lower[axis] + (best + 0.5) * g.cell_size, axis == 1);
    }
  } catch (const bigrasp::Error& e) {
    bigrasp::fuzz::Rejected(e.what());  // a clean rejection: one line for the user, exit 1
  }
  return 0;
}
