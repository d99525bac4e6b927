#pragma once
//! Cells a footprint covers, and cells a motion primitive sweeps, as offsets from the cell the
//! motion starts in. Computed once per primitive set and footprint (see ActionTable).
//! Rule: a cell is covered when the polygon overlaps it with positive area, found as the cells
//! crossed by the polygon's edges (exact grid traversal) plus the cells whose centre is inside.
//! An empty footprint is a point robot: the cell under the pose.
//!
//!   auto cells = footprintCells(Polygon::rectangle(-0.3, 0.3, -0.2, 0.2), {0, 0, 0.5}, 0.05);
//!   auto swept = sweptCells(footprint, primitive.poses, 0.05);  // excludes nothing
#include <vector>

#include "latnav/core/Expected.hpp"
#include "latnav/core/Grid.hpp"
#include "latnav/core/Polygon.hpp"
#include "latnav/core/Pose2.hpp"

namespace latnav::lattice {

struct CellOffset {
  int dx = 0;
  int dy = 0;
  bool operator==(const CellOffset&) const = default;
  auto operator<=>(const CellOffset&) const = default;
};

//! A footprint a planner on `geometry` can use: finite vertices (metres about the vehicle's
//! origin) that reach no farther than the map's diagonal. A larger one fits nowhere, and its cell
//! lists would grow with its area in cells (a 1e6 m box would never finish). `who` starts the
//! message, e.g. "lattice environment".
core::Status checkFootprintFits(const core::Polygon& footprint, const core::GridGeometry& geometry, const char* who);

//! Cell offset containing a point given relative to the centre of cell (0, 0).
CellOffset cellOf(double x, double y, double resolution_m);

//! Cells covered by `footprint` placed at `pose` (pose relative to the centre of cell (0, 0)).
//! Sorted, unique.
std::vector<CellOffset> footprintCells(const core::Polygon& footprint, const core::Pose2& pose, double resolution_m);

//! Largest motion of any footprint point between two samples of sweptCells() [cells].
inline constexpr double kSweepStep = 0.125;

//! Cells the footprint overlaps anywhere along the poses (linear interpolation of x, y and the
//! shortest heading change between consecutive poses), conservatively: samples are taken so that
//! no footprint point moves more than kSweepStep cells between them (translation plus rotation
//! times the footprint's circumscribed radius), and each sampled footprint is grown by half that
//! (its edges shifted outwards, its corners boxed), which contains every footprint in between. So no
//! cell the moving footprint overlaps is missed, and every extra cell lies within kSweepStep / 2 of
//! it, i.e. in the ring of cells around the exact swept cells (verified against FCL in
//! tests/lattice/SweptCellsFclTest.cpp). Plus the cells of the centre line. Sorted, unique.
std::vector<CellOffset> sweptCells(const core::Polygon& footprint, const std::vector<core::Pose2>& poses,
                                   double resolution_m);

//! Length of the polyline through `poses` inside each cell it crosses (exact segment-grid
//! traversal), in order of first visit; lengths sum to the polyline length.
struct CellLength {
  CellOffset cell;
  double length_m = 0.0;
  //! The sum of the segments' unit directions times their lengths in the cell: the direction of
  //! travel there (backwards for a reverse primitive); (0, 0) where no length falls.
  core::Point2 direction{0.0, 0.0};
};
std::vector<CellLength> centerlineCells(const std::vector<core::Pose2>& poses, double resolution_m);

}  // namespace latnav::lattice
