#pragma once
//! UnknownLayer (type "unknown"): gives cells that every layer below it left unknown (NaN) a
//! cost, e.g. the relatively high cost the paper's baseline gives unknown space. Elsewhere it
//! has no information (NaN).
//!
//!   map.addLayer(std::make_unique<UnknownLayer>("unknown", UnknownLayer::Params{50.0f}));
#include "latnav/costlayers/CostLayer.hpp"

namespace latnav::costlayers {

class UnknownLayer : public CostLayer {
 public:
  struct Params {
    float cost = 50.0f;  //!< >= 0; +inf makes unknown space lethal
    CombineRule combine = CombineRule::Max;
  };
  UnknownLayer(std::string name, const Params& params) : CostLayer(std::move(name), params.combine), params_(params) {}
  std::string type() const override { return "unknown"; }
  core::Status configure(const core::GridGeometry& geometry) override;
  void update(const core::CostGrid& master, const CellWindow& window) override;

 private:
  Params params_;
};

}  // namespace latnav::costlayers
