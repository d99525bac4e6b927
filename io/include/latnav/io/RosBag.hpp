#pragma once
//! ROS 1 bags (.bag, format 2.0, read through Debian's librosbag-storage) into latnav's types:
//! a nav_msgs/Odometry topic into a core::Trajectory, cut into demonstrations by a joystick
//! trigger (a sensor_msgs/Joy topic: recording while every listed button is held) and/or a time
//! window; sensor_msgs/LaserScan messages into a costlayers::ScanLogData with the sensor pose at
//! each scan interpolated from the odometry. ROS headers stay inside io/src: the API is latnav
//! types only. ROS 2 bags (.db3, .mcap) are not read (Debian 12 ships no rosbag2 library).
//!
//!   auto demos = extractBagDemonstrations("run.bag", {.odomTopic = "/odom", .triggerTopic = "/joy",
//!                                                     .triggerButtons = {4, 5}});
//!   if (!demos) { std::cerr << demos.error().message << "\n"; return 2; }
//!   for (const BagSegment& s : *demos) use(s.trajectory);
//!
//! Times are the messages' header stamps [s] (the bag's record time when a stamp is zero).
//! Window bounds (from_s, to_s) are seconds after the bag's first message. Readers never throw:
//! every error names the bag file, the topic and, for a bad message, its index on the topic
//! (0-based) and time; a missing topic lists the topics the bag has, with their types.
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "latnav/core/Expected.hpp"
#include "latnav/core/Pose2.hpp"
#include "latnav/core/Trajectory.hpp"
#include "latnav/costlayers/ScanLog.hpp"

namespace latnav::io {

//! The ROS message types this reader understands.
inline constexpr const char* kOdometryType = "nav_msgs/Odometry";
inline constexpr const char* kLaserScanType = "sensor_msgs/LaserScan";
inline constexpr const char* kJoyType = "sensor_msgs/Joy";

struct BagTopic {
  std::string topic;
  std::string type;  //!< e.g. "nav_msgs/Odometry"
  std::size_t messageCount = 0;
};

//! Every topic in the bag, sorted by name.
core::Expected<std::vector<BagTopic>> listBagTopics(const std::string& bagPath);

//! The whole odometry topic: x, y, yaw (from the orientation quaternion) and times, in message
//! order. Errors: missing topic, wrong type, no messages, non-finite pose, zero quaternion, time
//! going backwards.
core::Expected<core::Trajectory> readBagOdometry(const std::string& bagPath, const std::string& odomTopic);

struct DemoExtractOptions {
  std::string odomTopic = "/odom";
  //! Empty: no trigger (the whole window is one demonstration).
  std::string triggerTopic{};
  //! Joy button indices that must all be held (non-zero) while recording; empty with a trigger
  //! topic: any button held.
  std::vector<int> triggerButtons{};
  std::optional<double> from_s{};  //!< [s after the bag's first message] window start
  std::optional<double> to_s{};    //!< [s after the bag's first message] window end
  //! Segments with fewer odometry poses are dropped (counted in BagDemonstrations::dropped).
  std::size_t minPoses = 2;
};

struct BagSegment {
  double start_s = 0.0;  //!< [s] stamp of the trigger press (or window start), absolute
  double end_s = 0.0;    //!< [s] stamp of the release (or window end / last pose), absolute
  core::Trajectory trajectory;  //!< the odometry poses with start_s <= t <= end_s
};

struct BagDemonstrations {
  std::vector<BagSegment> segments;
  std::size_t dropped = 0;  //!< segments with fewer than minPoses poses
  double bagStart_s = 0.0;  //!< [s] the bag's first message time (origin of from_s / to_s)
};

//! The odometry cut into demonstrations: one per trigger press (press to release; a press still
//! held at the end runs to the last pose), intersected with the window.
core::Expected<BagDemonstrations> extractBagDemonstrations(const std::string& bagPath,
                                                           const DemoExtractOptions& options);

struct BagScanOptions {
  std::string scanTopic = "/scan";
  std::string odomTopic = "/odom";
  //! The laser's pose in the odometry's child (robot) frame [m, rad]; identity by default.
  core::Pose2 sensorOffset{};
};

//! Every scan whose time lies within the odometry's time span, with the sensor pose linearly
//! interpolated (yaw along the shorter arc) between the two odometry poses around it; scans
//! outside the span are counted in skippedLines. Ranges below the scan's range_min become NaN (no
//! return); rangeMax_m is the scan's range_max; source is the bag path.
core::Expected<costlayers::ScanLogData> readBagScans(const std::string& bagPath, const BagScanOptions& options);

//! The pose at time t_s on a trajectory with times (sorted), interpolated as readBagScans does;
//! nullopt outside [times.front(), times.back()].
std::optional<core::Pose2> interpolatePose(const core::Trajectory& trajectory, double t_s);

}  // namespace latnav::io
