// Shared helpers of the Python module (python/src/*.cc): the exception classes, numpy arrays that
// own a std::vector (no copy), and pose conversions. Frames and units as in the C++ layers
// (docs/notation.md): X_AB is frame B in frame A, a 4 x 4 homogeneous transform, metres, radians.
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <string>
#include <utility>
#include <vector>

#include "core/types.h"

namespace bigrasp::python {

namespace py = pybind11;

/// Creates bigrasp.Error and its subclasses on `m` and the translator of C++ exceptions.
void RegisterErrors(py::module_& m);
/// Raises bigrasp.ArgumentError (also a ValueError): a bad argument to a Python function, caught
/// before it reaches the C++ layers. `what` is the one-line message.
[[noreturn]] void ThrowArgument(const std::string& what);

void RegisterDatabase(py::module_& m);
void RegisterRobot(py::module_& m);
void RegisterOnline(py::module_& m);
void RegisterPlan(py::module_& m);

/// A numpy array of `shape` (row-major) over the vector's storage; the array owns the vector.
template <typename T>
py::array_t<T> TakeArray(std::vector<T>&& v, std::vector<py::ssize_t> shape) {
  auto* owned = new std::vector<T>(std::move(v));
  py::capsule owner(owned, [](void* p) { delete static_cast<std::vector<T>*>(p); });
  std::vector<py::ssize_t> strides(shape.size());
  py::ssize_t stride = sizeof(T);
  for (size_t i = shape.size(); i-- > 0;) {
    strides[i] = stride;
    stride *= shape[i];
  }
  return py::array_t<T>(shape, strides, owned->data(), owner);
}

/// 4 x 4 numpy array of a pose.
py::array_t<double> PoseArray(const Pose& X);
/// A pose from a 4 x 4 array (rotation orthonormal within 1e-6) or from 6 numbers (x, y, z, roll,
/// pitch, yaw: m, rad; the CLI's --object-pose). `what` names the argument in the error.
Pose PoseFromPython(const py::handle& value, const char* what);
/// A vector of n doubles from any sequence / array; `what` names the argument.
VecX VectorFromPython(const py::handle& value, int n, const char* what);

}  // namespace bigrasp::python
