#pragma once
// Internal to latnav_costlayers: which points of a cloud the log-odds layer integrates, shared by
// the layer (LogOddsLayer::integratePointCloud) and the map extent (mapBounds).
#include <cmath>

#include "latnav/costlayers/LogOddsLayer.hpp"
#include "latnav/io/ScanLog.hpp"

namespace latnav::costlayers::detail {

//! Calls f(wx, wy, dx, dy, d) for every point of `cloud` with finite world coordinates (wx, wy),
//! its height in [minZ_m, maxZ_m] and a horizontal distance d > 0 from the sensor (dx, dy: the
//! offset from the sensor). Points in the sensor frame are rotated and shifted first. The sensor
//! pose must be finite.
template <typename F>
void forEachCloudReturn(const io::PointCloud& cloud, const LogOddsLayer::Params& params, F&& f) {
  const core::Pose2& p = cloud.sensorPose;
  const double c = std::cos(p.theta), s = std::sin(p.theta);
  const bool sensorFrame = cloud.frame == io::PointCloud::Frame::Sensor;
  for (const io::Point3f& q : cloud.points) {
    double wx = q.x, wy = q.y, wz = q.z;
    if (sensorFrame) {
      wx = p.x + c * q.x - s * q.y;
      wy = p.y + s * q.x + c * q.y;
      wz = q.z + cloud.sensorHeight_m;
    }
    if (!std::isfinite(wx) || !std::isfinite(wy) || !(wz >= params.minZ_m && wz <= params.maxZ_m)) continue;
    const double dx = wx - p.x, dy = wy - p.y;
    const double d = std::hypot(dx, dy);
    if (!(d > 0.0)) continue;
    f(wx, wy, dx, dy, d);
  }
}

}  // namespace latnav::costlayers::detail
