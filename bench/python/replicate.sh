#!/usr/bin/env bash
# Usage: bench/python/replicate.sh BASE.db OUT.db OBJECTS REPLICAS
# A large grasp database from real planned grasps: OUT has OBJECTS objects (copies of BASE's first
# object's row, named <name>_000 ...), each with BASE's grasps REPLICAS times (attempt + r * 10^6),
# with their R*Tree rows (the schema's insert trigger), so that `bigrasp db verify` passes. The values repeat; the read cost of a
# row does not depend on them (the same columns, blobs of the same sizes).
set -euo pipefail
base=$1 out=$2 objects=$3 replicas=$4
rm -f "$out" "$out-wal" "$out-shm"
sqlite3 "$base" "PRAGMA wal_checkpoint(TRUNCATE);" >/dev/null
cp "$base" "$out"
sqlite3 "$out" <<SQL
PRAGMA journal_mode = OFF;
PRAGMA synchronous = OFF;
CREATE TEMP TABLE k(i INTEGER PRIMARY KEY);
WITH RECURSIVE c(i) AS (SELECT 0 UNION ALL SELECT i + 1 FROM c WHERE i + 1 < $objects) INSERT INTO k SELECT i FROM c;
CREATE TEMP TABLE r(i INTEGER PRIMARY KEY);
WITH RECURSIVE c(i) AS (SELECT 0 UNION ALL SELECT i + 1 FROM c WHERE i + 1 < $replicas) INSERT INTO r SELECT i FROM c;
CREATE TEMP TABLE src AS SELECT * FROM grasps;
CREATE TEMP TABLE obj AS SELECT * FROM objects ORDER BY id LIMIT 1;
DELETE FROM grasps;
DELETE FROM run_object_stats;
DELETE FROM objects;
INSERT INTO objects (id, name, mesh_path, mesh_sha256, scale, com_x, com_y, com_z, torque_scale, status, error, updated_at)
  SELECT k.i + 1, obj.name || printf('_%03d', k.i), obj.mesh_path, obj.mesh_sha256, obj.scale, obj.com_x, obj.com_y,
         obj.com_z, obj.torque_scale, obj.status, obj.error, obj.updated_at FROM k, obj;
INSERT INTO grasps (run_id, object_id, attempt, left_x, left_y, left_z, left_qw, left_qx, left_qy, left_qz,
  right_x, right_y, right_z, right_qw, right_qx, right_qy, right_qz, coa_x, coa_y, coa_z, coa_qw, coa_qx, coa_qy, coa_qz,
  joints, epsilon, gws_volume, manip_left, manip_right, cluster_volume, cluster_extents, left_candidate, right_candidate,
  left_kind, right_kind, rest_pose, contacts)
  SELECT s.run_id, k.i + 1, s.attempt + r.i * 1000000, s.left_x, s.left_y, s.left_z, s.left_qw, s.left_qx, s.left_qy,
    s.left_qz, s.right_x, s.right_y, s.right_z, s.right_qw, s.right_qx, s.right_qy, s.right_qz, s.coa_x, s.coa_y,
    s.coa_z, s.coa_qw, s.coa_qx, s.coa_qy, s.coa_qz, s.joints, s.epsilon, s.gws_volume, s.manip_left, s.manip_right,
    s.cluster_volume, s.cluster_extents, s.left_candidate, s.right_candidate, s.left_kind, s.right_kind, s.rest_pose,
    s.contacts
  FROM k, r, src AS s ORDER BY k.i, r.i, s.attempt;
SQL
sqlite3 "$out" "SELECT count(*) || ' grasps, ' || (SELECT count(*) FROM objects) || ' objects' FROM grasps;"
