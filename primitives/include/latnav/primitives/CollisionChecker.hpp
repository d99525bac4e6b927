#pragma once
//! CollisionChecker: exact collision of a vehicle's footprint, as a convex prism, against obstacle
//! cells as boxes (and convex obstacle polygons), through FCL (kept inside the .cpp). It is the reference the grid swept-cell
//! model (lattice/FootprintCells.hpp) is verified against, and what `latnav feasibility --map`
//! checks paths with.
//!
//!   auto checker = CollisionChecker::create(vehicle.footprint).value();
//!   checker.setObstacles(occupied);                     // Grid<uint8_t>, 1 = occupied
//!   std::vector<CollisionHit> hits = checker.checkPath(poses);
//!
//! Motion between two poses is the linear interpolation of x, y and the shortest heading change
//! (as the swept-cell model interpolates); it is sampled every <= maxStep_m of translation and
//! <= maxStep_m / circumscribed radius of rotation, so no point of the footprint moves more than
//! 2 * maxStep_m between samples, and each sample is an exact FCL prism-box test. A cell box
//! that only touches the footprint (zero overlap area) may go either way.
#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include "latnav/core/Expected.hpp"
#include "latnav/core/Grid.hpp"
#include "latnav/core/Polygon.hpp"
#include "latnav/core/Pose2.hpp"
#include "latnav/primitives/Feasibility.hpp"

namespace latnav::primitives {

struct CollisionHit {
  std::size_t poseIndex = 0;  //!< the path pose that ends the colliding segment (0: the first pose itself)
  core::Pose2 pose;           //!< the sampled pose that collides
  core::CellIndex cell;       //!< the obstacle cell hit (grid indices; may lie outside the grid)
  bool outsideMap = false;    //!< the cell lies outside the grid (outside counts as an obstacle)
  int polygon = -1;           //!< index of the obstacle polygon hit (setPolygonObstacles), -1 for a cell
};

//! Cell offset relative to the cell whose centre is (0, 0), as lattice::CellOffset.
struct CellXY {
  int x = 0;
  int y = 0;
  bool operator==(const CellXY&) const = default;
  auto operator<=>(const CellXY&) const = default;
};

class CollisionChecker {
 public:
  //! The footprint must be convex with at least 3 vertices (either orientation); the error says
  //! which vertex breaks convexity.
  static core::Expected<CollisionChecker> create(const core::Polygon& footprint);
  CollisionChecker(CollisionChecker&&) noexcept;
  CollisionChecker& operator=(CollisionChecker&&) noexcept;
  ~CollisionChecker();

  //! Occupied cells (value != 0) of a grid in world coordinates. Cells outside it are obstacles
  //! when `outsideIsObstacle`.
  void setObstacles(const core::Grid<std::uint8_t>& occupied, bool outsideIsObstacle = true);
  //! Obstacles as convex polygons in world coordinates (checked before the cells; a non-convex one
  //! is an error naming its index and reflex vertex, and leaves the previous ones in place).
  core::Status setPolygonObstacles(const std::vector<core::Polygon>& polygons);

  //! The first obstacle cell the footprint at `pose` (world frame) overlaps, if any.
  std::optional<CollisionHit> collision(const core::Pose2& pose) const;
  //! Every colliding segment of a path, one hit per segment (its first sample that collides); the
  //! first pose on its own is index 0. maxStep_m: see the header comment; 0 means resolution / 8
  //! (0.01 m without a grid).
  std::vector<CollisionHit> checkPath(const std::vector<core::Pose2>& poses, double maxStep_m = 0.0) const;

  //! Cells (offsets from the cell centred on the origin, cell size `resolution_m`) that the
  //! footprint overlaps anywhere along `poses` (relative to that cell's centre), by FCL on every
  //! cell of the sampled poses' bounding boxes. Sorted, unique. The exact counterpart of
  //! lattice::sweptCells(). maxStep_m 0: resolution / 16.
  std::vector<CellXY> sweptCells(const std::vector<core::Pose2>& poses, double resolution_m, double maxStep_m = 0.0) const;

  const core::Polygon& footprint() const;

 private:
  struct Impl;
  explicit CollisionChecker(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

//! Headings for a path without theta: the direction of travel of the segment leaving each pose
//! (the last pose keeps the previous one); at a cusp (a turn of more than pi / 2 between segments)
//! the vehicle reverses, so the heading stays and the travel is backwards.
std::vector<core::Pose2> headingsFromTravel(const std::vector<core::Pose2>& path);

//! checker.checkPath() as feasibility violations of type Collision (value: 1, limit: 0), one per
//! colliding segment, the message naming the path index, the colliding pose and the cell.
void appendCollisionViolations(const CollisionChecker& checker, const std::vector<core::Pose2>& path,
                               FeasibilityReport& report);

}  // namespace latnav::primitives
