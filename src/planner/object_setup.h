// The offline object step of the planner (paper Sec. III): load the mesh, compute its grid of
// medial spheres and the single-hand grasp candidates for a robot's hands.
#pragma once

#include "core/phase_times.h"
#include "core/strings.h"  // FileStem

#include <cstdint>
#include <string>
#include <vector>

#include "geometry/mesh.h"
#include "geometry/mesh_io.h"
#include "geometry/mesh_repair.h"
#include "grasp/palm_candidates.h"
#include "kinematics/robot_profile.h"
#include "medial/candidates.h"
#include "medial/medial_axis.h"

namespace bigrasp {

struct ObjectSetupOptions {
  double scale = 1.0;       ///< mesh units -> metres (applied after the file's own unit)
  /// Windings turned outward and small holes filled at load (geometry/mesh_repair.h), before the
  /// medial axis, the candidates and everything after them see the mesh.
  MeshRepairOptions repair;
  MedialOptions medial;
  CandidateOptions candidates;  ///< max_radius is replaced by the hands' limit (see below)
  /// Palm candidates for parts too big for one hand (grasp/palm_candidates.h); min_width 0 = twice
  /// the hands' max_grasp_radius. mu should be the run's friction coefficient.
  PalmCandidateOptions palm;
  uint64_t seed = 1;        ///< surface sampling seed
  /// Meshes with more triangles are refused (MeshLoadOptions::max_triangles; plan --max-triangles).
  /// Not part of the run's identity: it changes no result, only which meshes load.
  uint64_t max_triangles = MeshLoadOptions{}.max_triangles;
};

struct PreparedObject {
  std::string name;         ///< file stem unless given
  std::string mesh_path;    ///< as given
  double scale = 1.0;
  TriangleMesh mesh;        ///< frame O, metres, repaired
  MeshRepairReport repair;  ///< what the repair did (object info prints it)
  MedialAxis medial;
  std::vector<GraspCandidate> candidates;  ///< medial candidates first, then palm candidates
  CandidateStats candidate_stats;
  PalmCandidateStats palm_stats;
  PhaseTimes times;         ///< wall s of load, repair, medial, candidates, palm (Total(): all of it)
};

/// Loads `mesh_path` (LoadRepairedMesh with options.repair) and computes its candidates. The candidates' radius limit is the smaller of
/// the two hands' max_grasp_radius (both hands draw from the same candidate set).
/// Throws Error naming the file for a bad mesh.
PreparedObject PrepareObject(const std::string& mesh_path, const RobotProfile& profile,
                             const ObjectSetupOptions& options, const std::string& name = "");

}  // namespace bigrasp
