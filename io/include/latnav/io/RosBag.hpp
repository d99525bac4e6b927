#pragma once
//! ROS 1 bags (.bag, format 2.0, read through Debian's librosbag-storage) into latnav's types:
//! a nav_msgs/Odometry or sensor_msgs/NavSatFix topic into a core::Trajectory, cut into
//! demonstrations by a joystick trigger (a sensor_msgs/Joy topic: recording while every listed
//! button is held) and/or a time window; sensor_msgs/LaserScan messages into a
//! io::ScanLogData and sensor_msgs/PointCloud2 messages into point clouds, with the sensor
//! pose at each message interpolated from the trajectory topic; sensor_msgs/Image label images
//! with their sensor_msgs/CameraInfo into keyframes for GroundProjection (readBagLabelImages). TF
//! (tf2_msgs) is not read: give the sensor's mount as an offset in the robot frame. ROS headers stay inside io/src: the API is latnav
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
#include "latnav/core/Gps.hpp"
#include "latnav/core/Pose2.hpp"
#include "latnav/core/Trajectory.hpp"
#include "latnav/io/PcdFile.hpp"
#include "latnav/io/ScanLog.hpp"
#include "latnav/perception/CameraConfig.hpp"
#include "latnav/perception/FeatureSources.hpp"
#include "latnav/perception/LabelImage.hpp"

namespace latnav::io {

//! GPS fixes in metres from the first fix (UTM, its zone).
inline const core::GpsOptions kGpsFromFirstFix{std::nullopt, std::nullopt, core::GpsOptions::Origin::FirstPoint, {}, {}};

//! The ROS message types this reader understands.
inline constexpr const char* kOdometryType = "nav_msgs/Odometry";
inline constexpr const char* kLaserScanType = "sensor_msgs/LaserScan";
inline constexpr const char* kJoyType = "sensor_msgs/Joy";
inline constexpr const char* kNavSatFixType = "sensor_msgs/NavSatFix";
inline constexpr const char* kPointCloud2Type = "sensor_msgs/PointCloud2";
inline constexpr const char* kImageType = "sensor_msgs/Image";
inline constexpr const char* kCameraInfoType = "sensor_msgs/CameraInfo";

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

//! A trajectory topic: nav_msgs/Odometry (x, y, yaw of the pose) or sensor_msgs/NavSatFix
//! (latitude / longitude projected to UTM metres in one frame, core::Gps; heading from the
//! direction of travel; fixes with status NO_FIX are skipped). `gps` sets the GPS frame (default:
//! metres from the first fix); `frameOut` receives it. Errors: missing topic, another type, no
//! messages (or no fix), non-finite or out-of-range values, time going backwards.
core::Expected<core::Trajectory> readBagTrajectory(const std::string& bagPath, const std::string& topic,
                                                   const core::GpsOptions& gps = kGpsFromFirstFix,
                                                   core::UtmFrame* frameOut = nullptr);

struct DemoExtractOptions {
  std::string odomTopic = "/odom";  //!< nav_msgs/Odometry or sensor_msgs/NavSatFix
  core::GpsOptions gps = kGpsFromFirstFix;  //!< the frame of a NavSatFix topic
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
  std::string odomTopic = "/odom";  //!< nav_msgs/Odometry or sensor_msgs/NavSatFix
  core::GpsOptions gps = kGpsFromFirstFix;
  //! The laser's pose in the odometry's child (robot) frame [m, rad]; identity by default.
  core::Pose2 sensorOffset{};
};

//! Every scan whose time lies within the odometry's time span, with the sensor pose linearly
//! interpolated (yaw along the shorter arc) between the two odometry poses around it; scans
//! outside the span are counted in skippedLines. Ranges below the scan's range_min become NaN (no
//! return); rangeMax_m is the scan's range_max; source is the bag path.
core::Expected<io::ScanLogData> readBagScans(const std::string& bagPath, const BagScanOptions& options);

struct BagCloudOptions {
  std::string cloudTopic = "/points";
  std::string odomTopic = "/odom";  //!< nav_msgs/Odometry or sensor_msgs/NavSatFix
  core::GpsOptions gps = kGpsFromFirstFix;
  core::Pose2 sensorOffset{};  //!< the sensor's pose in the robot frame [m, rad]
  double sensorHeight_m = 0.0;  //!< the sensor's height above the ground [m]
};

//! Every PointCloud2 message within the trajectory's time span as a cloud in the sensor frame
//! (PointCloud::Frame::Sensor at the interpolated pose, the offset applied, sensorHeight_m): its
//! float32 or float64 fields x, y, z at their offsets, rows by row_step; points with a NaN or
//! infinite coordinate, or beyond 1e7 m, are skipped and counted (PcdCloud::skippedPoints).
//! source: "BAG:TOPIC:INDEX". Errors name the bag, topic and message: no x/y/z field, another
//! field type, big-endian data, data shorter than height x row_step, point_step 0.
core::Expected<std::vector<io::PcdCloud>> readBagClouds(const std::string& bagPath,
                                                                const BagCloudOptions& options);

struct BagLabelImageOptions {
  std::string imageTopic = "/labels";            //!< sensor_msgs/Image: one segmenter label id per pixel
  std::string cameraInfoTopic = "/camera_info";  //!< sensor_msgs/CameraInfo of those images
  std::string odomTopic = "/odom";               //!< nav_msgs/Odometry or sensor_msgs/NavSatFix
  core::GpsOptions gps = kGpsFromFirstFix;
  //! The camera body's pose in the robot frame [m, rad], exactly camera.yaml's `mounting`: body x
  //! forward, y left, z up, R_robot_camera = Rz(yaw) Ry(pitch) Rx(roll), pitch > 0 looks down. Not
  //! the ROS optical frame (z forward, x right, y down), which the image itself is in: a TF to
  //! `camera_optical_frame` is this mount followed by the fixed rotation roll = -pi/2, yaw = -pi/2.
  perception::CameraPose cameraMount{};
  //! Decodes colour-coded label images (rgb8, bgr8, rgba8, bgra8) by exact colour, as features build
  //! --colours does for PNGs; nullptr: colour images are refused.
  const perception::ColourTable* colours = nullptr;
};

struct BagLabelImages {
  //! Intrinsics from the CameraInfo topic (width, height, K, plumb_bob D); mounting = cameraMount;
  //! file names the bag and topic; maxRange_m unset (the caller's to choose).
  perception::CameraConfig camera;
  //! The images within the trajectory's time span, in message order: ids, the camera body's
  //! world pose (the trajectory pose interpolated to the stamp, composed with cameraMount as
  //! perception::composePose does for a keyframe list's `robot` pose), stamp, "bag: topic: message i".
  std::vector<perception::LabelKeyframe> keyframes;
  std::size_t images = 0;             //!< messages on the image topic
  std::size_t outsideTrajectory = 0;  //!< images skipped: stamp before the first or after the last pose
  std::size_t unknownPixels = 0;      //!< colour pixels in no colour-table entry (now kUnlabelled)
  double trajectoryStart_s = 0.0;     //!< [s] the trajectory's time span
  double trajectoryEnd_s = 0.0;
};

//! Label images from a bag. Encodings: mono8 / 8UC1 and mono16 / 16UC1 (pixel value = label id,
//! 65535 = unlabelled, either byte order), and with options.colours rgb8 / bgr8 / rgba8 / bgra8;
//! others are refused naming the encoding and the accepted ones. The camera is the first CameraInfo
//! message: fx = K[0], cx = K[2], fy = K[4], cy = K[5] (pixel centres at integers, as OpenCV and
//! latnav); K must be finite and a pinhole matrix (no skew); D is used as the raw image's
//! distortion (R and P are not read): plumb_bob k1 k2 p1 p2 k3, rational_polynomial when k4 = k5 =
//! k6 = 0, any model with all-zero D (equidistant, empty...); anything else is refused naming the
//! model and coefficients. Binning and a region of interest smaller than the image are refused,
//! and so is a later CameraInfo message that differs from the first. Errors name the bag, topic and
//! message: missing topics (listing the bag's), no CameraInfo message, an image whose size is not
//! CameraInfo's, data shorter than height x step.
core::Expected<BagLabelImages> readBagLabelImages(const std::string& bagPath, const BagLabelImageOptions& options);

//! The pose at time t_s on a trajectory with times (sorted), interpolated as readBagScans does;
//! nullopt outside [times.front(), times.back()].
std::optional<core::Pose2> interpolatePose(const core::Trajectory& trajectory, double t_s);

}  // namespace latnav::io
