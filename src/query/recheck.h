// The independent re-check of stored grasps: what a database row claims, verified from the row
// alone (its joints, frames, contacts and epsilon) with code paths other than the planner's.
// Used by `bigrasp db recheck DB --robot PROFILE` (tools/cmd_db_recheck.cc) and by the tests that
// re-check stored grasps: tests/query/recheck_test.cc, real_robots_test.cc (robots set up and
// planned through the CLI) and palm_grasps_test.cc (palm candidates, planned through the pipeline).
//
// Frames: O object, B robot base, L / R grasp frames, C Center of Arms (docs/notation.md).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "db/records.h"
#include "geometry/mesh.h"
#include "geometry/mesh_repair.h"
#include "kinematics/robot_profile.h"

namespace bigrasp {

struct RecheckOptions {
  /// FK of the stored joints vs the stored X_OR (relative to X_OL) and X_OC: the planner's IK
  /// tolerance times 1.5 (m, rad).
  double tol_position = 1.5e-4;
  double tol_rotation = 1.5e-3;
  /// A stored contact lies on the object surface and on the surface of its link posed by FK of the
  /// stored joints (m). The contact is the centre of a 0.3 mm deep patch and the finger stops
  /// 0.1 mm short of the surface (docs/hand_closing.md).
  double contact_on_object = 1e-3;
  double contact_on_link = 1e-3;
  /// Friction model of the recomputed epsilon (the run's), and the allowed difference.
  double mu = 0.5;
  int cone_edges = 8;
  double epsilon_tol = 1e-6;
  /// Also check collisions: the robot with open hands at the stored arm joints against the object
  /// and itself (Algorithm 1, line 9), and with the stored closed hands the body (all links but the
  /// hands) against the object and the whole robot against itself.
  bool collisions = true;
  /// How the run repaired the object mesh at load (runs.params "mesh_repair"): the re-check loads
  /// the mesh the same way (LoadRepairedMesh). Runs planned before the repair existed have no key:
  /// no repair (orient false, no hole filling).
  MeshRepairOptions mesh_repair;

  /// The tolerances and friction model a run used (runs.params JSON, pipeline/run_spec.cc:
  /// "wrench": {"mu", "cone_edges"} (older runs: top-level "mu", "cone_edges"), "ik":
  /// {"tol_position", "tol_rotation"}); missing keys keep the defaults.
  /// Throws Error if params_json is not a JSON object.
  static RecheckOptions FromRunParams(const std::string& params_json);
};

/// The mesh repair a run's params name (see RecheckOptions::mesh_repair). Throws Error if
/// params_json is not a JSON object.
MeshRepairOptions MeshRepairFromRunParams(const std::string& params_json);

/// Checks stored grasps of one object for one robot. Built once (collision models of the robot,
/// the object and every link); Check is const and thread-safe.
class GraspRecheck {
 public:
  /// object_O: the object mesh in O (scaled as object.scale says). Throws Error if a collision mesh
  /// cannot be loaded.
  GraspRecheck(const RobotProfile& profile, const TriangleMesh& object_O, const db::ObjectRecord& object,
               const RecheckOptions& options);
  ~GraspRecheck();
  GraspRecheck(GraspRecheck&&) noexcept;

  /// Problems of one stored grasp, one line each (empty = it passes):
  ///  - every stored joint names a moving joint of the robot; actuated joints within their limits;
  ///    stored mimic joints within theirs unless the URDF's mimic formula already leaves them at the
  ///    open hand; the hands' finger joints are all stored;
  ///  - tree FK (RobotModel::ForwardKinematics with the stored mimic values as overrides) puts the
  ///    right grasp frame where X_OL^-1 X_OR says and the Center of Arms where X_OC says;
  ///  - every contact: unit normal, on the object surface, on the surface of its (stored) link posed
  ///    by that FK, and both hands have contacts;
  ///  - epsilon recomputed from the stored contacts with the full qhull hull (not the planner's
  ///    expanding polytope) about the stored centre of mass and torque scale: force closure and the
  ///    stored epsilon within epsilon_tol;
  ///  - collisions (options.collisions), see RecheckOptions.
  std::vector<std::string> Check(const db::GraspRecord& grasp) const;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace bigrasp
