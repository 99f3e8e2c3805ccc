#include "planner/object_setup.h"

#include <algorithm>

#include "core/strings.h"
#include "geometry/mesh_io.h"
#include "raycast/ray_scene.h"

namespace bigrasp {

PreparedObject PrepareObject(const std::string& mesh_path, const RobotProfile& profile,
                             const ObjectSetupOptions& options, const std::string& name) {
  PreparedObject po;
  PhaseClock clock(&po.times);
  po.name = name.empty() ? FileStem(mesh_path) : name;
  po.mesh_path = mesh_path;
  po.scale = options.scale;
  MeshLoadOptions lo;
  lo.scale = options.scale;
  lo.max_triangles = options.max_triangles;
  po.mesh = LoadMesh(mesh_path, lo);
  clock.Lap("load");
  po.repair = RepairObjectMesh(&po.mesh, options.repair);
  clock.Lap("repair");
  po.medial = ComputeMedialAxis(po.mesh, options.medial, options.seed);
  clock.Lap("medial");
  // Medial candidates are closed on by the hands with fingers (a palm-only hand only presses).
  const bool palm_only[2] = {profile.hand(Side::kLeft).palm_only(), profile.hand(Side::kRight).palm_only()};
  CandidateOptions co = options.candidates;
  co.max_radius = std::min(profile.hand(Side::kLeft).max_grasp_radius,
                           profile.hand(Side::kRight).max_grasp_radius);
  if (palm_only[0] != palm_only[1]) co.max_radius = profile.hand(palm_only[0] ? Side::kRight : Side::kLeft).max_grasp_radius;
  if (!(palm_only[0] && palm_only[1])) {
    po.candidates = ComputeCandidates(po.medial, co, &po.candidate_stats);
    // A thin shell's open rims (holes the repair left open): the medial axis has no sphere there.
    const auto rims = ComputeShellRimCandidates(po.mesh, po.repair.open_loops, co, &po.candidate_stats);
    po.candidates.insert(po.candidates.end(), rims.begin(), rims.end());
    clock.Lap("candidates");
  }
  if (options.palm.enabled) {
    PalmCandidateOptions pc = options.palm;
    if (!(pc.min_width > 0)) pc.min_width = 2.0 * co.max_radius;
    pc.line_contacts = pc.line_contacts || palm_only[0] || palm_only[1];
    const RayScene scene(po.mesh);
    const auto palms = ComputePalmCandidates(po.mesh, scene, pc, &po.palm_stats);
    po.candidates.insert(po.candidates.end(), palms.begin(), palms.end());
    clock.Lap("palm");
  }
  return po;
}

}  // namespace bigrasp
