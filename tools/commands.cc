#include "tools/commands.h"

namespace bigrasp::tools {
namespace {
std::function<int()> g_action;
int g_exit_code = 0;
}  // namespace

void SetAction(std::function<int()> action) { g_action = std::move(action); }

void RunSelected() {
  if (g_action) g_exit_code = g_action();
}

int ExitCode() { return g_exit_code; }

void RegisterCommands(CLI::App& app) {
#ifdef BIGRASP_HAVE_ROBOT_COMMANDS
  RegisterRobotCommands(app);
#ifdef BIGRASP_HAVE_ROBOT_CHECK_COMMANDS
  RegisterRobotCheckCommand(app);  // adds `robot check` to the robot commands
#endif
#endif
#ifdef BIGRASP_HAVE_OBJECT_COMMANDS
  RegisterObjectCommands(app);
#endif
#ifdef BIGRASP_HAVE_REACH_COMMANDS
  RegisterReachCommands(app);
#endif
#ifdef BIGRASP_HAVE_GRASP_COMMANDS
  RegisterGraspCommands(app);
#endif
#ifdef BIGRASP_HAVE_PLAN_COMMANDS
  RegisterPlanCommands(app);
#endif
#ifdef BIGRASP_HAVE_DB_COMMANDS
  RegisterDbCommands(app);
#ifdef BIGRASP_HAVE_DB_RECHECK_COMMANDS
  RegisterDbRecheckCommand(app);  // adds `db recheck` to the db commands
#endif
#ifdef BIGRASP_HAVE_DB_MERGE_COMMANDS
  RegisterDbMergeCommands(app);  // adds `db merge` and `db digest`
#endif
#ifdef BIGRASP_HAVE_DB_REPORT_COMMANDS
  RegisterDbReportCommand(app);  // adds `db report`
#endif
#endif
#ifdef BIGRASP_HAVE_QUERY_COMMANDS
  RegisterQueryCommands(app);
#endif
#ifdef BIGRASP_HAVE_VALIDATE_COMMANDS
  RegisterValidateCommand(app);
#endif
}

}  // namespace bigrasp::tools
