#pragma once
//! InflationLayer (type "inflation"): cost that decays with the Euclidean distance d to the
//! nearest lethal cell of the layers below it (exact distance transform over the window grown by
//! the inflation radius), as Nav2's inflation does:
//!   d = 0 (a lethal cell)           : +inf
//!   0 < d <= r_inscribed            : +inf if inscribedLethal, else maxCost
//!   r_inscribed < d <= r_inflation  : maxCost * exp(-costScalingFactor * (d - r_inscribed))
//!   d > r_inflation                 : NaN (no information: unknown cells stay unknown)
//! The radii default to the footprint's inscribed and circumscribed radii.
//!
//!   InflationLayer::Params p; p.inflationRadius_m = 0.6;
//!   map.addLayer(std::make_unique<InflationLayer>("inflation", InflationLayer::withFootprint(p, footprint)));
#include <memory>
#include <vector>

#include "latnav/core/Polygon.hpp"
#include "latnav/costlayers/CostLayer.hpp"

namespace latnav::costlayers {

class InflationLayer : public CostLayer {
 public:
  struct Params {
    double inflationRadius_m = 0.55;     //!< < 0: the footprint's circumscribed radius
    double inscribedRadius_m = -1.0;     //!< < 0: the footprint's inscribed radius (0 for a point)
    double costScalingFactor = 3.0;      //!< [1/m]
    float maxCost = 100.0f;              //!< cost at the inscribed radius
    bool inscribedLethal = false;        //!< true: cells within the inscribed radius are lethal
    CombineRule combine = CombineRule::Max;
  };
  //! Resolves the negative (automatic) radii from the footprint.
  static Params withFootprint(Params p, const core::Polygon& footprint);

  InflationLayer(std::string name, const Params& params);
  std::string type() const override { return "inflation"; }
  core::Status configure(const core::GridGeometry& geometry) override;
  void update(const core::CostGrid& master, const CellWindow& window) override;
  const Params& params() const { return params_; }
  //! The cost at distance d [m] (the table above).
  float costAt(double d_m) const;

 private:
  Params params_;
  std::vector<float> table_;       // cost by squared distance in cells
  struct Work;                     // OpenCV buffers, kept out of this header
  std::shared_ptr<Work> work_;
  double tableResolution_ = 0.0;
};

}  // namespace latnav::costlayers
