#include "tools/commands.h"

#include <cmath>
#include <sstream>

#include "core/error.h"
#include "core/pose.h"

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

std::vector<double> ParseNumbers(const std::string& command, const std::string& text, size_t expected,
                                 const char* option, const char* names) {
  std::istringstream in(text);
  std::vector<double> v;
  std::string tok;
  while (in >> tok) {
    size_t used = 0;
    double x = 0;
    try {
      x = std::stod(tok, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != tok.size() || !std::isfinite(x))
      Fail(command, ": ", option, " '", text, "': '", tok, "' is not a finite number; expected ", names);
    v.push_back(x);
  }
  if (v.size() != expected)
    Fail(command, ": ", option, " '", text, "': ", v.size(), " numbers; expected ", expected, " (", names, ")");
  return v;
}

Pose ParsePoseText(const std::string& command, const std::string& text, const char* option) {
  const std::vector<double> v = ParseNumbers(command, text, 6, option, "x y z roll pitch yaw");
  return PoseFromXyzRpy(Vec3(v[0], v[1], v[2]), Vec3(v[3], v[4], v[5]));
}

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
