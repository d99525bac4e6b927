#include "latnav/core/Metrics.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace latnav::core {

double modifiedHausdorff(const std::vector<Point2>& a, const std::vector<Point2>& b) {
  if (a.empty() || b.empty()) return std::numeric_limits<double>::quiet_NaN();
  double sum = 0.0;
  for (const auto& p : a) {
    double best = std::numeric_limits<double>::infinity();
    for (const auto& q : b) best = std::min(best, (p.x - q.x) * (p.x - q.x) + (p.y - q.y) * (p.y - q.y));
    sum += std::sqrt(best);
  }
  return sum / static_cast<double>(a.size());
}

double modifiedHausdorff(const std::vector<Pose2>& a, const std::vector<Pose2>& b) {
  std::vector<Point2> pa, pb;
  pa.reserve(a.size());
  pb.reserve(b.size());
  for (const auto& p : a) pa.push_back({p.x, p.y});
  for (const auto& p : b) pb.push_back({p.x, p.y});
  return modifiedHausdorff(pa, pb);
}

double symmetricModifiedHausdorff(const std::vector<Point2>& a, const std::vector<Point2>& b) {
  return std::max(modifiedHausdorff(a, b), modifiedHausdorff(b, a));
}

std::vector<Point2> resamplePolyline(const std::vector<Point2>& points, double spacing) {
  if (points.size() < 2 || !(spacing > 0.0)) return points;
  std::vector<Point2> out{points.front()};
  double carried = 0.0;  // distance since the last emitted point
  for (std::size_t i = 1; i < points.size(); ++i) {
    const Point2 p = points[i - 1], q = points[i];
    const double len = std::hypot(q.x - p.x, q.y - p.y);
    double at = spacing - carried;
    while (at <= len) {
      const double t = at / len;
      out.push_back({p.x + t * (q.x - p.x), p.y + t * (q.y - p.y)});
      at += spacing;
    }
    carried = len - (at - spacing);
  }
  const Point2 last = points.back(), prev = out.back();
  if (std::hypot(last.x - prev.x, last.y - prev.y) > 1e-9) out.push_back(last);
  return out;
}

double resampledModifiedHausdorff(const std::vector<Pose2>& test, const std::vector<Pose2>& reference,
                                  double spacing) {
  const auto positions = [](const std::vector<Pose2>& poses) {
    std::vector<Point2> out;
    out.reserve(poses.size());
    for (const auto& p : poses) out.push_back({p.x, p.y});
    return out;
  };
  return modifiedHausdorff(resamplePolyline(positions(test), spacing), resamplePolyline(positions(reference), spacing));
}

}  // namespace latnav::core
