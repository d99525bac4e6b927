#include "latnav/costlayers/LayeredCostMap.hpp"

#include <cmath>
#include <algorithm>
#include <limits>

namespace latnav::costlayers {

LayeredCostMap::LayeredCostMap(const core::GridGeometry& geometry, LayeredCostMapParams params)
    : geometry_(geometry), params_(params) {
  master_ = std::make_shared<const core::CostGrid>(geometry_, params_.unknownCost);
}

core::Status LayeredCostMap::addLayer(std::unique_ptr<CostLayer> layer) {
  if (!layer) return core::makeError("layered cost map: null layer");
  for (const auto& l : layers_)
    if (l->name() == layer->name()) return core::makeError("layered cost map: duplicate layer name '" + layer->name() + "'");
  if (auto s = layer->configure(geometry_); !s)
    return core::makeError("layer '" + layer->name() + "' (" + layer->type() + "): " + s.error().message);
  std::lock_guard<std::mutex> lock(mutex_);
  layers_.push_back(std::move(layer));
  return core::Ok{};
}

void LayeredCostMap::update(const CellWindow& window) {
  std::lock_guard<std::mutex> lock(mutex_);
  const CellWindow w = window.clipped(geometry_);
  if (w.empty()) return;
  // Build the new master from a copy of the old one, so cells outside the window are kept and
  // planners holding the old snapshot are never disturbed. The buffer of the snapshot before it
  // is reused when no planner holds it any more.
  if (!(scratch_.geometry() == geometry_) || scratch_.size() != master_->size())
    scratch_ = core::CostGrid(geometry_, 0.0f);
  std::copy(master_->values().begin(), master_->values().end(), scratch_.values().begin());
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (int y = w.y0; y < w.y1; ++y) std::fill(&scratch_(w.x0, y), &scratch_(w.x0, y) + (w.x1 - w.x0), nan);
  for (auto& layer : layers_) {
    layer->update(scratch_, w);
    combineInto(scratch_, layer->costs(), layer->combineRule(), w);
  }
  for (int y = w.y0; y < w.y1; ++y)
    for (int x = w.x0; x < w.x1; ++x) {
      float& c = scratch_(x, y);
      if (c != c) c = params_.unknownCost;
    }
  auto previous = std::move(spare_);
  spare_ = master_;
  master_ = std::make_shared<const core::CostGrid>(std::move(scratch_));
  scratch_ = core::CostGrid();
  // The snapshot before last: if nobody holds it, its buffer becomes the next scratch.
  if (previous && previous.use_count() == 1) scratch_ = std::move(const_cast<core::CostGrid&>(*previous));
}

void LayeredCostMap::updateDirty(int margin) {
  CellWindow u{};
  bool any = false;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    for (const auto& l : layers_) {
      const CellWindow d = l->dirtyWindow();
      if (d.empty()) continue;
      u = any ? CellWindow{std::min(u.x0, d.x0), std::min(u.y0, d.y0), std::max(u.x1, d.x1), std::max(u.y1, d.y1)} : d;
      any = true;
    }
  }
  if (any) update(u.grown(margin));
}

std::shared_ptr<const core::CostGrid> LayeredCostMap::master() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return master_;
}

CostLayer* LayeredCostMap::findLayer(const std::string& name) {
  for (auto& l : layers_)
    if (l->name() == name) return l.get();
  return nullptr;
}

}  // namespace latnav::costlayers
