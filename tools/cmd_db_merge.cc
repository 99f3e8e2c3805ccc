// bigrasp db merge OUT IN...: the shard databases of one plan job into one (db/merge.h).
// bigrasp db digest DB [--grasps-only]: a content digest that ignores row ids and insertion order
// (db/digest.h), to compare a merge with a single-process run.
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "core/error.h"
#include "db/digest.h"
#include "db/grasp_db.h"
#include "db/merge.h"
#include "tools/commands.h"

namespace bigrasp::tools {

void RegisterDbMergeCommands(CLI::App& app) {
  CLI::App* db = app.get_subcommand("db");
  {
    struct MergeArgs {
      std::string out;
      std::vector<std::string> inputs;
    };
    auto a = std::make_shared<MergeArgs>();
    CLI::App* cmd = db->add_subcommand(
        "merge",
        "Merge grasp databases of one plan job (e.g. its --shard K/N parts) into OUT: refuses inputs whose robot, "
        "seed, run parameters or object meshes differ, or that hold different grasps for the same run and object; "
        "OUT (created if missing, else added to) is unchanged by a refused merge");
    // Existence is checked by the merge itself: one "db merge: open grasp db 'x': no such file" line.
    cmd->add_option("OUT", a->out, "Merged database (created if missing)")->required();
    cmd->add_option("IN", a->inputs, "Input databases")->required();
    cmd->callback([a] {
      SetAction([a] {
        const db::MergeStats stats = db::MergeDatabases(a->out, a->inputs);
        std::cout << db::FormatMergeSummary(stats, a->out) << "\n";
        return 0;
      });
    });
  }
  {
    auto path = std::make_shared<std::string>();
    auto grasps_only = std::make_shared<bool>(false);
    CLI::App* cmd = db->add_subcommand(
        "digest",
        "Content digest independent of row ids and insertion order: '<object> <status> <grasps> <sha256>' per "
        "object (sorted by name), then 'total <objects> <grasps> <sha256>'");
    cmd->add_option("DB", *path, "Grasp database file")->required();
    cmd->add_flag("--grasps-only", *grasps_only,
                  "Leave the run_object_stats counters out (objects and grasps only)");
    auto no_mesh_file = std::make_shared<bool>(false);
    cmd->add_flag("--no-mesh-file", *no_mesh_file,
                  "Leave each object's mesh file hash out: plans of two files with the same geometry (an "
                  "inward-wound copy, another format) give the same digest when their results are the same");
    cmd->callback([path, grasps_only, no_mesh_file] {
      SetAction([path, grasps_only, no_mesh_file] {
        const auto g = db::GraspDb::Open(*path, db::OpenMode::kReadOnly);
        std::cout << db::FormatDigest(db::ContentDigest(g, !*grasps_only, !*no_mesh_file));
        return 0;
      });
    });
  }
}

}  // namespace bigrasp::tools
