// bigrasp.Error and its subclasses. Every C++ bigrasp::Error carries the CLI's one-line message
// "<operation> '<file>': <problem>" (docs/errors.md); the class is chosen from the operation the
// message starts with, so a caller can catch what it can handle (a missing database vs a bad
// robot profile) and still print the CLI's line.
#include <pybind11/pybind11.h>

#include <cmath>
#include <exception>
#include <string>

#include "core/error.h"
#include "core/pose.h"
#include "db/grasp_db.h"
#include "python/src/bindings.h"

namespace bigrasp::python {
namespace {

struct Classes {
  PyObject* error = nullptr;
  PyObject* database = nullptr;
  PyObject* storage = nullptr;
  PyObject* robot = nullptr;
  PyObject* mesh = nullptr;
  PyObject* reach_map = nullptr;
  PyObject* query = nullptr;
  PyObject* plan = nullptr;
  PyObject* argument = nullptr;
  PyObject* internal = nullptr;
};
Classes g;

PyObject* NewClass(py::module_& m, const char* name, PyObject* base, const char* doc) {
  const std::string full = std::string("bigrasp.") + name;
  PyObject* cls = PyErr_NewExceptionWithDoc(full.c_str(), doc, base, nullptr);
  if (!cls) throw py::error_already_set();
  m.add_object(name, py::handle(cls));
  return cls;
}

bool StartsWith(const std::string& s, const char* prefix) { return s.rfind(prefix, 0) == 0; }

// The class of a bigrasp::Error by the operation its message starts with (docs/errors.md).
PyObject* ClassOf(const std::string& m) {
  static const std::pair<const char*, PyObject* Classes::*> kTable[] = {
      {"open grasp db", &Classes::database},   {"read grasp", &Classes::database},
      {"insert grasps", &Classes::database},   {"count grasps", &Classes::database},
      {"export grasp db", &Classes::database}, {"grasp db", &Classes::database},
      {"query coa box", &Classes::database},   {"verify grasp db", &Classes::database},
      {"load profile", &Classes::robot},       {"robot '", &Classes::robot},
      {"load urdf", &Classes::robot},          {"urdf '", &Classes::robot},
      {"profile '", &Classes::robot},          {"load mesh", &Classes::mesh},
      {"mesh '", &Classes::mesh},              {"load reach map", &Classes::reach_map},
      {"reach", &Classes::reach_map},          {"query", &Classes::query},
      {"plan", &Classes::plan},                {"object library", &Classes::plan},
      {"read srdf", &Classes::robot},          {"grasp writer", &Classes::database},
      {"digest grasp db", &Classes::database}, {"base placement", &Classes::query},
      {"save reach map", &Classes::reach_map}, {"solve grasp", &Classes::query},
  };
  for (const auto& [prefix, member] : kTable) {
    if (StartsWith(m, prefix)) return g.*member;
  }
  return g.error;
}

}  // namespace

void ThrowArgument(const std::string& what) {
  PyErr_SetString(g.argument, what.c_str());
  throw py::error_already_set();
}

void RegisterErrors(py::module_& m) {
  g.error = NewClass(m, "Error", PyExc_RuntimeError,
                     "Every failure bigrasp reports: str(e) is the CLI's one-line message, naming the file "
                     "and the problem (docs/errors.md).");
  g.database = NewClass(m, "DatabaseError", g.error,
                        "A grasp database could not be opened or read: missing, not a bigrasp database, another "
                        "schema version, damaged rows.");
  g.storage = NewClass(m, "StorageError", g.database,
                       "The storage under a database failed (disk full, file size limit, I/O error); what was "
                       "committed stays committed.");
  g.robot = NewClass(m, "RobotError", g.error, "A robot profile or its URDF is missing or invalid.");
  g.mesh = NewClass(m, "MeshError", g.error, "An object mesh is missing, unreadable or unusable.");
  g.reach_map = NewClass(m, "ReachMapError", g.error,
                         "A reachability map is missing, damaged or was built for another robot or chain.");
  g.query = NewClass(m, "QueryError", g.error, "A query or whole-body solve got bad input (unknown object, ...).");
  g.plan = NewClass(m, "PlanError", g.error, "A plan got bad input (options, library).");
  PyObject* bases = PyTuple_Pack(2, g.error, PyExc_ValueError);
  g.argument = NewClass(m, "ArgumentError", bases,
                        "A bad argument to a bigrasp function (wrong shape, unknown name), also a ValueError.");
  Py_DECREF(bases);
  g.internal = NewClass(m, "InternalError", g.error,
                        "A broken internal invariant: a bug in bigrasp (please report it with the message).");
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const db::StorageError& e) {
      PyErr_SetString(g.storage, e.what());
    } catch (const Error& e) {
      PyErr_SetString(ClassOf(e.what()), e.what());
    } catch (const InternalError& e) {
      PyErr_SetString(g.internal, (std::string("internal error (a bug): ") + e.what()).c_str());
    }
  });
}

py::array_t<double> PoseArray(const Pose& X) {
  py::array_t<double> a({4, 4});
  auto r = a.mutable_unchecked<2>();
  const Eigen::Matrix4d M = X.matrix();
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) r(i, j) = M(i, j);
  return a;
}

Pose PoseFromPython(const py::handle& value, const char* what) {
  py::array_t<double, py::array::c_style | py::array::forcecast> a;
  try {
    a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(value);
  } catch (const py::error_already_set&) {
  }
  if (!a) ThrowArgument(std::string(what) + ": expected a 4 x 4 transform or 6 numbers (x y z roll pitch yaw)");
  if (a.ndim() == 1 && a.shape(0) == 6) {
    const double* v = a.data();
    for (int k = 0; k < 6; ++k) {
      if (!std::isfinite(v[k])) ThrowArgument(std::string(what) + ": not a finite number in " + py::str(value).cast<std::string>());
    }
    return PoseFromXyzRpy(Vec3(v[0], v[1], v[2]), Vec3(v[3], v[4], v[5]));
  }
  if (a.ndim() != 2 || a.shape(0) != 4 || a.shape(1) != 4)
    ThrowArgument(std::string(what) + ": expected a 4 x 4 transform or 6 numbers (x y z roll pitch yaw), got shape " +
                  py::str(py::tuple(py::cast(std::vector<py::ssize_t>(a.shape(), a.shape() + a.ndim())))).cast<std::string>());
  Eigen::Matrix4d M;
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) M(i, j) = a.at(i, j);
  if (!M.allFinite()) ThrowArgument(std::string(what) + ": not all finite");
  const Mat3 R = M.topLeftCorner<3, 3>();
  if ((R.transpose() * R - Mat3::Identity()).cwiseAbs().maxCoeff() > 1e-6 || R.determinant() < 0 ||
      (M.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).cwiseAbs().maxCoeff() > 1e-12)
    ThrowArgument(std::string(what) + ": not a rigid transform (rotation not orthonormal within 1e-6, or last row not 0 0 0 1)");
  Pose X = Pose::Identity();
  X.linear() = R;
  X.translation() = M.topRightCorner<3, 1>();
  return X;
}

VecX VectorFromPython(const py::handle& value, int n, const char* what) {
  py::array_t<double, py::array::c_style | py::array::forcecast> a;
  try {
    a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(value);
  } catch (const py::error_already_set&) {
  }
  if (!a || a.ndim() != 1 || a.shape(0) != n)
    ThrowArgument(std::string(what) + ": expected " + std::to_string(n) + " numbers" +
                  (a ? ", got shape " + py::str(py::tuple(py::cast(std::vector<py::ssize_t>(a.shape(), a.shape() + a.ndim())))).cast<std::string>() : std::string()));
  VecX v(n);
  for (int k = 0; k < n; ++k) v[k] = a.data()[k];
  if (!v.allFinite()) ThrowArgument(std::string(what) + ": not all finite");
  return v;
}

}  // namespace bigrasp::python
