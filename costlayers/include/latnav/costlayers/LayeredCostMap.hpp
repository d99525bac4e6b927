#pragma once
//! LayeredCostMap: the ordered cost layers of a stack and the float master grid they combine
//! into, the grid the lattice planner searches. The map owns the only lock: updates build a new
//! master while planners keep reading their snapshot (`std::shared_ptr<const CostGrid>`), and
//! the swap is atomic. Cells still unknown after every layer get `unknownCost`, so the planner
//! never sees NaN.
//!
//!   LayeredCostMap map(geometry, {.unknownCost = 50.0f});
//!   map.addLayer(std::make_unique<StaticLayer>(...));
//!   map.update();
//!   auto grid = map.master();   // immutable snapshot for the planner
#include <array>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "latnav/core/Expected.hpp"
#include "latnav/core/Grid.hpp"
#include "latnav/costlayers/CostLayer.hpp"

namespace latnav::costlayers {

struct LayeredCostMapParams {
  float unknownCost = 50.0f;  //!< cost of cells no layer knows (>= 0; +inf makes unknown lethal)
};

class LayeredCostMap {
 public:
  LayeredCostMap(const core::GridGeometry& geometry, LayeredCostMapParams params = {});

  //! Configures the layer on the map's geometry and appends it; the error names the layer.
  core::Status addLayer(std::unique_ptr<CostLayer> layer);
  //! Every layer updates `window` (default: the whole map) in order, then the master is
  //! recombined there. Cells outside the window keep their values. Inside it the result equals
  //! a full update's (layers that read around a cell get their inputs from the window grown by
  //! their influence radius), provided the layers changed nothing outside it.
  void update(const CellWindow& window);
  void update() { update(CellWindow::all(geometry_)); }
  //! Updates only the union of the layers' dirty windows, grown by the layers' influence radii
  //! (so the master equals a full update's everywhere) plus `margin` cells.
  void updateDirty(int margin = 0);

  std::shared_ptr<const core::CostGrid> master() const;
  const core::GridGeometry& geometry() const { return geometry_; }
  const LayeredCostMapParams& params() const { return params_; }
  std::size_t layerCount() const { return layers_.size(); }
  CostLayer& layer(std::size_t i) { return *layers_[i]; }
  const CostLayer& layer(std::size_t i) const { return *layers_[i]; }
  //! nullptr when no layer has that name.
  CostLayer* findLayer(const std::string& name);
  //! Runs f(layer) under the map's lock (for feeding sensor data into a layer safely).
  template <class F>
  void withLayer(CostLayer& layer, F&& f) {
    std::lock_guard<std::mutex> lock(mutex_);
    f(layer);
  }

 private:
  static constexpr std::uint64_t kNoGeneration = ~std::uint64_t{0};
  int totalInfluenceCells() const;

  core::GridGeometry geometry_;
  LayeredCostMapParams params_;
  std::vector<std::unique_ptr<CostLayer>> layers_;
  mutable std::mutex mutex_;
  std::shared_ptr<const core::CostGrid> master_;
  std::shared_ptr<const core::CostGrid> spare_;  // the previous snapshot, recycled when unheld
  core::CostGrid scratch_;
  std::uint64_t generation_ = 0;                   // updates that built master_
  std::uint64_t scratchGeneration_ = kNoGeneration;  // the update that built scratch_'s contents, if known
  std::array<CellWindow, 2> recentWindows_{};      // windows of the updates that built master_ and spare_
};

}  // namespace latnav::costlayers
