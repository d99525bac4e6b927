#include "latnav/costlayers/StaticLayer.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace latnav::costlayers {

StaticLayer::StaticLayer(std::string name, core::CostGrid source, CombineRule rule)
    : CostLayer(std::move(name), rule), source_(std::move(source)) {}

core::Expected<std::unique_ptr<StaticLayer>> StaticLayer::fromFile(std::string name, const Params& params) {
  auto map = readRosMap(params.file);
  if (!map) return map.error();
  RosMap::CostParams cp;
  cp.unknownCost = std::numeric_limits<float>::quiet_NaN();  // unknown stays explicit
  cp.scaleMaxCost = params.scaleMaxCost;
  return std::make_unique<StaticLayer>(std::move(name), map->toCostGrid(cp), params.combine);
}

core::Status StaticLayer::configure(const core::GridGeometry& geometry) {
  costs_ = core::CostGrid(geometry, std::numeric_limits<float>::quiet_NaN());
  return core::Ok{};
}

void StaticLayer::update(const core::CostGrid&, const CellWindow& window) {
  const auto& g = costs_.geometry();
  const CellWindow w = window.clipped(g);
  const bool same = g == source_.geometry();
  const float nan = std::numeric_limits<float>::quiet_NaN();
  if (same) {
    for (int y = w.y0; y < w.y1; ++y) std::copy(&source_(w.x0, y), &source_(w.x0, y) + (w.x1 - w.x0), &costs_(w.x0, y));
    return;
  }
  for (int y = w.y0; y < w.y1; ++y)
    for (int x = w.x0; x < w.x1; ++x) {
      const auto c = source_.geometry().worldToCell(g.cellCenter(x, y));
      costs_(x, y) = c ? source_(c->x, c->y) : nan;
    }
}

}  // namespace latnav::costlayers
