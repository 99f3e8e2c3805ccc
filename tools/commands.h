// Subcommand registration. Each tools/cmd_*.cc adds its subcommands in a Register*Commands function
// and sets the action to run through SetAction (so that errors are reported by main()).
#pragma once

#include <CLI/CLI.hpp>

#include <cstdio>
#include <functional>
#include <string>
#include <vector>

#include "core/types.h"

namespace bigrasp::tools {

void RegisterCommands(CLI::App& app);
/// Stores the action of the parsed subcommand; called from a CLI11 callback.
void SetAction(std::function<int()> action);
void RunSelected();
int ExitCode();

// One per command family (tools/cmd_<family>.cc).
void RegisterRobotCommands(CLI::App& app);
void RegisterRobotCheckCommand(CLI::App& app);
void RegisterObjectCommands(CLI::App& app);
void RegisterReachCommands(CLI::App& app);
void RegisterGraspCommands(CLI::App& app);
void RegisterPlanCommands(CLI::App& app);
void RegisterDbCommands(CLI::App& app);
void RegisterDbRecheckCommand(CLI::App& app);
void RegisterDbMergeCommands(CLI::App& app);   // db merge, db digest (tools/cmd_db_merge.cc)
void RegisterDbReportCommand(CLI::App& app);   // db report (tools/cmd_db_report.cc)
void RegisterQueryCommands(CLI::App& app);
void RegisterValidateCommand(CLI::App& app);   // validate (tools/cmd_validate.cc)

/// The numbers of an option's text ("0 0.55 0.9 0 0 0"): exactly `expected` finite numbers, else Error
/// "<command>: <option> '<text>': ..." naming the bad token or the count, and `names` (what they are).
std::vector<double> ParseNumbers(const std::string& command, const std::string& text, size_t expected,
                                 const char* option, const char* names);
/// A pose from "x y z roll pitch yaw" (m, rad) text: ParseNumbers, then PoseFromXyzRpy.
Pose ParsePoseText(const std::string& command, const std::string& text, const char* option);

/// Prints each line on stderr as "bigrasp: warning: <line>" (e.g. RobotProfile::warnings()).
inline void PrintWarnings(const std::vector<std::string>& lines) {
  for (const std::string& w : lines) std::fprintf(stderr, "bigrasp: warning: %s\n", w.c_str());
}

}  // namespace bigrasp::tools
