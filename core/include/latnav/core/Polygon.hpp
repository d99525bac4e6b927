#pragma once
//! Polygon: a simple planar polygon (footprints, intel regions), vertices counter-clockwise
//! or clockwise, not closed (the last vertex connects to the first).
//!
//!   Polygon fp = Polygon::rectangle(-0.5, 0.5, -0.3, 0.3);
//!   Polygon moved = fp.transformed({2.0, 1.0, M_PI / 4});
//!   bool inside = moved.contains({2.0, 1.0});
#include <vector>

#include "latnav/core/Pose2.hpp"

namespace latnav::core {

class Polygon {
 public:
  Polygon() = default;
  explicit Polygon(std::vector<Point2> vertices) : vertices_(std::move(vertices)) {}
  static Polygon rectangle(double minX, double maxX, double minY, double maxY) {
    return Polygon({{minX, minY}, {maxX, minY}, {maxX, maxY}, {minX, maxY}});
  }

  const std::vector<Point2>& vertices() const { return vertices_; }
  bool empty() const { return vertices_.empty(); }
  std::size_t size() const { return vertices_.size(); }

  //! Even-odd rule; points on the boundary may go either way.
  bool contains(Point2 p) const;
  //! Rotated by pose.theta, then translated by (pose.x, pose.y).
  Polygon transformed(const Pose2& pose) const;
  double area() const;  //!< signed: > 0 counter-clockwise
  //! Largest distance from the origin to a vertex (circumscribed radius about the origin).
  double circumscribedRadius() const;
  //! Smallest distance from the origin to an edge (inscribed radius, origin inside).
  double inscribedRadius() const;
  void bounds(double& minX, double& maxX, double& minY, double& maxY) const;

 private:
  std::vector<Point2> vertices_;
};

}  // namespace latnav::core
