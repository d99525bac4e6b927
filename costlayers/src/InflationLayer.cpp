#include "latnav/costlayers/InflationLayer.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace latnav::costlayers {

InflationLayer::Params InflationLayer::withFootprint(Params p, const core::Polygon& footprint) {
  if (p.inscribedRadius_m < 0) p.inscribedRadius_m = footprint.size() >= 3 ? footprint.inscribedRadius() : 0.0;
  if (p.inflationRadius_m < 0) p.inflationRadius_m = footprint.size() >= 3 ? footprint.circumscribedRadius() : 0.0;
  return p;
}

InflationLayer::InflationLayer(std::string name, const Params& params)
    : CostLayer(std::move(name), params.combine), params_(params) {}

core::Status InflationLayer::configure(const core::GridGeometry& geometry) {
  if (params_.inscribedRadius_m < 0 || params_.inflationRadius_m < 0)
    return core::makeError("inflation radii must be resolved (>= 0); use InflationLayer::withFootprint");
  if (params_.inflationRadius_m < params_.inscribedRadius_m)
    return core::makeError("inflation_radius_m " + std::to_string(params_.inflationRadius_m) +
                           " is smaller than inscribed_radius_m " + std::to_string(params_.inscribedRadius_m));
  if (!(params_.costScalingFactor >= 0) || !(params_.maxCost >= 0))
    return core::makeError("cost_scaling_factor and max_cost must be >= 0");
  if (!(geometry.resolution_m > 0)) return core::makeError("inflation needs a resolution > 0");
  const double reach = std::ceil(params_.inflationRadius_m / geometry.resolution_m);
  if (reach > 1024)
    return core::makeError("inflation_radius_m " + std::to_string(params_.inflationRadius_m) +
                           " is more than 1024 cells");
  reach_ = static_cast<int>(reach);
  costs_ = core::CostGrid(geometry, std::numeric_limits<float>::quiet_NaN());
  // Cells at a squared distance k [cells^2] cost costAt(sqrt(k) * resolution); k >= (reach + 1)^2
  // is beyond the radius (NaN), so the table ends there.
  const int kFar = (reach_ + 1) * (reach_ + 1);
  table_.resize(static_cast<std::size_t>(kFar) + 1);
  for (int k = 0; k <= kFar; ++k)
    table_[static_cast<std::size_t>(k)] = costAt(std::sqrt(static_cast<double>(k)) * geometry.resolution_m);
  return core::Ok{};
}

float InflationLayer::costAt(double d) const {
  constexpr float kInf = std::numeric_limits<float>::infinity();
  if (d <= 0) return kInf;
  if (d <= params_.inscribedRadius_m) return params_.inscribedLethal ? kInf : params_.maxCost;
  if (d <= params_.inflationRadius_m)
    return static_cast<float>(params_.maxCost * std::exp(-params_.costScalingFactor * (d - params_.inscribedRadius_m)));
  return std::numeric_limits<float>::quiet_NaN();
}

template <class T>
void InflationLayer::inflate(const core::CostGrid& master, const CellWindow& w, std::vector<T>& column,
                             std::vector<T>& squared, std::vector<T>& best) {
  constexpr float kInf = std::numeric_limits<float>::infinity();
  const auto& g = costs_.geometry();
  const int r = reach_;
  const T cap = static_cast<T>(r + 1);  // "no lethal cell within reach": its square is already past the radius
  const int kFar = (r + 1) * (r + 1);   // table_[kFar] is NaN, and so is every larger squared distance
  // The input window: w grown by the reach. Rows are clipped to the grid; columns are padded with
  // cells that are never lethal, so the horizontal pass needs no bounds checks.
  const int by0 = std::max(0, w.y0 - r), by1 = std::min(g.height, w.y1 + r);
  const int bx0 = w.x0 - r;
  const int gx0 = std::max(0, bx0), gx1 = std::min(g.width, w.x1 + r);
  const int ww = w.x1 - w.x0;
  const std::size_t stride = static_cast<std::size_t>(ww + 2 * r);
  const int rows = by1 - by0;
  const std::size_t need = stride * static_cast<std::size_t>(rows);
  if (column.size() < need) column.resize(need);
  if (squared.size() < stride) squared.resize(stride);
  if (best.size() < static_cast<std::size_t>(ww)) best.resize(static_cast<std::size_t>(ww));
  const int i0 = gx0 - bx0, i1 = gx1 - bx0;  // columns inside the grid
  const std::size_t width = static_cast<std::size_t>(g.width);

  // Vertical pass: distance [cells] to the nearest lethal cell in the same column, capped.
  for (int y = 0; y < rows; ++y) {
    T* row = column.data() + static_cast<std::size_t>(y) * stride;
    const T* above = y > 0 ? row - stride : nullptr;
    const float* m = master.data() + static_cast<std::size_t>(by0 + y) * width + gx0 - i0;
    std::fill(row, row + i0, cap);
    std::fill(row + i1, row + stride, cap);
    if (above) {
      for (int i = i0; i < i1; ++i) {
        const T up = above[i] < cap ? static_cast<T>(above[i] + 1) : cap;
        row[i] = m[i] == kInf ? T{0} : up;
      }
    } else {
      for (int i = i0; i < i1; ++i) row[i] = m[i] == kInf ? T{0} : cap;
    }
  }
  for (int y = rows - 2; y >= 0; --y) {
    T* row = column.data() + static_cast<std::size_t>(y) * stride;
    const T* below = row + stride;
    for (int i = i0; i < i1; ++i) {
      const T down = static_cast<T>(below[i] + 1);
      row[i] = down < row[i] ? down : row[i];
    }
  }
  // Horizontal pass, for the output rows only: k(x) = min over |d| <= reach of dy(x + d)^2 + d^2.
  const float* table = table_.data();
  for (int y = w.y0; y < w.y1; ++y) {
    const T* col = column.data() + static_cast<std::size_t>(y - by0) * stride;
    T* sq = squared.data();
    for (std::size_t i = 0; i < stride; ++i) sq[i] = static_cast<T>(col[i] * col[i]);
    T* k = best.data();
    const T* centre = sq + r;
    for (int x = 0; x < ww; ++x) k[x] = centre[x];
    for (int d = 1; d < r + 1; ++d) {
      const T dd = static_cast<T>(d * d);
      const T* left = centre - d;
      const T* right = centre + d;
      for (int x = 0; x < ww; ++x) {
        const T side = left[x] < right[x] ? left[x] : right[x];
        const T c = static_cast<T>(side + dd);
        k[x] = c < k[x] ? c : k[x];
      }
    }
    float* out = &costs_(w.x0, y);
    for (int x = 0; x < ww; ++x) out[x] = table[k[x] < kFar ? k[x] : kFar];
  }
}

void InflationLayer::update(const core::CostGrid& master, const CellWindow& window) {
  const CellWindow w = window.clipped(costs_.geometry());
  if (w.empty()) return;
  // 16-bit squared distances while 2 (reach + 1)^2 fits: twice the cells per SIMD instruction.
  if (2 * (reach_ + 1) * (reach_ + 1) <= std::numeric_limits<std::int16_t>::max())
    inflate(master, w, column16_, squared16_, best16_);
  else
    inflate(master, w, column32_, squared32_, best32_);
}

}  // namespace latnav::costlayers
