#pragma once
// Private to primitives/src: Pose3 <-> Eigen isometries (URDF's rpy: R = Rz(yaw) Ry(pitch) Rx(roll)).
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "latnav/primitives/Vehicle.hpp"

namespace latnav::primitives::detail {

inline Eigen::Isometry3d toIsometry(const Pose3& p) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translate(Eigen::Vector3d(p.x, p.y, p.z));
  t.rotate(Eigen::AngleAxisd(p.yaw, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(p.pitch, Eigen::Vector3d::UnitY()) *
           Eigen::AngleAxisd(p.roll, Eigen::Vector3d::UnitX()));
  return t;
}

inline Pose3 toPose3(const Eigen::Isometry3d& t) {
  const Eigen::Matrix3d r = t.rotation();
  Pose3 p{t.translation().x(), t.translation().y(), t.translation().z(), 0.0, 0.0, 0.0};
  p.pitch = std::asin(std::clamp(-r(2, 0), -1.0, 1.0)) + 0.0;  // + 0.0: no "-0" in output
  if (std::fabs(r(2, 0)) < 1.0 - 1e-12) {
    p.roll = std::atan2(r(2, 1), r(2, 2));
    p.yaw = std::atan2(r(1, 0), r(0, 0));
  } else {  // gimbal lock: all of the rotation about z goes into yaw
    p.yaw = std::atan2(-r(0, 1), r(1, 1));
  }
  return p;
}

}  // namespace latnav::primitives::detail
