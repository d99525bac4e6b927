#pragma once
//! StaticLayer (type "static"): a prior map, e.g. a ROS map_server map: occupied +inf, free 0,
//! unknown NaN (or, in scale mode, a cost between). Sampled by world position onto the master's
//! geometry (nearest cell), so the map and the master need not share a grid.
//!
//!   auto layer = StaticLayer::fromFile("static", "depot.yaml", {}).value();
//!   map.addLayer(std::move(layer));
#include <memory>
#include <string>

#include "latnav/costlayers/CostLayer.hpp"
#include "latnav/io/RosMap.hpp"

namespace latnav::costlayers {

class StaticLayer : public CostLayer {
 public:
  struct Params {
    std::string file;             //!< ROS map YAML
    float scaleMaxCost = 100.0f;  //!< scale mode: cost just below the occupied threshold
    CombineRule combine = CombineRule::Max;
  };
  //! `costs` on its own geometry: >= 0, +inf lethal, NaN unknown.
  StaticLayer(std::string name, core::CostGrid source, CombineRule rule = CombineRule::Max);
  static core::Expected<std::unique_ptr<StaticLayer>> fromFile(std::string name, const Params& params);

  std::string type() const override { return "static"; }
  //! Samples the source onto `geometry` once; the prior never changes afterwards.
  core::Status configure(const core::GridGeometry& geometry) override;
  //! Nothing to recompute: the costs were sampled in configure().
  void update(const core::CostGrid& master, const CellWindow& window) override;
  const core::CostGrid& source() const { return source_; }

 private:
  core::CostGrid source_;
};

}  // namespace latnav::costlayers
