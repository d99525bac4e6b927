#include "latnav/costlayers/StaticLayer.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace latnav::costlayers {

StaticLayer::StaticLayer(std::string name, core::CostGrid source, CombineRule rule)
    : CostLayer(std::move(name), rule), source_(std::move(source)) {}

core::Expected<std::unique_ptr<StaticLayer>> StaticLayer::fromFile(std::string name, const Params& params) {
  auto map = io::readRosMap(params.file);
  if (!map) return map.error();
  io::RosMap::CostParams cp;
  cp.unknownCost = std::numeric_limits<float>::quiet_NaN();  // unknown stays explicit
  cp.scaleMaxCost = params.scaleMaxCost;
  return std::make_unique<StaticLayer>(std::move(name), map->toCostGrid(cp), params.combine);
}

core::Status StaticLayer::configure(const core::GridGeometry& geometry) {
  // The prior never changes: sample it onto the master's geometry once, here, so an update has
  // nothing to recompute (copying it again on every update was a tenth of a full update).
  const auto& src = source_.geometry();
  if (geometry == src) {
    costs_ = source_;
    return core::Ok{};
  }
  costs_ = core::CostGrid(geometry, std::numeric_limits<float>::quiet_NaN());
  for (int y = 0; y < geometry.height; ++y)
    for (int x = 0; x < geometry.width; ++x) {
      const auto c = src.worldToCell(geometry.cellCenter(x, y));
      if (c) costs_(x, y) = source_(c->x, c->y);
    }
  return core::Ok{};
}

void StaticLayer::update(const core::CostGrid&, const CellWindow&) {}

}  // namespace latnav::costlayers
