// `bigrasp db ...`: inspect, verify and export grasp databases (db/grasp_db.h).
#include <fstream>
#include <iostream>
#include <string>

#include "core/error.h"
#include "db/grasp_db.h"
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
    CLI::App* cmd = db->add_subcommand("export", "Write all grasps (and metadata) as JSON or CSV");
    auto path = std::make_shared<std::string>();
    auto format = std::make_shared<std::string>("json");
    auto out_path = std::make_shared<std::string>();
    cmd->add_option("DB", *path, "Grasp database file")->required();
    cmd->add_option("--format", *format, "json (one document, with contacts) or csv (one row per grasp)")
        ->check(CLI::IsMember({"json", "csv"}));
    cmd->add_option("-o,--output", *out_path, "Output file (default: stdout)");
    cmd->callback([path, format, out_path] {
      SetAction([path, format, out_path] {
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
