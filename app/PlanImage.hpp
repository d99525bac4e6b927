#pragma once
//! Pictures of plans: the cost map (grey, darker = costlier, black = lethal), the expanded
//! states (light blue), the plan's dense centre line (red) and footprint outlines along it
//! (orange), start (green) and goal (blue); the title, a legend and a scale bar top- and
//! bottom-left, the grey ramp's costs top-right. Written as PNG through OpenCV.
//!
//!   PlanImageOptions o; o.footprint = fp;
//!   Status s = writePlanImage("plan.png", costs, {&plan}, o);
#include <string>
#include <vector>

#include "latnav/core/Expected.hpp"
#include "latnav/core/Grid.hpp"
#include "latnav/core/Polygon.hpp"
#include "latnav/lattice/PlannerTypes.hpp"

namespace latnav::app {

struct PlanImageOptions {
  core::Polygon footprint;               //!< drawn every `footprintEvery` states when not empty
  int footprintEvery = 4;
  std::vector<core::Point2> expanded;    //!< world positions of expanded states
  int maxSide_px = 1600;                 //!< large maps are drawn scaled down
  std::string title;
  std::vector<std::string> planLabels;   //!< the legend's name of each plan ("plan 1", ... when missing)
};

core::Status writePlanImage(const std::string& path, const core::CostGrid& costs,
                            const std::vector<const lattice::Plan*>& plans, const PlanImageOptions& options);

}  // namespace latnav::app
