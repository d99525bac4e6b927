#pragma once
//! InflationLayer (type "inflation"): cost that decays with the Euclidean distance d to the
//! nearest lethal cell of the layers below it, as Nav2's inflation does:
//!   d = 0 (a lethal cell)           : +inf
//!   0 < d <= r_inscribed            : +inf if inscribedLethal, else maxCost
//!   r_inscribed < d <= r_inflation  : maxCost * exp(-costScalingFactor * (d - r_inscribed))
//!   d > r_inflation                 : NaN (no information: unknown cells stay unknown)
//! The radii default to the footprint's inscribed and circumscribed radii.
//! The distance is exact (squared distance in cells, dx^2 + dy^2, to the nearest lethal cell) but
//! only looked for up to the inflation radius: a window's costs depend on the master inside the
//! window grown by influenceRadiusCells(), so a windowed update equals a full one there.
//!
//!   InflationLayer::Params p; p.inflationRadius_m = 0.6;
//!   map.addLayer(std::make_unique<InflationLayer>("inflation", InflationLayer::withFootprint(p, footprint)));
#include <cstdint>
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
  //! ceil(inflation radius / resolution): lethal cells farther (in x or y) cannot matter.
  int influenceRadiusCells() const override { return reach_; }
  const Params& params() const { return params_; }
  //! The cost at distance d [m] (the table above).
  float costAt(double d_m) const;

 private:
  template <class T>
  void inflate(const core::CostGrid& master, const CellWindow& w, std::vector<T>& column, std::vector<T>& squared,
               std::vector<T>& best);

  Params params_;
  int reach_ = 0;                   // [cells] ceil(inflation radius / resolution)
  std::vector<float> table_;        // cost by squared distance k = dx^2 + dy^2 [cells^2], k <= (reach_ + 1)^2
  // Work buffers reused across updates (a per-update allocation of the full-map buffers costs
  // page faults). 16-bit while the squared distances fit, which halves the memory traffic.
  std::vector<std::int16_t> column16_, squared16_, best16_;
  std::vector<std::int32_t> column32_, squared32_, best32_;
};

}  // namespace latnav::costlayers
