#include "latnav/sim/Sensors.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <string>

#include "latnav/core/Format.hpp"
#include "latnav/perception/CameraConfig.hpp"
#include "latnav/primitives/Vehicle.hpp"

namespace latnav::sim {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

//! Uniform in [0, 1) from the top 53 bits of one draw (no distribution object, no state).
double uniform01(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }

bool finitePose(const core::Pose2& p) { return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.theta); }
bool finitePose(const perception::CameraPose& p) {
  return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z) && std::isfinite(p.roll) &&
         std::isfinite(p.pitch) && std::isfinite(p.yaw);
}

std::string terrainName(std::uint8_t v) {
  return v < kTerrainCount ? toString(static_cast<Terrain>(v)) : "terrain value " + std::to_string(v);
}

core::Pose2 compose(const core::Pose2& a, const core::Pose2& b) {
  const double c = std::cos(a.theta), s = std::sin(a.theta);
  return {a.x + c * b.x - s * b.y, a.y + s * b.x + c * b.y, core::normalizeAngle(a.theta + b.theta)};
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// LiDAR

core::Status LidarParams::validate() const {
  if (beams < 1 || beams > 100000)
    return core::makeError("lidar beams: expected an integer in [1, 100000], got " + std::to_string(beams));
  if (!std::isfinite(fov_rad) || !(fov_rad > 0.0) || fov_rad > core::kTwoPi + 1e-12)
    return core::makeError("lidar fov_rad: expected a finite angle in (0, 2 pi] rad, got " + core::formatG(fov_rad, 17));
  if (!std::isfinite(rangeMax_m) || !(rangeMax_m > 0.0))
    return core::makeError("lidar rangeMax_m: expected a finite range > 0 m, got " + core::formatG(rangeMax_m, 17));
  if (!std::isfinite(rangeNoise_m) || !(rangeNoise_m >= 0.0))
    return core::makeError("lidar rangeNoise_m: expected a finite sigma >= 0 m, got " + core::formatG(rangeNoise_m, 17));
  if (!(dropoutProbability >= 0.0 && dropoutProbability <= 1.0))
    return core::makeError("lidar dropoutProbability: expected a probability in [0, 1], got " + core::formatG(dropoutProbability, 17));
  if (!(treeTransparency >= 0.0 && treeTransparency <= 1.0))
    return core::makeError("lidar treeTransparency: expected a probability in [0, 1], got " + core::formatG(treeTransparency, 17));
  return core::Ok{};
}

double LidarParams::angleMin() const {
  if (fov_rad >= core::kTwoPi - 1e-12) return -core::kPi;
  return beams > 1 ? -0.5 * fov_rad : 0.0;
}

double LidarParams::angleIncrement() const {
  if (fov_rad >= core::kTwoPi - 1e-12) return core::kTwoPi / static_cast<double>(beams);
  return beams > 1 ? fov_rad / static_cast<double>(beams - 1) : 0.0;
}

core::Expected<io::LaserScan> simulateScan(const World& world, const core::Pose2& sensorPose,
                                                   const LidarParams& params, std::mt19937_64& rng, double time_s) {
  if (auto ok = params.validate(); !ok) return ok.error();
  if (!finitePose(sensorPose))
    return core::makeError("simulateScan: expected a finite sensor pose, got (" + core::formatG(sensorPose.x, 17) + ", " +
                           core::formatG(sensorPose.y, 17) + ", " + core::formatG(sensorPose.theta, 17) + ")");
  const core::GridGeometry& g = world.geometry();
  if (g.cellCount() == 0 || !(g.resolution_m > 0.0) || !std::isfinite(g.resolution_m))
    return core::makeError("simulateScan: expected a world with cells and a resolution > 0, got " +
                           std::to_string(g.width) + " x " + std::to_string(g.height) + " cells at " +
                           core::formatG(g.resolution_m, 17) + " m");
  const auto start = g.worldToCell({sensorPose.x, sensorPose.y});
  if (!start)
    return core::makeError("simulateScan: sensor pose (" + core::formatG(sensorPose.x, 17) + ", " + core::formatG(sensorPose.y, 17) +
                           ") lies off the map (expected inside [" + core::formatG(g.origin.x, 17) + ", " +
                           core::formatG(g.origin.x + g.widthMeters(), 17) + ") x [" + core::formatG(g.origin.y, 17) + ", " +
                           core::formatG(g.origin.y + g.heightMeters(), 17) + "))");
  const std::uint8_t startValue = world.terrain(start->x, start->y);
  if (isSolid(static_cast<Terrain>(startValue)))
    return core::makeError("simulateScan: sensor pose (" + core::formatG(sensorPose.x, 17) + ", " + core::formatG(sensorPose.y, 17) +
                           ") lies inside a solid cell (" + std::to_string(start->x) + ", " +
                           std::to_string(start->y) + ") of class " + terrainName(startValue) +
                           " (expected a drivable cell)");

  io::LaserScan scan;
  scan.time_s = time_s;
  scan.sensorPose = sensorPose;
  scan.angleMin_rad = params.angleMin();
  scan.angleIncrement_rad = params.angleIncrement();
  scan.rangeMax_m = params.rangeMax_m;
  scan.ranges_m.assign(static_cast<std::size_t>(params.beams), std::numeric_limits<float>::infinity());

  const double res = g.resolution_m;
  const double px = sensorPose.x - g.origin.x;  // sensor relative to the grid's origin [m]
  const double py = sensorPose.y - g.origin.y;
  const std::uint8_t* cells = world.terrain.data();
  const double rangeMax = params.rangeMax_m;
  const double transparency = params.treeTransparency;
  std::normal_distribution<double> noise(0.0, 1.0);

  for (std::size_t i = 0; i < scan.ranges_m.size(); ++i) {
    if (params.dropoutProbability > 0.0 && uniform01(rng) < params.dropoutProbability) continue;
    const double a = scan.beamAngle(i);
    const double dx = std::cos(a), dy = std::sin(a);
    const int stepX = dx > 0.0 ? 1 : (dx < 0.0 ? -1 : 0);
    const int stepY = dy > 0.0 ? 1 : (dy < 0.0 ? -1 : 0);
    int cx = start->x, cy = start->y;
    double hit = kInf;
    // Amanatides-Woo: the distance to the next cell boundary along each axis is computed from the
    // cell index (not accumulated), so each entry distance is exact to rounding.
    for (;;) {
      const double tx = stepX > 0   ? ((cx + 1) * res - px) / dx
                        : stepX < 0 ? (cx * res - px) / dx
                                    : kInf;
      const double ty = stepY > 0   ? ((cy + 1) * res - py) / dy
                        : stepY < 0 ? (cy * res - py) / dy
                                    : kInf;
      const double t = std::max(0.0, std::min(tx, ty));
      if (!(t < rangeMax)) break;
      if (tx <= ty) cx += stepX;
      if (ty <= tx) cy += stepY;  // both on an exact corner: into the diagonal cell
      if (!g.contains(cx, cy)) break;
      const auto cls = static_cast<Terrain>(cells[g.index(cx, cy)]);
      if (!isSolid(cls)) continue;
      if (cls == Terrain::Tree && uniform01(rng) < transparency) continue;
      hit = t;
      break;
    }
    if (hit == kInf) continue;
    double r = hit;
    if (params.rangeNoise_m > 0.0) r = std::max(0.0, r + params.rangeNoise_m * noise(rng));
    if (r < rangeMax) scan.ranges_m[i] = static_cast<float>(r);
  }
  return scan;
}

// ---------------------------------------------------------------------------------------------
// Camera

ConfusionMatrix identityConfusion() {
  ConfusionMatrix m{};
  for (int i = 0; i < kTerrainCount; ++i) m[static_cast<std::size_t>(i)][static_cast<std::size_t>(i)] = 1.0;
  return m;
}

perception::CameraIntrinsics defaultSimIntrinsics() {
  perception::CameraIntrinsics k;
  k.width = 160;
  k.height = 120;
  k.fx = k.fy = 90.0;
  k.cx = 79.5;
  k.cy = 59.5;
  return k;
}

core::Status CameraSimParams::validate() const {
  if (auto ok = intrinsics.validate(); !ok) return core::makeError("camera intrinsics: " + ok.error().message);
  if (!std::isfinite(maxRange_m) || !(maxRange_m > 0.0))
    return core::makeError("camera maxRange_m: expected a finite range > 0 m, got " + core::formatG(maxRange_m, 17));
  for (int r = 0; r < kTerrainCount; ++r) {
    double sum = 0.0;
    const std::string row = toString(static_cast<Terrain>(r));
    for (int c = 0; c < kTerrainCount; ++c) {
      const double p = confusion[static_cast<std::size_t>(r)][static_cast<std::size_t>(c)];
      if (!(p >= 0.0 && p <= 1.0))
        return core::makeError("camera confusion[" + std::to_string(r) + "][" + std::to_string(c) + "] (true " +
                               row + ", reported " + toString(static_cast<Terrain>(c)) +
                               "): expected a probability in [0, 1], got " + core::formatG(p, 17));
      sum += p;
    }
    if (!(std::fabs(sum - 1.0) <= 1e-9))
      return core::makeError("camera confusion row " + std::to_string(r) + " (true " + row +
                             "): expected probabilities summing to 1 (within 1e-9), got a sum of " + core::formatG(sum, 17));
  }
  if (!std::isfinite(boundaryBlur_m) || !(boundaryBlur_m >= 0.0))
    return core::makeError("camera boundaryBlur_m: expected a finite distance >= 0 m, got " + core::formatG(boundaryBlur_m, 17));
  if (!std::isfinite(rate_hz) || !(rate_hz > 0.0))
    return core::makeError("camera rate_hz: expected a finite rate > 0 Hz, got " + core::formatG(rate_hz, 17));
  return core::Ok{};
}

core::Expected<perception::LabelImage> renderLabels(const World& world, const perception::CameraPose& cameraPose,
                                                    const CameraSimParams& params, std::mt19937_64& rng) {
  if (auto ok = params.validate(); !ok) return ok.error();
  if (!finitePose(cameraPose))
    return core::makeError("renderLabels: expected a finite camera pose, got (" + core::formatG(cameraPose.x, 17) + ", " +
                           core::formatG(cameraPose.y, 17) + ", " + core::formatG(cameraPose.z, 17) + ", " + core::formatG(cameraPose.roll, 17) + ", " +
                           core::formatG(cameraPose.pitch, 17) + ", " + core::formatG(cameraPose.yaw, 17) + ")");
  if (!(cameraPose.z > 0.0))
    return core::makeError("renderLabels: camera pose z: expected a height above the ground > 0 m, got " +
                           core::formatG(cameraPose.z, 17));
  const core::GridGeometry& g = world.geometry();
  const int w = params.intrinsics.width, h = params.intrinsics.height;
  perception::LabelImage image(w, h, kVoidLabel);
  if (g.cellCount() == 0) return image;

  // Per pixel: the cell its ray meets on the ground (-1: void), and the ground point for the blur.
  const perception::PosedCamera camera(params.intrinsics, cameraPose);
  const std::size_t n = image.ids.size();
  std::vector<std::int64_t> cellOf(n, -1);
  std::vector<core::Point2> ground(n);
  const double maxRange2 = params.maxRange_m * params.maxRange_m;
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      const std::size_t k = static_cast<std::size_t>(v) * static_cast<std::size_t>(w) + static_cast<std::size_t>(u);
      const auto p = camera.groundPoint({static_cast<double>(u), static_cast<double>(v)}, 0.0);
      if (!p) continue;
      const double ex = p->x - cameraPose.x, ey = p->y - cameraPose.y;
      if (ex * ex + ey * ey > maxRange2) continue;
      const auto c = g.worldToCell(*p);
      if (!c) continue;
      cellOf[k] = static_cast<std::int64_t>(g.index(c->x, c->y));
      ground[k] = *p;
    }
  }

  // Cumulative confusion rows; rows that are exactly the identity draw nothing.
  std::array<std::array<double, kTerrainCount>, kTerrainCount> cdf{};
  std::array<bool, kTerrainCount> exact{};
  std::array<int, kTerrainCount> lastNonZero{};
  for (std::size_t r = 0; r < static_cast<std::size_t>(kTerrainCount); ++r) {
    double acc = 0.0;
    for (std::size_t c = 0; c < static_cast<std::size_t>(kTerrainCount); ++c) {
      acc += params.confusion[r][c];
      cdf[r][c] = acc;
      if (params.confusion[r][c] > 0.0) lastNonZero[r] = static_cast<int>(c);
    }
    exact[r] = params.confusion[r][r] == 1.0;
  }

  const std::uint8_t* cells = world.terrain.data();
  const double blur = params.boundaryBlur_m;
  for (std::size_t k = 0; k < n; ++k) {
    if (cellOf[k] < 0) continue;
    std::uint8_t cls = cells[static_cast<std::size_t>(cellOf[k])];
    if (blur > 0.0) {
      const double rad = blur * std::sqrt(uniform01(rng));
      const double ang = core::kTwoPi * uniform01(rng);
      const auto c = g.worldToCell({ground[k].x + rad * std::cos(ang), ground[k].y + rad * std::sin(ang)});
      if (c) cls = cells[g.index(c->x, c->y)];
    }
    if (cls < kTerrainCount && !exact[cls]) {
      const double x = uniform01(rng);
      const auto& row = cdf[cls];
      int reported = lastNonZero[cls];
      for (int c = 0; c < kTerrainCount; ++c) {
        if (x < row[static_cast<std::size_t>(c)]) {
          reported = c;
          break;
        }
      }
      cls = static_cast<std::uint8_t>(reported);
    }
    image.ids[k] = cls;  // values outside the Terrain range pass through (vote nothing)
  }
  return image;
}

perception::TerrainClassTable simTerrainClasses() {
  auto id = [](Terrain t) { return static_cast<std::uint16_t>(t); };
  auto table = perception::TerrainClassTable::create({"road", "grass", "building", "tree", "obstacle"},
                                                     {{id(Terrain::Paved), 0},
                                                      {id(Terrain::Gravel), 0},
                                                      {id(Terrain::Dirt), 0},
                                                      {id(Terrain::Grass), 1},
                                                      {id(Terrain::Building), 2},
                                                      {id(Terrain::Tree), 3},
                                                      {id(Terrain::Obstacle), 4}});
  return std::move(table).value();  // a fixed, valid table: cannot fail
}

// ---------------------------------------------------------------------------------------------
// Rig and logging

core::Status SensorRig::validate() const {
  if (auto ok = lidar.validate(); !ok) return core::makeError("sensor rig: " + ok.error().message);
  if (auto ok = camera.validate(); !ok) return core::makeError("sensor rig: " + ok.error().message);
  if (!finitePose(lidarMount))
    return core::makeError("sensor rig lidarMount: expected a finite pose, got (" + core::formatG(lidarMount.x, 17) + ", " +
                           core::formatG(lidarMount.y, 17) + ", " + core::formatG(lidarMount.theta, 17) + ")");
  if (!finitePose(cameraMount)) return core::makeError("sensor rig cameraMount: expected a finite pose");
  if (!std::isfinite(lidarRate_hz) || !(lidarRate_hz > 0.0))
    return core::makeError("sensor rig lidarRate_hz: expected a finite rate > 0 Hz, got " + core::formatG(lidarRate_hz, 17));
  if (!std::isfinite(keyframeTravel_m) || !(keyframeTravel_m >= 0.0))
    return core::makeError("sensor rig keyframeTravel_m: expected a finite distance >= 0 m, got " +
                           core::formatG(keyframeTravel_m, 17));
  return core::Ok{};
}

SensorRig rigFor(const primitives::Vehicle& vehicle, const SensorRig& defaults) {
  SensorRig rig = defaults;
  bool haveLidar = false, haveCamera = false;
  for (const primitives::SensorMount& s : vehicle.sensors) {
    if (s.type == primitives::SensorType::Lidar && !haveLidar) {
      rig.lidarMount = {s.pose.x, s.pose.y, s.pose.yaw};
      haveLidar = true;
    } else if (s.type == primitives::SensorType::Camera && !haveCamera) {
      rig.cameraMount = {s.pose.x, s.pose.y, s.pose.z, s.pose.roll, s.pose.pitch, s.pose.yaw};
      haveCamera = true;
    }
  }
  return rig;
}

core::Expected<perception::GroundProjection> groundProjectionFor(const core::GridGeometry& grid, const SensorRig& rig) {
  perception::GroundProjection::Params gp;
  gp.maxRange_m = rig.camera.maxRange_m;
  return perception::GroundProjection::create(grid, rig.camera.intrinsics, simTerrainClasses(), gp);
}

core::Expected<SensorStream> SensorStream::create(const SensorRig& rig) {
  if (auto ok = rig.validate(); !ok) return ok.error();
  SensorStream s;
  s.rig_ = rig;
  s.lidarPeriod_s_ = 1.0 / rig.lidarRate_hz;
  s.cameraPeriod_s_ = 1.0 / rig.camera.rate_hz;
  s.policy_ = perception::KeyframePolicy(rig.keyframeTravel_m);
  return s;
}

core::Expected<SensorStream::Reading> SensorStream::sense(const World& world, const core::Pose2& robot, double t,
                                                         std::mt19937_64& rng) {
  return senseImpl(world, robot, t, rng, true);
}

core::Expected<SensorStream::Reading> SensorStream::senseStrict(const World& world, const core::Pose2& robot, double t,
                                                               std::mt19937_64& rng) {
  return senseImpl(world, robot, t, rng, false);
}

core::Expected<SensorStream::Reading> SensorStream::senseImpl(const World& world, const core::Pose2& robot, double t,
                                                             std::mt19937_64& rng, bool skipSolid) {
  if (!std::isfinite(t)) return core::makeError("SensorStream: expected a finite time, got " + core::formatG(t, 17));
  if (last_ && t < *last_)
    return core::makeError("SensorStream: expected non-decreasing times, got " + core::formatG(t, 17) + " after " + core::formatG(*last_, 17));
  if (!finitePose(robot))
    return core::makeError("SensorStream: expected a finite pose, got (" + core::formatG(robot.x, 17) + ", " + core::formatG(robot.y, 17) + ", " +
                           core::formatG(robot.theta, 17) + ")");
  if (!t0_) t0_ = t;
  last_ = t;
  Reading out;
  if (skipSolid) {
    const auto terrain = world.terrainAt({robot.x, robot.y});
    if (!terrain || !isDrivable(*terrain)) return out;
  }
  // Each clock is due when t reaches its next tick; the next tick is then the first one after t.
  constexpr double kEps = 1e-9;
  auto due = [&](long long& next, double period) {
    if (t < *t0_ + static_cast<double>(next) * period - kEps) return false;
    next = static_cast<long long>(std::floor((t - *t0_) / period + kEps)) + 1;
    return true;
  };
  if (due(nextLidar_, lidarPeriod_s_)) {
    auto scan = simulateScan(world, compose(robot, rig_.lidarMount), rig_.lidar, rng, t);
    if (!scan) return scan.error();
    out.scan = std::move(*scan);
    ++scans_;
  }
  if (due(nextCamera_, cameraPeriod_s_)) {
    const perception::CameraPose camera =
        perception::composePose({robot.x, robot.y, 0.0, 0.0, 0.0, robot.theta}, rig_.cameraMount);
    if (policy_.offer(camera)) {
      auto labels = renderLabels(world, camera, rig_.camera, rng);
      if (!labels) return labels.error();
      out.keyframe.emplace(std::move(*labels), camera);
      ++keyframes_;
    }
  }
  return out;
}

core::Expected<SensorLog> senseAlong(const World& world, const std::vector<core::Pose2>& robotPoses,
                                     const std::vector<double>& times, const SensorRig& rig, std::mt19937_64& rng) {
  auto stream = SensorStream::create(rig);
  if (!stream) return stream.error();
  if (robotPoses.size() != times.size())
    return core::makeError("senseAlong: expected one time per robot pose, got " + std::to_string(robotPoses.size()) +
                           " poses and " + std::to_string(times.size()) + " times");
  for (std::size_t i = 0; i < times.size(); ++i) {
    if (!std::isfinite(times[i]))
      return core::makeError("senseAlong: times[" + std::to_string(i) + "]: expected a finite time, got " +
                             core::formatG(times[i], 17));
    if (i > 0 && times[i] < times[i - 1])
      return core::makeError("senseAlong: times[" + std::to_string(i) + "]: expected non-decreasing times, got " +
                             core::formatG(times[i], 17) + " after " + core::formatG(times[i - 1], 17));
  }
  SensorLog log;
  log.scans.source = "simulated";
  for (std::size_t i = 0; i < robotPoses.size(); ++i) {
    const core::Pose2& robot = robotPoses[i];
    const auto where = [i] { return "senseAlong: robot pose " + std::to_string(i) + ": "; };
    if (!finitePose(robot))
      return core::makeError(where() + "expected a finite pose, got (" + core::formatG(robot.x, 17) + ", " + core::formatG(robot.y, 17) + ", " +
                             core::formatG(robot.theta, 17) + ")");
    auto r = stream->senseStrict(world, robot, times[i], rng);
    if (!r) return core::makeError(where() + r.error().message);
    if (r->scan) log.scans.scans.push_back(std::move(*r->scan));
    if (r->keyframe) {
      log.keyframes.push_back(std::move(*r->keyframe));
      log.keyframeTimes_s.push_back(times[i]);
    }
  }
  return log;
}

}  // namespace latnav::sim
