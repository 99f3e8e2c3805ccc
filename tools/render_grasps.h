// Pictures of planned grasps (paper Fig. 5-8), drawn from a grasp database.
#pragma once

#include <string>
#include <vector>

#include "db/grasp_db.h"
#include "geometry/mesh.h"
#include "kinematics/robot_profile.h"

namespace bigrasp::tools {

/// An object of a database with its grasps (one snapshot) and its mesh loaded as the first grasp's
/// run loaded it (its scale and mesh repair): what the pictures and the glTF scenes draw. Throws Error
/// "render: database '<db>' has no object named '<name>'" or "... has no grasps in ...".
struct ObjectWithGrasps {
  db::ObjectRecord object;
  std::vector<db::GraspRecord> grasps;  ///< in (run, attempt) order
  TriangleMesh mesh_O;
};
ObjectWithGrasps LoadObjectWithGrasps(const db::GraspDb& gdb, const std::string& object_name);

/// Writes a PNG of object `object_name` with (left panel) up to `num_posed` grasps with both arms
/// and hands posed (frame O; the best grasps by epsilon, each in its own colour, contact points as
/// dots and normals as short lines) and (right panel) the manipulability clusters of all grasps as
/// ellipsoids at their Center of Arms positions (semi-axes = translational extents, as in the
/// paper's Fig. 6-7). The mesh is loaded from the path stored in the database (with its scale).
/// Each posed grasp's configuration: RobotProfile::ConfigurationFromJoints of its stored joints
/// (open-hands reference, named joints set). Throws Error if the object is unknown or has no
/// grasps, or a posed grasp stores a joint the robot does not have ("render: database '<db>',
/// grasp <id>: stored joint '<name>' is not a moving joint of robot '<robot>'").
void RenderGraspsPng(const db::GraspDb& gdb, const std::string& object_name,
                     const RobotProfile& profile, const std::string& png_path, int num_posed);

}  // namespace bigrasp::tools
