// `bigrasp db ...`: inspect, verify and export grasp databases (db/grasp_db.h).
#include <fstream>
#include <iostream>
#include <string>

#include "core/error.h"
#include "db/grasp_db.h"
#include "interop/exports.h"
#include "kinematics/robot_profile.h"
#include "tools/commands.h"

namespace bigrasp::tools {

void RegisterDbCommands(CLI::App& app) {
  CLI::App* db = app.add_subcommand("db", "Inspect, verify and export grasp databases");
  db->require_subcommand(1);

  {
    CLI::App* cmd = db->add_subcommand("info", "Print robots, objects, runs, counts and quality distribution");
    auto path = std::make_shared<std::string>();
    cmd->add_option("DB", *path, "Grasp database file")->required();
    cmd->callback([path] {
      SetAction([path] {
        const auto g = db::GraspDb::Open(*path, db::OpenMode::kReadOnly);
        std::cout << db::FormatInfo(g.Info());
        return 0;
      });
    });
  }
  {
    CLI::App* cmd = db->add_subcommand(
        "verify", "Full consistency check; prints one line per problem, exits 1 if there are any");
    auto path = std::make_shared<std::string>();
    cmd->add_option("DB", *path, "Grasp database file")->required();
    cmd->callback([path] {
      SetAction([path] {
        const auto g = db::GraspDb::Open(*path, db::OpenMode::kReadOnly);
        const auto problems = g.Verify();
        for (const auto& p : problems) std::cout << *path << ": " << p << "\n";
        if (problems.empty()) std::cout << *path << ": ok\n";
        return problems.empty() ? 0 : 1;
      });
    });
  }
  {
    CLI::App* cmd = db->add_subcommand(
        "migrate", "Upgrade an older grasp database to this bigrasp's schema, in place (one transaction)");
    auto path = std::make_shared<std::string>();
    cmd->add_option("DB", *path, "Grasp database file")->required();
    cmd->callback([path] {
      SetAction([path] {
        const auto g = db::GraspDb::Open(*path, db::OpenMode::kReadWrite);  // migrates
        const int was = g.schema_version_at_open(), now = db::GraspDb::SchemaVersion();
        if (was == now) {
          std::cout << *path << ": schema version " << now << ", nothing to migrate\n";
        } else {
          std::cout << *path << ": migrated schema version " << was << " -> " << now << "\n";
        }
        return 0;
      });
    });
  }
  {
    CLI::App* cmd = db->add_subcommand(
        "export", "Write the grasps as JSON or CSV, or per object in other tools' formats (docs/exports.md)");
    auto path = std::make_shared<std::string>();
    auto format = std::make_shared<std::string>("json");
    auto out_path = std::make_shared<std::string>();
    struct Extra {
      std::string out_dir, robot, object, object_pose, protocol = "dexgraspbench";
    };
    auto x = std::make_shared<Extra>();
    cmd->add_option("DB", *path, "Grasp database file")->required();
    cmd->add_option("--format", *format,
                    "json (one document, with contacts), csv (one row per grasp), acronym (HDF5 per object), "
                    "bimangrasp (.npz per object), moveit (YAML per object: moveit_msgs/Grasp per hand)")
        ->check(CLI::IsMember({"json", "csv", "acronym", "bimangrasp", "moveit"}));
    cmd->add_option("-o,--output", *out_path, "Output file of json / csv (default: stdout)");
    cmd->add_option("--out", x->out_dir, "Output folder of acronym / bimangrasp / moveit (one file per object)");
    cmd->add_option("--robot", x->robot, "Robot profile (bimangrasp, moveit: which joints are each hand's and arm's)");
    cmd->add_option("--object", x->object, "Only this object (acronym, bimangrasp, moveit)");
    cmd->add_option("--object-pose", x->object_pose,
                    "moveit: object pose X_BO \"x y z roll pitch yaw\" (m, rad) in the robot base frame; the grasp "
                    "poses are then also given in the base frame");
    cmd->add_option("--protocol", x->protocol, "The physics verdicts exported (acronym, bimangrasp; default dexgraspbench)");
    cmd->callback([path, format, out_path, x] {
      SetAction([path, format, out_path, x] {
        if (*format == "acronym" || *format == "bimangrasp" || *format == "moveit") {
          if (x->out_dir.empty()) Fail("db export: --format ", *format, " needs --out DIR (one file per object)");
          if (!out_path->empty()) Fail("db export: --format ", *format, " writes a folder: use --out DIR, not -o");
          if (*format != "acronym" && x->robot.empty())
            Fail("db export: --format ", *format, " needs --robot PROFILE (which joints are each hand's and arm's)");
          if (!x->object_pose.empty() && *format != "moveit") Fail("db export: --object-pose is for --format moveit");
          interop::ExportOptions o;
          if (!x->object.empty()) o.object = x->object;
          o.protocol = x->protocol;
          if (!x->object_pose.empty()) o.X_BO = ParsePoseText("db export", x->object_pose, "--object-pose");
          const auto g = db::GraspDb::Open(*path, db::OpenMode::kReadOnly);
          std::vector<interop::ExportedFile> files;
          if (*format == "acronym") {
            files = interop::ExportAcronym(g, x->out_dir, o);
          } else {
            const RobotProfile profile = RobotProfile::Load(x->robot);
            PrintWarnings(profile.warnings());
            files = *format == "moveit" ? interop::ExportMoveit(g, profile, x->out_dir, o)
                                        : interop::ExportBimanGrasp(g, profile, x->out_dir, o);
          }
          for (const auto& f : files) std::printf("%s: %lld grasps -> %s\n", f.object.c_str(), static_cast<long long>(f.grasps), f.path.c_str());
          if (files.empty()) std::printf("no object with grasps: nothing written\n");
          return 0;
        }
        if (!x->out_dir.empty() || !x->robot.empty() || !x->object.empty() || !x->object_pose.empty())
          Fail("db export: --out, --robot, --object and --object-pose are for --format acronym, bimangrasp or moveit");
        const auto fmt = db::ExportFormatFromName(*format);
        const auto g = db::GraspDb::Open(*path, db::OpenMode::kReadOnly);
        if (out_path->empty()) {
          g.Export(fmt, std::cout);
          std::cout.flush();
          return 0;
        }
        // Write to a temporary name and rename, so a failed export leaves no half-written file.
        const std::string tmp = *out_path + ".tmp";
        {
          std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
          if (!out) Fail("export grasp db '", *path, "': cannot write '", tmp, "'");
          g.Export(fmt, out);
          out.close();
          if (!out) Fail("export grasp db '", *path, "': write to '", tmp, "' failed");
        }
        if (std::rename(tmp.c_str(), out_path->c_str()) != 0) {
          Fail("export grasp db '", *path, "': cannot rename '", tmp, "' to '", *out_path, "'");
        }
        return 0;
      });
    });
  }
}

}  // namespace bigrasp::tools
