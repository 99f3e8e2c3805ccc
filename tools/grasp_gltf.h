// glTF scenes of planned grasps (render --gltf, db report --html's 3D view; docs/exports.md): the
// object mesh in O, and per grasp a group node "grasp <id>" (extras: grasp_id, epsilon) holding the
// posed robot links and the contacts (5 mm spheres, 3 cm normals), all in the object frame O.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "db/grasp_db.h"
#include "interop/gltf.h"
#include "kinematics/robot_profile.h"

namespace bigrasp::tools {

enum class GltfLinks { kHands, kArms, kRobot };
/// "hands" / "arms" / "robot"; throws Error otherwise.
GltfLinks GltfLinksFromName(const std::string& name);

struct GraspGltfOptions {
  int max_grasps = 0;               ///< the best grasps by epsilon; 0 = all
  GltfLinks links = GltfLinks::kArms;  ///< hands only, arms and hands (default), or every link
};

struct GraspGltf {
  interop::GltfScene scene;
  std::vector<int64_t> grasp_ids;  ///< the grasps in the scene, best epsilon first
  std::vector<double> epsilon;     ///< theirs
};

/// The scene of object `object_name`'s grasps. Each grasp's robot: RobotProfile::
/// ConfigurationFromJoints of its stored joints, placed by BaseInObject (as the PNG pictures).
/// The mesh is loaded as the first grasp's run loaded it. Throws Error as RenderGraspsPng.
GraspGltf BuildGraspGltf(const db::GraspDb& gdb, const std::string& object_name, const RobotProfile& profile,
                         const GraspGltfOptions& options);

}  // namespace bigrasp::tools
