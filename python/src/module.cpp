// The _mot3d extension: bindings over the C++ library, one file per module.

#include <sstream>

#include <fmt/format.h>

#include "bindings.hpp"
#include "mot3d/io/parse_error.hpp"

namespace mot3d::python {

DoubleArray real_array(const py::handle& obj, const char* what) {
  // The common case, a C-contiguous float64 array, is taken as it is (no conversion, no dtype lookups).
  if (py::isinstance<DoubleArray>(obj)) return py::reinterpret_borrow<DoubleArray>(obj);
  py::array a;
  try {
    a = py::array::ensure(obj);
  } catch (const py::error_already_set&) {
    a = py::array();
  }
  if (!a) throw py::value_error(fmt::format("{} must be an array of real numbers", what));
  const char kind = a.dtype().kind();
  if (kind != 'f' && kind != 'i' && kind != 'u') {
    throw py::value_error(fmt::format("{} must hold real numbers (a float or integer dtype), got dtype {}", what,
                                      std::string(py::str(a.dtype()))));
  }
  return DoubleArray::ensure(a);
}

py::ssize_t require_rows(const DoubleArray& a, py::ssize_t cols, const char* what) {
  if (a.ndim() != 2 || a.shape(1) != cols) {
    std::string shape = "(";
    for (py::ssize_t i = 0; i < a.ndim(); ++i) shape += fmt::format("{}{}", i ? ", " : "", a.shape(i));
    shape += a.ndim() == 1 ? ",)" : ")";
    throw py::value_error(fmt::format("{} must have shape (N, {}), got {}", what, cols, shape));
  }
  return a.shape(0);
}

}  // namespace mot3d::python

PYBIND11_MODULE(_mot3d, m) {
  namespace py = pybind11;
  m.doc() = "mot3d: real-time 3D multi-object tracking (AB3DMOT) and 3D MOT evaluation (C++ core)";
  // mot3d.ParseError: a ValueError carrying file, line and column of the bad input.
  static py::exception<mot3d::io::ParseError> parse_error(m, "ParseError", PyExc_ValueError);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const mot3d::io::ParseError& e) {
      py::object err = py::reinterpret_borrow<py::object>(parse_error.ptr())(e.what());
      err.attr("file") = e.file();
      err.attr("line") = e.line();
      err.attr("column") = e.column();
      err.attr("reason") = e.message();
      PyErr_SetObject(parse_error.ptr(), err.ptr());
    }
  });
  mot3d::python::bind_geometry(m);
  mot3d::python::bind_track(m);
  mot3d::python::bind_waymo(m);
  mot3d::python::bind_eval(m);
}
