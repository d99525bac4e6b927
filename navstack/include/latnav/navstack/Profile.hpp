#pragma once
//! Profile: one YAML file that composes a navigation stack: the vehicle (footprint), the
//! primitive set (a file, or generated for the vehicle), the cost layers with their parameters,
//! the cost mode and the planner with its settings. The paper's baseline and IOC planners are two
//! profiles of the same stack (profiles/baseline.yaml, later profiles/ioc.yaml). Loading checks
//! everything and names every problem by file, line and key.
//!
//!   auto profile = loadProfile("profiles/baseline.yaml").value();
//!   auto stack = buildStack(profile, {.mapFile = "depot.yaml"}).value();
//!   auto result = stack.plan(start, goal);
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "latnav/baselines/GridPlanner.hpp"
#include "latnav/baselines/OmplPlanner.hpp"
#include "latnav/core/Expected.hpp"
#include "latnav/core/Polygon.hpp"
#include "latnav/costlayers/LayeredCostMap.hpp"
#include "latnav/io/PcdFile.hpp"
#include "latnav/io/ScanLog.hpp"
#include "latnav/lattice/LatticePlanner.hpp"
#include "latnav/navstack/PlannerRegistry.hpp"
#include "latnav/primitives/PrimitiveGenerator.hpp"
#include "latnav/primitives/Vehicle.hpp"

namespace latnav::learn {
struct Behaviour;
}
namespace latnav::perception {
class FeatureStack;
}

namespace latnav::navstack {

struct Profile {
  std::string file;
  std::string name;
  std::string description;
  core::Polygon footprint;
  //! `vehicle: {urdf: R.urdf, limits: R.limits.yaml}`: the vehicle the footprint (its URDF's) and
  //! generated primitives (its drive and turning radius) follow from; a primitives file must be
  //! drivable by it. Absent with `vehicle: {footprint | footprint_box}`.
  std::optional<primitives::Vehicle> vehicle;
  std::string primitivesFile;                          //!< either a file ...
  std::optional<primitives::GeneratorParams> generate;  //!< ... or generated (resolution 0: the map's)
  struct LayerSpec {
    std::string name, type;
    std::string yaml;  //!< the layer's YAML, validated when the profile was loaded
  };
  std::vector<LayerSpec> layers;
  float unknownCost = 50.0f;
  lattice::CostMode costMode = lattice::CostMode::integralMode();
  lattice::PlannerParams planner;
  //! Which planner searches the master grid: the lattice planner (algorithm astar, wastar,
  //! arastar), or a baseline of baselines/ (issue 10): the 8-connected grid search (algorithm
  //! grid or dijkstra) or an OMPL planner (rrtstar, bitstar, prmstar; keys space and
  //! turning_radius). All share the layers, the footprint and planner.time_limit_s.
  using PlannerKind = navstack::PlannerKind;
  PlannerKind plannerKind = PlannerKind::Lattice;
  std::string plannerName = "arastar";  //!< the `planner.algorithm` value
  baselines::GridPlannerParams grid;
  baselines::OmplPlannerParams ompl;
  //! One line per Nav2 parameter name read as latnav's ("file:line: inflation_radius (Nav2) is read
  //! as inflation_radius_m"); `latnav profile check` prints them (docs/nav2.md).
  std::vector<std::string> notes;
};

core::Expected<Profile> loadProfile(const std::string& path);

//! The profile's motion primitives: its file, or generated at `resolution_m` when its
//! `generate:` leaves the resolution at 0 (the map's).
core::Expected<primitives::MotionPrimitiveSetPtr> profilePrimitives(const Profile& profile, double resolution_m);

struct StackOptions {
  std::string mapFile;  //!< fills the static layer (replacing its file, or adding one first)
  //! Laser logs (CARMEN or scan CSV) fed into the profile's log_odds layers before the first
  //! master update, in this order (Stack::integrateScans).
  std::vector<std::string> scanFiles = {};  // (a default: one-element {map} initialisers stay warning-free)
  //! PCD point clouds fed into the same layers after the scans, in this order
  //! (Stack::integrateSensorData).
  std::vector<std::string> cloudFiles = {};
  //! The map's geometry when there is no map file (the simulator builds its maps from sensors):
  //! the profile's static layers are then left out, and every other layer starts empty.
  std::optional<core::GridGeometry> geometry = {};
  //! Weights for every ioc_reward layer (replacing the profile's `behaviour:`), and the feature
  //! stack they apply to (replacing `site:`). An ioc_reward layer left without weights is an error.
  std::shared_ptr<const learn::Behaviour> behaviour = {};
  std::shared_ptr<const perception::FeatureStack> features = {};
};

//! A built stack: the layered cost map, the primitives and the lattice environment over the
//! current master grid.
class Stack {
 public:
  lattice::PlanResult plan(const core::Pose2& start, const core::Pose2& goal,
                           const std::atomic<bool>* cancel = nullptr) const;
  //! The same with other lattice planner parameters (e.g. a replan's looser final epsilon); the
  //! grid and OMPL planners keep their own.
  lattice::PlanResult plan(const core::Pose2& start, const core::Pose2& goal, const lattice::PlannerParams& lattice,
                           const std::atomic<bool>* cancel = nullptr) const;
  //! Recombines the layers and rebuilds the lattice environment on the new master grid.
  core::Status refresh();
  //! Recombines only the layers' dirty windows (LayeredCostMap::updateDirty) and gives the
  //! lattice environment the new master, keeping its precomputed actions.
  core::Status refreshDirty();
  //! Integrates every scan of the log, in order, into each log_odds layer of the profile (beams
  //! clipped to the map), then refreshes. Error: the profile has no log_odds layer. Returns the
  //! number of layers fed.
  core::Expected<std::size_t> integrateScans(const io::ScanLogData& log);
  //! As integrateScans, then every cloud in order (LogOddsLayer::integratePointCloud), with one
  //! refresh at the end.
  core::Expected<std::size_t> integrateSensorData(const io::ScanLogData& log,
                                                  const std::vector<io::PcdCloud>& clouds);
  const Profile& profile() const { return profile_; }
  costlayers::LayeredCostMap& costMap() { return *map_; }
  const lattice::LatticeEnvironment& environment() const { return *env_; }
  primitives::MotionPrimitiveSetPtr primitives() const { return primitives_; }

 private:
  friend core::Expected<Stack> buildStack(const Profile&, const StackOptions&);
  //! The per-primitive costs of the lattice behaviours of the ioc_reward layers, into env_.
  core::Status applyLearnedActionCosts();
  Profile profile_;
  std::unique_ptr<costlayers::LayeredCostMap> map_;
  primitives::MotionPrimitiveSetPtr primitives_;
  std::unique_ptr<lattice::LatticeEnvironment> env_;
};

core::Expected<Stack> buildStack(const Profile& profile, const StackOptions& options);

}  // namespace latnav::navstack
