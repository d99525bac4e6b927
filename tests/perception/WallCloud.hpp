#pragma once
// A point cloud of one wall, shared by the map-building tests (MapBuildTest) and `latnav map build`'s
// (tests/app/MapBuildCliTest.cpp).
#include "latnav/io/PcdFile.hpp"

namespace latnav::testing {

// A wall 3.02 m in front of a sensor at (1, 2), 0.5 m up, facing +x: points y in [-1, 1],
// 0.1 to 1.0 m above the ground.
inline io::PointCloud wallCloud() {
  io::PointCloud c;
  c.frame = io::PointCloud::Frame::Sensor;
  c.sensorPose = {1.0, 2.0, 0.0};
  c.sensorHeight_m = 0.5;
  for (int i = 0; i <= 40; ++i)
    for (int k = 0; k < 4; ++k) c.points.push_back({3.02f, -1.0f + 0.05f * i, 0.3f * k - 0.4f});
  return c;
}

}  // namespace latnav::testing
