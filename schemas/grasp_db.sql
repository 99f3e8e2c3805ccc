-- bigrasp grasp database schema. Single source: db/CMakeLists.txt embeds this file into the library
-- at build time (generated header), and db/grasp_db.cc runs it on a new file. Documented in
-- docs/database.md. Frames follow docs/notation.md: every pose, point and normal is in the object
-- frame O (the mesh's own frame after scaling); SI units (m, rad, s); quaternions (w, x, y, z), w >= 0.
--
-- Versioning: PRAGMA user_version is the schema version (last statement below); PRAGMA application_id
-- marks the file as a bigrasp database. A change to any table bumps user_version.
--   1: first version.
--   2: objects.status gains 'exhausted' and 'interrupted'. GraspDb::Open (write modes) migrates a
--      version-1 file in place by rebuilding the objects table in one transaction (same ids).
--   3: grasps gain left_kind / right_kind (the candidate type of each hand: 'medial' = the paper's
--      medial-axis power grasp, 'palm' = a palm pressed on a face too big for one hand) and
--      rest_pose (the object's resting pose the grasp was planned for, NULL = free-floating); new
--      table rest_poses. Migrated in place by ALTER TABLE ADD COLUMN (old grasps: 'medial', NULL).
--   4: compact grasp rows. grasps.joints becomes a BLOB of little-endian float64 in the order of the
--      robot's joint_names (a new robots column, set by the robot's first stored grasp);
--      grasps.cluster_extents a BLOB of 12 little-endian float64; the contacts table (and its index)
--      is replaced by grasps.contacts, one BLOB per grasp of 27-byte contacts (hand, index into the
--      new robots.contact_links, point and normal as float32). Layouts: docs/database.md, "Blob
--      layouts". Views robot_joints and robot_links list the names as rows. GraspDb::Open (write
--      modes) migrates versions 1, 2 and 3 to 4 in ONE transaction (grasps table rebuilt, same ids).
--      New files get 16 KiB pages (set by GraspDb::Open before this script; docs/database.md).
--   5: the physics check (bigrasp validate, docs/physics.md): new tables physics (one verdict per
--      grasp and protocol) and convex_pieces (the object meshes' convex pieces, cached per mesh).
--      Migrated in place by creating the two tables (no other table changes).
--   6: grasps_coa_rtree boxes groups of grasps instead of single grasps: one box per group of up
--      to 32 grasps of one object (auxiliary columns object_id and ids, the group's grasp ids),
--      near each other (a k-d split of p_OC; a fraction of the insert cost per grasp; the
--      R*Tree gains an object dimension); the insert and update triggers add a
--      one-grasp group. Migrated in place by rebuilding the R*Tree from the grasps.
--   7: grasps_coa_rtree gains the object as a fourth dimension (min_object = max_object = the
--      group's object id; object_id stays as an auxiliary column, exact): a query for one object
--      no longer visits the groups of every other object whose box meets its box (at 2000
--      objects, 1.3 s instead of milliseconds). Migrated in place by rebuilding the R*Tree.

PRAGMA application_id = 1111970384;  -- 0x42475250, "BGRP"

-- A robot profile a run planned with. Same (name, profile, URDF) -> same row.
CREATE TABLE robots (
  id             INTEGER PRIMARY KEY,
  name           TEXT NOT NULL,
  profile_sha256 TEXT NOT NULL,   -- SHA-256 (hex) of the robot profile file
  urdf_sha256    TEXT NOT NULL,   -- SHA-256 (hex) of the URDF file
  profile_json   TEXT NOT NULL DEFAULT '{}' CHECK (json_valid(profile_json)),  -- the profile itself
  created_at     TEXT NOT NULL,   -- UTC ISO-8601
  -- schema 4 (the last columns, where ALTER TABLE ADD COLUMN puts them on a migrated file):
  -- the joint order of grasps.joints: a JSON array of joint names, sorted by name (byte-wise, the
  -- iteration order of GraspRecord::joints); NULL until the robot's first grasp is stored, which sets
  -- it. Every grasp of the robot must have exactly these joints.
  joint_names    TEXT CHECK (joint_names IS NULL OR json_valid(joint_names)),
  -- the link names grasps.contacts index into: a JSON array, appended to as new links touch.
  contact_links  TEXT NOT NULL DEFAULT '[]' CHECK (json_valid(contact_links)),
  UNIQUE (name, profile_sha256, urdf_sha256)
);

-- An object to grasp. status tracks bulk generation (docs/planner.md, "Statuses"): 'pending', 'running'
-- while a plan works on it, then 'done' (the grasps asked for are stored), 'exhausted' (the per-object
-- budget ran out or the object has fewer than 2 grasp candidates; error holds the reason in words),
-- 'failed' (broken input, error holds the one-line error) or 'interrupted' (SIGINT; resumable).
CREATE TABLE objects (
  id           INTEGER PRIMARY KEY,
  name         TEXT NOT NULL UNIQUE,
  mesh_path    TEXT NOT NULL,
  mesh_sha256  TEXT NOT NULL,     -- SHA-256 (hex) of the mesh file as read
  scale        REAL NOT NULL CHECK (scale > 0),  -- mesh units -> metres; frame O is the scaled mesh frame
  com_x        REAL NOT NULL,     -- centre of mass p_OM_O (m), the torque reference point
  com_y        REAL NOT NULL,
  com_z        REAL NOT NULL,
  torque_scale REAL NOT NULL CHECK (torque_scale > 0),  -- rho (m): torque = (p - com) x f / rho
  status       TEXT NOT NULL DEFAULT 'pending'
               CHECK (status IN ('pending', 'running', 'done', 'exhausted', 'failed', 'interrupted')),
  error        TEXT NOT NULL DEFAULT '',  -- one line: the error of 'failed', the reason of 'exhausted'
  updated_at   TEXT NOT NULL      -- UTC ISO-8601 of the last upsert / status change
);

-- One planner invocation: everything that shaped its results.
CREATE TABLE runs (
  id          INTEGER PRIMARY KEY,
  robot_id    INTEGER NOT NULL REFERENCES robots(id),
  params      TEXT NOT NULL CHECK (json_valid(params)),  -- every setting: mu, cone_edges, tolerances, map files...
  seed        INTEGER NOT NULL,   -- uint64 seed stored as its int64 bit pattern
  threads     INTEGER NOT NULL DEFAULT 0,
  version     TEXT NOT NULL,      -- bigrasp version
  git_sha     TEXT NOT NULL,
  host        TEXT NOT NULL,
  cpu         TEXT NOT NULL,
  started_at  TEXT NOT NULL,      -- UTC ISO-8601
  finished_at TEXT,               -- NULL while running (or after a crash)
  stats       TEXT CHECK (stats IS NULL OR json_valid(stats))  -- run summary, set by FinishRun
);

-- Per run and object: the counters behind the paper's Table I. Averages are derived:
--   planning one bimanual grasp     = planning_time_s / valid_grasps
--   bi-grasp candidates evaluated   = bimanual_candidates / valid_grasps
--   bi-grasps until a valid result  = bimanual_hypotheses / valid_grasps
--   per hypothesis: cluster         = cluster_time_s / cluster_count (wrench, collision likewise)
CREATE TABLE run_object_stats (
  run_id              INTEGER NOT NULL REFERENCES runs(id),
  object_id           INTEGER NOT NULL REFERENCES objects(id),
  attempts            INTEGER NOT NULL,  -- planner attempts made
  valid_grasps        INTEGER NOT NULL,  -- grasps stored
  bimanual_candidates INTEGER NOT NULL,  -- two-hand candidates (pairs of single-hand candidates) evaluated
  bimanual_hypotheses INTEGER NOT NULL,  -- bimanual grasps generated (IK solved), valid or not
  planning_time_s     REAL NOT NULL,     -- sum of per-attempt planning times (thread-seconds)
  cluster_count       INTEGER NOT NULL,
  cluster_time_s      REAL NOT NULL,
  wrench_count        INTEGER NOT NULL,
  wrench_time_s       REAL NOT NULL,
  collision_count     INTEGER NOT NULL,
  collision_time_s    REAL NOT NULL,
  extra               TEXT NOT NULL DEFAULT '{}' CHECK (json_valid(extra)),
  PRIMARY KEY (run_id, object_id)
);

-- One valid bimanual grasp. attempt is the planner's deterministic attempt index: a resumed run
-- skips attempts already stored, and UNIQUE (run_id, object_id, attempt) makes a repeat a no-op.
-- The grasp's robot is runs.robot_id of its run: joints and contacts are decoded with that robot's
-- joint_names and contact_links. Blob layouts (all little-endian): docs/database.md, "Blob layouts".
CREATE TABLE grasps (
  id        INTEGER PRIMARY KEY,
  run_id    INTEGER NOT NULL REFERENCES runs(id),
  object_id INTEGER NOT NULL REFERENCES objects(id),
  attempt   INTEGER NOT NULL CHECK (attempt >= 0),
  -- X_OL: left grasp frame (GCP L) in O
  left_x REAL NOT NULL, left_y REAL NOT NULL, left_z REAL NOT NULL,
  left_qw REAL NOT NULL, left_qx REAL NOT NULL, left_qy REAL NOT NULL, left_qz REAL NOT NULL,
  -- X_OR: right grasp frame (GCP R) in O
  right_x REAL NOT NULL, right_y REAL NOT NULL, right_z REAL NOT NULL,
  right_qw REAL NOT NULL, right_qx REAL NOT NULL, right_qy REAL NOT NULL, right_qz REAL NOT NULL,
  -- X_OC: Center of Arms in O
  coa_x REAL NOT NULL, coa_y REAL NOT NULL, coa_z REAL NOT NULL,
  coa_qw REAL NOT NULL, coa_qx REAL NOT NULL, coa_qy REAL NOT NULL, coa_qz REAL NOT NULL,
  -- joint values (rad or m), both arms + closed fingers: float64[n] in the order of robots.joint_names
  joints          BLOB NOT NULL CHECK (typeof(joints) = 'blob' AND length(joints) % 8 = 0),
  epsilon         REAL NOT NULL,   -- wrench-space quality (grasp layer's definition)
  gws_volume      REAL NOT NULL,   -- grasp wrench space hull volume; 0 = not computed (plan without --gws-volume)
  manip_left      REAL NOT NULL,   -- manipulability of the left arm at the grasp
  manip_right     REAL NOT NULL,
  cluster_volume  REAL NOT NULL,   -- 6D manipulability cluster volume (m^3 rad^3), > 0
  cluster_extents BLOB NOT NULL CHECK (typeof(cluster_extents) = 'blob' AND length(cluster_extents) = 96),
      -- float64[12] [lo_x, hi_x, lo_y, hi_y, lo_z, hi_z, lo_roll, hi_roll, lo_pitch, hi_pitch, lo_yaw, hi_yaw]:
      -- the cluster's bounds as offsets from X_OC along the CoA frame's axes (m, rad), lo <= 0 <= hi
  left_candidate  INTEGER,         -- planner's single-hand candidate indices (NULL if not recorded)
  right_candidate INTEGER,
  -- schema 3 (the last columns, where ALTER TABLE ADD COLUMN puts them on a migrated file):
  left_kind  TEXT NOT NULL DEFAULT 'medial' CHECK (left_kind IN ('medial', 'palm')),
  right_kind TEXT NOT NULL DEFAULT 'medial' CHECK (right_kind IN ('medial', 'palm')),
  rest_pose  INTEGER CHECK (rest_pose IS NULL OR rest_pose >= 0),  -- rest_poses.pose of the object
  -- schema 4: the finger/palm contacts, 27 bytes each (stored order): hand uint8 ('L' = 76 or
  -- 'R' = 82), link uint16 (index into robots.contact_links), p_OQ_O float32[3] (m), n_O float32[3]
  -- (outward unit surface normal). float32: each coordinate within 2^-24 of its magnitude
  -- (<= 0.06 um below 2 m); at least one contact (checked on insert and by db verify).
  contacts   BLOB NOT NULL CHECK (typeof(contacts) = 'blob' AND length(contacts) % 27 = 0),
  UNIQUE (run_id, object_id, attempt)
);
CREATE INDEX grasps_object_epsilon ON grasps (object_id, epsilon);

-- Quasi-static resting poses of an object on a horizontal plane (docs/objects.md): X_SO is the
-- object in the support frame S (z up, origin on the plane below the centre of mass).
CREATE TABLE rest_poses (
  object_id   INTEGER NOT NULL REFERENCES objects(id),
  pose        INTEGER NOT NULL CHECK (pose >= 0),   -- index, most probable first
  probability REAL NOT NULL CHECK (probability >= 0 AND probability <= 1),
  x REAL NOT NULL, y REAL NOT NULL, z REAL NOT NULL,
  qw REAL NOT NULL, qx REAL NOT NULL, qy REAL NOT NULL, qz REAL NOT NULL,
  PRIMARY KEY (object_id, pose)
);

-- schema 5: the physics check of a stored grasp (bigrasp validate / plan --validate; docs/physics.md).
-- One verdict per (grasp, protocol). holds: in every one of the 6 push directions the object moved
-- < hold_m and turned < hold_rad (params.protocol); holds_strict: the same under strict_m / strict_rad;
-- slip_m / slip_rad: the worst displacement (m) and rotation (rad) over the directions (a direction
-- stops once the object is drop_m away, so larger slips read as about drop_m); worst_direction:
-- '+x', '-x', '+y', '-y', '+z', '-z' of O, '' when the simulation stopped before the push (reason
-- says why: 'penetrating start: ...', a MuJoCo error); sim_s: simulated seconds; params: the
-- protocol, the model's parameters, the convex pieces' method and the object's mass (JSON).
CREATE TABLE physics (
  grasp_id        INTEGER NOT NULL REFERENCES grasps(id),
  protocol        TEXT NOT NULL,
  holds           INTEGER NOT NULL CHECK (holds IN (0, 1)),
  holds_strict    INTEGER NOT NULL CHECK (holds_strict IN (0, 1)),
  slip_m          REAL NOT NULL CHECK (slip_m >= 0),
  slip_rad        REAL NOT NULL CHECK (slip_rad >= 0),
  worst_direction TEXT NOT NULL CHECK (worst_direction IN ('', '+x', '-x', '+y', '-y', '+z', '-z')),
  sim_s           REAL NOT NULL CHECK (sim_s >= 0),
  reason          TEXT NOT NULL DEFAULT '',  -- why it does not hold, in words ('' when it holds)
  params          TEXT NOT NULL CHECK (json_valid(params)),
  PRIMARY KEY (grasp_id, protocol)
);

-- schema 5: convex pieces of an object mesh for the physics check (physics/convex_pieces.h), cached
-- per mesh file content, scale, load-time repair and method. pieces: uint32 piece count, per piece
-- uint32 vertex count and float64[3] per vertex (little-endian), in O (m).
CREATE TABLE convex_pieces (
  mesh_sha256 TEXT NOT NULL,
  scale       REAL NOT NULL,
  mesh_repair TEXT NOT NULL,   -- the repair options' description (runs.params "mesh_repair")
  method      TEXT NOT NULL,   -- the decomposition and its options
  pieces      BLOB NOT NULL,
  seconds     REAL NOT NULL,   -- computing time
  PRIMARY KEY (mesh_sha256, scale, mesh_repair, method)
);

-- The robots' name lists as rows, for sqlite3 / pandas users (the blobs themselves need a decoder:
-- plain SQL cannot turn bytes into a REAL; docs/database.md shows numpy's, and 'bigrasp db export'
-- writes every grasp with its joints and contacts expanded).
CREATE VIEW robot_joints AS
  SELECT r.id AS robot_id, CAST(j.key AS INTEGER) AS idx, j.value AS name
  FROM robots AS r, json_each(r.joint_names) AS j;
CREATE VIEW robot_links AS
  SELECT r.id AS robot_id, CAST(l.key AS INTEGER) AS idx, l.value AS name
  FROM robots AS r, json_each(r.contact_links) AS l;

-- Spatial index over the Center of Arms positions p_OC, one box per group of grasps of one object:
-- ids = the group's grasp ids, ascending, as decimal text separated by ',' (e.g. '12,40,41'); the
-- box contains the p_OC of each of them (R*Tree stores 32-bit floats rounded outwards, so queries
-- filter exactly on grasps.coa_* afterwards). The fourth dimension is the object: min_object =
-- max_object = object_id (exact up to 2^24, wider rounded above: readers also test object_id). Every grasp is in a group of its object whose box
-- contains its p_OC; an id may be in more than one group, and an id of a deleted grasp may stay
-- (readers merge and test every row). GraspDb writes groups of up to 32 grasps near each other
-- (docs/database.md, "The R*Tree"); the triggers, for every other writer, add a one-grasp group
-- per inserted or moved grasp. The R*Tree id is the group's own (no grasp id).
CREATE VIRTUAL TABLE grasps_coa_rtree USING rtree (id, min_x, max_x, min_y, max_y, min_z, max_z,
                                                   min_object, max_object, +object_id, +ids);

CREATE TRIGGER grasps_coa_rtree_insert AFTER INSERT ON grasps BEGIN
  INSERT INTO grasps_coa_rtree (min_x, max_x, min_y, max_y, min_z, max_z, min_object, max_object, object_id, ids)
  VALUES (NEW.coa_x, NEW.coa_x, NEW.coa_y, NEW.coa_y, NEW.coa_z, NEW.coa_z, NEW.object_id, NEW.object_id,
          NEW.object_id, CAST(NEW.id AS TEXT));
END;
CREATE TRIGGER grasps_coa_rtree_update AFTER UPDATE OF coa_x, coa_y, coa_z, object_id ON grasps BEGIN
  INSERT INTO grasps_coa_rtree (min_x, max_x, min_y, max_y, min_z, max_z, min_object, max_object, object_id, ids)
  VALUES (NEW.coa_x, NEW.coa_x, NEW.coa_y, NEW.coa_y, NEW.coa_z, NEW.coa_z, NEW.object_id, NEW.object_id,
          NEW.object_id, CAST(NEW.id AS TEXT));
END;

PRAGMA user_version = 7;
