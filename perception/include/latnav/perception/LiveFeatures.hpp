#pragma once
//! LiveFeatures: a site's binary feature maps (paper §3.2) and the feature stack built from them,
//! kept current while the robot drives: camera keyframes through the ground projection (terrain
//! classes by majority vote), the LiDAR's log-odds occupancy (`obstacle`), and intel (zones of
//! danger). Each input marks the cells it changed; update() rebuilds the binary maps and the
//! blurred features only over those cells (grown by the largest blur kernel), so a keyframe costs
//! its view, not the map. The navigator (navstack/Navigator.hpp), the experiments' demonstrations
//! and `latnav features build` all assemble features here.
//!
//!   auto live = LiveFeatures::create(featureSet, GroundProjection::create(grid, camera, classes).value()).value();
//!   live.addKeyframe(labels, cameraPose);              // marks the view's cells
//!   live.updateObstacles(lidarLayer, scanWindow);     // obstacle = occupancy within the window
//!   CellWindow changed = live.update().value();        // features rebuilt there only
//!   rewardLayer.setFeatures(live.stack());             // once; later: markFeaturesChanged(changed)
//!
//! The stack is rebuilt in place (stack() keeps pointing at the same object): a holder of it sees
//! the new values after update(). Values equal those of buildFeatureStack over the whole maps.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "latnav/core/Expected.hpp"
#include "latnav/core/Grid.hpp"
#include "latnav/costlayers/CostLayer.hpp"
#include "latnav/perception/FeatureStack.hpp"
#include "latnav/perception/GroundProjection.hpp"
#include "latnav/perception/Intel.hpp"

namespace latnav::costlayers {
class LogOddsLayer;
}

namespace latnav::perception {

//! The largest blur kernel's reach [cells] of a feature set's features on a grid of `resolution_m`
//! (0 when it has no blurred copies).
core::Expected<int> featureReach(const FeatureSet& set, double resolution_m);

//! Rebuilds `stack`'s features over the cells whose inputs may have changed: every cell within the
//! kernel reach of `changed` (clipped). Reads `maps` around them. Returns the window rebuilt.
//! Errors: buildFeatureStack's, a stack of another geometry or feature list than `set` on `maps`.
core::Expected<costlayers::CellWindow> rebuildFeatureStackWindow(FeatureStack& stack, const FeatureSet& set, const BinaryMaps& maps,
                                                     const costlayers::CellWindow& changed, const BuildOptions& options = {});

struct LiveFeaturesOptions {
  //! Terrain classes the camera reports that are solid: their cells join the `obstacle` map (with
  //! the LiDAR's occupancy), so a building seen by the camera is an obstacle where the laser only
  //! saw its wall. Names not in the projection's class table are ignored.
  std::vector<std::string> solidClasses{"building", "tree", "obstacle"};
};

//! The fusion rule of LiveFeatures for maps built in one go (`latnav features build`): ORs every
//! map of `maps` named in `solidClasses` (terrain classes from the camera) into `obstacle`,
//! creating it when absent. Returns the names that were fused.
std::vector<std::string> fuseSolidClasses(BinaryMaps& maps, const std::vector<std::string>& solidClasses,
                                          const std::string& obstacle = "obstacle");

class LiveFeatures {
 public:
  //! The maps live on the projection's grid; the set's sources that no input provides (e.g.
  //! `avoidance` before any intel) are all zeros. Errors: the set's (resolve) at that resolution.
  static core::Expected<LiveFeatures> create(FeatureSet set, GroundProjection projection,
                                             const LiveFeaturesOptions& options = {});

  //! Projects a label image; marks its view's cells. Errors: the projection's.
  core::Status addKeyframe(const LabelImage& labels, const CameraPose& pose);
  //! `obstacle` from the layer's occupancy inside `window` (the cells new scans touched).
  //! Error: the layer is on another geometry.
  core::Status updateObstacles(const costlayers::LogOddsLayer& layer, const costlayers::CellWindow& window);
  //! Replaces the intel shapes (all of the intel maps change).
  core::Status setIntel(const Intel& intel);

  //! Rebuilds the features over the changed cells; returns the feature cells rebuilt (empty when
  //! nothing changed since the last call).
  core::Expected<costlayers::CellWindow> update();

  std::shared_ptr<const FeatureStack> stack() const { return stack_; }
  const BinaryMaps& maps() const { return maps_; }
  //! 1 where the robot knows what the cell is: a camera label, or a LiDAR obstacle (free space
  //! the laser crossed but the camera never saw says nothing of its terrain: unknown). Shared so a reward layer can mark unknown cells.
  std::shared_ptr<const core::Grid<std::uint8_t>> observed() const { return observed_; }
  //! 1 where the cell is solid: the LiDAR's occupancy or a solid camera class (the fused
  //! `obstacle` map, kept even when the feature set has no obstacle map). Shared, like observed().
  std::shared_ptr<const core::Grid<std::uint8_t>> solid() const { return solidMap_; }
  const FeatureSet& featureSet() const { return set_; }
  const GroundProjection& projection() const { return *projection_; }
  const core::GridGeometry& geometry() const { return projection_->geometry(); }
  bool dirty() const { return !changed_.empty(); }

 private:
  LiveFeatures() = default;
  void mark(const costlayers::CellWindow& w);
  FeatureSet set_;
  std::unique_ptr<GroundProjection> projection_;
  std::vector<std::string> intelNames_;  //!< the maps the current intel writes
  BinaryMaps maps_;
  std::shared_ptr<FeatureStack> stack_;
  costlayers::CellWindow changed_{};  //!< binary-map cells changed since the last update()
  bool lidarObstacles_ = false;
  std::vector<int> solid_;                 //!< solid class indices
  core::Grid<std::uint8_t> lidar_;         //!< the LiDAR's occupancy
  std::shared_ptr<core::Grid<std::uint8_t>> observed_;
  std::shared_ptr<core::Grid<std::uint8_t>> solidMap_;
  void fuseObstacles(const costlayers::CellWindow& w);  //!< `obstacle` comes from the LiDAR (updateObstacles was called)
};

}  // namespace latnav::perception
