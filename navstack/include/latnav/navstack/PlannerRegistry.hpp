#pragma once
//! PlannerRegistry: creates planners (core::Planner) by name, as LayerRegistry creates layers,
//! so the CLI, profiles, stacks and the bench dispatch in one place. Built-in names: lattice
//! (the lattice planner with its params as given), astar, wastar, arastar (the lattice planner
//! with that algorithm), grid (8-connected A*), dijkstra (the same without heuristic), rrtstar,
//! bitstar, prmstar (OMPL). Includes no OMPL header.
//!
//!   PlannerRegistry reg = PlannerRegistry::withBuiltins();
//!   auto planner = reg.create("grid", {.costs = map.master()}, PlannerConfig{}).value();
//!   core::PlanResult r = planner->plan(start, goal, core::StopCondition{}.withCancel(&cancel));
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "latnav/baselines/GridPlanner.hpp"
#include "latnav/baselines/OmplPlanner.hpp"
#include "latnav/core/Expected.hpp"
#include "latnav/core/Planner.hpp"
#include "latnav/core/Polygon.hpp"
#include "latnav/lattice/LatticePlanner.hpp"

namespace latnav::navstack {

//! The three families of planners: the lattice planner and the two baselines of baselines/.
enum class PlannerKind { Lattice, Grid, Ompl };
//! The family of a built-in name: lattice, astar, wastar, arastar: Lattice; grid, dijkstra: Grid;
//! rrtstar, bitstar, prmstar: Ompl; any other name: none. The one place that says what a name is.
std::optional<PlannerKind> builtinPlannerKind(const std::string& name);

//! What a planner searches. Lattice planners need `environment`; the baselines need `costs`
//! (the master grid) and OMPL the footprint.
struct PlannerInputs {
  std::shared_ptr<const core::CostGrid> costs;  //!< kept alive by the planner
  //! Not owned: it must outlive the planner.
  const lattice::LatticeEnvironment* environment = nullptr;
  core::Polygon footprint = {};  //!< empty: a point
};

//! Every planner's settings; a planner reads its own. The name sets the algorithm fields (astar:
//! lattice.algorithm, dijkstra: grid.useHeuristic = false, bitstar: ompl.algorithm, ...).
struct PlannerConfig {
  lattice::PlannerParams lattice;
  baselines::GridPlannerParams grid;
  baselines::OmplPlannerParams ompl;
};

using PlannerFactory = std::function<core::Expected<std::unique_ptr<core::Planner>>(
    const std::string& name, const PlannerInputs& inputs, const PlannerConfig& config)>;

class PlannerRegistry {
 public:
  static PlannerRegistry withBuiltins();
  //! The registry of built-in planners, created once.
  static const PlannerRegistry& builtins();
  void add(const std::string& name, PlannerFactory factory);
  bool has(const std::string& name) const { return factories_.count(name) > 0; }
  std::vector<std::string> names() const;  //!< sorted
  //! Errors: an unknown name (listing the known ones), missing inputs.
  core::Expected<std::unique_ptr<core::Planner>> create(const std::string& name, const PlannerInputs& inputs,
                                                        const PlannerConfig& config) const;

 private:
  std::map<std::string, PlannerFactory> factories_;
};

//! A grid search's cell path as a plan: poses at the cell centres heading along the path (the
//! first keeps `startTheta`), dense poses the same, cost, cumulative costs and length.
core::PlanResult toPlanResult(const baselines::GridPlanResult& r, double startTheta);
//! An OMPL result as a plan: its waypoints, dense poses, cost and length.
core::PlanResult toPlanResult(const baselines::OmplPlanResult& r);

}  // namespace latnav::navstack
