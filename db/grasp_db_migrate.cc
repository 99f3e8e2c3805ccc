// GraspDb's in-place schema migrations, run by GraspDb::Open for kCreate / kReadWrite: version 1 -> 2
// (the objects table rebuilt for its new status CHECK), 2 -> 3 (grasps gain left_kind, right_kind
// and rest_pose; the rest_poses table), 3 -> 4 (compact grasp rows: joints, cluster_extents and
// contacts as blobs, the robots' joint_names and contact_links; the grasps table rebuilt with the
// same ids, the contacts table dropped), 4 -> 5 (the physics and convex_pieces tables) and 5 -> 6
// (the Center of Arms R*Tree boxes groups of grasps, rebuilt from the grasps). The
// steps from the file's version to the current one run in ONE transaction, take their definitions
// from the embedded current schema so that a migrated file reads like a new one, and re-read the
// version under the write lock (another process may migrate the same file concurrently).
#include <cmath>
#include <cstring>
#include <map>
#include <string>
#include <unordered_map>
#include <vector>

#include "core/error.h"
#include "db/grasp_db_internal.h"
#include "db/grasp_db_schema.h"  // generated from schemas/grasp_db.sql
#include "db/sqlite_stmt.h"

namespace bigrasp::db::detail {

namespace {

// The objects table's CREATE statement in the current schema (schemas/grasp_db.sql), so that a
// migrated file gets exactly the table a new file gets.
std::string CurrentObjectsTableSql() {
  const std::string schema = kGraspDbSchemaSql;
  const std::string head = "CREATE TABLE objects (";
  const size_t a = schema.find(head);
  const size_t b = a == std::string::npos ? a : schema.find("\n);", a);
  BIGRASP_CHECK(b != std::string::npos, "the embedded schema defines no objects table");
  return schema.substr(a, b + 3 - a);
}

// The CREATE TABLE statement of `table` in the embedded schema.
std::string CurrentTableSql(const char* table) {
  const std::string schema = kGraspDbSchemaSql;
  const std::string head = StrCat("CREATE TABLE ", table, " (");
  const size_t a = schema.find(head);
  const size_t b = a == std::string::npos ? a : schema.find("\n);", a);
  BIGRASP_CHECK(b != std::string::npos, "the embedded schema defines no such table");
  return schema.substr(a, b + 3 - a);
}

// The statement of the embedded schema that starts with `head` and ends with `end` (included).
std::string CurrentStatementSql(const std::string& head, const std::string& end) {
  const std::string schema = kGraspDbSchemaSql;
  const size_t a = schema.find(head);
  const size_t b = a == std::string::npos ? a : schema.find(end, a);
  BIGRASP_CHECK(b != std::string::npos, "the embedded schema lacks a statement");
  return schema.substr(a, b + end.size() - a);
}

int64_t CountOf(Conn& c, const char* sql) {
  Stmt s(c, sql);
  return s.Step() ? s.Int(0) : int64_t{-1};
}

// Schema version 1 -> 2: objects.status gains 'exhausted' and 'interrupted'. SQLite cannot alter a
// CHECK constraint, so the objects table is rebuilt by SQLite's documented procedure for other
// table changes (https://sqlite.org/lang_altertable.html, "Making Other Kinds Of Table Schema
// Changes"), inside MigrateToCurrent's transaction with foreign keys off: create the new table,
// copy every row with its id, drop the old table, rename the new one (the REFERENCES objects(id)
// clauses of runs' neighbours name the table, so they now point at it); PRAGMA foreign_key_check
// must find nothing.
void Migrate1To2(Conn& c) {
  constexpr const char* kColumns =
      "id, name, mesh_path, mesh_sha256, scale, com_x, com_y, com_z, torque_scale, status, error, "
      "updated_at";
  std::string create = CurrentObjectsTableSql();
  create.replace(0, std::strlen("CREATE TABLE objects"), "CREATE TABLE objects_v2");
  c.Exec(create.c_str());
  c.Exec(StrCat("INSERT INTO objects_v2 (", kColumns, ") SELECT ", kColumns, " FROM objects").c_str());
  if (CountOf(c, "SELECT count(*) FROM objects_v2") != CountOf(c, "SELECT count(*) FROM objects"))
    c.Throw("migrate schema 1 -> 2: the objects table did not copy completely");
  c.Exec("DROP TABLE objects");
  c.Exec("ALTER TABLE objects_v2 RENAME TO objects");
  {
    Stmt fk(c, "PRAGMA foreign_key_check");
    if (fk.Step())
      c.Throw(StrCat("migrate schema 1 -> 2: ", fk.Text(0), " row ", fk.Int(1), " refers to a missing ", fk.Text(2),
                  " row; the file was not changed"));
  }
}

// Schema version 2 -> 3: grasps gain left_kind, right_kind (default 'medial': every grasp before
// was a medial candidate's) and rest_pose (NULL: planned free-floating); the rest_poses table is
// created. ALTER TABLE ADD COLUMN appends the columns where the version-3 schema had them.
void Migrate2To3(Conn& c) {
  c.Exec("ALTER TABLE grasps ADD COLUMN left_kind TEXT NOT NULL DEFAULT 'medial' "
         "CHECK (left_kind IN ('medial', 'palm'))");
  c.Exec("ALTER TABLE grasps ADD COLUMN right_kind TEXT NOT NULL DEFAULT 'medial' "
         "CHECK (right_kind IN ('medial', 'palm'))");
  c.Exec("ALTER TABLE grasps ADD COLUMN rest_pose INTEGER CHECK (rest_pose IS NULL OR rest_pose >= 0)");
  c.Exec(CurrentTableSql("rest_poses").c_str());
}

// Schema version 3 -> 4: compact grasp rows. robots gain joint_names and contact_links (ALTER TABLE
// ADD COLUMN, where the version-4 schema has them); the grasps table is rebuilt (SQLite's procedure
// for other table changes, as in 1 -> 2) with every row converted in order of id: the joints JSON
// object becomes float64 in the robot's joint order (the sorted names of its first grasp; a grasp of
// the same robot with other joint names stops the migration, naming both grasps), cluster_extents
// JSON becomes float64[12], the grasp's contacts rows (in rowid order) become its contacts blob, the
// link names interned in the robot's contact_links in order of first use. The ids stay, so the
// R*Tree rows stay valid; the contacts table and its index are dropped; the index, the R*Tree
// triggers and the views come from the embedded schema.
void Migrate3To4(Conn& c) {
  c.Exec("ALTER TABLE robots ADD COLUMN joint_names TEXT CHECK (joint_names IS NULL OR json_valid(joint_names))");
  c.Exec("ALTER TABLE robots ADD COLUMN contact_links TEXT NOT NULL DEFAULT '[]' CHECK (json_valid(contact_links))");
  std::string create = CurrentTableSql("grasps");
  create.replace(0, std::strlen("CREATE TABLE grasps"), "CREATE TABLE grasps_v4");
  c.Exec(create.c_str());

  auto fail = [&](const auto&... what) {
    c.Throw(StrCat("migrate schema 3 -> 4: ", what..., "; the file was not changed"));
  };
  struct Robot {
    bool have_order = false;
    int64_t order_from = 0;  // the grasp whose joints set the order
    std::vector<std::string> order;
    std::vector<std::string> links;
    std::unordered_map<std::string, unsigned> link_index;
  };
  std::unordered_map<int64_t, Robot> robots;
  std::unordered_map<int64_t, int64_t> run_robot;
  {
    Stmt runs(c, "SELECT id, robot_id FROM runs");
    while (runs.Step()) run_robot[runs.Int(0)] = runs.Int(1);
  }
  constexpr const char* kCopied =
      "id, run_id, object_id, attempt, "
      "left_x, left_y, left_z, left_qw, left_qx, left_qy, left_qz, "
      "right_x, right_y, right_z, right_qw, right_qx, right_qy, right_qz, "
      "coa_x, coa_y, coa_z, coa_qw, coa_qx, coa_qy, coa_qz, "
      "joints, epsilon, gws_volume, manip_left, manip_right, cluster_volume, cluster_extents, "
      "left_candidate, right_candidate, left_kind, right_kind, rest_pose";
  constexpr int kColumns = 37;
  Stmt old(c, StrCat("SELECT ", kCopied, " FROM grasps ORDER BY id").c_str());
  Stmt contacts(c, "SELECT hand, link, px, py, pz, nx, ny, nz FROM contacts WHERE grasp_id = ? ORDER BY rowid");
  Stmt ins(c, StrCat("INSERT INTO grasps_v4 (", kCopied, ", contacts) VALUES (",
                  "?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ",
                  "?, ?, ?, ?)")
                  .c_str());
  std::vector<unsigned char> jb, eb(kExtentsBytes), cb;
  int64_t converted = 0;
  while (old.Step()) {
    const int64_t id = old.Int(0);
    const auto robot_it = run_robot.find(old.Int(1));
    if (robot_it == run_robot.end()) fail("grasp ", id, " refers to a missing run ", old.Int(1));
    Robot& robot = robots[robot_it->second];
    // joints
    const Json joints = Json::parse(old.Text(kJointsColumn), nullptr, false);
    if (!joints.is_object()) fail("grasp ", id, ": joints is not a JSON object");
    std::map<std::string, double> values;
    for (const auto& [name, v] : joints.items()) {
      if (!v.is_number()) fail("grasp ", id, ": joint '", name, "' is not a number");
      values[name] = v.get<double>();
    }
    if (!robot.have_order) {
      robot.have_order = true;
      robot.order_from = id;
      for (const auto& [name, v] : values) robot.order.push_back(name);
    }
    bool same = values.size() == robot.order.size();
    for (size_t k = 0; same && k < robot.order.size(); ++k) same = values.count(robot.order[k]) > 0;
    if (!same)
      fail("grasp ", id, " has other joints than grasp ", robot.order_from, " of the same robot (robot ",
           robot_it->second, ", ", values.size(), " vs ", robot.order.size(),
           " joints); schema 4 stores one joint order per robot");
    jb.resize(8 * robot.order.size());
    for (size_t k = 0; k < robot.order.size(); ++k) PutF64(jb.data() + 8 * k, values[robot.order[k]]);
    // cluster_extents
    const Json ext = Json::parse(old.Text(kExtentsColumn), nullptr, false);
    if (!ext.is_array() || ext.size() != kClusterExtents)
      fail("grasp ", id, ": cluster_extents is not a JSON array of 12 numbers");
    for (int k = 0; k < kClusterExtents; ++k) {
      if (!ext[k].is_number()) fail("grasp ", id, ": cluster_extents[", k, "] is not a number");
      PutF64(eb.data() + 8 * k, ext[k].get<double>());
    }
    // contacts
    cb.clear();
    contacts.Bind(1, id);
    while (contacts.Step()) {
      unsigned char rec[kContactBytes];
      const std::string hand = contacts.Text(0);
      const std::string link = contacts.Text(1);
      auto li = robot.link_index.find(link);
      if (li == robot.link_index.end()) {
        if (robot.links.size() >= static_cast<size_t>(kMaxContactLinks))
          fail("robot ", robot_it->second, " has more than ", kMaxContactLinks, " contact links");
        robot.links.push_back(link);
        li = robot.link_index.emplace(link, static_cast<unsigned>(robot.links.size() - 1)).first;
      }
      double v[6];
      for (int k = 0; k < 6; ++k) {
        if (!contacts.IsNumber(2 + k)) fail("grasp ", id, ": a contact value is not a number");
        v[k] = contacts.Double(2 + k);
      }
      detail::EncodeContact(hand.size() == 1 ? static_cast<unsigned char>(hand[0]) : static_cast<unsigned char>('?'),
                            li->second, v, rec);
      cb.insert(cb.end(), rec, rec + kContactBytes);
    }
    contacts.Reset();
    // The row: the copied columns as they are (sqlite3_bind_value keeps type and bits), the blobs.
    for (int k = 0; k < kColumns; ++k) {
      int rc = SQLITE_OK;
      if (k == kJointsColumn) {
        ins.BindBlob(k + 1, jb.data(), jb.size());
      } else if (k == kExtentsColumn) {
        ins.BindBlob(k + 1, eb.data(), eb.size());
      } else {
        rc = sqlite3_bind_value(ins.raw(), k + 1, sqlite3_column_value(old.raw(), k));
      }
      if (rc != SQLITE_OK) c.ThrowSqlite();
    }
    ins.BindBlob(kColumns + 1, cb.data(), cb.size());
    ins.Run();
    ++converted;
  }
  if (converted != CountOf(c, "SELECT count(*) FROM grasps")) fail("the grasps table did not copy completely");
  for (const auto& [robot_id, r] : robots) {
    Stmt up(c, "UPDATE robots SET joint_names = ?, contact_links = ? WHERE id = ?");
    up.Bind(1, DumpJson(Json(r.order))).Bind(2, DumpJson(Json(r.links))).Bind(3, robot_id);
    up.Run();
  }
  c.Exec("DROP TABLE contacts");  // and its index contacts_grasp
  c.Exec("DROP TABLE grasps");    // and its index and triggers
  c.Exec("ALTER TABLE grasps_v4 RENAME TO grasps");
  c.Exec(CurrentStatementSql("CREATE INDEX grasps_object_epsilon", ";").c_str());
  // The R*Tree's triggers went with the old table; RebuildCoaRtree (which always follows) rebuilds
  // the R*Tree and creates them.
  for (const char* view : {"CREATE VIEW robot_joints", "CREATE VIEW robot_links"}) {
    c.Exec(CurrentStatementSql(view, ";").c_str());
  }
  Stmt fk(c, "PRAGMA foreign_key_check");
  if (fk.Step()) fail(fk.Text(0), " row ", fk.Int(1), " refers to a missing ", fk.Text(2), " row");
}

// Schema version 4 -> 5: the physics check's tables (physics, convex_pieces), nothing else changes.
void Migrate4To5(Conn& c) {
  c.Exec(CurrentTableSql("physics").c_str());
  c.Exec(CurrentTableSql("convex_pieces").c_str());
}

// Schema version 5 or 6 -> 7: the Center of Arms R*Tree as the current schema defines it (6:
// groups of up to kCoaGroupSize grasps of one object near each other instead of single grasps; 7:
// the object as its fourth dimension). The old R*Tree and its triggers are dropped; the new one is
// filled object by object, each object's grasps grouped as InsertGrasps groups a batch (the ids
// stay); the triggers come from the embedded schema.
void RebuildCoaRtree(Conn& c) {
  for (const char* trigger : {"grasps_coa_rtree_insert", "grasps_coa_rtree_update", "grasps_coa_rtree_delete"}) {
    c.Exec(StrCat("DROP TRIGGER IF EXISTS ", trigger).c_str());
  }
  c.Exec("DROP TABLE IF EXISTS grasps_coa_rtree");
  c.Exec(CurrentStatementSql("CREATE VIRTUAL TABLE grasps_coa_rtree", "+ids);").c_str());
  Stmt insert(c, CoaGroupInsertSql());
  std::vector<CoaEntry> entries;  // one object's grasps at a time
  Stmt s(c, "SELECT id, object_id, coa_x, coa_y, coa_z FROM grasps ORDER BY object_id, id");
  while (s.Step()) {
    const CoaEntry e{s.Int(0), s.Int(1), s.Double(2), s.Double(3), s.Double(4)};
    if (!entries.empty() && entries.back().object_id != e.object_id) {
      InsertCoaGroups(insert, entries);
      entries.clear();
    }
    entries.push_back(e);
  }
  InsertCoaGroups(insert, entries);
  for (const char* trigger : {"CREATE TRIGGER grasps_coa_rtree_insert", "CREATE TRIGGER grasps_coa_rtree_update"}) {
    c.Exec(CurrentStatementSql(trigger, "END;").c_str());
  }
}

}  // namespace

// From the file's version to the current one in ONE transaction: foreign keys off (set before the
// transaction; Open enables them only afterwards), the version re-read under the write lock, every
// step, user_version = the current one. Any failure rolls everything back and leaves the file as it
// was.
void MigrateToCurrent(Conn& c) {
  static_assert(kGraspDbSchemaVersion == 7, "add the step from the previous schema version");
  c.Exec("PRAGMA foreign_keys = OFF");
  c.Exec("BEGIN IMMEDIATE");
  try {
    const int64_t from = CountOf(c, "PRAGMA user_version");
    if (from >= 1 && from < kGraspDbSchemaVersion) {
      if (from <= 1) Migrate1To2(c);
      if (from <= 2) Migrate2To3(c);
      if (from <= 3) Migrate3To4(c);
      if (from <= 4) Migrate4To5(c);
      if (from <= 6) RebuildCoaRtree(c);  // 5 -> 6 and 6 -> 7
      c.Exec(StrCat("PRAGMA user_version = ", kGraspDbSchemaVersion).c_str());
    }
    c.Exec("COMMIT");
  } catch (...) {
    sqlite3_exec(c.db, "ROLLBACK", nullptr, nullptr, nullptr);
    throw;
  }
}

}  // namespace bigrasp::db::detail
