// Bindings of latnav::costlayers: ROS map_server maps (read and write), feature sets, and feature
// stacks built from binary maps given as numpy uint8 arrays; a stack's values are a read-only
// numpy view of the C++ stack's own storage, (height, width, features), no copy.
#include "latnav/io/RosMap.hpp"
#include "latnav/perception/FeatureStack.hpp"

#include "Bindings.hpp"
#include "Convert.hpp"

namespace latnav::python {

namespace {

using perception::FeatureStack;

//! The (height, width, features) view of a stack's cell-major values.
py::array stackValues(const FeatureStack& stack, py::handle base) {
  const auto& g = stack.geometry();
  const auto k = static_cast<py::ssize_t>(stack.count());
  constexpr auto f = static_cast<py::ssize_t>(sizeof(float));
  return readOnly(py::array(py::dtype::of<float>(),
                            {static_cast<py::ssize_t>(g.height), static_cast<py::ssize_t>(g.width), k},
                            {static_cast<py::ssize_t>(g.width) * k * f, k * f, f}, stack.values().data(), base));
}

//! One feature of a stack as a strided (height, width) view.
py::array stackFeature(const FeatureStack& stack, std::size_t index, py::handle base) {
  const auto& g = stack.geometry();
  const auto k = static_cast<py::ssize_t>(stack.count());
  constexpr auto f = static_cast<py::ssize_t>(sizeof(float));
  return readOnly(py::array(py::dtype::of<float>(),
                            {static_cast<py::ssize_t>(g.height), static_cast<py::ssize_t>(g.width)},
                            {static_cast<py::ssize_t>(g.width) * k * f, k * f}, stack.values().data() + index, base));
}

std::size_t featureIndex(const FeatureStack& stack, const py::object& feature) {
  if (py::isinstance<py::str>(feature)) {
    const auto name = feature.cast<std::string>();
    if (auto i = stack.indexOf(name)) return *i;
    std::string names;
    for (const auto& n : stack.names()) names += (names.empty() ? "" : ", ") + n;
    throw py::key_error("feature stack '" + stack.setName + "': no feature '" + name + "' (features: " + names + ")");
  }
  const auto i = feature.cast<long long>();
  if (i < 0 || static_cast<std::size_t>(i) >= stack.count())
    throw py::index_error("feature stack '" + stack.setName + "': feature index " + std::to_string(i) +
                          " out of range [0, " + std::to_string(stack.count()) + ")");
  return static_cast<std::size_t>(i);
}

}  // namespace

void bindCostlayers(py::module_& m) {
  py::enum_<io::RosMapMode>(m, "RosMapMode")
      .value("TRINARY", io::RosMapMode::Trinary)
      .value("SCALE", io::RosMapMode::Scale)
      .value("RAW", io::RosMapMode::Raw);

  py::class_<io::RosMap>(m, "RosMap", "A ROS map_server map (io/RosMap.hpp), read with read_ros_map.")
      .def_property_readonly(
          "occupancy", [](py::object self) { return gridView(self.cast<const io::RosMap&>().occupancy, self); },
          "Occupancy probability per cell in [0, 1], NaN unknown: a read-only (height, width) float32 view, row 0 the "
          "bottom of the map (np.flipud gives the image's orientation).")
      .def_property_readonly("geometry", [](const io::RosMap& r) { return r.occupancy.geometry(); })
      .def_readonly("mode", &io::RosMap::mode)
      .def_readonly("occupied_threshold", &io::RosMap::occupiedThreshold)
      .def_readonly("free_threshold", &io::RosMap::freeThreshold)
      .def_readonly("image_path", &io::RosMap::imagePath)
      .def_readonly("yaml_path", &io::RosMap::yamlPath)
      .def(
          "to_cost_grid",
          [](const io::RosMap& r, float unknownCost, float scaleMaxCost) {
            return gridToArray(r.toCostGrid({unknownCost, scaleMaxCost}));
          },
          py::arg("unknown_cost") = 50.0f, py::arg("scale_max_cost") = 100.0f,
          "Costs (height, width) float32: trinary occupied +inf, free 0, unknown unknown_cost; scale mode linear "
          "between the thresholds up to scale_max_cost.")
      .def(
          "count_trinary",
          [](const io::RosMap& r) {
            std::size_t occupied = 0, freeCells = 0, unknown = 0;
            r.countTrinary(occupied, freeCells, unknown);
            return py::make_tuple(occupied, freeCells, unknown);
          },
          "(occupied, free, unknown) cell counts under the trinary thresholds.");
  m.def(
      "read_ros_map", [](const std::string& path) { return unwrap(io::readRosMap(path)); }, py::arg("path"),
      "Reads a ROS map_server YAML and its image. Errors (latnav.Error) name the file and key.");
  m.def(
      "write_ros_map",
      [](const std::string& path, const FloatArray& occupancy, double resolution_m, std::array<double, 2> origin) {
        check(io::writeRosMap(arrayToGrid(occupancy, "write_ros_map: occupancy", resolution_m, toPoint(origin)),
                                      path));
      },
      py::arg("path"), py::arg("occupancy"), py::arg("resolution_m"),
      py::arg("origin") = std::array<double, 2>{0.0, 0.0},
      "Writes occupancy (height, width) in [0, 1], NaN unknown, row 0 the bottom, as a trinary YAML + PGM, "
      "atomically.");

  py::class_<perception::FeatureMapSpec>(m, "FeatureMapSpec", "One binary map of a feature set and its blur radii.")
      .def(py::init<>())
      .def_readwrite("source", &perception::FeatureMapSpec::source)
      .def_readwrite("radii", &perception::FeatureMapSpec::radii)
      .def_readwrite("radii_in_meters", &perception::FeatureMapSpec::radiiInMeters)
      .def_readwrite("include_map", &perception::FeatureMapSpec::includeMap);

  py::class_<perception::FeatureSet>(m, "FeatureSet",
                                     "A behaviour's feature set (perception/FeatureStack.hpp): which binary maps, "
                                     "blurred at which radii, plus a bias.")
      .def(py::init<>())
      .def_static(
          "load", [](const std::string& path) { return unwrap(perception::FeatureSet::load(path)); }, py::arg("path"),
          "Reads and validates a feature set YAML (features/*.yaml).")
      .def_static(
          "parse",
          [](const std::string& text, const std::string& file) {
            return unwrap(perception::FeatureSet::parse(text, file));
          },
          py::arg("text"), py::arg("file") = "<python>")
      .def_readwrite("name", &perception::FeatureSet::name)
      .def_readwrite("description", &perception::FeatureSet::description)
      .def_readwrite("maps", &perception::FeatureSet::maps)
      .def_readwrite("bias", &perception::FeatureSet::bias)
      .def_readwrite("file", &perception::FeatureSet::file)
      .def("feature_names", &perception::FeatureSet::featureNames)
      .def("feature_count", &perception::FeatureSet::featureCount)
      .def("sources", &perception::FeatureSet::sources, "The binary maps the set reads, in file order.")
      .def("validate", [](const perception::FeatureSet& s) { check(s.validate()); })
      .def("__repr__", [](const perception::FeatureSet& s) {
        return "FeatureSet('" + s.name + "', " + std::to_string(s.featureCount()) + " features)";
      });

  py::class_<FeatureStack, std::shared_ptr<FeatureStack>>(
      m, "FeatureStack",
      "Per-cell feature vectors on one geometry (build_feature_stack). `values` is a read-only numpy view of the C++ "
      "storage, no copy.")
      .def_property_readonly("geometry", &FeatureStack::geometry)
      .def_property_readonly("count", &FeatureStack::count, "Features per cell.")
      .def_property_readonly("cell_count", &FeatureStack::cellCount)
      .def_property_readonly("names", &FeatureStack::names)
      .def_readonly("set_name", &FeatureStack::setName)
      .def_property_readonly(
          "values", [](py::object self) { return stackValues(self.cast<const FeatureStack&>(), self); },
          "All values as a read-only (height, width, count) float32 view of the stack's memory (values[y, x, k]); the "
          "array keeps the stack alive.")
      .def(
          "feature",
          [](py::object self, const py::object& feature) {
            const auto& stack = self.cast<const FeatureStack&>();
            return stackFeature(stack, featureIndex(stack, feature), self);
          },
          py::arg("feature"), "One feature (by name or index) as a read-only strided (height, width) view.")
      .def("index_of", &FeatureStack::indexOf, py::arg("name"), "The feature's index, None when absent.")
      .def("__repr__", [](const FeatureStack& s) {
        return "FeatureStack('" + s.setName + "', " + std::to_string(s.geometry().width) + " x " +
               std::to_string(s.geometry().height) + " cells, " + std::to_string(s.count()) + " features)";
      });

  m.def(
      "build_feature_stack",
      [](const perception::FeatureSet& set, const std::map<std::string, ByteArray>& maps, double resolution_m,
         std::array<double, 2> origin, bool missingMapsEmpty, int threads) {
        perception::BinaryMaps binary;
        for (const auto& [name, array] : maps)
          binary.emplace(name, arrayToGrid(array, ("build_feature_stack: maps['" + name + "']").c_str(), resolution_m,
                                           toPoint(origin)));
        perception::BuildOptions options;
        options.missingMapsEmpty = missingMapsEmpty;
        options.threads = threads;
        core::Expected<FeatureStack> stack = core::makeError("");
        {
          py::gil_scoped_release release;
          stack = perception::buildFeatureStack(set, binary, options);
        }
        return std::make_shared<FeatureStack>(unwrap(std::move(stack)));
      },
      py::arg("feature_set"), py::arg("maps"), py::arg("resolution_m"),
      py::arg("origin") = std::array<double, 2>{0.0, 0.0}, py::arg("missing_maps_empty") = false,
      py::arg("threads") = 1,
      "Builds a feature set's stack from binary maps: a dict name -> (height, width) array (nonzero = present; "
      "converted to uint8 and copied into latnav's grids), all on one geometry given by resolution_m and the origin "
      "[m] of cell (0, 0); row = y, row 0 the bottom. Errors (latnav.Error): a missing map (unless "
      "missing_maps_empty), maps of different shapes, a radius out of range.");
  m.def(
      "gaussian_blur",
      [](const FloatArray& values, double radiusCells) {
        return gridToArray(
            perception::gaussianBlur(arrayToGrid(values, "gaussian_blur: values", 1.0, {}), radiusCells));
      },
      py::arg("values"), py::arg("radius_cells"),
      "latnav's feature blur (Gaussian, sigma = r / 2 cells, zero outside the grid) of a (height, width) array.");
}

}  // namespace latnav::python
