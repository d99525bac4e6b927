// Bindings of latnav::navstack and the planners behind it: navigation profiles, stacks built from
// them (the layered cost map, primitives and lattice environment), plan requests with their
// status and statistics (poses as numpy views of the C++ result), and the 8-connected grid
// planner of baselines/ on any numpy cost array.
#include <limits>

#include "latnav/baselines/GridPlanner.hpp"
#include "latnav/learn/RewardLayer.hpp"
#include "latnav/navstack/Profile.hpp"

#include "Bindings.hpp"
#include "Convert.hpp"

namespace latnav::python {

namespace {

static_assert(sizeof(lattice::LatticeState) == 3 * sizeof(int) && std::is_standard_layout_v<lattice::LatticeState>);

//! The grid planner over a grid it owns (baselines::GridPlanner keeps a reference to its grid).
struct OwnedGridPlanner {
  explicit OwnedGridPlanner(core::CostGrid costs)
      : grid(std::make_shared<const core::CostGrid>(std::move(costs))), planner(*grid) {}
  explicit OwnedGridPlanner(std::shared_ptr<const core::CostGrid> costs) : grid(std::move(costs)), planner(*grid) {}
  std::shared_ptr<const core::CostGrid> grid;
  baselines::GridPlanner planner;
};

//! A read-only view of a master snapshot; the array's base owns a reference to the snapshot.
py::array snapshotView(std::shared_ptr<const core::CostGrid> snapshot) {
  std::shared_ptr<const core::CostGrid>* owned = nullptr;
  py::capsule base = owningCapsule(std::move(snapshot), &owned);
  return gridView(**owned, base);
}

//! The reward layers of a stack (ioc_reward), for the adapters below.
std::vector<learn::IocRewardLayer*> rewardLayers(navstack::Stack& stack) {
  std::vector<learn::IocRewardLayer*> out;
  for (std::size_t i = 0; i < stack.costMap().layerCount(); ++i)
    if (auto* r = dynamic_cast<learn::IocRewardLayer*>(&stack.costMap().layer(i))) out.push_back(r);
  if (out.empty()) throw core::LatnavError(stack.profile().file + ": the profile has no ioc_reward layer");
  return out;
}

py::object optionalCost(bool have, double cost) { return have ? py::object(py::float_(cost)) : py::object(py::none()); }

const char* plannerKindName(navstack::Profile::PlannerKind k) {
  switch (k) {
    case navstack::Profile::PlannerKind::Lattice:
      return "lattice";
    case navstack::Profile::PlannerKind::Grid:
      return "grid";
    case navstack::Profile::PlannerKind::Ompl:
      return "ompl";
  }
  return "?";
}

}  // namespace

void bindNavstack(py::module_& m) {
  py::enum_<lattice::PlannerStatus> plannerStatus(
      m, "PlannerStatus", "A plan request's outcome; str() gives latnav's name (as `latnav plan --json`).");
  plannerStatus.value("SOLVED", lattice::PlannerStatus::Solved)
      .value("APPROXIMATE", lattice::PlannerStatus::Approximate)
      .value("TIMEOUT", lattice::PlannerStatus::Timeout)
      .value("START_IN_COLLISION", lattice::PlannerStatus::StartInCollision)
      .value("GOAL_IN_COLLISION", lattice::PlannerStatus::GoalInCollision)
      .value("NO_PATH", lattice::PlannerStatus::NoPath)
      .value("INVALID_INPUT", lattice::PlannerStatus::InvalidInput)
      .def_property_readonly(
          "exit_code", [](lattice::PlannerStatus s) { return lattice::exitCode(s); },
          "The CLI's exit code for the status (docs/cli.md).");
  setEnumStr(plannerStatus, [](auto v) { return lattice::toString(v); });

  py::class_<lattice::PlannerParams>(m, "PlannerParams",
                                     "The lattice planner's settings (a profile's planner section).")
      .def(py::init<>())
      .def_property(
          "algorithm", [](const lattice::PlannerParams& p) { return std::string(lattice::toString(p.algorithm)); },
          [](lattice::PlannerParams& p, const std::string& name) {
            p.algorithm = unwrap(lattice::parseAlgorithm(name));
          },
          "'astar', 'wastar' or 'arastar'.")
      .def_readwrite("epsilon", &lattice::PlannerParams::epsilon)
      .def_readwrite("final_epsilon", &lattice::PlannerParams::finalEpsilon)
      .def_readwrite("epsilon_step", &lattice::PlannerParams::epsilonStep)
      .def_readwrite("time_limit_s", &lattice::PlannerParams::timeLimit_s)
      .def_readwrite("max_expansions", &lattice::PlannerParams::maxExpansions)
      .def_readwrite("goal_tolerance_m", &lattice::PlannerParams::goalTolerance_m)
      .def_readwrite("goal_heading_tolerance_rad", &lattice::PlannerParams::goalHeadingTolerance_rad)
      .def_readwrite("use_dijkstra_heuristic", &lattice::PlannerParams::useDijkstraHeuristic)
      .def_readwrite("allow_approximate", &lattice::PlannerParams::allowApproximate)
      .def_readwrite("backward", &lattice::PlannerParams::backward);

  py::class_<baselines::GridPlannerParams>(m, "GridPlannerParams", "The 8-connected grid planner's settings.")
      .def(py::init<>())
      .def_readwrite("use_heuristic", &baselines::GridPlannerParams::useHeuristic, "False: Dijkstra.")
      .def_readwrite("base_cost_per_m", &baselines::GridPlannerParams::baseCostPerMeter)
      .def_readwrite("time_limit_s", &baselines::GridPlannerParams::timeLimit_s)
      .def_readwrite("max_expansions", &baselines::GridPlannerParams::maxExpansions);

  py::class_<lattice::IterationStats>(m, "IterationStats", "One ARA* iteration.")
      .def_readonly("epsilon", &lattice::IterationStats::epsilon)
      .def_readonly("cost", &lattice::IterationStats::cost)
      .def_readonly("expansions", &lattice::IterationStats::expansions)
      .def_readonly("seconds", &lattice::IterationStats::seconds);

  py::class_<lattice::PlanResult>(m, "PlanResult",
                                  "A plan request's result value (lattice/PlannerTypes.hpp): status, message, plan "
                                  "and statistics. Arrays are read-only views of the result's own vectors.")
      .def_readonly("status", &lattice::PlanResult::status)
      .def_readonly("message", &lattice::PlanResult::message)
      .def_property_readonly("solved",
                             [](const lattice::PlanResult& r) { return r.status == lattice::PlannerStatus::Solved; })
      .def_property_readonly(
          "cost", [](const lattice::PlanResult& r) { return optionalCost(!r.plan.empty(), r.plan.cost); },
          "The plan's cost under the planner's objective; None without a plan (as `latnav plan --json`).")
      .def_property_readonly("expansions", [](const lattice::PlanResult& r) { return r.stats.expansions; })
      .def_property_readonly("generated", [](const lattice::PlanResult& r) { return r.stats.generated; })
      .def_property_readonly("seconds", [](const lattice::PlanResult& r) { return r.stats.seconds; })
      .def_property_readonly("first_solution_seconds",
                             [](const lattice::PlanResult& r) { return r.stats.firstSolutionSeconds; })
      .def_property_readonly(
          "epsilon", [](const lattice::PlanResult& r) { return r.stats.epsilonReached; },
          "Suboptimality bound of the returned plan (0: none).")
      .def_property_readonly("iterations", [](const lattice::PlanResult& r) { return r.stats.iterations; })
      .def_property_readonly(
          "poses", [](py::object self) { return posesView(self.cast<const lattice::PlanResult&>().plan.poses, self); },
          "(N, 3) [x, y, theta] world poses of the plan's states, start .. goal [m, rad].")
      .def_property_readonly(
          "dense_poses",
          [](py::object self) { return posesView(self.cast<const lattice::PlanResult&>().plan.densePoses, self); },
          "(M, 3) every intermediate pose of every primitive (the drivable path).")
      .def_property_readonly(
          "states",
          [](py::object self) {
            const auto& s = self.cast<const lattice::PlanResult&>().plan.states;
            constexpr auto d = static_cast<py::ssize_t>(sizeof(int));
            return readOnly(py::array(py::dtype::of<int>(), {static_cast<py::ssize_t>(s.size()), py::ssize_t{3}},
                                      {3 * d, d}, s.empty() ? nullptr : &s.front().x, self));
          },
          "(N, 3) int32 lattice states [cell x, cell y, heading bin] (empty for the baselines, which fill poses only).")
      .def_property_readonly("cumulative_cost",
                             [](py::object self) {
                               return doublesView(self.cast<const lattice::PlanResult&>().plan.cumulativeCost, self);
                             })
      .def("__repr__", [](const lattice::PlanResult& r) {
        return std::string("PlanResult(status=") + lattice::toString(r.status) +
               ", cost=" + py::repr(optionalCost(!r.plan.empty(), r.plan.cost)).cast<std::string>() +
               ", expansions=" + std::to_string(r.stats.expansions) + ")";
      });

  py::class_<navstack::Profile>(m, "Profile", "A navigation profile (navstack/Profile.hpp), read with load_profile.")
      .def_readonly("file", &navstack::Profile::file)
      .def_readonly("name", &navstack::Profile::name)
      .def_readonly("description", &navstack::Profile::description)
      .def_property_readonly(
          "footprint",
          [](const navstack::Profile& p) {
            const auto& v = p.footprint.vertices();
            py::array_t<double> a({static_cast<py::ssize_t>(v.size()), py::ssize_t{2}});
            auto r = a.mutable_unchecked<2>();
            for (std::size_t i = 0; i < v.size(); ++i) {
              r(static_cast<py::ssize_t>(i), 0) = v[i].x;
              r(static_cast<py::ssize_t>(i), 1) = v[i].y;
            }
            return a;
          },
          "(N, 2) footprint polygon in the base frame [m].")
      .def_property_readonly(
          "layers",
          [](const navstack::Profile& p) {
            py::list out;
            for (const auto& l : p.layers) out.append(py::make_tuple(l.name, l.type));
            return out;
          },
          "[(name, type)] in combination order.")
      .def_readwrite("unknown_cost", &navstack::Profile::unknownCost)
      .def_readonly("planner_name", &navstack::Profile::plannerName, "The planner.algorithm value.")
      .def_property_readonly(
          "planner_kind", [](const navstack::Profile& p) { return std::string(plannerKindName(p.plannerKind)); },
          "'lattice', 'grid' or 'ompl'.")
      .def_readwrite("planner", &navstack::Profile::planner,
                     "The lattice planner's settings (edit before build_stack).")
      .def_readwrite("grid", &navstack::Profile::grid,
                     "The grid planner's settings (planner.algorithm grid, dijkstra).")
      .def_property(
          "time_limit_s", [](const navstack::Profile& p) { return p.planner.timeLimit_s; },
          [](navstack::Profile& p, double s) {
            p.planner.timeLimit_s = s;
            p.grid.timeLimit_s = s;
            p.ompl.timeLimit_s = s;
          },
          "The planning budget of whichever planner the profile names (as `latnav plan --time-limit`).")
      .def("__repr__",
           [](const navstack::Profile& p) { return "Profile('" + p.name + "', planner='" + p.plannerName + "')"; });
  m.def(
      "load_profile", [](const std::string& path) { return unwrap(navstack::loadProfile(path)); }, py::arg("path"),
      "Reads and checks a profile YAML; errors (latnav.Error) name the file, line and key.");

  py::class_<navstack::Stack>(m, "Stack",
                              "A built navigation stack (build_stack): layered cost map, primitives and the lattice "
                              "environment over the current master grid.")
      .def(
          "plan",
          [](const navstack::Stack& s, std::array<double, 3> start, std::array<double, 3> goal,
             std::optional<lattice::PlannerParams> params) {
            py::gil_scoped_release release;
            return params ? s.plan(toPose(start), toPose(goal), *params) : s.plan(toPose(start), toPose(goal));
          },
          py::arg("start"), py::arg("goal"), py::arg("params") = py::none(),
          "Plans from start to goal ((x, y, theta) [m, rad]) with the profile's planner; params: other lattice planner "
          "settings. Normal outcomes (no path, timeout, ...) are statuses, not exceptions.")
      .def(
          "refresh", [](navstack::Stack& s) { check(s.refresh()); },
          "Recombines the layers and rebuilds the environment.")
      .def_property_readonly("profile", &navstack::Stack::profile)
      .def_property_readonly("geometry", [](navstack::Stack& s) { return s.costMap().geometry(); })
      .def_property_readonly("layer_names",
                             [](navstack::Stack& s) {
                               std::vector<std::string> names;
                               for (std::size_t i = 0; i < s.costMap().layerCount(); ++i)
                                 names.push_back(s.costMap().layer(i).name());
                               return names;
                             })
      .def_property_readonly("primitive_count", [](const navstack::Stack& s) { return s.primitives()->size(); })
      .def_property_readonly("heading_count", [](const navstack::Stack& s) { return s.primitives()->headingCount(); })
      .def(
          "master_costs", [](navstack::Stack& s) { return snapshotView(s.costMap().master()); },
          "The current master grid (cost per metre, +inf lethal) as a read-only (height, width) float32 view of the "
          "immutable snapshot the planners read (no copy).")
      .def(
          "set_reward_weights",
          [](navstack::Stack& s, const DoubleArray& weights) {
            if (weights.ndim() != 1)
              throw py::value_error("set_reward_weights: expected a 1D array, got shape " + shapeText(weights));
            for (auto* r : rewardLayers(s))
              check(r->setWeights(std::vector<double>(weights.data(), weights.data() + weights.shape(0))));
            check(s.refresh());
          },
          py::arg("weights"), "New weights for every ioc_reward layer, then a refresh.")
      .def(
          "set_reward_lethal_mask",
          [](navstack::Stack& s, const std::optional<ByteArray>& mask) {
            for (auto* r : rewardLayers(s)) {
              std::shared_ptr<const core::Grid<std::uint8_t>> grid;
              if (mask) {
                const auto& g = r->features()->geometry();
                grid = std::make_shared<const core::Grid<std::uint8_t>>(
                    arrayToGrid(*mask, "set_reward_lethal_mask: mask", g.resolution_m, g.origin));
              }
              r->setLethalMask(grid);
            }
            check(s.refresh());
          },
          py::arg("mask"),
          "Cells where the mask (on the feature stack's geometry) is 1 are lethal in every ioc_reward layer, as the "
          "learner's lethal cells were in training; None: none. Then a refresh.");

  m.def(
      "build_stack",
      [](const navstack::Profile& profile, const std::string& mapFile, const std::string& scansFile,
         std::vector<std::string> scanFiles, std::vector<std::string> cloudFiles, std::optional<core::GridGeometry> geometry,
         std::shared_ptr<learn::Behaviour> behaviour, std::shared_ptr<perception::FeatureStack> features) {
        navstack::StackOptions options;
        options.mapFile = mapFile;
        // Several logs fuse in order, as their concatenation does (`latnav plan --scans A B`).
        if (!scansFile.empty()) options.scanFiles.push_back(scansFile);
        for (auto& f : scanFiles) options.scanFiles.push_back(std::move(f));
        options.cloudFiles = std::move(cloudFiles);
        options.geometry = geometry;
        options.behaviour = behaviour ? std::make_shared<const learn::Behaviour>(*behaviour) : nullptr;
        options.features = std::move(features);
        core::Expected<navstack::Stack> stack = core::makeError("");
        {
          py::gil_scoped_release release;
          stack = navstack::buildStack(profile, options);
        }
        return unwrap(std::move(stack));
      },
      py::arg("profile"), py::arg("map_file") = "", py::arg("scans_file") = "",
      py::arg("scan_files") = std::vector<std::string>{}, py::arg("cloud_files") = std::vector<std::string>{}, py::arg("geometry") = py::none(),
      py::arg("behaviour") = py::none(), py::arg("features") = py::none(),
      "Builds a profile's stack (as `latnav plan --profile P --map M [--scans L ...] [--behaviour B]`): map_file "
      "fills the static layer; scans_file, then scan_files in order (several logs fuse as their concatenation does), "
      "and cloud_files feed the log_odds layers; geometry replaces a map (static layers "
      "left out); behaviour and features give every ioc_reward layer its weights and feature stack.");

  py::class_<baselines::GridPlanResult>(m, "GridPlanResult", "The grid planner's result (baselines/GridPlanner.hpp).")
      .def_readonly("status", &baselines::GridPlanResult::status)
      .def_readonly("message", &baselines::GridPlanResult::message)
      .def_property_readonly(
          "cost", [](const baselines::GridPlanResult& r) { return optionalCost(!r.path.empty(), r.path.cost); })
      .def_property_readonly(
          "length_m", [](const baselines::GridPlanResult& r) { return optionalCost(!r.path.empty(), r.path.length_m); })
      .def_readonly("expansions", &baselines::GridPlanResult::expansions)
      .def_readonly("seconds", &baselines::GridPlanResult::seconds)
      .def_property_readonly(
          "cells",
          [](py::object self) { return cellsView(self.cast<const baselines::GridPlanResult&>().path.cells, self); },
          "(N, 2) int32 cells [x, y], start .. goal.")
      .def_property_readonly(
          "points",
          [](py::object self) { return pointsView(self.cast<const baselines::GridPlanResult&>().path.points, self); },
          "(N, 2) cell centres [m].")
      .def_property_readonly("cumulative_cost",
                             [](py::object self) {
                               return doublesView(self.cast<const baselines::GridPlanResult&>().path.cumulativeCost,
                                                  self);
                             })
      .def("__repr__", [](const baselines::GridPlanResult& r) {
        return std::string("GridPlanResult(status=") + lattice::toString(r.status) +
               ", cost=" + py::repr(optionalCost(!r.path.empty(), r.path.cost)).cast<std::string>() + ")";
      });

  py::class_<OwnedGridPlanner>(m, "GridPlanner",
                               "8-connected A* / Dijkstra over a cost grid (cost per metre >= 0, +inf blocked): a move "
                               "of length L costs L * (base + (cost(a) + cost(b)) / 2); no corner cutting.")
      .def(py::init([](const FloatArray& costs, double resolution_m, std::array<double, 2> origin) {
             return std::make_unique<OwnedGridPlanner>(
                 arrayToGrid(costs, "GridPlanner: costs", resolution_m, toPoint(origin)));
           }),
           py::arg("costs"), py::arg("resolution_m") = 1.0, py::arg("origin") = std::array<double, 2>{0.0, 0.0},
           "Over a copy of a (height, width) cost array, row = y.")
      .def_static(
          "from_stack", [](navstack::Stack& s) { return std::make_unique<OwnedGridPlanner>(s.costMap().master()); },
          py::arg("stack"), "Over a stack's current master snapshot (shared, no copy).")
      .def_property_readonly("geometry", [](const OwnedGridPlanner& p) { return p.grid->geometry(); })
      .def(
          "plan",
          [](const OwnedGridPlanner& p, std::array<double, 2> start, std::array<double, 2> goal,
             std::optional<baselines::GridPlannerParams> params) {
            py::gil_scoped_release release;
            return p.planner.plan(toPoint(start), toPoint(goal), params.value_or(baselines::GridPlannerParams{}));
          },
          py::arg("start"), py::arg("goal"), py::arg("params") = py::none(), "From and to world points (x, y) [m].")
      .def(
          "plan_cells",
          [](const OwnedGridPlanner& p, std::array<int, 2> start, std::array<int, 2> goal,
             std::optional<baselines::GridPlannerParams> params) {
            py::gil_scoped_release release;
            return p.planner.plan(core::CellIndex{start[0], start[1]}, core::CellIndex{goal[0], goal[1]},
                                  params.value_or(baselines::GridPlannerParams{}));
          },
          py::arg("start"), py::arg("goal"), py::arg("params") = py::none(), "From and to cells (x, y).")
      .def(
          "path_cost",
          [](const OwnedGridPlanner& p, const IntArray& cells, double baseCostPerMeter) {
            return p.planner.pathCost(arrayToCells(cells, "path_cost: cells"), baseCostPerMeter);
          },
          py::arg("cells"), py::arg("base_cost_per_m") = 1.0,
          "The cost model's sum along a cell path (+inf when a step is illegal).");
}

}  // namespace latnav::python
