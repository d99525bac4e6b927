#include "latnav/costlayers/InflationLayer.hpp"

#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>

namespace latnav::costlayers {

struct InflationLayer::Work {
  cv::Mat freeMask, dist;
};

InflationLayer::Params InflationLayer::withFootprint(Params p, const core::Polygon& footprint) {
  if (p.inscribedRadius_m < 0) p.inscribedRadius_m = footprint.size() >= 3 ? footprint.inscribedRadius() : 0.0;
  if (p.inflationRadius_m < 0) p.inflationRadius_m = footprint.size() >= 3 ? footprint.circumscribedRadius() : 0.0;
  return p;
}

InflationLayer::InflationLayer(std::string name, const Params& params) : CostLayer(std::move(name), params.combine), params_(params) {}

core::Status InflationLayer::configure(const core::GridGeometry& geometry) {
  if (params_.inscribedRadius_m < 0 || params_.inflationRadius_m < 0)
    return core::makeError("inflation radii must be resolved (>= 0); use InflationLayer::withFootprint");
  if (params_.inflationRadius_m < params_.inscribedRadius_m)
    return core::makeError("inflation_radius_m " + std::to_string(params_.inflationRadius_m) +
                           " is smaller than inscribed_radius_m " + std::to_string(params_.inscribedRadius_m));
  if (!(params_.costScalingFactor >= 0) || !(params_.maxCost >= 0))
    return core::makeError("cost_scaling_factor and max_cost must be >= 0");
  costs_ = core::CostGrid(geometry, std::numeric_limits<float>::quiet_NaN());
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

void InflationLayer::update(const core::CostGrid& master, const CellWindow& window) {
  const auto& g = costs_.geometry();
  const CellWindow w = window.clipped(g);
  if (w.empty()) return;
  const double res = g.resolution_m;
  const int margin = static_cast<int>(std::ceil(params_.inflationRadius_m / res)) + 1;
  const CellWindow big = w.grown(margin).clipped(g);
  const int bw = big.x1 - big.x0, bh = big.y1 - big.y0;
  // Distance to the nearest lethal cell of the master (the layers below), in cells.
  // Work buffers are members: reallocating 5 MB per update costs page faults.
  if (!work_) work_ = std::make_shared<Work>();
  cv::Mat& freeMask = work_->freeMask;
  freeMask.create(bh, bw, CV_8UC1);
  bool anyLethal = false;
  for (int y = 0; y < bh; ++y) {
    unsigned char* row = freeMask.ptr<unsigned char>(y);
    for (int x = 0; x < bw; ++x) {
      const bool lethal = master(big.x0 + x, big.y0 + y) == std::numeric_limits<float>::infinity();
      row[x] = lethal ? 0 : 255;
      anyLethal = anyLethal || lethal;
    }
  }
  const float nan = std::numeric_limits<float>::quiet_NaN();
  if (!anyLethal) {
    for (int y = w.y0; y < w.y1; ++y)
      for (int x = w.x0; x < w.x1; ++x) costs_(x, y) = nan;
    return;
  }
  cv::Mat& dist = work_->dist;
  cv::distanceTransform(freeMask, dist, cv::DIST_L2, cv::DIST_MASK_PRECISE);
  // The exact transform gives sqrt(k) for integer k = dx^2 + dy^2: tabulate the cost by k.
  const int maxK = (margin + 1) * (margin + 1) * 2;
  if (static_cast<int>(table_.size()) != maxK + 1 || tableResolution_ != res) {
    table_.resize(static_cast<std::size_t>(maxK) + 1);
    for (int k = 0; k <= maxK; ++k) table_[static_cast<std::size_t>(k)] = costAt(std::sqrt(static_cast<double>(k)) * res);
    tableResolution_ = res;
  }
  for (int y = w.y0; y < w.y1; ++y) {
    const float* drow = dist.ptr<float>(y - big.y0);
    float* out = &costs_(w.x0, y);
    for (int x = w.x0; x < w.x1; ++x) {
      const float d = drow[x - big.x0];
      const int k = static_cast<int>(d * d + 0.5f);
      *out++ = k <= maxK ? table_[static_cast<std::size_t>(k)] : nan;
    }
  }
}

}  // namespace latnav::costlayers
