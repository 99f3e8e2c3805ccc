// The grasp database: one SQLite file (schema: schemas/grasp_db.sql; design: docs/database.md).
//
// Durability: WAL journal, synchronous=NORMAL. A committed transaction survives a crash or SIGKILL of
// the writing process; a power loss may roll back the last few commits (never corrupts the file);
// resumed runs redo those attempts. Every value reaches SQLite as a bound parameter.
//
// Threading: a GraspDb is one connection; use it from one thread at a time. Several GraspDb objects
// (threads or processes) may open the same file; writers wait up to 30 s for each other
// (busy timeout). Bulk inserts from planner threads go through GraspWriter (grasp_writer.h).
//
// Errors: bad files and bad records throw bigrasp::Error "<operation> '<file>': <problem>".
#pragma once

#include <cstdint>
#include <functional>
#include <iosfwd>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "core/error.h"
#include "db/records.h"

namespace bigrasp::db {

enum class OpenMode {
  kCreate,     // create the file (and schema) if missing or empty; else open an existing bigrasp db
  kReadWrite,  // the file must be a bigrasp database
  kReadOnly,   // likewise; writes throw
};

/// The storage under the database failed, not its content: the disk is full, a file size limit
/// (`ulimit -f`, RLIMIT_FSIZE) or quota was reached, or an I/O error. Every later write would fail
/// the same way, so a plan stops at once instead of recording objects as failed. Message:
/// "<operation> '<file>': disk full or file size limit reached (SQLite: <message>[; <errno text>])"
/// or "<operation> '<file>': I/O error (SQLite: ...)". What was committed before stays committed.
class StorageError : public Error {
 public:
  using Error::Error;
};

enum class ExportFormat { kJson, kCsv };
/// "json" / "csv"; throws Error otherwise.
ExportFormat ExportFormatFromName(const std::string& name);

struct InsertResult {
  int64_t inserted = 0;  // new grasps
  int64_t skipped = 0;   // (run, object, attempt) already stored: ignored, contacts not added
};

/// Which grasps to read; every set field must match. Order: (run_id, object_id, attempt).
struct GraspFilter {
  std::optional<int64_t> object_id;
  std::optional<int64_t> run_id;
  std::optional<double> min_epsilon;  // epsilon >= min_epsilon
  std::optional<int64_t> limit;       // at most this many
  std::optional<int64_t> attempt_below;  // attempt < attempt_below
};

/// Summary statistics of a value over a set of grasps (NaN if count == 0).
struct Distribution {
  int64_t count = 0;
  double min = 0, p10 = 0, median = 0, p90 = 0, max = 0, mean = 0;
};

struct ObjectInfo {
  ObjectRecord object;
  int64_t grasps = 0;
  Distribution epsilon;
  Distribution cluster_volume;
};

struct DbInfo {
  std::string path;
  int schema_version = 0;  // PRAGMA user_version of the file
  int64_t file_bytes = 0;
  int64_t robots = 0, objects = 0, runs = 0, grasps = 0, contacts = 0;
  std::vector<RobotRecord> robot_list;
  std::vector<RunRecord> run_list;
  std::vector<ObjectInfo> object_list;
  std::vector<RunObjectStats> stats;
};
/// Human-readable multi-line rendering of Info() (what `bigrasp db info` prints).
std::string FormatInfo(const DbInfo& info);

/// Which grasps GraspDb::ReadColumns returns; every set field must match. Order: (run_id, object_id,
/// attempt), as ForEachGrasp.
struct ColumnFilter {
  std::optional<int64_t> object_id;
  std::optional<int64_t> run_id;
  std::optional<double> min_epsilon;  // epsilon >= min_epsilon
  /// The physics verdict under `protocol` (schema 5): true = only grasps that hold, false = only
  /// grasps checked that do not hold; unset = every grasp.
  std::optional<bool> holds;
  std::string protocol = "dexgraspbench";  // the protocol of `holds` and of the verdict columns
  bool contacts = true;                    // also read the contacts (else the contact arrays stay empty)
};

/// Grasps as columns: n rows in the filter's order, every array row-major (what numpy expects), read
/// in one pass and one snapshot without a per-grasp record (the Python module's Database.grasps;
/// docs/python.md). Values are as a GraspRecord read gives them: poses from PoseRecord::ToPose
/// (quaternion normalised), contacts the stored float32.
struct GraspColumns {
  int64_t n = 0;
  /// The joints' order: the robot's stored joint order (robots.joint_names). One order for all rows:
  /// ReadColumns refuses a selection whose robots have different orders.
  std::vector<std::string> joint_names;
  std::vector<int64_t> id, run_id, object_id, attempt;   // n each
  std::vector<double> X_OL, X_OR, X_OC;                   // n x 4 x 4 homogeneous transforms in O
  std::vector<double> joints;                             // n x joint_names.size()
  std::vector<double> epsilon, gws_volume, manip_left, manip_right, cluster_volume;  // n each
  std::vector<double> cluster_extents;                    // n x 12 (GraspRecord::cluster_extents)
  std::vector<int8_t> left_kind, right_kind;              // 0 = medial, 1 = palm
  std::vector<int64_t> left_candidate, right_candidate, rest_pose;  // -1 = none (NULL)
  /// The physics verdict under the filter's protocol: holds 1 / 0, -1 = no verdict; slips NaN then.
  std::vector<int8_t> holds;
  std::vector<double> slip_m, slip_rad;
  // Contacts, flat (m rows in grasp order, then stored order): the row of their grasp (0..n-1), the
  // hand ('L' = 76, 'R' = 82), the index of the link into contact_links, point and normal in O.
  std::vector<int64_t> contact_grasp;
  std::vector<uint8_t> contact_hand;
  std::vector<int32_t> contact_link;
  std::vector<std::string> contact_links;
  std::vector<float> contact_p_O, contact_n_O;            // m x 3 each (float32, as stored)
};

class GraspDb {
 public:
  /// The schema version this library writes and reads (PRAGMA user_version).
  static int SchemaVersion();
  /// The embedded schemas/grasp_db.sql.
  static const char* SchemaSql();

  /// Opens (or with kCreate creates) a grasp database. Sets WAL mode (not for kReadOnly),
  /// synchronous=NORMAL, foreign_keys=ON. A file of schema version 1, 2 or 3 is migrated in place to
  /// version 4 by kCreate / kReadWrite, every step in ONE transaction (ids kept; see
  /// docs/database.md, "Versioning and identification"; an old file whose grasps of one robot have
  /// different joint names is refused and left as it was) and rejected by kReadOnly ("schema version
  /// 3 is older than this bigrasp's 4; migrate it in place with 'bigrasp db migrate <path>' ...").
  /// Throws Error "open grasp db '<path>': <problem>" for a missing file (kReadWrite/kReadOnly), a
  /// non-database file ("file is not a database"), a foreign SQLite file ("not a bigrasp database
  /// (user_version 0, expected 4)"), another schema version, or a file whose schema pages are
  /// corrupt ("database disk image is malformed"). Open does not read every page: run Verify() for
  /// a full check.
  static GraspDb Open(const std::string& path, OpenMode mode);

  GraspDb(GraspDb&&) noexcept;
  GraspDb& operator=(GraspDb&&) noexcept;
  ~GraspDb();

  const std::string& path() const;
  /// The file's schema version before Open: SchemaVersion(), or the older version Open migrated.
  int schema_version_at_open() const;

  // ---- robots, objects, runs --------------------------------------------------------------------
  /// Inserts the robot or returns the id of the row with the same (name, profile_sha256,
  /// urdf_sha256) (then profile_json is not changed).
  int64_t UpsertRobot(const RobotRecord& robot);
  /// Inserts the object or updates the row with the same name (mesh_path, scale, com, torque_scale;
  /// status and error are kept). Throws Error if the stored mesh_sha256 or scale differs and grasps of
  /// the object exist (they would no longer match the mesh). Returns the id.
  int64_t UpsertObject(const ObjectRecord& object);
  std::optional<ObjectRecord> FindObject(const std::string& name) const;
  std::optional<ObjectRecord> ReadObject(int64_t object_id) const;
  std::vector<ObjectRecord> ListObjects() const;
  std::vector<RobotRecord> ListRobots() const;
  /// Sets status and error (the one-line error of kFailed, the reason of kExhausted; empty
  /// otherwise). Throws Error if no such object.
  void SetObjectStatus(int64_t object_id, ObjectStatus status, const std::string& error = "");

  /// Inserts a run; empty provenance fields (version, git_sha, host, cpu, started_at) are filled
  /// from core/version.h. params_json must be valid JSON. Returns the new run id.
  int64_t BeginRun(RunRecord run);
  /// Sets finished_at (now) and the run summary stats_json (valid JSON).
  void FinishRun(int64_t run_id, const std::string& stats_json = "{}");
  std::optional<RunRecord> ReadRun(int64_t run_id) const;
  std::vector<RunRecord> ListRuns() const;
  /// Inserts or replaces the Table I counters of (stats.run_id, stats.object_id).
  void UpsertRunStats(const RunObjectStats& stats);
  /// Counters of a run (all objects), ordered by object_id.
  std::vector<RunObjectStats> ReadRunStats(int64_t run_id) const;

  /// Replaces the resting poses of an object (rest_poses rows; each record's object_id is set to
  /// object_id) in one transaction. Throws Error for a bad record (probability outside [0, 1],
  /// non-unit quaternion, unknown object).
  void SetRestPoses(int64_t object_id, const std::vector<RestPoseRecord>& poses);
  /// The object's resting poses, by pose index (empty if none stored).
  std::vector<RestPoseRecord> ReadRestPoses(int64_t object_id) const;

  // ---- grasps -----------------------------------------------------------------------------------
  /// Inserts grasps with their contacts in ONE transaction (all or nothing), in the given order.
  /// A grasp whose (run_id, object_id, attempt) is already stored is skipped (counted in skipped),
  /// also within the batch: the first one wins. Throws Error (and inserts nothing) if a record is
  /// invalid: non-finite number, quaternion not unit (|q| - 1 > 1e-6), no contacts, hand not L/R,
  /// a contact value beyond float32's range, cluster_volume <= 0, unknown run/object, or joint
  /// names other than its robot's joint order (schema 4: the robot of the grasp's run stores one
  /// order, the sorted joint names of its first stored grasp; the error names the grasp and the
  /// first differing joint). A record's `physics` verdict (plan --validate) is stored with it in the
  /// same transaction (validated as UpsertPhysics does). Contacts are stored as float32 (AsStored() in db/records.h gives what
  /// a read returns); every other value bit-exactly. Sets each stored record's id in `grasps` if the
  /// non-const overload is used. One prepared statement serves every call on this connection.
  InsertResult InsertGrasps(const std::vector<GraspRecord>& grasps);
  InsertResult InsertGrasps(std::vector<GraspRecord>* grasps);

  /// Attempt indices stored for (run, object): a resumed run skips these.
  std::set<int64_t> AttemptsDone(int64_t run_id, int64_t object_id) const;
  /// Largest stored attempt index of (run, object), or -1 if none.
  int64_t MaxAttempt(int64_t run_id, int64_t object_id) const;
  int64_t CountGrasps(const GraspFilter& filter = {}) const;

  /// Grasps (with contacts) of an object, filtered; ordered by (run_id, attempt).
  std::vector<GraspRecord> ReadGrasps(int64_t object_id, GraspFilter filter = {}) const;
  std::optional<GraspRecord> ReadGrasp(int64_t grasp_id) const;
  /// Streams matching grasps (with contacts) without holding them all in memory.
  void ForEachGrasp(const GraspFilter& filter,
                    const std::function<void(const GraspRecord&)>& visit) const;

  /// The grasps matching `filter` as columns (GraspColumns), read in one snapshot. Throws Error
  /// "read grasps from '<path>': ..." for a damaged row (as ForEachGrasp), when the selected grasps'
  /// robots store different joint orders ("select one run"), and when filter.holds is set but none of
  /// the selected object's (or the file's) grasps has a verdict under filter.protocol.
  GraspColumns ReadColumns(const ColumnFilter& filter) const;

  /// Ids of the object's grasps whose Center of Arms position p_OC lies in the closed box (O frame,
  /// m), ascending. Uses the R*Tree, then filters exactly on the stored doubles.
  std::vector<int64_t> QueryCoaBox(int64_t object_id, const Box3& box_O) const;

  // ---- the online query's lean read path (src/query/grasp_summaries.h) --------------------------
  // Only the columns the query needs (GraspSummary), fixed SQL, every value bound; errors read
  // "query '<path>': <problem>".
  /// Number of the object's grasps with epsilon >= min_epsilon (if set): index only.
  int64_t CountObjectGrasps(int64_t object_id, std::optional<double> min_epsilon) const;
  /// The same count restricted to grasps without a resting pose or with rest_pose in `rest_poses`.
  int64_t CountObjectGrasps(int64_t object_id, std::optional<double> min_epsilon,
                            const std::vector<int64_t>& rest_poses) const;
  /// Grasp ids listed by the object's R*Tree groups whose box meets box_O (the grasps the R*Tree
  /// path reads at most), counted up to `limit`.
  int64_t CountCoaRtreeBox(int64_t object_id, const Box3& box_O, int64_t limit) const;
  /// Streams the object's grasps with epsilon >= min_epsilon (if set) and p_OC in box_O (closed; if
  /// set) in ascending id order, through one prepared statement and one reused GraspSummary.
  /// use_rtree: the box goes through the R*Tree (cost ~ the grasps listed by the object's groups that
  /// meet the box); else the object's rows are scanned and tested (cost ~ the object's
  /// grasps). Same rows either way.
  void ForEachSummary(int64_t object_id, std::optional<double> min_epsilon, const std::optional<Box3>& box_O,
                      bool use_rtree, const std::function<void(const GraspSummary&)>& visit) const;

  // ---- the physics check (schema 5; docs/physics.md) ------------------------------------------
  /// Inserts or replaces verdicts (key: grasp_id, protocol) in ONE transaction. Throws Error for an
  /// unknown grasp, a non-finite or negative slip, a bad direction or params that are not JSON.
  void UpsertPhysics(const std::vector<PhysicsRecord>& verdicts);
  /// Verdicts of the object's grasps (all objects if object_id is unset) under `protocol` (all
  /// protocols if empty), ordered by (grasp_id, protocol).
  std::vector<PhysicsRecord> ReadPhysics(std::optional<int64_t> object_id, const std::string& protocol = "") const;
  /// Per object id: (grasps checked, grasps that hold) under `protocol`.
  std::map<int64_t, std::pair<int64_t, int64_t>> PhysicsShares(const std::string& protocol) const;
  /// Cached convex pieces (convex_pieces table) of a mesh: the blob, if stored.
  std::optional<std::string> ReadConvexPieces(const std::string& mesh_sha256, double scale,
                                              const std::string& mesh_repair, const std::string& method) const;
  void StoreConvexPieces(const std::string& mesh_sha256, double scale, const std::string& mesh_repair,
                         const std::string& method, const std::string& pieces, double seconds);

  // ---- merging (db/merge.h) --------------------------------------------------------------------
  /// Number of stored grasps per (run_id, object_id) that has any.
  std::map<std::pair<int64_t, int64_t>, int64_t> CountGraspsByRunObject() const;
  /// Overwrites a run's started_at, finished_at and stats_json (NULL when empty optionals): the
  /// merged run of several shards spans them all. Throws Error if no such run or stats_json is
  /// not JSON.
  void SetRunSpan(int64_t run_id, const std::string& started_at, const std::optional<std::string>& finished_at,
                  const std::optional<std::string>& stats_json);

  // ---- inspection ------------------------------------------------------------------------------
  /// Counts, robots, runs, objects with their grasps' distributions and counters, read in one
  /// snapshot (ReadSnapshot): consistent while another process writes.
  DbInfo Info() const;
  /// Full check; one line per problem, empty if the database is sound: PRAGMA integrity_check,
  /// foreign_key_check, R*Tree check, schema version, per object: a known status and a non-empty
  /// error / reason for 'failed' / 'exhausted', and per grasp: finite values, unit
  /// quaternions, the joints blob (as many finite float64 as its robot's joint order has names),
  /// the contacts blob (at least one contact; hand L/R, link index in the robot's contact_links,
  /// finite values, unit normals), cluster_extents 12 finite float64 with lo <= hi,
  /// cluster_volume > 0, R*Tree row containing p_OC.
  std::vector<std::string> Verify() const;
  /// Writes everything: kJson = one JSON document {schema_version, robots, objects, runs,
  /// run_object_stats, grasps (with contacts)}; kCsv = one row per grasp (header first, RFC 4180
  /// quoting), doubles printed as the shortest round-trip-exact decimal, the 12 cluster extents as
  /// columns cluster_lo_x ... cluster_hi_yaw, joints as a JSON string, contacts as their count.
  /// Runs in one read transaction (a consistent snapshot while a writer appends).
  void Export(ExportFormat format, std::ostream& out) const;

  /// Runs `body` in one transaction (BEGIN IMMEDIATE ... COMMIT; ROLLBACK if it throws).
  void Transaction(const std::function<void()>& body);
  /// Runs `body` in one read transaction (BEGIN ... COMMIT): every read in it sees one snapshot of
  /// the file, also while another connection or process commits (WAL: the writer and the readers
  /// never block each other). Inside a transaction it just runs `body`. While a snapshot is open
  /// the writer's checkpoints cannot restart the WAL past it, so the -wal file grows by what is
  /// committed meanwhile (docs/database.md, "Readers during writes"): keep snapshots short.
  void ReadSnapshot(const std::function<void()>& body) const;

 private:
  struct Impl;
  explicit GraspDb(std::unique_ptr<Impl> impl);
  DbInfo InfoInSnapshot() const;  // Info()'s reads, inside ReadSnapshot
  std::unique_ptr<Impl> impl_;
};

}  // namespace bigrasp::db
