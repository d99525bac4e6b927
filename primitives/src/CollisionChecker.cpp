// Exact footprint collision checks with FCL: the footprint as a convex prism, cells as boxes.
#include "latnav/primitives/CollisionChecker.hpp"

#include <fcl/narrowphase/collision.h>
#include <fcl/narrowphase/collision_object.h>

#include <algorithm>
#include <cmath>
#include <sstream>

#include "latnav/core/Format.hpp"

namespace latnav::primitives {

namespace {

// Prism and boxes share the slab z in [-0.5, 0.5] m, so only the planar overlap decides.
constexpr double kSlabHeight_m = 1.0;
// Path sampling without a grid to take a cell size from [m].
constexpr double kPolygonOnlyStep_m = 0.01;

}  // namespace

struct CollisionChecker::Impl {
  core::Polygon footprint;  // counter-clockwise
  double radius_m = 0.0;    // circumscribed about the origin
  std::shared_ptr<fcl::Convexd> prism;
  mutable fcl::CollisionObjectd prismObject;
  mutable fcl::CollisionObjectd boxObject;
  mutable double boxSize_m = 0.0;
  fcl::CollisionRequestd request;
  mutable fcl::CollisionResultd result;
  core::Grid<std::uint8_t> occupied;
  bool outsideIsObstacle = true;
  struct PolygonObstacle {
    fcl::CollisionObjectd object;
    double x0, x1, y0, y1;  // bounds [m]
  };
  std::vector<PolygonObstacle> polygons;

  Impl(core::Polygon fp, std::shared_ptr<fcl::Convexd> convex)
      : footprint(std::move(fp)),
        radius_m(footprint.circumscribedRadius()),
        prism(std::move(convex)),
        prismObject(prism),
        boxObject(std::make_shared<fcl::Boxd>(1.0, 1.0, kSlabHeight_m)) {}

  void setBoxSize(double size_m) const {
    if (size_m == boxSize_m) return;
    boxSize_m = size_m;
    boxObject = fcl::CollisionObjectd(std::make_shared<fcl::Boxd>(size_m, size_m, kSlabHeight_m));
  }

  void placePrism(const core::Pose2& pose) const {
    fcl::Transform3d t = fcl::Transform3d::Identity();
    t.translation() = fcl::Vector3d(pose.x, pose.y, 0.0);
    t.linear() = Eigen::AngleAxisd(pose.theta, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    prismObject.setTransform(t);
  }

  // Exact test of the placed prism against a box centred at (cx, cy).
  bool hitsBox(double cx, double cy) const {
    fcl::Transform3d t = fcl::Transform3d::Identity();
    t.translation() = fcl::Vector3d(cx, cy, 0.0);
    boxObject.setTransform(t);
    result.clear();
    return fcl::collide(&prismObject, &boxObject, request, result) > 0;
  }

  // Bounding box of the footprint at `pose`, without allocating.
  void bounds(const core::Pose2& pose, double& x0, double& x1, double& y0, double& y1) const {
    const double c = std::cos(pose.theta), s = std::sin(pose.theta);
    x0 = y0 = std::numeric_limits<double>::infinity();
    x1 = y1 = -x0;
    for (const auto& v : footprint.vertices()) {
      const double x = pose.x + c * v.x - s * v.y, y = pose.y + s * v.x + c * v.y;
      x0 = std::min(x0, x), x1 = std::max(x1, x), y0 = std::min(y0, y), y1 = std::max(y1, y);
    }
  }

  // Calls f(pose) for poses interpolated from a to b (a excluded, b included) so that no footprint
  // point moves more than 2 * step between consecutive samples.
  template <typename F>
  bool sampleSegment(const core::Pose2& a, const core::Pose2& b, double step, F&& f) const {
    const double dTheta = core::normalizeAngle(b.theta - a.theta);
    const double dist = std::hypot(b.x - a.x, b.y - a.y);
    const double turn = std::fabs(dTheta) * std::max(radius_m, 1e-9);
    const int n = std::max(1, static_cast<int>(std::ceil(std::max(dist, turn) / step)));
    for (int k = 1; k <= n; ++k) {
      const double t = static_cast<double>(k) / n;
      if (f(core::Pose2{a.x + t * (b.x - a.x), a.y + t * (b.y - a.y), a.theta + t * dTheta})) return true;
    }
    return false;
  }

  std::optional<CollisionHit> collision(const core::Pose2& pose) const {
    double x0, x1, y0, y1;
    bounds(pose, x0, x1, y0, y1);
    if (!polygons.empty()) placePrism(pose);
    for (std::size_t i = 0; i < polygons.size(); ++i) {
      const PolygonObstacle& o = polygons[i];
      if (o.x0 > x1 || o.x1 < x0 || o.y0 > y1 || o.y1 < y0) continue;
      result.clear();
      if (fcl::collide(&prismObject, &o.object, request, result) > 0) {
        CollisionHit h{0, pose, {-1, -1}, false};
        h.polygon = static_cast<int>(i);
        return h;
      }
    }
    const core::GridGeometry& g = occupied.geometry();
    if (g.cellCount() == 0) return std::nullopt;  // no grid: no cells, and no outside
    setBoxSize(g.resolution_m);
    const core::CellIndex lo = g.worldToCellUnchecked({x0, y0});
    const core::CellIndex hi = g.worldToCellUnchecked({x1, y1});
    placePrism(pose);
    for (int y = lo.y; y <= hi.y; ++y)
      for (int x = lo.x; x <= hi.x; ++x) {
        const bool inside = g.contains(x, y);
        if (inside ? occupied(x, y) == 0 : !outsideIsObstacle) continue;
        const core::Point2 c = g.cellCenter(x, y);
        if (hitsBox(c.x, c.y)) return CollisionHit{0, pose, {x, y}, !inside};
      }
    return std::nullopt;
  }
};

CollisionChecker::CollisionChecker(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
CollisionChecker::CollisionChecker(CollisionChecker&&) noexcept = default;
CollisionChecker& CollisionChecker::operator=(CollisionChecker&&) noexcept = default;
CollisionChecker::~CollisionChecker() = default;

namespace {

// The polygon counter-clockwise, or the reason it is not convex with >= 3 vertices.
core::Expected<std::vector<core::Point2>> convexCounterClockwise(const core::Polygon& polygon, const std::string& what) {
  const std::size_t n = polygon.size();
  if (n < 3)
    return core::makeError(what + ": expected a convex polygon with >= 3 vertices, got " + std::to_string(n) + " vertices");
  std::vector<core::Point2> v = polygon.vertices();
  if (polygon.area() < 0) std::reverse(v.begin(), v.end());
  for (std::size_t i = 0; i < n; ++i) {
    const auto& a = v[i];
    const auto& b = v[(i + 1) % n];
    const auto& c = v[(i + 2) % n];
    const double cross = (b.x - a.x) * (c.y - b.y) - (b.y - a.y) * (c.x - b.x);
    if (cross < -1e-12)
      return core::makeError(what + ": expected a convex polygon, vertex " + std::to_string((i + 1) % n) + " (" +
                             core::formatG(b.x) + ", " + core::formatG(b.y) + ") is a reflex corner");
  }
  return v;
}

// A prism over a counter-clockwise convex polygon, z in the shared slab.
std::shared_ptr<fcl::Convexd> makePrism(const std::vector<core::Point2>& v) {
  auto vertices = std::make_shared<std::vector<fcl::Vector3d>>();
  for (const auto& p : v) vertices->emplace_back(p.x, p.y, -0.5 * kSlabHeight_m);
  for (const auto& p : v) vertices->emplace_back(p.x, p.y, 0.5 * kSlabHeight_m);
  // Faces, counter-clockwise seen from outside: bottom (reversed), top, then one quad per edge.
  auto faces = std::make_shared<std::vector<int>>();
  const int m = static_cast<int>(v.size());
  faces->push_back(m);
  for (int i = m - 1; i >= 0; --i) faces->push_back(i);
  faces->push_back(m);
  for (int i = 0; i < m; ++i) faces->push_back(m + i);
  for (int i = 0; i < m; ++i) {
    const int j = (i + 1) % m;
    faces->insert(faces->end(), {4, i, j, m + j, m + i});
  }
  return std::make_shared<fcl::Convexd>(vertices, m + 2, faces);
}

}  // namespace

core::Expected<CollisionChecker> CollisionChecker::create(const core::Polygon& footprint) {
  auto v = convexCounterClockwise(footprint, "collision checker: footprint");
  if (!v) return v.error();
  auto convex = makePrism(*v);
  return CollisionChecker(std::make_unique<Impl>(core::Polygon(std::move(*v)), std::move(convex)));
}

core::Status CollisionChecker::setPolygonObstacles(const std::vector<core::Polygon>& polygons) {
  std::vector<Impl::PolygonObstacle> obstacles;
  for (std::size_t i = 0; i < polygons.size(); ++i) {
    auto v = convexCounterClockwise(polygons[i], "collision checker: obstacle polygon " + std::to_string(i));
    if (!v) return v.error();
    Impl::PolygonObstacle o{fcl::CollisionObjectd(makePrism(*v)), 0, 0, 0, 0};
    polygons[i].bounds(o.x0, o.x1, o.y0, o.y1);
    o.object.setTransform(fcl::Transform3d::Identity());
    obstacles.push_back(std::move(o));
  }
  impl_->polygons = std::move(obstacles);
  return core::Ok{};
}

const core::Polygon& CollisionChecker::footprint() const { return impl_->footprint; }

void CollisionChecker::setObstacles(const core::Grid<std::uint8_t>& occupied, bool outsideIsObstacle) {
  impl_->occupied = occupied;
  impl_->outsideIsObstacle = outsideIsObstacle;
  impl_->setBoxSize(occupied.resolution());
}

std::optional<CollisionHit> CollisionChecker::collision(const core::Pose2& pose) const { return impl_->collision(pose); }

std::vector<CollisionHit> CollisionChecker::checkPath(const std::vector<core::Pose2>& poses, double maxStep_m) const {
  std::vector<CollisionHit> hits;
  if (poses.empty()) return hits;
  const double step = maxStep_m > 0 ? maxStep_m
                     : impl_->occupied.size() > 0 ? impl_->occupied.resolution() / 8.0
                                                  : kPolygonOnlyStep_m;
  if (auto h = impl_->collision(poses[0])) hits.push_back(*h);
  for (std::size_t i = 1; i < poses.size(); ++i) {
    impl_->sampleSegment(poses[i - 1], poses[i], step, [&](const core::Pose2& p) {
      auto h = impl_->collision(p);
      if (!h) return false;
      h->poseIndex = i;
      hits.push_back(*h);
      return true;
    });
  }
  return hits;
}

std::vector<CellXY> CollisionChecker::sweptCells(const std::vector<core::Pose2>& poses, double res, double maxStep_m) const {
  std::vector<CellXY> out;
  if (poses.empty() || !(res > 0)) return out;
  const double step = maxStep_m > 0 ? maxStep_m : res / 16.0;
  impl_->setBoxSize(res);
  // A dense map of cells already found over the poses' reach, so each cell is tested until hit.
  double x0 = poses[0].x, x1 = x0, y0 = poses[0].y, y1 = y0;
  for (const auto& p : poses) x0 = std::min(x0, p.x), x1 = std::max(x1, p.x), y0 = std::min(y0, p.y), y1 = std::max(y1, p.y);
  const double r = impl_->radius_m + res;
  const int ox = static_cast<int>(std::floor((x0 - r) / res + 0.5)), oy = static_cast<int>(std::floor((y0 - r) / res + 0.5));
  const int w = static_cast<int>(std::floor((x1 + r) / res + 0.5)) - ox + 1;
  const int h = static_cast<int>(std::floor((y1 + r) / res + 0.5)) - oy + 1;
  std::vector<std::uint8_t> found(static_cast<std::size_t>(w) * static_cast<std::size_t>(h), 0);
  auto visit = [&](const core::Pose2& p) {
    double bx0, bx1, by0, by1;
    impl_->bounds(p, bx0, bx1, by0, by1);
    impl_->placePrism(p);
    const int cx0 = static_cast<int>(std::floor(bx0 / res + 0.5)), cx1 = static_cast<int>(std::floor(bx1 / res + 0.5));
    const int cy0 = static_cast<int>(std::floor(by0 / res + 0.5)), cy1 = static_cast<int>(std::floor(by1 / res + 0.5));
    for (int y = cy0; y <= cy1; ++y)
      for (int x = cx0; x <= cx1; ++x) {
        std::uint8_t& f = found[static_cast<std::size_t>(y - oy) * static_cast<std::size_t>(w) + static_cast<std::size_t>(x - ox)];
        if (!f && impl_->hitsBox(x * res, y * res)) {
          f = 1;
          out.push_back({x, y});
        }
      }
    return false;
  };
  visit(poses[0]);
  for (std::size_t i = 1; i < poses.size(); ++i) impl_->sampleSegment(poses[i - 1], poses[i], step, visit);
  std::sort(out.begin(), out.end());
  return out;
}

std::vector<core::Pose2> headingsFromTravel(const std::vector<core::Pose2>& path) {
  std::vector<core::Pose2> out = path;
  double heading = path.empty() ? 0.0 : path[0].theta;
  bool first = true;
  double prevTravel = 0.0;
  for (std::size_t i = 0; i + 1 < path.size(); ++i) {
    const double dx = path[i + 1].x - path[i].x, dy = path[i + 1].y - path[i].y;
    if (std::hypot(dx, dy) <= kSamePoint_m) {
      out[i].theta = heading;
      continue;
    }
    const double travel = std::atan2(dy, dx);
    if (first) heading = travel;
    else if (core::angleDistance(travel, prevTravel) <= core::kPi / 2) heading += core::normalizeAngle(travel - prevTravel);
    // else: a cusp, the vehicle reverses along the line it came: the heading stays.
    first = false;
    prevTravel = travel;
    out[i].theta = heading;
  }
  if (!out.empty()) out.back().theta = heading;
  return out;
}

void appendCollisionViolations(const CollisionChecker& checker, const std::vector<core::Pose2>& path,
                               FeasibilityReport& report) {
  for (const CollisionHit& h : checker.checkPath(path)) {
    FeasibilityViolation v;
    v.type = FeasibilityViolation::Type::Collision;
    v.poseIndex = h.poseIndex;
    v.pose = h.pose;
    v.value = 1.0;
    v.limit = 0.0;
    std::ostringstream m;
    m << "collision: path " << (h.poseIndex == 0 ? "pose 0" : "segment " + std::to_string(h.poseIndex - 1) + " -> " +
                                                              std::to_string(h.poseIndex))
      << ": the footprint at (" << h.pose.x << ", " << h.pose.y << ", " << h.pose.theta << ") ";
    if (h.polygon >= 0) m << "overlaps obstacle polygon " << h.polygon;
    else m << (h.outsideMap ? "leaves the map at cell (" : "overlaps occupied cell (") << h.cell.x << ", " << h.cell.y << ")";
    v.message = m.str();
    report.violations.push_back(std::move(v));
  }
}

}  // namespace latnav::primitives
