#include "latnav/perception/GroundProjection.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <utility>

#include "latnav/io/LayerStack.hpp"
#include "latnav/core/Format.hpp"

namespace latnav::perception {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
//! Border rays sampled per image side for the footprint.
constexpr int kFootprintSamplesPerSide = 16;
//! The search for a fold-over of the radial distortion stops at this normalised radius (84 deg
//! off the optical axis); a distortion still monotonic there counts as monotonic.
constexpr double kRadiusSearchLimit = 10.0;
constexpr double kRadiusSearchStep = 1e-3;
constexpr int kNewtonIterations = 50;

//! OpenCV's radial-tangential distortion of normalised coordinates.
inline void distort(const CameraIntrinsics& k, double x, double y, double& xd, double& yd) {
  const double r2 = x * x + y * y;
  const double radial = 1.0 + r2 * (k.k1 + r2 * (k.k2 + r2 * k.k3));
  xd = x * radial + 2.0 * k.p1 * x * y + k.p2 * (r2 + 2.0 * x * x);
  yd = y * radial + k.p1 * (r2 + 2.0 * y * y) + 2.0 * k.p2 * x * y;
}

//! The first normalised radius where d/dr [r (1 + k1 r^2 + k2 r^4 + k3 r^6)] <= 0, less a step.
double monotonicRadius(const CameraIntrinsics& k) {
  if (!k.hasDistortion()) return kInf;
  for (double r = kRadiusSearchStep; r <= kRadiusSearchLimit; r += kRadiusSearchStep) {
    const double r2 = r * r;
    const double slope = 1.0 + r2 * (3.0 * k.k1 + r2 * (5.0 * k.k2 + r2 * 7.0 * k.k3));
    if (slope <= 0.0) return r - kRadiusSearchStep;
  }
  return kRadiusSearchLimit;
}

//! The per-vertex projection of the hot loop: R (row-major R_world_optical), centre c.
//! False behind the camera or beyond the monotonic distortion radius.
inline bool projectPoint(const double* R, const CameraPose& c, const CameraIntrinsics& k, double maxRadius2, double X,
                         double Y, double Z, double& u, double& v) {
  const double dx = X - c.x, dy = Y - c.y, dz = Z - c.z;
  // Optical coordinates = R^T (p - c).
  const double ox = R[0] * dx + R[3] * dy + R[6] * dz;
  const double oy = R[1] * dx + R[4] * dy + R[7] * dz;
  const double oz = R[2] * dx + R[5] * dy + R[8] * dz;
  if (!(oz > PosedCamera::kMinDepth_m)) return false;
  double x = ox / oz, y = oy / oz;
  if (x * x + y * y > maxRadius2) return false;
  if (k.hasDistortion()) {
    double xd = 0.0, yd = 0.0;
    distort(k, x, y, xd, yd);
    x = xd;
    y = yd;
  }
  u = k.fx * x + k.cx;
  v = k.fy * y + k.cy;
  return true;
}

//! A quad edge in scan order (ya < yb), so both cells that share it cut a row at the same x.
struct Edge {
  double xa, ya, yb, slope;
};

inline bool makeEdge(const PixelPoint& p, const PixelPoint& q, Edge& e) {
  if (p.v == q.v) return false;  // horizontal: cuts no row under the half-open rule
  const PixelPoint& a = p.v < q.v ? p : q;
  const PixelPoint& b = p.v < q.v ? q : p;
  e = {a.u, a.v, b.v, (b.u - a.u) / (b.v - a.v)};
  return true;
}

//! ceil(x) as an int, clamped to [lo, hi] first (x may be huge or infinite).
inline int ceilClamped(double x, int lo, int hi) {
  if (!(x > lo)) return lo;
  if (!(x < hi)) return hi;
  return static_cast<int>(std::ceil(x));
}

core::Status checkPose(const CameraPose& p) {
  for (double v : {p.x, p.y, p.z, p.roll, p.pitch, p.yaw})
    if (!std::isfinite(v))
      return core::makeError("ground projection: expected a finite camera pose, got x " + std::to_string(p.x) + ", y " +
                             std::to_string(p.y) + ", z " + std::to_string(p.z) + ", roll " + std::to_string(p.roll) +
                             ", pitch " + std::to_string(p.pitch) + ", yaw " + std::to_string(p.yaw));
  return core::Ok{};
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Cameras

core::Status CameraIntrinsics::validate() const {
  if (width < 1 || height < 1)
    return core::makeError("camera: expected an image of at least 1 x 1 px, got " + std::to_string(width) + " x " +
                           std::to_string(height));
  if (!(fx > 0) || !(fy > 0) || !std::isfinite(fx) || !std::isfinite(fy))
    return core::makeError("camera: expected finite focal lengths fx, fy > 0 px, got " + core::formatTrimmed(fx) + ", " + core::formatTrimmed(fy));
  for (double v : {cx, cy, k1, k2, k3, p1, p2})
    if (!std::isfinite(v))
      return core::makeError("camera: expected finite cx, cy, k1, k2, k3, p1, p2, got " + core::formatTrimmed(cx) + ", " + core::formatTrimmed(cy) +
                             ", " + core::formatTrimmed(k1) + ", " + core::formatTrimmed(k2) + ", " + core::formatTrimmed(k3) + ", " + core::formatTrimmed(p1) + ", " + core::formatTrimmed(p2));
  return core::Ok{};
}

PosedCamera::PosedCamera(const CameraIntrinsics& intrinsics, const CameraPose& pose)
    : k_(intrinsics), pose_(pose), r_{}, maxRadius_(monotonicRadius(intrinsics)) {
  const double cr = std::cos(pose.roll), sr = std::sin(pose.roll);
  const double cp = std::cos(pose.pitch), sp = std::sin(pose.pitch);
  const double cyaw = std::cos(pose.yaw), syaw = std::sin(pose.yaw);
  // R_world_body = Rz(yaw) Ry(pitch) Rx(roll).
  const double B[9] = {cyaw * cp,
                       cyaw * sp * sr - syaw * cr,
                       cyaw * sp * cr + syaw * sr,
                       syaw * cp,
                       syaw * sp * sr + cyaw * cr,
                       syaw * sp * cr - cyaw * sr,
                       -sp,
                       cp * sr,
                       cp * cr};
  // Optical axes in the body: x = -y_body, y = -z_body, z = x_body.
  for (int row = 0; row < 3; ++row) {
    r_[row * 3 + 0] = -B[row * 3 + 1];
    r_[row * 3 + 1] = -B[row * 3 + 2];
    r_[row * 3 + 2] = B[row * 3 + 0];
  }
}

Point3 PosedCamera::toOptical(const Point3& p) const {
  const double dx = p.x - pose_.x, dy = p.y - pose_.y, dz = p.z - pose_.z;
  return {r_[0] * dx + r_[3] * dy + r_[6] * dz, r_[1] * dx + r_[4] * dy + r_[7] * dz,
          r_[2] * dx + r_[5] * dy + r_[8] * dz};
}

std::optional<PixelPoint> PosedCamera::project(const Point3& world) const {
  PixelPoint px;
  if (!projectPoint(r_, pose_, k_, maxRadius_ * maxRadius_, world.x, world.y, world.z, px.u, px.v)) return std::nullopt;
  return px;
}

std::optional<Point3> PosedCamera::ray(const PixelPoint& pixel) const {
  const double xd = (pixel.u - k_.cx) / k_.fx, yd = (pixel.v - k_.cy) / k_.fy;
  double x = xd, y = yd;
  if (k_.hasDistortion()) {
    bool converged = false;
    for (int it = 0; it < kNewtonIterations && !converged; ++it) {
      const double r2 = x * x + y * y;
      const double radial = 1.0 + r2 * (k_.k1 + r2 * (k_.k2 + r2 * k_.k3));
      const double dRadial = k_.k1 + r2 * (2.0 * k_.k2 + r2 * 3.0 * k_.k3);  // d radial / d r2
      double fx = 0.0, fy = 0.0;
      distort(k_, x, y, fx, fy);
      fx -= xd;
      fy -= yd;
      const double jxx = radial + 2.0 * x * x * dRadial + 2.0 * k_.p1 * y + 6.0 * k_.p2 * x;
      const double jxy = 2.0 * x * y * dRadial + 2.0 * k_.p1 * x + 2.0 * k_.p2 * y;
      const double jyx = jxy;
      const double jyy = radial + 2.0 * y * y * dRadial + 6.0 * k_.p1 * y + 2.0 * k_.p2 * x;
      const double det = jxx * jyy - jxy * jyx;
      if (!(std::fabs(det) > 1e-300)) return std::nullopt;
      const double sx = (jyy * fx - jxy * fy) / det, sy = (jxx * fy - jyx * fx) / det;
      x -= sx;
      y -= sy;
      converged = std::fabs(sx) + std::fabs(sy) <= 1e-14 * (1.0 + std::fabs(x) + std::fabs(y));
    }
    double cx = 0.0, cy = 0.0;
    distort(k_, x, y, cx, cy);
    if (!std::isfinite(x) || !std::isfinite(y) || std::hypot(cx - xd, cy - yd) > 1e-9 || std::hypot(x, y) > maxRadius_)
      return std::nullopt;
  }
  // World direction = R_world_optical (x, y, 1).
  Point3 d{r_[0] * x + r_[1] * y + r_[2], r_[3] * x + r_[4] * y + r_[5], r_[6] * x + r_[7] * y + r_[8]};
  const double n = std::sqrt(d.x * d.x + d.y * d.y + d.z * d.z);
  return Point3{d.x / n, d.y / n, d.z / n};
}

std::optional<core::Point2> PosedCamera::groundPoint(const PixelPoint& pixel, double groundHeight_m) const {
  if (!(pose_.z > groundHeight_m)) return std::nullopt;
  const auto d = ray(pixel);
  if (!d || !(d->z < 0.0)) return std::nullopt;
  const double t = (groundHeight_m - pose_.z) / d->z;
  return core::Point2{pose_.x + t * d->x, pose_.y + t * d->y};
}

// ---------------------------------------------------------------------------------------------
// Keyframe policy

bool KeyframePolicy::offer(const CameraPose& pose) {
  if (!last_) {
    last_ = pose;
    travel_m_ = 0.0;
    return true;
  }
  travel_m_ += std::hypot(pose.x - last_->x, pose.y - last_->y);
  last_ = pose;
  if (travel_m_ < minTravel_m_) return false;
  travel_m_ = 0.0;
  return true;
}

// ---------------------------------------------------------------------------------------------
// Ground projection

GroundProjection::GroundProjection(core::GridGeometry grid, CameraIntrinsics camera, TerrainClassTable classes,
                                   Params params)
    : grid_(grid),
      camera_(camera),
      classes_(std::move(classes)),
      params_(params),
      counts_(grid.cellCount() * static_cast<std::size_t>(classes_.classCount()), 0u),
      labels_(grid, -1) {}

core::Expected<GroundProjection> GroundProjection::create(core::GridGeometry grid, CameraIntrinsics camera,
                                                          TerrainClassTable classes, Params params) {
  if (grid.width < 1 || grid.height < 1 || !(grid.resolution_m > 0) || !std::isfinite(grid.resolution_m) ||
      !std::isfinite(grid.origin.x) || !std::isfinite(grid.origin.y))
    return core::makeError(
        "ground projection: expected a grid of at least 1 x 1 cells with a finite resolution > 0 "
        "m/cell and a finite origin, got " +
        std::to_string(grid.width) + " x " + std::to_string(grid.height) + " cells at " + core::formatTrimmed(grid.resolution_m) +
        " m/cell");
  if (grid.cellCount() > std::numeric_limits<std::uint32_t>::max())
    return core::makeError("ground projection: expected at most 2^32 - 1 cells, got " +
                           std::to_string(grid.cellCount()));
  if (auto s = camera.validate(); !s) return core::makeError("ground projection: " + s.error().message);
  if (!(params.maxRange_m > 0) || !std::isfinite(params.maxRange_m))
    return core::makeError("ground projection: expected a finite max range > 0 m, got " + core::formatTrimmed(params.maxRange_m));
  if (!std::isfinite(params.groundHeight_m))
    return core::makeError("ground projection: expected a finite ground height, got " + core::formatTrimmed(params.groundHeight_m));
  if (camera.hasDistortion()) {
    // Every border ray must invert inside the monotonic part of the distortion.
    const PosedCamera cam(camera, {});
    const double w = camera.width, h = camera.height;
    for (int s = 0; s <= kFootprintSamplesPerSide; ++s) {
      const double t = static_cast<double>(s) / kFootprintSamplesPerSide;
      for (const PixelPoint p : {PixelPoint{-0.5 + t * w, -0.5}, PixelPoint{-0.5 + t * w, h - 0.5},
                                 PixelPoint{-0.5, -0.5 + t * h}, PixelPoint{w - 0.5, -0.5 + t * h}})
        if (!cam.ray(p))
          return core::makeError("ground projection: the distortion (k1 " + core::formatTrimmed(camera.k1) + ", k2 " + core::formatTrimmed(camera.k2) +
                                 ", k3 " + core::formatTrimmed(camera.k3) + ") folds over inside the image, at pixel (" + core::formatTrimmed(p.u) +
                                 ", " + core::formatTrimmed(p.v) + "): expected a calibration valid up to the image border");
    }
  }
  return GroundProjection(grid, camera, std::move(classes), params);
}

std::vector<core::Point2> GroundProjection::viewFootprint(const CameraPose& pose) const {
  std::vector<core::Point2> out;
  const double h = params_.groundHeight_m, range = params_.maxRange_m;
  if (!(pose.z > h)) return out;
  const PosedCamera cam(camera_, pose);
  const double w = camera_.width, ht = camera_.height;
  out.reserve(4 * kFootprintSamplesPerSide);
  for (int side = 0; side < 4; ++side) {
    for (int s = 0; s < kFootprintSamplesPerSide; ++s) {
      const double t = static_cast<double>(s) / kFootprintSamplesPerSide;
      const PixelPoint p = side == 0   ? PixelPoint{-0.5 + t * w, -0.5}
                           : side == 1 ? PixelPoint{w - 0.5, -0.5 + t * ht}
                           : side == 2 ? PixelPoint{w - 0.5 - t * w, ht - 0.5}
                                       : PixelPoint{-0.5, ht - 0.5 - t * ht};
      const auto d = cam.ray(p);
      if (!d) continue;
      const double n = std::hypot(d->x, d->y);
      if (d->z < 0.0) {
        const double t_m = (h - pose.z) / d->z;
        if (t_m * n <= range) {
          out.push_back({pose.x + t_m * d->x, pose.y + t_m * d->y});
          continue;
        }
      }
      if (n < 1e-12) continue;  // straight up
      out.push_back({pose.x + range * d->x / n, pose.y + range * d->y / n});
    }
  }
  return out;
}

template <typename ClassAt>
void GroundProjection::castVotesImpl(const CameraPose& pose, ClassAt classAt, std::vector<Vote>& out) const {
  out.clear();
  const std::vector<core::Point2> footprint = viewFootprint(pose);
  if (footprint.empty()) return;
  const double res = grid_.resolution_m, range = params_.maxRange_m, h = params_.groundHeight_m;
  // Cells bounded by the footprint (one cell of margin) and by the range disc, inside the grid.
  double minX = pose.x + range, maxX = pose.x - range, minY = pose.y + range, maxY = pose.y - range;
  for (const auto& p : footprint) {
    minX = std::min(minX, p.x), maxX = std::max(maxX, p.x);
    minY = std::min(minY, p.y), maxY = std::max(maxY, p.y);
  }
  minX = std::max(minX, pose.x - range), maxX = std::min(maxX, pose.x + range);
  minY = std::max(minY, pose.y - range), maxY = std::min(maxY, pose.y + range);
  auto cellOf = [&](double world, double origin, int size) {
    const double c = std::floor((world - origin) / res);
    return static_cast<int>(std::clamp(c, -2.0, static_cast<double>(size) + 1.0));
  };
  const int x0 = std::max(0, cellOf(minX, grid_.origin.x, grid_.width) - 1);
  const int x1 = std::min(grid_.width - 1, cellOf(maxX, grid_.origin.x, grid_.width) + 1);
  const int y0 = std::max(0, cellOf(minY, grid_.origin.y, grid_.height) - 1);
  const int y1 = std::min(grid_.height - 1, cellOf(maxY, grid_.origin.y, grid_.height) + 1);
  if (x0 > x1 || y0 > y1) return;

  // Project the grid vertices of the window once; neighbouring cells share them exactly, so the
  // quads tile the image and each pixel votes at most once.
  const PosedCamera cam(camera_, pose);
  const double maxRadius2 = cam.maxNormalisedRadius() * cam.maxNormalisedRadius();
  const double* R = cam.rotation();
  const int nx = x1 - x0 + 2, ny = y1 - y0 + 2;
  std::vector<PixelPoint> vertices(static_cast<std::size_t>(nx) * static_cast<std::size_t>(ny));
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  for (int j = 0; j < ny; ++j) {
    const double Y = grid_.origin.y + (y0 + j) * res;
    for (int i = 0; i < nx; ++i) {
      const double X = grid_.origin.x + (x0 + i) * res;
      PixelPoint& p =
          vertices[static_cast<std::size_t>(j) * static_cast<std::size_t>(nx) + static_cast<std::size_t>(i)];
      if (!projectPoint(R, pose, camera_, maxRadius2, X, Y, h, p.u, p.v)) p = {kNaN, kNaN};
    }
  }

  const int W = camera_.width, H = camera_.height;
  const int classCount = classes_.classCount();
  std::array<std::uint32_t, 256> counts{};
  const double range2 = range * range;
  for (int cy = y0; cy <= y1; ++cy) {
    const double centreY = grid_.origin.y + (cy + 0.5) * res - pose.y;
    const PixelPoint* row0 = &vertices[static_cast<std::size_t>(cy - y0) * static_cast<std::size_t>(nx)];
    const PixelPoint* row1 = row0 + nx;
    for (int cx = x0; cx <= x1; ++cx) {
      const double centreX = grid_.origin.x + (cx + 0.5) * res - pose.x;
      if (centreX * centreX + centreY * centreY > range2) continue;
      const int i = cx - x0;
      const PixelPoint q[4] = {row0[i], row0[i + 1], row1[i + 1], row1[i]};
      if (std::isnan(q[0].u) || std::isnan(q[1].u) || std::isnan(q[2].u) || std::isnan(q[3].u)) continue;
      double vMin = q[0].v, vMax = q[0].v, uMin = q[0].u, uMax = q[0].u;
      for (int k = 1; k < 4; ++k) {
        vMin = std::min(vMin, q[k].v), vMax = std::max(vMax, q[k].v);
        uMin = std::min(uMin, q[k].u), uMax = std::max(uMax, q[k].u);
      }
      // Pixel centres (u, v) with vMin <= v < vMax and, per row, xLeft <= u < xRight.
      const int r0 = ceilClamped(vMin, 0, H), r1 = ceilClamped(vMax, 0, H) - 1;
      if (r0 > r1 || ceilClamped(uMin, 0, W) > ceilClamped(uMax, 0, W) - 1) continue;
      Edge edges[4];
      int edgeCount = 0;
      for (int k = 0; k < 4; ++k)
        if (makeEdge(q[k], q[(k + 1) % 4], edges[edgeCount])) ++edgeCount;
      bool any = false;
      for (int v = r0; v <= r1; ++v) {
        double xLeft = kInf, xRight = -kInf;
        for (int k = 0; k < edgeCount; ++k) {
          const Edge& e = edges[k];
          if (v < e.ya || v >= e.yb) continue;
          const double x = e.xa + (v - e.ya) * e.slope;
          xLeft = std::min(xLeft, x), xRight = std::max(xRight, x);
        }
        const int u0 = ceilClamped(xLeft, 0, W), u1 = ceilClamped(xRight, 0, W) - 1;
        const std::size_t rowStart = static_cast<std::size_t>(v) * static_cast<std::size_t>(W);
        for (int u = u0; u <= u1; ++u) ++counts[classAt(rowStart + static_cast<std::size_t>(u))];
        any |= u0 <= u1;
      }
      if (!any) continue;
      const auto cell = static_cast<std::uint32_t>(grid_.index(cx, cy));
      for (int c = 0; c < classCount; ++c) {
        if (counts[static_cast<std::size_t>(c)] == 0) continue;
        out.push_back({cell, counts[static_cast<std::size_t>(c)], static_cast<std::uint8_t>(c)});
        counts[static_cast<std::size_t>(c)] = 0;
      }
      counts[TerrainClassTable::kNoClass] = 0;
    }
  }
}

core::Status GroundProjection::castVotes(const LabelImage& labels, const CameraPose& pose,
                                         std::vector<Vote>& out) const {
  if (labels.width != camera_.width || labels.height != camera_.height ||
      labels.ids.size() != static_cast<std::size_t>(labels.width) * static_cast<std::size_t>(labels.height))
    return core::makeError("ground projection: expected a " + std::to_string(camera_.width) + " x " +
                           std::to_string(camera_.height) + " px label image (the camera's), got " +
                           std::to_string(labels.width) + " x " + std::to_string(labels.height) + " px");
  if (auto s = checkPose(pose); !s) return s;
  const std::uint16_t* ids = labels.ids.data();
  const std::uint8_t* lookup = classes_.lookup();
  castVotesImpl(
      pose, [ids, lookup](std::size_t i) { return lookup[ids[i]]; }, out);
  return core::Ok{};
}

void GroundProjection::apply(const std::vector<Vote>& votes, bool add) {
  const auto classCount = static_cast<std::size_t>(classes_.classCount());
  for (const Vote& v : votes) {
    std::uint32_t& c = counts_[v.cell * classCount + v.classIndex];
    c = add ? c + v.pixels : c - v.pixels;
  }
  // Votes are sorted by cell: relabel each touched cell once.
  for (std::size_t i = 0; i < votes.size(); ++i) {
    if (i > 0 && votes[i].cell == votes[i - 1].cell) continue;
    const std::uint32_t* cellCounts = &counts_[votes[i].cell * classCount];
    std::int16_t best = -1;
    std::uint32_t bestCount = 0;
    for (std::size_t c = 0; c < classCount; ++c)
      if (cellCounts[c] > bestCount) bestCount = cellCounts[c], best = static_cast<std::int16_t>(c);
    labels_[votes[i].cell] = best;
  }
}

core::Expected<GroundProjection::KeyframeId> GroundProjection::addKeyframe(const LabelImage& labels,
                                                                           const CameraPose& pose) {
  Keyframe kf;
  kf.pose = pose;
  if (auto s = castVotes(labels, pose, kf.votes); !s) return s.error();
  kf.classes.resize(labels.ids.size());
  const std::uint8_t* lookup = classes_.lookup();
  std::transform(labels.ids.begin(), labels.ids.end(), kf.classes.begin(),
                 [lookup](std::uint16_t id) { return lookup[id]; });
  apply(kf.votes, true);
  const KeyframeId id = nextId_++;
  keyframes_.emplace(id, std::move(kf));
  return id;
}

core::Status GroundProjection::updateKeyframePose(KeyframeId id, const CameraPose& pose) {
  const auto it = keyframes_.find(id);
  if (it == keyframes_.end())
    return core::makeError("ground projection: no keyframe " + std::to_string(id) + " to move");
  if (auto s = checkPose(pose); !s) return s;
  Keyframe& kf = it->second;
  std::vector<Vote> votes;
  const std::uint8_t* classes = kf.classes.data();
  castVotesImpl(
      pose, [classes](std::size_t i) { return classes[i]; }, votes);
  apply(kf.votes, false);
  apply(votes, true);
  kf.votes = std::move(votes);
  kf.pose = pose;
  return core::Ok{};
}

core::Status GroundProjection::removeKeyframe(KeyframeId id) {
  const auto it = keyframes_.find(id);
  if (it == keyframes_.end())
    return core::makeError("ground projection: no keyframe " + std::to_string(id) + " to remove");
  apply(it->second.votes, false);
  keyframes_.erase(it);
  return core::Ok{};
}

const CameraPose* GroundProjection::keyframePose(KeyframeId id) const {
  const auto it = keyframes_.find(id);
  return it == keyframes_.end() ? nullptr : &it->second.pose;
}

const std::vector<GroundProjection::Vote>* GroundProjection::keyframeVotes(KeyframeId id) const {
  const auto it = keyframes_.find(id);
  return it == keyframes_.end() ? nullptr : &it->second.votes;
}

std::uint32_t GroundProjection::votes(int x, int y, int classIndex) const {
  if (!grid_.contains(x, y) || classIndex < 0 || classIndex >= classes_.classCount()) return 0;
  return counts_[grid_.index(x, y) * static_cast<std::size_t>(classes_.classCount()) +
                 static_cast<std::size_t>(classIndex)];
}

core::Grid<std::uint8_t> GroundProjection::classMask(int classIndex) const {
  core::Grid<std::uint8_t> mask(grid_, 0);
  for (std::size_t i = 0; i < mask.size(); ++i) mask[i] = labels_[i] == classIndex ? 1 : 0;
  return mask;
}

std::vector<core::Grid<std::uint8_t>> GroundProjection::classMasks() const {
  std::vector<core::Grid<std::uint8_t>> masks;
  for (int c = 0; c < classes_.classCount(); ++c) masks.push_back(classMask(c));
  return masks;
}

core::Status GroundProjection::addToLayerStack(io::LayerStack& stack, const std::string& labelLayer) const {
  if (!(stack.geometry() == grid_))
    return core::makeError("ground projection: the layer stack's geometry (" + std::to_string(stack.geometry().width) +
                           " x " + std::to_string(stack.geometry().height) + " cells at " +
                           core::formatTrimmed(stack.geometry().resolution_m) + " m/cell) is not the projection's (" +
                           std::to_string(grid_.width) + " x " + std::to_string(grid_.height) + " cells at " +
                           core::formatTrimmed(grid_.resolution_m) + " m/cell)");
  // Check every name first, so a failure leaves the stack as it was.
  for (const auto& name : classes_.classNames())
    if (stack.has(name) || name == labelLayer)
      return core::makeError("ground projection: the layer stack already has a layer '" + name + "'");
  if (stack.has(labelLayer))
    return core::makeError("ground projection: the layer stack already has a layer '" + labelLayer + "'");
  std::string names;
  for (int c = 0; c < classes_.classCount(); ++c) {
    core::Grid<float> layer(grid_, 0.0f);
    for (std::size_t i = 0; i < layer.size(); ++i) layer[i] = labels_[i] == c ? 1.0f : 0.0f;
    const std::string& name = classes_.classNames()[static_cast<std::size_t>(c)];
    if (auto s = stack.add({name, "binary", "1"}, std::move(layer)); !s) return s;
    names += (names.empty() ? "" : ",") + name;
  }
  core::Grid<float> label(grid_, std::numeric_limits<float>::quiet_NaN());
  for (std::size_t i = 0; i < label.size(); ++i)
    if (labels_[i] >= 0) label[i] = static_cast<float>(labels_[i]);
  if (auto s = stack.add({labelLayer, "label", "1"}, std::move(label)); !s) return s;
  stack.metadata["terrain_classes"] = names;
  return core::Ok{};
}

}  // namespace latnav::perception
