"""bigrasp: bimanual grasp databases from Python (docs/python.md).

The module wraps bigrasp's C++ layers (not its CLI): the grasp database, robot profiles with their
kinematics, the online query and whole-body solve, and the planner.

    import bigrasp
    db = bigrasp.Database("out/armar3_vase.db")
    g = db.grasps(object="vase")          # a Grasps record of numpy arrays
    g.X_OL.shape, g.joints.shape          # (N, 4, 4), (N, len(g.joint_names))

Frames (docs/notation.md): X_AB is frame B in frame A as a 4 x 4 homogeneous transform; O is the
object, L / R the left / right grasp frames, C the Center of Arms, B the robot base. Metres, radians.

Errors raise bigrasp.Error subclasses whose message is the CLI's one line (docs/errors.md):
DatabaseError (StorageError), RobotError, MeshError, ReachMapError, QueryError, PlanError,
ArgumentError (also a ValueError) and InternalError (a bug).
"""

import enum
import json
import math
import os

try:
    import numpy as np
except ImportError:  # the arrays need numpy; opening a database, robots and reprs do not
    np = None

from ._bigrasp import (  # noqa: F401  (re-exported)
    SCHEMA_VERSION,
    ArgumentError,
    Chain,
    DatabaseError,
    Error,
    InternalError,
    MeshError,
    PlanError,
    QueryError,
    ReachMap,
    ReachMapError,
    Robot,
    RobotError,
    StorageError,
    __version__,
    _Database,
    _plan,
    _pose_matrix,
    _query,
    _solve,
)

__all__ = [
    "Database", "Grasps", "Contacts", "Object", "Run", "Robot", "Chain", "ReachMap", "query", "solve",
    "QueryResult", "Solution", "SolveStatus", "plan", "PlanSummary", "Error", "DatabaseError", "StorageError",
    "RobotError", "MeshError", "ReachMapError", "QueryError", "PlanError", "ArgumentError", "InternalError",
    "KINDS", "SCHEMA_VERSION",
]

#: Candidate kinds of Grasps.left_kind / right_kind: 0 = the paper's medial-axis power grasp,
#: 1 = a palm pressed on a face too big for one hand (docs/objects.md, "Palm candidates").
KINDS = ("medial", "palm")


def _plural(n, word):
    return f"{n} {word}{'' if n == 1 else 's'}"


class Object:
    """An object row of a database: name, mesh, scale, status ('done', 'exhausted', ...)."""

    __slots__ = ("id", "name", "mesh_path", "mesh_sha256", "scale", "com", "torque_scale", "status", "error",
                 "updated_at", "grasps")

    def __init__(self, d, grasps=0):
        for k in self.__slots__[:-1]:
            setattr(self, k, d[k])
        self.grasps = grasps

    def __repr__(self):
        err = f", {self.error!r}" if self.error else ""
        return f"<bigrasp.Object {self.name!r}: {self.status}{err}, {_plural(self.grasps, 'grasp')}, mesh {self.mesh_path!r}>"


class Run:
    """A planner run: its robot, seed, parameters (the run's identity) and provenance."""

    __slots__ = ("id", "robot_id", "robot", "seed", "threads", "params", "version", "git_sha", "host", "cpu",
                 "started_at", "finished_at", "stats")

    def __init__(self, d, robot_names):
        self.id = d["id"]
        self.robot_id = d["robot_id"]
        self.robot = robot_names.get(d["robot_id"], "")
        self.seed = d["seed"]
        self.threads = d["threads"]
        self.params = json.loads(d["params_json"])
        for k in ("version", "git_sha", "host", "cpu", "started_at", "finished_at"):
            setattr(self, k, d[k])
        self.stats = json.loads(d["stats_json"]) if d["stats_json"] else None

    def __repr__(self):
        state = f"finished {self.finished_at}" if self.finished_at else "not finished"
        return f"<bigrasp.Run {self.id}: robot {self.robot!r}, seed {self.seed}, started {self.started_at}, {state}>"


class Contacts:
    """The contacts of a Grasps selection as flat arrays (m rows, grouped by grasp in grasp order).

    grasp: row of the contact's grasp in the Grasps arrays; hand: 'L' (76) or 'R' (82) as uint8;
    link: index into links (the contact link names); p_O, n_O: point and outward unit normal of the
    object surface in O (m x 3 float32, as stored: each coordinate within 2^-24 of its magnitude).
    """

    __slots__ = ("grasp", "hand", "link", "links", "p_O", "n_O")

    def __init__(self, c):
        self.grasp = c["contact_grasp"]
        self.hand = c["contact_hand"]
        self.link = c["contact_link"]
        self.links = list(c["contact_links"])
        self.p_O = c["contact_p_O"]
        self.n_O = c["contact_n_O"]

    def __len__(self):
        return len(self.grasp)

    def of(self, row):
        """The slice of the contacts of grasp `row` (contacts are stored grouped by grasp)."""
        lo, hi = np.searchsorted(self.grasp, [row, row + 1])
        return slice(int(lo), int(hi))

    def __repr__(self):
        return f"<bigrasp.Contacts: {len(self)} contacts on {_plural(len(self.links), 'link')}>"


class Grasps:
    """Bimanual grasps as numpy arrays, one row per grasp (Database.grasps).

    id, run_id, object_id, attempt: int64 (N); X_OL, X_OR, X_OC: (N, 4, 4) left / right grasp frame
    and Center of Arms in the object frame O; joints: (N, len(joint_names)) float64, both arms and
    the closed fingers (rad or m); epsilon, gws_volume, manip_left, manip_right, cluster_volume:
    float64 (N); cluster_extents: (N, 12) [lo_x, hi_x, lo_y, hi_y, lo_z, hi_z, lo_roll, ..., hi_yaw]
    offsets from X_OC along C's axes (m, rad); left_kind, right_kind: int8 indices into KINDS;
    left_candidate, right_candidate, rest_pose: int64, -1 = none; holds: int8 physics verdict under
    `protocol` (1 held, 0 did not, -1 not checked), slip_m / slip_rad its worst slip (NaN if none);
    contacts: Contacts. object_names maps object ids to names.
    """

    _ARRAYS = ("id", "run_id", "object_id", "attempt", "X_OL", "X_OR", "X_OC", "joints", "epsilon", "gws_volume",
               "manip_left", "manip_right", "cluster_volume", "cluster_extents", "left_kind", "right_kind",
               "left_candidate", "right_candidate", "rest_pose", "holds", "slip_m", "slip_rad")

    def __init__(self, columns, object_names, protocol, with_contacts):
        for k in self._ARRAYS:
            setattr(self, k, columns[k])
        self.joint_names = list(columns["joint_names"])
        self.object_names = object_names
        self.protocol = protocol
        self.contacts = Contacts(columns) if with_contacts else None

    def __len__(self):
        return len(self.id)

    def joint(self, name):
        """The column of joint `name` (N values)."""
        try:
            return self.joints[:, self.joint_names.index(name)]
        except ValueError:
            raise ArgumentError(f"Grasps.joint: no joint named {name!r} (joint_names has "
                                f"{len(self.joint_names)})") from None

    def joint_map(self, row):
        """{joint name: value} of grasp `row`: what Robot.fk / Robot.configuration accept."""
        return dict(zip(self.joint_names, self.joints[row].tolist()))

    def row(self, grasp_id):
        """The row of grasp id `grasp_id` in these arrays."""
        hits = np.flatnonzero(self.id == grasp_id)
        if len(hits) == 0:
            raise ArgumentError(f"Grasps.row: grasp {grasp_id} is not in this selection")
        return int(hits[0])

    def __repr__(self):
        objs = sorted({self.object_names.get(int(i), str(i)) for i in np.unique(self.object_id)})
        shown = ", ".join(repr(o) for o in objs[:3]) + (", ..." if len(objs) > 3 else "")
        contacts = f", {len(self.contacts)} contacts" if self.contacts is not None else ""
        return (f"<bigrasp.Grasps: {_plural(len(self), 'grasp')} of {_plural(len(objs), 'object')}"
                f"{' (' + shown + ')' if objs else ''}, {_plural(len(self.joint_names), 'joint')}{contacts}>")


class Database:
    """A grasp database (SQLite; docs/database.md), opened read-only unless writable=True.

    Database(path) raises DatabaseError with the CLI's message for a missing file, a file that is not
    a bigrasp database, another schema version (older files: `bigrasp db migrate` or writable=True
    migrates in place) or damaged schema pages. Use it as a context manager or call close().
    """

    def __init__(self, path, writable=False):
        self._db = _Database(os.fspath(path), bool(writable))
        self.path = os.fspath(path)

    def close(self):
        """Closes the connection (later calls raise DatabaseError)."""
        self._db.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def info(self):
        """Counts: schema_version, file_bytes, robots, objects, runs, grasps, contacts, grasps_per_object."""
        return self._db.info()

    @property
    def schema_version(self):
        """The file's schema version: always this bigrasp's (SCHEMA_VERSION): an older file is refused
        read-only and migrated by writable=True."""
        return SCHEMA_VERSION

    @property
    def objects(self):
        """The objects (Object records) in id order, with their grasp counts."""
        counts = self._db.grasp_counts()
        return [Object(d, counts.get(d["id"], 0)) for d in self._db.objects()]

    @property
    def statuses(self):
        """{object name: status} ('pending', 'running', 'done', 'failed', 'exhausted', 'interrupted')."""
        return {d["name"]: d["status"] for d in self._db.objects()}

    @property
    def robots(self):
        """The robot rows: id, name, profile hashes, the profile itself (dict)."""
        out = []
        for r in self._db.robots():
            r = dict(r)
            r["profile"] = json.loads(r.pop("profile_json"))
            out.append(r)
        return out

    @property
    def runs(self):
        """The runs (Run records) in id order."""
        names = {r["id"]: r["name"] for r in self._db.robots()}
        return [Run(d, names) for d in self._db.runs()]

    def _object_id(self, name):
        if name is None:
            return None
        d = self._db.find_object(str(name))
        if d is None:
            raise QueryError(f"read grasps from '{self.path}': no object named '{name}'")
        return d["id"]

    def grasps(self, object=None, min_epsilon=None, holds=None, run=None, protocol="dexgraspbench", contacts=True):
        """The grasps as a Grasps record of numpy arrays, in (run, object, attempt) order.

        object: an object name (default: every object); min_epsilon: only epsilon >= it; holds: True =
        only grasps that held in the physics check (bigrasp validate) under `protocol`, False = only
        those checked that did not, None = all (a filter on verdicts that were never computed raises
        DatabaseError); run: a run id; contacts: also the contacts (flat arrays). Grasps of robots with
        different joints cannot share one joints array: select a run or object then.
        """
        if holds is not None and not (isinstance(holds, bool) or (np is not None and isinstance(holds, np.bool_))):
            raise ArgumentError(f"Database.grasps: holds must be True, False or None, not {holds!r}")
        cols = self._db.columns(self._object_id(object), None if run is None else int(run),
                                None if min_epsilon is None else float(min_epsilon),
                                None if holds is None else bool(holds), str(protocol), bool(contacts))
        names = {d["id"]: d["name"] for d in self._db.objects()}
        return Grasps(cols, names, protocol, contacts)

    def grasp(self, grasp_id):
        """One grasp as a dict in the layout of `db export --format json` (plus 4 x 4 matrices), or None."""
        return self._db.grasp(int(grasp_id))

    def physics(self, object=None, protocol=""):
        """Physics verdicts (dicts: grasp_id, protocol, holds, holds_strict, slip_m, slip_rad,
        worst_direction, sim_s, reason, params_json) of an object's grasps (or all), by grasp id."""
        return self._db.physics(self._object_id(object), str(protocol))

    def rest_poses(self, object):
        """The object's resting poses (plan --rest): dicts pose, probability, X_SO (4 x 4)."""
        return self._db.rest_poses(self._object_id(object))

    def verify(self):
        """`bigrasp db verify`: one line per problem, [] if the database is sound."""
        return self._db.verify()

    def __repr__(self):
        if self._db.closed:
            return f"<bigrasp.Database '{self.path}' (closed)>"
        i = self._db.info()
        return (f"<bigrasp.Database '{self.path}': schema {i['schema_version']}, {_plural(i['objects'], 'object')}, "
                f"{_plural(i['runs'], 'run')}, {_plural(i['grasps'], 'grasp')}, {_plural(i['contacts'], 'contact')}>")


def _db_path(db):
    if isinstance(db, Database):
        return db.path
    if isinstance(db, (str, os.PathLike)):
        return os.fspath(db)
    raise ArgumentError(f"expected a bigrasp.Database or a path, not {type(db).__name__}")


def _robot(robot):
    if isinstance(robot, Robot):
        return robot
    if isinstance(robot, (str, os.PathLike)):
        return Robot(os.fspath(robot))
    raise ArgumentError(f"expected a bigrasp.Robot or a profile path, not {type(robot).__name__}")


def _base_map(base_map, robot):
    if isinstance(base_map, ReachMap):
        return base_map
    if isinstance(base_map, (str, os.PathLike)):
        return ReachMap(os.fspath(base_map), robot, "base")
    raise ArgumentError(f"base_map: expected a bigrasp.ReachMap or a path, not {type(base_map).__name__}")


def _object_in_base(object_pose, base_pose):
    """X_BO from the object pose (in B, or in W when base_pose = (x, y, yaw) gives X_WB), as the CLI."""
    if base_pose is None:
        return object_pose
    b = np.asarray(base_pose, dtype=float)
    if b.shape != (3,):
        raise ArgumentError(f"base_pose: expected 3 numbers (x y yaw), got shape {b.shape}")
    X_WB = _pose_matrix([b[0], b[1], 0.0, 0.0, 0.0, b[2]], "base_pose")
    return np.linalg.inv(X_WB) @ _pose_matrix(object_pose, "object_pose")


class QueryResult:
    """The reachable grasps of query(), best first: arrays grasp_id, attempt, score, epsilon,
    manip_left, manip_right, cluster_volume, reachable_probes, best_count, X_BC ((n, 4, 4): the
    Center of Arms each needs, in B); probes per grasp; stats (object_grasps, candidates, reachable,
    rtree_used, seconds); rest_poses / rest_line: the resting-pose rule's choice (docs/query.md)."""

    def __init__(self, d, object):
        self.object = object
        for k, v in d.items():
            setattr(self, k, v)

    def __len__(self):
        return len(self.grasp_id)

    def __repr__(self):
        s = self.stats
        return (f"<bigrasp.QueryResult {self.object!r}: {s['reachable']} of {s['object_grasps']} grasps reachable, "
                f"{len(self)} returned, {1e3 * s['seconds']:.1f} ms>")


def query(db, robot, object, object_pose, base_map, base_pose=None, min_epsilon=None, holds=False,
          holds_protocol="dexgraspbench", top=10, probes=45, min_count=1, free_xy=False, use_rtree=True,
          rest_tolerance=math.radians(10)):
    """The stored grasps of `object` the robot reaches at `object_pose`, ranked (as `bigrasp query`).

    db: Database or path; robot: Robot or profile path; object_pose: X_BO (4 x 4, or x y z roll pitch
    yaw) in the base frame B, or in the world W when base_pose = (x, y, yaw) is the platform's pose
    X_WB; base_map: ReachMap (chain 'base') or its path. holds: only grasps that held in the physics
    check under holds_protocol. top: hits returned (0 = all); probes, min_count, free_xy, use_rtree
    as the CLI's --probes, --min-count, --free-xy, --no-rtree; rest_tolerance (rad) as --rest-tolerance.
    Returns a QueryResult; raises QueryError for an unknown object, ReachMapError for a map of
    another robot or chain.
    """
    robot = _robot(robot)
    X_BO = _object_in_base(object_pose, base_pose)
    r = _query(_db_path(db), robot, str(object), X_BO, _base_map(base_map, robot),
               None if min_epsilon is None else float(min_epsilon), holds_protocol if holds else None,
               int(top), int(probes), int(min_count), bool(free_xy), bool(use_rtree), float(rest_tolerance))
    return QueryResult(r, object)


class SolveStatus(str, enum.Enum):
    """Outcome of solve(): as `bigrasp query --solve` (exit 0 / 2 / 5)."""
    SOLVED = "solved"
    NOT_REACHED = "not_reached"
    IN_COLLISION = "in_collision"


class Solution:
    """The whole-body configuration of one grasp (solve()): status (SolveStatus), solved, q (the
    robot configuration, Robot.joint_names order), joints {name: value} (base chain, arms, fingers),
    errors (hand position / rotation errors by FK, m / rad), coa_shift, rounds, collision_check
    ('checked', 'off', 'not_checked'), collisions (link pairs when in collision), stored_fingers,
    starts_tried, colliding_starts, grasp_id."""

    def __init__(self, d):
        for k, v in d.items():
            setattr(self, k, v)
        self.status = SolveStatus(d["status"])
        self.solved = self.status is SolveStatus.SOLVED

    def __repr__(self):
        e = self.errors
        return (f"<bigrasp.Solution grasp {self.grasp_id}: {self.status.value}, hand errors "
                f"{1e3 * max(e['left_position_m'], e['right_position_m']):.2f} mm, collision check "
                f"{self.collision_check}, {len(self.joints)} joints>")


def solve(db, robot, object, object_pose, grasp=None, base_map=None, base_pose=None, collision_check=True,
          object_mesh=None, seed=1, starts=25, min_epsilon=None, holds=False, holds_protocol="dexgraspbench"):
    """The whole-body configuration for one stored grasp at `object_pose` (the paper's online IK, as
    `bigrasp query --solve`): the base chain and both arms solved so that both hands sit on the grasp,
    then the final collision check against the object mesh (collision_check=False skips it;
    object_mesh replaces the database's mesh path). grasp: a grasp id, or None for the best grasp of
    query() (then base_map is needed). Returns a Solution (status solved / not_reached / in_collision);
    raises QueryError when no grasp is reachable or the grasp is not the object's.
    """
    robot = _robot(robot)
    X_BO = _object_in_base(object_pose, base_pose)
    if grasp is None:
        if base_map is None:
            raise ArgumentError("solve: give grasp=ID, or base_map to pick the best reachable grasp")
        hits = query(db, robot, object, X_BO, base_map, min_epsilon=min_epsilon, holds=holds,
                     holds_protocol=holds_protocol, top=1)
        if len(hits) == 0:
            raise QueryError(f"query --solve: no reachable grasp of '{object}' for this object pose")
        grasp = int(hits.grasp_id[0])
    d = _solve(_db_path(db), robot, str(object), X_BO, int(grasp), bool(collision_check),
               "" if object_mesh is None else os.fspath(object_mesh), int(seed), int(starts))
    warning = d.pop("warning")
    if warning:
        import warnings
        warnings.warn(warning)
    return Solution(d)


class PlanSummary:
    """What plan() did: done, exhausted, failed, interrupted, not_started (object counts), grasps
    (stored for the planned objects), results (one dict per planned object: name, outcome, reason,
    run_id, object_id, grasps, planned, seconds, attempts, planning_time_s, table_one)."""

    def __init__(self, d):
        for k, v in d.items():
            setattr(self, k, v)

    def __repr__(self):
        return (f"<bigrasp.PlanSummary: {_plural(self.objects, 'object')}: {self.done} done, {self.exhausted} "
                f"exhausted, {self.failed} failed, {self.interrupted} interrupted, {self.not_started} not started; "
                f"{_plural(self.grasps, 'grasp')}>")


def plan(robot, objects, db, grasps=100, threads=0, seed=1, arms_map=None, reach=True, map_samples=0, palm=True,
         name=None, scale=1.0, max_attempts=None, patience=None, validate=False, save_arms_map=None, progress=None):
    """Plans bimanual grasps (Algorithm 1) into the database `db` (created if missing), as `bigrasp plan`.

    objects: one mesh file, a library (a folder of meshes or a JSON manifest), or a list of mesh
    files. The run's identity is the CLI's (robot, seed, options): the same call resumes an
    interrupted plan without duplicates, and the same seed gives the same grasps for any `threads`.
    arms_map: the arms reachability map file (built from map_samples samples if None, and saved to
    save_arms_map if given: pass that file as arms_map next time); reach=False plans without it (--no-reach); palm=False: medial candidates only (--no-palm); validate: keep only
    grasps that hold in the physics check. progress(event) is called in the caller's thread with a
    dict: kind ('info', 'progress', 'object'), line, and for 'object' the object's result. The GIL is
    released while planning; Ctrl-C stops the running attempts, stores them, marks the objects
    'interrupted' and raises KeyboardInterrupt (during the arms map build: within about 0.5 s, nothing
    written). A single mesh that cannot be planned raises (MeshError
    ...); in a library such an object is recorded 'failed' and the plan goes on. Returns a PlanSummary.
    """
    robot_path = robot.profile_path if isinstance(robot, Robot) else os.fspath(robot)
    if isinstance(objects, (str, os.PathLike)):
        p = os.fspath(objects)
        # A folder, a .json manifest or a name without a suffix is a library; any other file a mesh.
        suffix = os.path.splitext(p)[1].lower()
        single = os.path.isfile(p) and suffix != ".json" or (not os.path.exists(p) and suffix not in ("", ".json"))
        files, library = ([p], "") if single else ([], p)
    else:
        files, library = [os.fspath(o) for o in objects], ""
        if not files:
            raise ArgumentError("plan: objects is an empty list")
        if name is not None:
            raise ArgumentError("plan: name is for a single mesh")
    kw = {}
    if max_attempts is not None:
        kw["max_attempts"] = int(max_attempts)
    if patience is not None:
        kw["patience"] = int(patience)
    d = _plan(robot_path, files, library, _db_path(db), int(grasps), int(threads), int(seed),
              "" if arms_map is None else os.fspath(arms_map), bool(reach), int(map_samples), bool(palm),
              "" if name is None else str(name), float(scale), validate=bool(validate),
              save_arms_map="" if save_arms_map is None else os.fspath(save_arms_map), progress=progress, **kw)
    return PlanSummary(d)
