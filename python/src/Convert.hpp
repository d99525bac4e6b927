#pragma once
//! Conversions between latnav's values and Python for the bindings (python/src/*.cpp): Expected
//! results unwrapped into latnav.Error, grids and pose lists as numpy arrays. Arrays that view
//! memory a C++ object owns keep that object alive through the array's `base`; results the
//! bindings create are moved into a capsule that owns them, so neither is copied.
//!
//!   core::Grid<float> g = unwrap(io::readRosMap(path)).occupancy;
//!   py::array a = gridToArray(std::move(g));         // owns the grid, no copy
//!   py::array v = gridView(map.occupancy, self);       // views it, keeps `self` alive
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "latnav/core/Expected.hpp"
#include "latnav/core/Grid.hpp"
#include "latnav/core/Pose2.hpp"
#include "latnav/core/Trajectory.hpp"

namespace latnav::python {

namespace py = pybind11;

// The pose and point lists are viewed as (N, 3) and (N, 2) float64 arrays: that needs the
// structs to be tightly packed doubles.
static_assert(sizeof(core::Pose2) == 3 * sizeof(double) && std::is_standard_layout_v<core::Pose2>);
static_assert(sizeof(core::Point2) == 2 * sizeof(double) && std::is_standard_layout_v<core::Point2>);
static_assert(sizeof(core::CellIndex) == 2 * sizeof(int) && std::is_standard_layout_v<core::CellIndex>);

//! The value, or core::LatnavError (latnav.Error in Python) with latnav's message verbatim.
template <typename T>
T unwrap(core::Expected<T>&& result) {
  return std::move(result).value();
}
inline void check(const core::Status& status) { (void)status.value(); }

//! Float arrays accepted from Python: converted (e.g. from int or float32) and made C-contiguous.
using DoubleArray = py::array_t<double, py::array::c_style | py::array::forcecast>;
using FloatArray = py::array_t<float, py::array::c_style | py::array::forcecast>;
using ByteArray = py::array_t<std::uint8_t, py::array::c_style | py::array::forcecast>;
using IntArray = py::array_t<int, py::array::c_style | py::array::forcecast>;

//! Marks an array read-only (views of data the C++ side treats as immutable).
inline py::array readOnly(py::array a) {
  a.attr("setflags")(py::arg("write") = false);
  return a;
}

//! "(3, 4)": an array's shape for messages.
inline std::string shapeText(const py::array& a) {
  std::string s = "(";
  for (py::ssize_t i = 0; i < a.ndim(); ++i) s += (i ? ", " : "") + std::to_string(a.shape(i));
  return s + (a.ndim() == 1 ? ",)" : ")");
}

//! A (height, width) view of a grid (row = y, row 0 the bottom of the map); `base` keeps the
//! grid's owner alive.
template <typename T>
py::array gridView(const core::Grid<T>& grid, py::handle base, bool writable = false) {
  const auto w = static_cast<py::ssize_t>(grid.width()), h = static_cast<py::ssize_t>(grid.height());
  py::array a(py::dtype::of<T>(), {h, w},
              {w * static_cast<py::ssize_t>(sizeof(T)), static_cast<py::ssize_t>(sizeof(T))}, grid.data(), base);
  return writable ? a : readOnly(a);
}

//! Takes ownership of a value and returns a capsule that deletes it: the base of arrays that view
//! the value's memory.
template <typename T>
py::capsule owningCapsule(T value, T** out) {
  auto heap = std::make_unique<T>(std::move(value));
  py::capsule capsule(heap.get(), [](void* p) { delete static_cast<T*>(p); });
  *out = heap.release();  // the capsule owns it now
  return capsule;
}

//! A grid moved into a (height, width) array that owns it (no copy).
template <typename T>
py::array gridToArray(core::Grid<T>&& grid) {
  core::Grid<T>* owned = nullptr;
  py::capsule base = owningCapsule(std::move(grid), &owned);
  return gridView(*owned, base, /*writable=*/true);
}

//! Geometry of a 2D array given the resolution [m/cell] and origin [m] of its cell (0, 0).
template <typename T>
core::GridGeometry geometryOf(const py::array_t<T, py::array::c_style | py::array::forcecast>& a, const char* what,
                              double resolution_m, core::Point2 origin) {
  if (a.ndim() != 2)
    throw py::value_error(std::string(what) + ": expected a 2D array (height, width), got " + std::to_string(a.ndim()) +
                          " dimensions");
  return core::GridGeometry{static_cast<int>(a.shape(1)), static_cast<int>(a.shape(0)), resolution_m, origin};
}

//! A copy of a 2D array (row = y) as a grid; the C++ grids own their storage.
template <typename T>
core::Grid<T> arrayToGrid(const py::array_t<T, py::array::c_style | py::array::forcecast>& a, const char* what,
                          double resolution_m, core::Point2 origin) {
  core::Grid<T> grid(geometryOf(a, what, resolution_m, origin));
  std::copy(a.data(), a.data() + grid.size(), grid.data());
  return grid;
}

//! A (N, 3) [x, y, theta] view of poses; `base` keeps their owner alive.
inline py::array posesView(const std::vector<core::Pose2>& poses, py::handle base) {
  const auto n = static_cast<py::ssize_t>(poses.size());
  constexpr auto d = static_cast<py::ssize_t>(sizeof(double));
  return readOnly(py::array(py::dtype::of<double>(), {n, py::ssize_t{3}}, {3 * d, d},
                            poses.empty() ? nullptr : &poses.front().x, base));
}
//! Poses moved into an (N, 3) array that owns them.
inline py::array posesToArray(std::vector<core::Pose2>&& poses) {
  std::vector<core::Pose2>* owned = nullptr;
  py::capsule base = owningCapsule(std::move(poses), &owned);
  const auto n = static_cast<py::ssize_t>(owned->size());
  constexpr auto d = static_cast<py::ssize_t>(sizeof(double));
  return py::array(py::dtype::of<double>(), {n, py::ssize_t{3}}, {3 * d, d},
                   owned->empty() ? nullptr : &owned->front().x, base);
}
//! A (N, 2) [x, y] view of points.
inline py::array pointsView(const std::vector<core::Point2>& points, py::handle base) {
  const auto n = static_cast<py::ssize_t>(points.size());
  constexpr auto d = static_cast<py::ssize_t>(sizeof(double));
  return readOnly(py::array(py::dtype::of<double>(), {n, py::ssize_t{2}}, {2 * d, d},
                            points.empty() ? nullptr : &points.front().x, base));
}
//! A (N, 2) [x, y] int32 view of cells.
inline py::array cellsView(const std::vector<core::CellIndex>& cells, py::handle base) {
  const auto n = static_cast<py::ssize_t>(cells.size());
  constexpr auto d = static_cast<py::ssize_t>(sizeof(int));
  return readOnly(py::array(py::dtype::of<int>(), {n, py::ssize_t{2}}, {2 * d, d},
                            cells.empty() ? nullptr : &cells.front().x, base));
}
//! A 1D view of doubles.
inline py::array doublesView(const std::vector<double>& values, py::handle base) {
  return readOnly(py::array(py::dtype::of<double>(), {static_cast<py::ssize_t>(values.size())},
                            {static_cast<py::ssize_t>(sizeof(double))}, values.empty() ? nullptr : values.data(),
                            base));
}
//! Doubles copied into a new array (small vectors such as weights).
inline py::array_t<double> doublesToArray(const std::vector<double>& values) {
  py::array_t<double> a(static_cast<py::ssize_t>(values.size()));
  std::copy(values.begin(), values.end(), a.mutable_data());
  return a;
}

//! Rows of an (N, 2) or (N, >= 3) array; `minColumns` 2 or 3.
inline void checkRows(const DoubleArray& a, const char* what, py::ssize_t minColumns) {
  if (a.ndim() != 2 || a.shape(1) < minColumns)
    throw py::value_error(std::string(what) + ": expected an (N, " + std::to_string(minColumns) +
                          ") array, got shape " + shapeText(a));
}
//! Points from an (N, 2) array (further columns, e.g. headings, are ignored).
inline std::vector<core::Point2> arrayToPoints(const DoubleArray& a, const char* what) {
  checkRows(a, what, 2);
  std::vector<core::Point2> out(static_cast<std::size_t>(a.shape(0)));
  const auto cols = static_cast<std::size_t>(a.shape(1));
  for (std::size_t i = 0; i < out.size(); ++i) out[i] = {a.data()[i * cols], a.data()[i * cols + 1]};
  return out;
}
//! Poses from an (N, 3) array [x, y, theta].
inline std::vector<core::Pose2> arrayToPoses(const DoubleArray& a, const char* what) {
  checkRows(a, what, 3);
  std::vector<core::Pose2> out(static_cast<std::size_t>(a.shape(0)));
  const auto cols = static_cast<std::size_t>(a.shape(1));
  for (std::size_t i = 0; i < out.size(); ++i)
    out[i] = {a.data()[i * cols], a.data()[i * cols + 1], a.data()[i * cols + 2]};
  return out;
}
//! A trajectory from an (N, 2) [x, y] or (N, 3) [x, y, theta] array, optional times (N,).
inline core::Trajectory arrayToTrajectory(const DoubleArray& a, const std::optional<DoubleArray>& times,
                                          const char* what) {
  checkRows(a, what, 2);
  core::Trajectory t;
  t.hasTheta = a.shape(1) >= 3;
  const auto cols = static_cast<std::size_t>(a.shape(1));
  t.poses.resize(static_cast<std::size_t>(a.shape(0)));
  for (std::size_t i = 0; i < t.poses.size(); ++i)
    t.poses[i] = {a.data()[i * cols], a.data()[i * cols + 1], t.hasTheta ? a.data()[i * cols + 2] : 0.0};
  if (times) {
    if (times->ndim() != 1 || times->shape(0) != a.shape(0))
      throw py::value_error(std::string(what) + ": expected one time per pose (" + std::to_string(a.shape(0)) +
                            "), got shape " + shapeText(*times));
    t.times.assign(times->data(), times->data() + times->shape(0));
  }
  return t;
}
//! Cells from an (N, 2) int array [x, y].
inline std::vector<core::CellIndex> arrayToCells(const IntArray& a, const char* what) {
  if (a.ndim() != 2 || a.shape(1) != 2)
    throw py::value_error(std::string(what) + ": expected an (N, 2) array of cells [x, y], got shape " + shapeText(a));
  std::vector<core::CellIndex> out(static_cast<std::size_t>(a.shape(0)));
  for (std::size_t i = 0; i < out.size(); ++i) out[i] = {a.data()[2 * i], a.data()[2 * i + 1]};
  return out;
}

//! str() of an enum value: latnav's own name for it (py::enum_'s default is "Type.NAME"; a plain
//! .def("__str__") would only be added behind it as an overload).
template <typename E, typename F>
void setEnumStr(py::enum_<E>& e, F toString) {
  e.attr("__str__") =
      py::cpp_function([toString](E v) { return std::string(toString(v)); }, py::name("__str__"), py::is_method(e));
}

inline core::Pose2 toPose(const std::array<double, 3>& p) { return {p[0], p[1], p[2]}; }
inline core::Point2 toPoint(const std::array<double, 2>& p) { return {p[0], p[1]}; }

}  // namespace latnav::python
