// libFuzzer harness: mesh loading and validation, as `bigrasp object info` / `object poses` do it:
// LoadMesh (assimp: OBJ, STL, PLY, OFF, COLLADA, glTF/GLB) -> RepairObjectMesh (orientation, CGAL hole
// filling) -> AnalyzeMesh -> ComputeStablePoses.
// Input: byte 0 picks the file extension (kExtensions[byte % 7]), the rest is the file's content,
// written to a per-process scratch folder. A bigrasp::Error is a clean rejection; anything else
// (a crash, an ASan/UBSan report, another exception, a hang, a huge allocation) is a finding.
#include <cstddef>
#include <cstdint>
#include <string>

#include "core/error.h"
#include "fuzz/fuzz_util.h"
#include "geometry/mesh_analysis.h"
#include "geometry/mesh_io.h"
#include "geometry/mesh_repair.h"
#include "geometry/stable_poses.h"

namespace {
constexpr const char* kExtensions[] = {".obj", ".stl", ".ply", ".off", ".dae", ".gltf", ".glb"};
constexpr size_t kNumExtensions = sizeof(kExtensions) / sizeof(kExtensions[0]);
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  const std::string path =
      bigrasp::fuzz::ScratchDir("mesh") + "/input" + kExtensions[data[0] % kNumExtensions];
  bigrasp::fuzz::WriteFileOrDie(path, data + 1, size - 1);
  try {
    bigrasp::MeshLoadStats stats;
    bigrasp::TriangleMesh mesh = bigrasp::LoadMesh(path, {}, &stats);
    (void)bigrasp::RepairObjectMesh(&mesh);  // as every object load does
    const bigrasp::MeshReport report = bigrasp::AnalyzeMesh(mesh);
    (void)report;
    // Resting poses about the vertex mean (strictly inside the hull whenever the hull is 3D), with
    // few drop directions: the default 20000 only refine the probabilities and cost 0.2 s per input.
    bigrasp::StablePoseOptions poses;
    poses.num_directions = 256;
    bigrasp::Vec3 mean = bigrasp::Vec3::Zero();
    for (const auto& v : mesh.vertices) mean += v;
    mean /= static_cast<double>(mesh.vertices.size());
    (void)bigrasp::ComputeStablePoses(mesh, mean, poses);
  } catch (const bigrasp::Error& e) {
    bigrasp::fuzz::Rejected(e.what());  // a clean rejection: one line for the user, exit 1
  }
  return 0;
}
