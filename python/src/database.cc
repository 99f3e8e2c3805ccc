// bigrasp._Database: one grasp database connection (db/grasp_db.h) for the Python module. The
// public class is bigrasp.Database (python/bigrasp/__init__.py), which turns these dicts and
// arrays into records. Grasp columns come from GraspDb::ReadColumns: one pass, no per-grasp record,
// each array handed to numpy without a copy. The GIL is released while SQLite reads; a mutex
// keeps two Python threads from using the one connection at once.
#include <cmath>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <utility>

#include "db/grasp_db.h"
#include "python/src/bindings.h"

namespace bigrasp::python {
namespace {

class PyDatabase {
 public:
  PyDatabase(const std::string& path, bool writable)
      : db_(std::make_unique<db::GraspDb>(
            db::GraspDb::Open(path, writable ? db::OpenMode::kReadWrite : db::OpenMode::kReadOnly))),
        path_(path) {}

  db::GraspDb& Get() {
    if (!db_) Fail("grasp db '", path_, "': the database is closed");
    return *db_;
  }
  std::mutex& mutex() { return mu_; }
  const std::string& path() const { return path_; }
  void Close() {
    std::lock_guard<std::mutex> lock(mu_);
    db_.reset();
  }
  bool closed() const { return !db_; }

 private:
  std::unique_ptr<db::GraspDb> db_;
  std::string path_;
  std::mutex mu_;
};

py::dict ObjectDict(const db::ObjectRecord& o) {
  py::dict d;
  d["id"] = o.id;
  d["name"] = o.name;
  d["mesh_path"] = o.mesh_path;
  d["mesh_sha256"] = o.mesh_sha256;
  d["scale"] = o.scale;
  d["com"] = py::make_tuple(o.p_OM_O.x(), o.p_OM_O.y(), o.p_OM_O.z());
  d["torque_scale"] = o.torque_scale;
  d["status"] = db::ObjectStatusName(o.status);
  d["error"] = o.error;
  d["updated_at"] = o.updated_at;
  return d;
}

py::dict PoseDict(const db::PoseRecord& p) {
  return py::dict(py::arg("xyz") = py::make_tuple(p.x, p.y, p.z),
                  py::arg("quaternion_wxyz") = py::make_tuple(p.qw, p.qx, p.qy, p.qz),
                  py::arg("matrix") = PoseArray(p.ToPose()));
}

// One grasp as `db export --format json` writes it (plus 4 x 4 matrices beside the quaternions).
py::dict GraspDict(const db::GraspRecord& g) {
  py::dict d;
  d["id"] = g.id;
  d["run_id"] = g.run_id;
  d["object_id"] = g.object_id;
  d["attempt"] = g.attempt;
  d["left"] = PoseDict(g.X_OL);
  d["right"] = PoseDict(g.X_OR);
  d["coa"] = PoseDict(g.X_OC);
  d["joints"] = g.joints;
  d["epsilon"] = g.epsilon;
  d["gws_volume"] = g.gws_volume;
  d["manip_left"] = g.manip_left;
  d["manip_right"] = g.manip_right;
  d["cluster_volume"] = g.cluster_volume;
  d["cluster_extents"] = std::vector<double>(g.cluster_extents.begin(), g.cluster_extents.end());
  d["left_candidate"] = g.left_candidate ? py::object(py::int_(*g.left_candidate)) : py::object(py::none());
  d["right_candidate"] = g.right_candidate ? py::object(py::int_(*g.right_candidate)) : py::object(py::none());
  d["left_kind"] = db::CandidateKindName(g.left_kind);
  d["right_kind"] = db::CandidateKindName(g.right_kind);
  d["rest_pose"] = g.rest_pose ? py::object(py::int_(*g.rest_pose)) : py::object(py::none());
  py::list contacts;
  for (const auto& c : g.contacts) {
    contacts.append(py::dict(py::arg("hand") = std::string(1, c.hand), py::arg("link") = c.link,
                             py::arg("p") = py::make_tuple(c.p_OQ_O.x(), c.p_OQ_O.y(), c.p_OQ_O.z()),
                             py::arg("n") = py::make_tuple(c.n_O.x(), c.n_O.y(), c.n_O.z())));
  }
  d["contacts"] = contacts;
  return d;
}

py::dict ColumnsDict(db::GraspColumns&& c) {
  const py::ssize_t n = c.n, nj = static_cast<py::ssize_t>(c.joint_names.size());
  const py::ssize_t m = static_cast<py::ssize_t>(c.contact_grasp.size());
  py::dict d;
  d["n"] = n;
  d["joint_names"] = c.joint_names;
  d["id"] = TakeArray(std::move(c.id), {n});
  d["run_id"] = TakeArray(std::move(c.run_id), {n});
  d["object_id"] = TakeArray(std::move(c.object_id), {n});
  d["attempt"] = TakeArray(std::move(c.attempt), {n});
  d["X_OL"] = TakeArray(std::move(c.X_OL), {n, 4, 4});
  d["X_OR"] = TakeArray(std::move(c.X_OR), {n, 4, 4});
  d["X_OC"] = TakeArray(std::move(c.X_OC), {n, 4, 4});
  d["joints"] = TakeArray(std::move(c.joints), {n, nj});
  d["epsilon"] = TakeArray(std::move(c.epsilon), {n});
  d["gws_volume"] = TakeArray(std::move(c.gws_volume), {n});
  d["manip_left"] = TakeArray(std::move(c.manip_left), {n});
  d["manip_right"] = TakeArray(std::move(c.manip_right), {n});
  d["cluster_volume"] = TakeArray(std::move(c.cluster_volume), {n});
  d["cluster_extents"] = TakeArray(std::move(c.cluster_extents), {n, db::kClusterExtents});
  d["left_kind"] = TakeArray(std::move(c.left_kind), {n});
  d["right_kind"] = TakeArray(std::move(c.right_kind), {n});
  d["left_candidate"] = TakeArray(std::move(c.left_candidate), {n});
  d["right_candidate"] = TakeArray(std::move(c.right_candidate), {n});
  d["rest_pose"] = TakeArray(std::move(c.rest_pose), {n});
  d["holds"] = TakeArray(std::move(c.holds), {n});
  d["slip_m"] = TakeArray(std::move(c.slip_m), {n});
  d["slip_rad"] = TakeArray(std::move(c.slip_rad), {n});
  d["contact_grasp"] = TakeArray(std::move(c.contact_grasp), {m});
  d["contact_hand"] = TakeArray(std::move(c.contact_hand), {m});
  d["contact_link"] = TakeArray(std::move(c.contact_link), {m});
  d["contact_links"] = c.contact_links;
  d["contact_p_O"] = TakeArray(std::move(c.contact_p_O), {m, 3});
  d["contact_n_O"] = TakeArray(std::move(c.contact_n_O), {m, 3});
  return d;
}

// Runs `body(db)` with the connection locked and the GIL released; returns its result.
template <typename F>
auto Locked(PyDatabase& self, F&& body) {
  py::gil_scoped_release release;
  std::lock_guard<std::mutex> lock(self.mutex());
  return body(self.Get());
}

}  // namespace

void RegisterDatabase(py::module_& m) {
  py::class_<PyDatabase>(m, "_Database", "One connection to a grasp database (use bigrasp.Database).")
      .def(py::init<const std::string&, bool>(), py::arg("path"), py::arg("writable") = false)
      .def_property_readonly("path", &PyDatabase::path)
      .def_property_readonly("closed", &PyDatabase::closed)
      .def("close", &PyDatabase::Close)
      .def("info",
           [](PyDatabase& self) {
             const db::DbInfo i = Locked(self, [](db::GraspDb& g) { return g.Info(); });
             py::dict d;
             d["path"] = i.path;
             d["schema_version"] = i.schema_version;
             d["file_bytes"] = i.file_bytes;
             d["robots"] = i.robots;
             d["objects"] = i.objects;
             d["runs"] = i.runs;
             d["grasps"] = i.grasps;
             d["contacts"] = i.contacts;
             py::dict per_object;
             for (const auto& o : i.object_list) per_object[py::str(o.object.name)] = o.grasps;
             d["grasps_per_object"] = per_object;
             return d;
           })
      .def("grasp_counts",
           [](PyDatabase& self) {
             const auto by_run = Locked(self, [](db::GraspDb& g) { return g.CountGraspsByRunObject(); });
             std::map<int64_t, int64_t> by_object;  // {object id: grasps}, an index count (no row read)
             for (const auto& [key, n] : by_run) by_object[key.second] += n;
             return by_object;
           })
      .def("objects",
           [](PyDatabase& self) {
             const auto list = Locked(self, [](db::GraspDb& g) { return g.ListObjects(); });
             py::list out;
             for (const auto& o : list) out.append(ObjectDict(o));
             return out;
           })
      .def("robots",
           [](PyDatabase& self) {
             const auto list = Locked(self, [](db::GraspDb& g) { return g.ListRobots(); });
             py::list out;
             for (const auto& r : list) {
               out.append(py::dict(py::arg("id") = r.id, py::arg("name") = r.name,
                                   py::arg("profile_sha256") = r.profile_sha256, py::arg("urdf_sha256") = r.urdf_sha256,
                                   py::arg("profile_json") = r.profile_json, py::arg("created_at") = r.created_at));
             }
             return out;
           })
      .def("runs",
           [](PyDatabase& self) {
             const auto list = Locked(self, [](db::GraspDb& g) { return g.ListRuns(); });
             py::list out;
             for (const auto& r : list) {
               py::dict d;
               d["id"] = r.id;
               d["robot_id"] = r.robot_id;
               d["params_json"] = r.params_json;
               d["seed"] = r.seed;
               d["threads"] = r.threads;
               d["version"] = r.version;
               d["git_sha"] = r.git_sha;
               d["host"] = r.host;
               d["cpu"] = r.cpu;
               d["started_at"] = r.started_at;
               d["finished_at"] = r.finished_at ? py::object(py::str(*r.finished_at)) : py::object(py::none());
               d["stats_json"] = r.stats_json ? py::object(py::str(*r.stats_json)) : py::object(py::none());
               out.append(d);
             }
             return out;
           })
      .def("find_object",
           [](PyDatabase& self, const std::string& name) -> py::object {
             const auto o = Locked(self, [&](db::GraspDb& g) { return g.FindObject(name); });
             if (!o) return py::none();
             return ObjectDict(*o);
           })
      .def(
          "columns",
          [](PyDatabase& self, std::optional<int64_t> object_id, std::optional<int64_t> run_id,
             std::optional<double> min_epsilon, std::optional<bool> holds, const std::string& protocol,
             bool contacts) {
            db::ColumnFilter f;
            f.object_id = object_id;
            f.run_id = run_id;
            f.min_epsilon = min_epsilon;
            f.holds = holds;
            f.protocol = protocol;
            f.contacts = contacts;
            if (min_epsilon && !std::isfinite(*min_epsilon))
              ThrowArgument("Database.grasps: min_epsilon must be a finite number");
            db::GraspColumns c = Locked(self, [&](db::GraspDb& g) { return g.ReadColumns(f); });
            return ColumnsDict(std::move(c));
          },
          py::arg("object_id") = py::none(), py::arg("run_id") = py::none(), py::arg("min_epsilon") = py::none(),
          py::arg("holds") = py::none(), py::arg("protocol") = "dexgraspbench", py::arg("contacts") = true)
      .def("grasp",
           [](PyDatabase& self, int64_t id) -> py::object {
             const auto g = Locked(self, [&](db::GraspDb& d) { return d.ReadGrasp(id); });
             if (!g) return py::none();
             return GraspDict(*g);
           })
      .def(
          "physics",
          [](PyDatabase& self, std::optional<int64_t> object_id, const std::string& protocol) {
            const auto v = Locked(self, [&](db::GraspDb& g) { return g.ReadPhysics(object_id, protocol); });
            py::list out;
            for (const auto& p : v) {
              py::dict d;
              d["grasp_id"] = p.grasp_id;
              d["protocol"] = p.protocol;
              d["holds"] = p.holds;
              d["holds_strict"] = p.holds_strict;
              d["slip_m"] = p.slip_m;
              d["slip_rad"] = p.slip_rad;
              d["worst_direction"] = p.worst_direction;
              d["sim_s"] = p.sim_s;
              d["reason"] = p.reason;
              d["params_json"] = p.params_json;
              out.append(d);
            }
            return out;
          },
          py::arg("object_id") = py::none(), py::arg("protocol") = "")
      .def("rest_poses",
           [](PyDatabase& self, int64_t object_id) {
             const auto v = Locked(self, [&](db::GraspDb& g) { return g.ReadRestPoses(object_id); });
             py::list out;
             for (const auto& r : v) {
               out.append(py::dict(py::arg("pose") = r.pose, py::arg("probability") = r.probability,
                                   py::arg("X_SO") = PoseArray(r.X_SO.ToPose())));
             }
             return out;
           })
      .def("verify", [](PyDatabase& self) { return Locked(self, [](db::GraspDb& g) { return g.Verify(); }); })
      .def("__repr__", [](const PyDatabase& self) {
        return "<bigrasp._Database '" + self.path() + "'" + (self.closed() ? " (closed)>" : ">");
      });
}

}  // namespace bigrasp::python
