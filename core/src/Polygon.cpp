#include "latnav/core/Polygon.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace latnav::core {

bool Polygon::contains(Point2 p) const {
  bool inside = false;
  const std::size_t n = vertices_.size();
  for (std::size_t i = 0, j = n - 1; i < n; j = i++) {
    const Point2& a = vertices_[i];
    const Point2& b = vertices_[j];
    if ((a.y > p.y) != (b.y > p.y)) {
      const double xCross = (b.x - a.x) * (p.y - a.y) / (b.y - a.y) + a.x;
      if (p.x < xCross) inside = !inside;
    }
  }
  return inside;
}

Polygon Polygon::transformed(const Pose2& pose) const {
  const double c = std::cos(pose.theta);
  const double s = std::sin(pose.theta);
  std::vector<Point2> out;
  out.reserve(vertices_.size());
  for (const Point2& v : vertices_) out.push_back({pose.x + c * v.x - s * v.y, pose.y + s * v.x + c * v.y});
  return Polygon(std::move(out));
}

double Polygon::area() const {
  double a = 0.0;
  const std::size_t n = vertices_.size();
  for (std::size_t i = 0, j = n - 1; i < n; j = i++) a += vertices_[j].x * vertices_[i].y - vertices_[i].x * vertices_[j].y;
  return 0.5 * a;
}

double Polygon::circumscribedRadius() const {
  double r = 0.0;
  for (const Point2& v : vertices_) r = std::max(r, std::hypot(v.x, v.y));
  return r;
}

double Polygon::inscribedRadius() const {
  if (vertices_.size() < 3) return 0.0;
  double r = std::numeric_limits<double>::infinity();
  const std::size_t n = vertices_.size();
  for (std::size_t i = 0, j = n - 1; i < n; j = i++) {
    const Point2& a = vertices_[j];
    const Point2& b = vertices_[i];
    const double dx = b.x - a.x;
    const double dy = b.y - a.y;
    const double len2 = dx * dx + dy * dy;
    double t = len2 > 0 ? -(a.x * dx + a.y * dy) / len2 : 0.0;
    t = std::clamp(t, 0.0, 1.0);
    r = std::min(r, std::hypot(a.x + t * dx, a.y + t * dy));
  }
  return contains({0.0, 0.0}) ? r : 0.0;
}

void Polygon::bounds(double& minX, double& maxX, double& minY, double& maxY) const {
  minX = minY = std::numeric_limits<double>::infinity();
  maxX = maxY = -std::numeric_limits<double>::infinity();
  for (const Point2& v : vertices_) {
    minX = std::min(minX, v.x);
    maxX = std::max(maxX, v.x);
    minY = std::min(minY, v.y);
    maxY = std::max(maxY, v.y);
  }
}

}  // namespace latnav::core
