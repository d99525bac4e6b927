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

namespace {
void copyWindow(core::CostGrid& to, const core::CostGrid& from, const CellWindow& w) {
  for (int y = w.y0; y < w.y1; ++y) std::copy(&from(w.x0, y), &from(w.x0, y) + (w.x1 - w.x0), &to(w.x0, y));
}
}  // namespace

int LayeredCostMap::totalInfluenceCells() const {
  int total = 0;
  for (const auto& l : layers_) total += l->influenceRadiusCells();
  return total;
}

void LayeredCostMap::update(const CellWindow& window) {
  std::lock_guard<std::mutex> lock(mutex_);
  const CellWindow w = window.clipped(geometry_);
  if (w.empty()) return;
  const CellWindow all = CellWindow::all(geometry_);
  // A layer that reads the master around a cell (inflation) needs the layers before it over its
  // window grown by its influence radius; so layer i computes w grown by the influence radii of
  // the layers after it, and every layer sees exactly the inputs a full update would give it.
  int reach = totalInfluenceCells();
  const CellWindow inputs = w.grown(reach).clipped(geometry_);
  // Build the new master in a buffer apart from the snapshot planners hold, so they are never
  // disturbed: cells outside the window keep the current master's values. The buffer is usually
  // the snapshot before last, which differs from the current master only in the last two
  // windows; otherwise it is copied whole.
  if (!(scratch_.geometry() == geometry_) || scratch_.size() != master_->size()) {
    scratch_ = core::CostGrid(geometry_, 0.0f);
    scratchGeneration_ = kNoGeneration;
  }
  if (!(inputs == all)) {
    if (scratchGeneration_ != kNoGeneration && scratchGeneration_ + 2 == generation_) {
      copyWindow(scratch_, *master_, recentWindows_[0]);
      copyWindow(scratch_, *master_, recentWindows_[1]);
    } else {
      std::copy(master_->values().begin(), master_->values().end(), scratch_.values().begin());
    }
  }
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (int y = inputs.y0; y < inputs.y1; ++y)
    std::fill(&scratch_(inputs.x0, y), &scratch_(inputs.x0, y) + (inputs.x1 - inputs.x0), nan);
  for (auto& layer : layers_) {
    reach -= layer->influenceRadiusCells();
    const CellWindow lw = w.grown(reach).clipped(geometry_);
    layer->update(scratch_, lw);
    combineInto(scratch_, layer->costs(), layer->combineRule(), lw);
  }
  const float unknown = params_.unknownCost;
  for (int y = w.y0; y < w.y1; ++y) {
    float* row = &scratch_(w.x0, y);
    for (int x = 0; x < w.x1 - w.x0; ++x) row[x] = row[x] != row[x] ? unknown : row[x];
  }
  // Around the window the buffer holds partial combinations (inputs of later layers): restore them.
  for (int y = inputs.y0; y < inputs.y1; ++y) {
    if (y < w.y0 || y >= w.y1) {
      copyWindow(scratch_, *master_, {inputs.x0, y, inputs.x1, y + 1});
    } else {
      copyWindow(scratch_, *master_, {inputs.x0, y, w.x0, y + 1});
      copyWindow(scratch_, *master_, {w.x1, y, inputs.x1, y + 1});
    }
  }
  auto previous = std::move(spare_);
  spare_ = master_;
  master_ = std::make_shared<const core::CostGrid>(std::move(scratch_));
  ++generation_;
  recentWindows_[1] = recentWindows_[0];
  recentWindows_[0] = w;
  scratch_ = core::CostGrid();
  scratchGeneration_ = kNoGeneration;
  // The snapshot before last: if nobody holds it, its buffer becomes the next scratch.
  if (previous && previous.use_count() == 1) {
    scratch_ = std::move(const_cast<core::CostGrid&>(*previous));
    scratchGeneration_ = generation_ - 2;
  }
}

void LayeredCostMap::updateDirty(int margin) {
  CellWindow u{};
  bool any = false;
  int influence = 0;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    for (const auto& l : layers_) {
      const CellWindow d = l->dirtyWindow();
      if (d.empty()) continue;
      u = any ? CellWindow{std::min(u.x0, d.x0), std::min(u.y0, d.y0), std::max(u.x1, d.x1), std::max(u.y1, d.y1)} : d;
      any = true;
    }
    influence = totalInfluenceCells();
  }
  // A change reaches at most the sum of the influence radii of the layers above it.
  if (any) update(u.grown(margin + influence));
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
