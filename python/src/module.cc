// The compiled part of the Python module: bigrasp._bigrasp. python/bigrasp/__init__.py imports it
// and adds the record classes (Database, Grasps, QueryResult, Solution, PlanSummary).
#include "core/version.h"
#include "db/grasp_db.h"
#include "python/src/bindings.h"

PYBIND11_MODULE(_bigrasp, m) {
  namespace py = pybind11;
  m.doc() = "bigrasp's C++ layers for Python (the compiled part; use the package bigrasp).";
  bigrasp::python::RegisterErrors(m);
  bigrasp::python::RegisterDatabase(m);
  bigrasp::python::RegisterRobot(m);
  bigrasp::python::RegisterOnline(m);
  bigrasp::python::RegisterPlan(m);
  m.attr("__version__") = bigrasp::Version() + " (" + bigrasp::GitSha() + ")";
  m.attr("SCHEMA_VERSION") = bigrasp::db::GraspDb::SchemaVersion();
}
