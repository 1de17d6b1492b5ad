// Bindings of geometry and assign: IoU helpers, pairwise matrices, linear assignment.

#include <cmath>
#include <string>

#include <fmt/format.h>

#include "bindings.hpp"
#include "mot3d/assign/linear_assignment.hpp"
#include "mot3d/geometry/overlap.hpp"

namespace mot3d::python {
namespace {

/// Box order of the 7 columns: AB3DMOT's (h, w, l, x, y, z, rot_y) or (x, y, z, yaw, l, w, h).
enum class BoxOrder { kHwlxyzr, kXyzylwh };

BoxOrder parse_order(const std::string& s) {
  if (s == "hwlxyzr" || s == "h,w,l,x,y,z,rot_y") return BoxOrder::kHwlxyzr;
  if (s == "xyzylwh" || s == "x,y,z,yaw,l,w,h") return BoxOrder::kXyzylwh;
  throw py::value_error(fmt::format("box_order must be \"hwlxyzr\" or \"xyzylwh\", got \"{}\"", s));
}

Box3D box_at(const double* r, BoxOrder o) {
  if (o == BoxOrder::kHwlxyzr) return Box3D{r[3], r[4], r[5], r[6], r[2], r[1], r[0]};
  return Box3D{r[0], r[1], r[2], r[3], r[4], r[5], r[6]};
}

std::vector<Box3D> boxes_of(const py::object& obj, BoxOrder o, const char* what) {
  const DoubleArray a = real_array(obj, what);
  const py::ssize_t n = require_rows(a, 7, what);
  std::vector<Box3D> out(static_cast<std::size_t>(n));
  const double* p = a.data();
  for (py::ssize_t i = 0; i < n; ++i) {
    out[static_cast<std::size_t>(i)] = box_at(p + 7 * i, o);
    if (!is_valid(out[static_cast<std::size_t>(i)])) {
      throw py::value_error(fmt::format("{} row {} is not finite or has a negative size", what, i));
    }
  }
  return out;
}

Box3D one_box(const py::object& obj, BoxOrder o, const char* what) {
  const DoubleArray a = real_array(obj, what);
  if (a.ndim() != 1 || a.shape(0) != 7) throw py::value_error(fmt::format("{} must have shape (7,)", what));
  const Box3D b = box_at(a.data(), o);
  if (!is_valid(b)) throw py::value_error(fmt::format("{} is not finite or has a negative size", what));
  return b;
}

template <double (*F)(const Box3D&, const Box3D&)>
py::array_t<double> pairwise(const py::object& a, const py::object& b, const std::string& order) {
  const BoxOrder o = parse_order(order);
  const std::vector<Box3D> ba = boxes_of(a, o, "A");
  const std::vector<Box3D> bb = boxes_of(b, o, "B");
  py::array_t<double> out({static_cast<py::ssize_t>(ba.size()), static_cast<py::ssize_t>(bb.size())});
  double* p = out.mutable_data();
  {
    py::gil_scoped_release release;
    for (std::size_t i = 0; i < ba.size(); ++i) {
      for (std::size_t j = 0; j < bb.size(); ++j) p[i * bb.size() + j] = F(ba[i], bb[j]);
    }
  }
  return out;
}

double iou_3d_fn(const Box3D& a, const Box3D& b) { return iou_3d(a, b); }
double giou_3d_fn(const Box3D& a, const Box3D& b) { return giou_3d(a, b); }
double iou_bev_fn(const Box3D& a, const Box3D& b) { return iou_bev(a, b); }
double giou_bev_fn(const Box3D& a, const Box3D& b) { return giou_bev(a, b); }

}  // namespace

void bind_geometry(py::module_& m) {
  const char* order_doc =
      "box_order: \"hwlxyzr\" (AB3DMOT: h, w, l, x, y, z, rot_y) or \"xyzylwh\" (x, y, z, yaw, l, w, h)";
  m.def(
      "iou3d",
      [](const py::object& a, const py::object& b, const std::string& order) {
        const BoxOrder o = parse_order(order);
        return iou_3d(one_box(a, o, "a"), one_box(b, o, "b"));
      },
      py::arg("a"), py::arg("b"), py::arg("box_order") = "hwlxyzr",
      (std::string("3D IoU of two boxes (7 values each, KITTI camera frame; (x, y, z) the bottom centre).\n") +
       order_doc)
          .c_str());
  m.def(
      "giou3d",
      [](const py::object& a, const py::object& b, const std::string& order) {
        const BoxOrder o = parse_order(order);
        return giou_3d(one_box(a, o, "a"), one_box(b, o, "b"));
      },
      py::arg("a"), py::arg("b"), py::arg("box_order") = "hwlxyzr",
      "Generalised 3D IoU of two boxes, as AB3DMOT 2022 defines giou_3d; in [-1, 1].");
  m.def("iou3d_matrix", &pairwise<iou_3d_fn>, py::arg("A"), py::arg("B"), py::arg("box_order") = "hwlxyzr",
        "Pairwise 3D IoU: (N, 7) and (M, 7) boxes give an (N, M) float64 matrix.");
  m.def("giou3d_matrix", &pairwise<giou_3d_fn>, py::arg("A"), py::arg("B"), py::arg("box_order") = "hwlxyzr",
        "Pairwise generalised 3D IoU, (N, M).");
  m.def("iou_bev_matrix", &pairwise<iou_bev_fn>, py::arg("A"), py::arg("B"), py::arg("box_order") = "hwlxyzr",
        "Pairwise bird's-eye-view IoU, (N, M).");
  m.def("giou_bev_matrix", &pairwise<giou_bev_fn>, py::arg("A"), py::arg("B"), py::arg("box_order") = "hwlxyzr",
        "Pairwise bird's-eye-view GIoU, (N, M).");
  m.def(
      "linear_assignment",
      [](const py::object& cost_obj, bool maximize) {
        const DoubleArray cost = real_array(cost_obj, "cost");
        if (cost.ndim() != 2)
          throw py::value_error(fmt::format("cost must be a 2-D array, got {} dimensions", cost.ndim()));
        const int rows = static_cast<int>(cost.shape(0));
        const int cols = static_cast<int>(cost.shape(1));
        for (py::ssize_t i = 0; i < cost.size(); ++i) {
          if (std::isnan(cost.data()[i])) throw py::value_error("cost contains NaN");
        }
        std::vector<int> r2c(static_cast<std::size_t>(rows), -1);
        bool ok = true;
        {
          py::gil_scoped_release release;
          LinearAssignmentSolver solver;
          ok = solver.solve({cost.data(), rows, cols}, maximize, r2c);
        }
        if (!ok) throw py::value_error("cost matrix is infeasible");
        std::vector<py::ssize_t> ri, ci;
        for (int r = 0; r < rows; ++r) {
          if (r2c[static_cast<std::size_t>(r)] >= 0) {
            ri.push_back(r);
            ci.push_back(r2c[static_cast<std::size_t>(r)]);
          }
        }
        py::array_t<std::int64_t> rows_out(static_cast<py::ssize_t>(ri.size()));
        py::array_t<std::int64_t> cols_out(static_cast<py::ssize_t>(ci.size()));
        for (std::size_t k = 0; k < ri.size(); ++k) {
          rows_out.mutable_data()[k] = ri[k];
          cols_out.mutable_data()[k] = ci[k];
        }
        return py::make_tuple(rows_out, cols_out);
      },
      py::arg("cost"), py::arg("maximize") = false,
      "Optimal rectangular assignment (the optimum scipy.optimize.linear_sum_assignment finds, same tie "
      "breaking). Returns (row_ind, col_ind) as int64 arrays, rows ascending. +inf marks a forbidden pair.");
}

}  // namespace mot3d::python
