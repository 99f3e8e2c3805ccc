// Shared by the export files (exports.cc, acronym_h5.cc); not part of the interface.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "db/grasp_db.h"
#include "interop/exports.h"

namespace bigrasp::interop::detail {

struct ObjectColumns {
  db::ObjectRecord object;
  db::GraspColumns columns;
  std::string stem;  ///< file name stem, unique among the objects written
};
/// The objects to write (options.object, or every one with grasps), their grasps as columns; makes `dir`.
std::vector<ObjectColumns> ReadObjects(const db::GraspDb& db, const ExportOptions& options, const std::string& dir);
/// Row i of an n x 4 x 4 column.
Pose PoseAt(const std::vector<double>& m, int64_t i);
std::map<std::string, double> JointMap(const db::GraspColumns& c, int64_t i);

}  // namespace bigrasp::interop::detail
