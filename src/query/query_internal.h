// Helpers shared by the query's files (query.cc, whole_body.cc, base_placement.cc); not API.
#pragma once

#include <chrono>
#include <string>

#include "db/grasp_db.h"
#include "kinematics/robot_profile.h"
#include "query/query.h"
#include "reach/reach_map.h"

namespace bigrasp::query::detail {

using Clock = std::chrono::steady_clock;
inline double Since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

/// The object record of `name` (a bound parameter); Error "query '<db>': no object named '<name>'".
db::ObjectRecord FindObjectOrFail(const db::GraspDb& db, const std::string& name);
/// Error "query: base map ..." unless `map` is a base map of `profile`.
void CheckBaseMap(const ReachMap& map, const RobotProfile& profile);
/// Error "query: ..." for options RunQuery and BasePlacement refuse.
void CheckOptions(const QueryOptions& o);

}  // namespace bigrasp::query::detail
