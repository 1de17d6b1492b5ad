#pragma once
// Shared declarations of the binding files (one per library module).

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

namespace mot3d::python {

namespace py = pybind11;

void bind_geometry(py::module_& m);
void bind_track(py::module_& m);
void bind_eval(py::module_& m);
void bind_waymo(py::module_& m);

/// A float64 C-contiguous view of any real array (float32, float64, strided, ...): one copy at most.
using DoubleArray = py::array_t<double, py::array::c_style | py::array::forcecast>;

/// `obj` as a float64 array when it holds real numbers (any float, signed or unsigned integer dtype, any
/// strides); ValueError naming `what` for booleans, complex numbers, objects or anything numpy cannot
/// read as an array, which a silent cast would turn into numbers that were never given.
DoubleArray real_array(const py::handle& obj, const char* what);

/// Checks that `a` is (n, cols) and returns n; ValueError naming `what` and the shape otherwise.
py::ssize_t require_rows(const DoubleArray& a, py::ssize_t cols, const char* what);

}  // namespace mot3d::python
