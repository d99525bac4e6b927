#include "latnav/costlayers/UnknownLayer.hpp"

#include <limits>

namespace latnav::costlayers {

core::Status UnknownLayer::configure(const core::GridGeometry& geometry) {
  if (!(params_.cost >= 0)) return core::makeError("cost must be >= 0, got " + std::to_string(params_.cost));
  costs_ = core::CostGrid(geometry, std::numeric_limits<float>::quiet_NaN());
  return core::Ok{};
}

void UnknownLayer::update(const core::CostGrid& master, const CellWindow& window) {
  const CellWindow w = window.clipped(costs_.geometry());
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (int y = w.y0; y < w.y1; ++y)
    for (int x = w.x0; x < w.x1; ++x) {
      const float m = master(x, y);
      costs_(x, y) = m != m ? params_.cost : nan;
    }
}

}  // namespace latnav::costlayers
