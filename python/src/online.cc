// The online phase from Python (docs/query.md): bigrasp.ReachMap (a reachability map loaded for a
// robot and chain), bigrasp._query (RunQuery: which stored grasps the base map reaches at an object
// pose, ranked) and bigrasp._solve (SolveWholeBody: the whole-body configuration of one grasp, with
// the final collision check), as `bigrasp query` and `bigrasp query --solve` run them: the same
// options, the same resting-pose rule (query::SelectRestPoses), the same errors. The public
// functions bigrasp.query / bigrasp.solve (python/bigrasp/__init__.py) wrap the results.
#include <cmath>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "collision/scene_collision.h"
#include "core/error.h"
#include "core/hash.h"
#include "db/grasp_db.h"
#include "geometry/mesh.h"
#include "python/src/bindings.h"
#include "query/query.h"
#include "reach/robot_maps.h"

namespace bigrasp::python {
namespace {

struct PyReachMap {
  std::shared_ptr<const ReachMap> map;
  std::string path, chain;
  std::shared_ptr<const RobotProfile> robot;
};

// The database of a bigrasp.Database (its _Database) as a C++ GraspDb: the Python side passes the
// path; the online functions open their own read-only connection (cheap: no page is read until
// queried), so that a query never shares a connection with another Python thread.
db::GraspDb OpenForQuery(const std::string& path) { return db::GraspDb::Open(path, db::OpenMode::kReadOnly); }

py::dict HitsDict(const query::QueryResult& r, int probes) {
  const py::ssize_t n = static_cast<py::ssize_t>(r.hits.size());
  std::vector<int64_t> id(n), attempt(n), reachable(n), best_count(n);
  std::vector<double> score(n), eps(n), ml(n), mr(n), cv(n), X(16 * n);
  for (py::ssize_t i = 0; i < n; ++i) {
    const query::QueryHit& h = r.hits[i];
    id[i] = h.grasp_id;
    attempt[i] = h.attempt;
    reachable[i] = h.reachable_probes;
    best_count[i] = h.best_count;
    score[i] = h.score;
    eps[i] = h.epsilon;
    ml[i] = h.manip_left;
    mr[i] = h.manip_right;
    cv[i] = h.cluster_volume;
    const Eigen::Matrix4d M = h.X_BC.matrix();
    for (int a = 0; a < 4; ++a)
      for (int b = 0; b < 4; ++b) X[16 * i + 4 * a + b] = M(a, b);
  }
  py::dict d;
  d["object_id"] = r.object_id;
  d["grasp_id"] = TakeArray(std::move(id), {n});
  d["attempt"] = TakeArray(std::move(attempt), {n});
  d["score"] = TakeArray(std::move(score), {n});
  d["epsilon"] = TakeArray(std::move(eps), {n});
  d["manip_left"] = TakeArray(std::move(ml), {n});
  d["manip_right"] = TakeArray(std::move(mr), {n});
  d["cluster_volume"] = TakeArray(std::move(cv), {n});
  d["reachable_probes"] = TakeArray(std::move(reachable), {n});
  d["best_count"] = TakeArray(std::move(best_count), {n});
  d["X_BC"] = TakeArray(std::move(X), {n, 4, 4});
  d["probes"] = probes;
  d["stats"] = py::dict(py::arg("object_grasps") = r.stats.object_grasps, py::arg("candidates") = r.stats.candidates,
                        py::arg("reachable") = r.stats.reachable, py::arg("rtree_used") = r.stats.rtree_used,
                        py::arg("seconds") = r.stats.seconds);
  return d;
}

py::dict SolutionDict(const query::WholeBodySolution& s, bool collision_given) {
  py::dict d;
  d["status"] = query::SolveStatusName(s.status);
  d["grasp_id"] = s.grasp_id;
  std::vector<double> q(s.q_robot.data(), s.q_robot.data() + s.q_robot.size());
  d["q"] = TakeArray(std::move(q), {static_cast<py::ssize_t>(s.q_robot.size())});
  d["joints"] = s.joints;
  d["errors"] = py::dict(py::arg("left_position_m") = s.left_position_error,
                         py::arg("left_rotation_rad") = s.left_rotation_error,
                         py::arg("right_position_m") = s.right_position_error,
                         py::arg("right_rotation_rad") = s.right_rotation_error);
  d["coa_shift"] = py::dict(py::arg("position_m") = s.coa_shift_position, py::arg("rotation_rad") = s.coa_shift_rotation);
  d["rounds"] = s.rounds;
  d["collision_check"] = !collision_given ? "off" : s.collision_checked ? "checked" : "not_checked";
  py::list pairs;
  for (const auto& p : s.collisions) pairs.append(py::make_tuple(p.a, p.b));
  d["collisions"] = pairs;
  d["stored_fingers"] = s.stored_fingers;
  d["starts_tried"] = s.starts_tried;
  d["colliding_starts"] = s.colliding_starts;
  return d;
}

struct QueryArgs {
  std::string object;
  std::optional<double> min_epsilon;
  std::optional<std::string> holds_protocol;
  int top = 10, probes = 45;
  uint32_t min_count = 1;
  bool free_xy = false, use_rtree = true;
  double rest_tolerance = 10.0 * M_PI / 180;
};

query::QueryOptions Options(const QueryArgs& a) {
  if (a.probes < 1) ThrowArgument("query: probes must be >= 1");
  if (a.top < 0) ThrowArgument("query: top must be >= 0 (0 = all)");
  if (a.min_epsilon && !std::isfinite(*a.min_epsilon)) ThrowArgument("query: min_epsilon must be finite");
  if (!(a.rest_tolerance >= 0)) ThrowArgument("query: rest_tolerance must be >= 0 (rad)");
  query::QueryOptions o;
  o.object = a.object;
  o.min_epsilon = a.min_epsilon;
  o.holds_protocol = a.holds_protocol;
  o.top = a.top;
  o.probes = a.probes;
  o.min_count = a.min_count;
  o.free_xy = a.free_xy;
  o.use_rtree = a.use_rtree;
  return o;
}

const PyReachMap& BaseMap(const py::handle& h, const RobotProfile& robot) {
  const PyReachMap& m = h.cast<const PyReachMap&>();
  if (m.chain != "base")
    ThrowArgument("query: base_map '" + m.path + "' is the " + m.chain + " map; the query needs the base map "
                  "(bigrasp reach build --chain base)");
  if (m.robot->profile_sha256() != robot.profile_sha256() || m.robot->urdf_sha256() != robot.urdf_sha256())
    ThrowArgument("query: base_map '" + m.path + "' was loaded for robot '" + m.robot->profile_path() +
                  "', not for '" + robot.profile_path() + "'");
  return m;
}

}  // namespace

void RegisterOnline(py::module_& m) {
  py::class_<PyReachMap>(m, "ReachMap",
                         "A reachability map (bigrasp reach build) loaded for a robot: ReachMap(path, robot, "
                         "chain='base'). Load it once and pass it to query() / solve() for many object poses.")
      .def(py::init([](const std::string& path, const std::shared_ptr<RobotProfile>& robot, const std::string& chain) {
             const ReachChainKind kind = ParseReachChain(chain);
             py::gil_scoped_release release;
             auto map = std::make_shared<const ReachMap>(LoadRobotReachMap(path, *robot, kind));
             return PyReachMap{map, path, ReachChainName(kind), robot};
           }),
           py::arg("path"), py::arg("robot"), py::arg("chain") = "base")
      .def_property_readonly("path", [](const PyReachMap& r) { return r.path; }, "The map file.")
      .def_property_readonly("chain", [](const PyReachMap& r) { return r.chain; }, "'arms' or 'base'.")
      .def_property_readonly("cells", [](const PyReachMap& r) { return r.map->num_cells(); },
                             "Cells with a count (reached).")
      .def_property_readonly("samples", [](const PyReachMap& r) { return r.map->info().samples; }, "Samples drawn to build it.")
      .def_property_readonly("max_count", [](const PyReachMap& r) { return r.map->max_count(); }, "The largest cell count.")
      .def(
          "count",
          [](const PyReachMap& r, const py::handle& X_AB) { return r.map->Count(PoseFromPython(X_AB, "ReachMap.count(X_AB)")); },
          py::arg("X_AB"), "Samples counted in the cell of the pose X_AB (0 outside the grid).")
      .def("__repr__", [](const PyReachMap& r) {
        return "<bigrasp.ReachMap '" + r.path + "': " + r.chain + " chain of '" + r.robot->name() + "', " +
               std::to_string(r.map->num_cells()) + " cells, " + std::to_string(r.map->info().samples) + " samples>";
      });

  m.def(
      "_pose_matrix",
      [](const py::handle& value, const std::string& what) { return PoseArray(PoseFromPython(value, what.c_str())); },
      py::arg("value"), py::arg("what") = "pose",
      "X (4 x 4) from a 4 x 4 transform (checked rigid) or 6 numbers x y z roll pitch yaw (m, rad; "
      "R = Rz(yaw) Ry(pitch) Rx(roll), as the CLI's --object-pose).");
  m.def(
      "_query",
      [](const std::string& db_path, const std::shared_ptr<RobotProfile>& robot, const std::string& object,
         const py::handle& X_BO_in, const py::handle& base_map, std::optional<double> min_epsilon,
         std::optional<std::string> holds_protocol, int top, int probes, uint32_t min_count, bool free_xy,
         bool use_rtree, double rest_tolerance) {
        QueryArgs a{object, min_epsilon, holds_protocol, top, probes, min_count, free_xy, use_rtree, rest_tolerance};
        query::QueryOptions o = Options(a);
        const Pose X_BO = PoseFromPython(X_BO_in, "query(object_pose)");
        const PyReachMap& map = BaseMap(base_map, *robot);
        query::QueryResult r;
        query::RestPoseSelection rest;
        {
          py::gil_scoped_release release;
          const db::GraspDb gdb = OpenForQuery(db_path);
          rest = query::SelectRestPoses(gdb, X_BO.linear(), rest_tolerance, &o);
          r = query::RunQuery(gdb, *robot, *map.map, X_BO, o);
        }
        py::dict d = HitsDict(r, o.probes);
        d["rest_poses"] = o.rest_poses ? py::object(py::cast(*o.rest_poses)) : py::object(py::none());
        d["rest_line"] = rest.line;
        return d;
      },
      py::arg("db"), py::arg("robot"), py::arg("object"), py::arg("X_BO"), py::arg("base_map"),
      py::arg("min_epsilon") = py::none(), py::arg("holds_protocol") = py::none(), py::arg("top") = 10,
      py::arg("probes") = 45, py::arg("min_count") = 1, py::arg("free_xy") = false, py::arg("use_rtree") = true,
      py::arg("rest_tolerance") = 10.0 * M_PI / 180);

  m.def(
      "_solve",
      [](const std::string& db_path, const std::shared_ptr<RobotProfile>& robot, const std::string& object,
         const py::handle& X_BO_in, int64_t grasp_id, bool collision_check, const std::string& object_mesh,
         uint64_t seed, int starts) {
        const Pose X_BO = PoseFromPython(X_BO_in, "solve(object_pose)");
        if (starts < 1) ThrowArgument("solve: starts must be >= 1");
        query::WholeBodySolution s;
        std::string warning;
        bool collision_given = false;
        {
          py::gil_scoped_release release;
          const db::GraspDb gdb = OpenForQuery(db_path);
          const std::optional<db::ObjectRecord> obj = gdb.FindObject(object);
          if (!obj) Fail("query '", db_path, "': no object named '", object, "'");
          const std::optional<db::GraspRecord> g = gdb.ReadGrasp(grasp_id);
          if (!g || g->object_id != obj->id)
            Fail("query --solve: no grasp ", grasp_id, " of object '", object, "' in '", db_path, "'");
          std::unique_ptr<SceneCollision> collision;
          if (collision_check) {
            const TriangleMesh mesh_O = query::LoadObjectMesh(*obj, object_mesh);
            if (!object_mesh.empty() && !obj->mesh_sha256.empty() && Sha256File(object_mesh) != obj->mesh_sha256)
              warning = "object_mesh '" + object_mesh + "' differs from the mesh the database records for '" + object +
                        "' (sha256)";
            collision = std::make_unique<SceneCollision>(*robot, mesh_O);
            collision_given = true;
          }
          query::SolveOptions so;
          so.seed = seed;
          so.starts = starts;
          s = query::SolveWholeBody(*robot, *g, X_BO, so, collision.get());
        }
        py::dict d = SolutionDict(s, collision_given);
        d["warning"] = warning;
        return d;
      },
      py::arg("db"), py::arg("robot"), py::arg("object"), py::arg("X_BO"), py::arg("grasp"),
      py::arg("collision_check") = true, py::arg("object_mesh") = "", py::arg("seed") = 1, py::arg("starts") = 25);
}

}  // namespace bigrasp::python
