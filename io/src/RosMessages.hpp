#pragma once
// The ROS 1 message types latnav reads, usable under C++20. Debian's generated message headers
// name `ContainerAllocator::rebind<T>::other`, which std::allocator no longer has in C++20;
// RosAllocator is std::allocator with rebind put back, and the aliases below are the message
// templates over it. Same wire format, MD5 sums and type names as nav_msgs::Odometry etc.
// Private to io/src and its tests: latnav's public headers never include ROS.
#include <memory>

template <class T>
struct RosAllocator : std::allocator<T> {
  template <class U>
  struct rebind {
    using other = RosAllocator<U>;
  };
  RosAllocator() = default;
  template <class U>
  RosAllocator(const RosAllocator<U>&) noexcept {}  // NOLINT: allocators convert implicitly
};

#include <nav_msgs/Odometry.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/Joy.h>
#include <sensor_msgs/LaserScan.h>
#include <sensor_msgs/NavSatFix.h>
#include <sensor_msgs/PointCloud2.h>

namespace latnav::io::ros1 {
using Odometry = nav_msgs::Odometry_<RosAllocator<void>>;
using LaserScan = sensor_msgs::LaserScan_<RosAllocator<void>>;
using Joy = sensor_msgs::Joy_<RosAllocator<void>>;
using NavSatFix = sensor_msgs::NavSatFix_<RosAllocator<void>>;
using PointCloud2 = sensor_msgs::PointCloud2_<RosAllocator<void>>;
using PointField = sensor_msgs::PointField_<RosAllocator<void>>;
using Image = sensor_msgs::Image_<RosAllocator<void>>;
using CameraInfo = sensor_msgs::CameraInfo_<RosAllocator<void>>;
}  // namespace latnav::io::ros1
