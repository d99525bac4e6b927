// Bindings of latnav::core: grid geometry, the modified Hausdorff distance and polyline
// resampling on numpy point arrays, trajectory CSV files.
#include "latnav/core/Metrics.hpp"
#include "latnav/core/Trajectory.hpp"

#include "Bindings.hpp"
#include "Convert.hpp"

namespace latnav::python {

void bindCore(py::module_& m) {
  py::class_<core::GridGeometry>(m, "GridGeometry",
                                 "A raster's geometry: width x height cells of resolution_m [m/cell], origin [m] the "
                                 "lower-left corner of cell (0, 0). Arrays of a grid are (height, width), row = y.")
      .def(py::init([](int width, int height, double resolution_m, std::array<double, 2> origin) {
             return core::GridGeometry{width, height, resolution_m, toPoint(origin)};
           }),
           py::arg("width"), py::arg("height"), py::arg("resolution_m") = 1.0,
           py::arg("origin") = std::array<double, 2>{0.0, 0.0})
      .def_readwrite("width", &core::GridGeometry::width)
      .def_readwrite("height", &core::GridGeometry::height)
      .def_readwrite("resolution_m", &core::GridGeometry::resolution_m)
      .def_property(
          "origin", [](const core::GridGeometry& g) { return py::make_tuple(g.origin.x, g.origin.y); },
          [](core::GridGeometry& g, std::array<double, 2> o) { g.origin = toPoint(o); })
      .def_property_readonly(
          "shape", [](const core::GridGeometry& g) { return py::make_tuple(g.height, g.width); },
          "(height, width): the shape of the grid's arrays")
      .def_property_readonly(
          "extent",
          [](const core::GridGeometry& g) {
            return py::make_tuple(g.origin.x, g.origin.x + g.widthMeters(), g.origin.y, g.origin.y + g.heightMeters());
          },
          "(x_min, x_max, y_min, y_max) [m], for matplotlib's imshow(..., origin='lower', extent=...)")
      .def(
          "cell_center",
          [](const core::GridGeometry& g, int x, int y) {
            const core::Point2 p = g.cellCenter(x, y);
            return py::make_tuple(p.x, p.y);
          },
          py::arg("x"), py::arg("y"), "World position [m] of a cell's centre.")
      .def(
          "world_to_cell",
          [](const core::GridGeometry& g, double x, double y) -> py::object {
            auto c = g.worldToCell({x, y});
            if (!c) return py::none();
            return py::make_tuple(c->x, c->y);
          },
          py::arg("x"), py::arg("y"), "The cell (x, y) containing a world point, None off the grid.")
      .def("contains", py::overload_cast<int, int>(&core::GridGeometry::contains, py::const_), py::arg("x"),
           py::arg("y"))
      .def("__eq__", [](const core::GridGeometry& a, const core::GridGeometry& b) { return a == b; })
      .def("__repr__", [](const core::GridGeometry& g) {
        return "GridGeometry(width=" + std::to_string(g.width) + ", height=" + std::to_string(g.height) +
               ", resolution_m=" + py::repr(py::float_(g.resolution_m)).cast<std::string>() + ", origin=(" +
               py::repr(py::float_(g.origin.x)).cast<std::string>() + ", " +
               py::repr(py::float_(g.origin.y)).cast<std::string>() + "))";
      });

  m.def(
      "modified_hausdorff",
      [](const DoubleArray& a, const DoubleArray& b) {
        return core::modifiedHausdorff(arrayToPoints(a, "modified_hausdorff: a"),
                                       arrayToPoints(b, "modified_hausdorff: b"));
      },
      py::arg("a"), py::arg("b"),
      "Directed modified Hausdorff distance h(A, B) = mean over a in A of min over b in B of |a - b| [m] "
      "(core/Metrics.hpp), A and B (N, 2) arrays [x, y] (further columns such as headings are ignored). NaN when "
      "either is empty.");
  m.def(
      "symmetric_modified_hausdorff",
      [](const DoubleArray& a, const DoubleArray& b) {
        return core::symmetricModifiedHausdorff(arrayToPoints(a, "symmetric_modified_hausdorff: a"),
                                                arrayToPoints(b, "symmetric_modified_hausdorff: b"));
      },
      py::arg("a"), py::arg("b"), "max(h(A, B), h(B, A)) (Dubuisson and Jain).");
  m.def(
      "resample_polyline",
      [](const DoubleArray& points, double spacing_m) {
        const auto out = core::resamplePolyline(arrayToPoints(points, "resample_polyline: points"), spacing_m);
        py::array_t<double> a({static_cast<py::ssize_t>(out.size()), py::ssize_t{2}});
        auto r = a.mutable_unchecked<2>();
        for (std::size_t i = 0; i < out.size(); ++i) {
          r(static_cast<py::ssize_t>(i), 0) = out[i].x;
          r(static_cast<py::ssize_t>(i), 1) = out[i].y;
        }
        return a;
      },
      py::arg("points"), py::arg("spacing_m"),
      "Points every spacing_m metres along the polyline (first and last kept), as an (M, 2) array.");
  m.def(
      "read_trajectory_csv",
      [](const std::string& path) {
        core::Trajectory t = unwrap(core::readTrajectoryCsv(path));
        py::object times = py::none();
        if (!t.times.empty()) times = doublesToArray(t.times);
        return py::make_tuple(posesToArray(std::move(t.poses)), times);
      },
      py::arg("path"),
      "A trajectory CSV (t,x,y,theta; t and theta optional): (poses (N, 3), times (N,) or None). Errors name the "
      "file, line and column.");
}

}  // namespace latnav::python
