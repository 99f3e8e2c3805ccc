// `bigrasp robot init`: a robot profile draft (schemas/robot_profile.schema.json) guessed from a
// URDF and optionally an SRDF, with the disabled collision pairs. The rules are in
// docs/robot_setup.md; every guess is explained in the report.
#pragma once

#include <string>
#include <vector>

#include "robot_setup/collision_setup.h"

namespace bigrasp {

struct RobotInitOptions {
  std::string urdf_path;
  std::string srdf_path;     ///< Optional input SRDF: its groups and disable_collisions are used.
  std::string profile_path;  ///< Output profile (JSON); its directory must exist.
  std::string srdf_out;      ///< Optional: write the disabled pairs to this SRDF instead of the profile.
  std::vector<std::string> package_paths;  ///< For package:// mesh URIs (absolute or relative to cwd).
  /// Optional two links, one on each arm (any link of the chain or its hand), to choose among more
  /// than two arm candidates.
  std::vector<std::string> arm_links;
  /// Write the draft although some guesses are uncertain (they are marked in the JSON and warned).
  bool accept_guesses = false;
  /// Skip upstream defects with a warning, as MoveIt does: a URDF <mimic> naming a joint that does
  /// not exist (RobotModel::LoadOptions), SRDF end effectors, groups and disable_collisions naming
  /// links or joints that do not exist. The profile records `lenient` and what was skipped.
  bool lenient = false;
  int min_arm_dof = 6, max_arm_dof = 7;
  CollisionSetupOptions collision;
};

struct RobotInitResult {
  std::vector<std::string> report;    ///< What was guessed and why (one line each).
  std::vector<std::string> warnings;  ///< Accepted uncertain guesses, skipped defects (--lenient).
  CollisionSetupResult collision;
  std::vector<std::string> link_names;  ///< Link names by index (to print collision pairs).
  std::string profile_json;           ///< The text written to profile_path.
};

/// Builds the draft and writes profile_path (and srdf_out). Throws Error with one line
/// "robot init 'F': ..." on bad input (missing or malformed URDF/SRDF, missing mesh) and on
/// ambiguities (not exactly two arm candidates, sides or a finger that cannot be told apart
/// without accept_guesses, a hand without movable joint); nothing is written then.
RobotInitResult DraftRobotProfile(const RobotInitOptions& options);

}  // namespace bigrasp
