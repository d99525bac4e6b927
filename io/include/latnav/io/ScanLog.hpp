#pragma once
//! Range sensor data as the obstacle layers consume it (2D laser scans, 3D point clouds) and the
//! logs it comes from: CARMEN logs (FLASER and ROBOTLASER1 lines; plain text or .gz, read
//! directly) and latnav's own scan CSV, which is also written. Sensor and robot positions must be
//! finite and within +-1e7 m (UTM-scale), times and angles finite. Readers never throw: a malformed
//! line gives an error naming the file, the line, the field, what was expected and what was found.
//!
//!   auto log = readScanLog("aces-corrected.log.gz");   // CARMEN or scan CSV, by content
//!   if (!log) { std::cerr << log.error().message << "\n"; return 2; }
//!   for (const LaserScan& s : log->scans) layer.integrateScan(s);
//!
//! CARMEN lines (metres, radians; one message per line; '#' comments):
//!   FLASER n r_1 ... r_n x y theta odom_x odom_y odom_theta ipc_timestamp hostname logger_timestamp
//!     (x, y, theta): the laser's world pose. First beam at theta - pi/2, increment 1 degree for
//!     180 or 181 beams, 0.5 degree for 360 or 361, otherwise pi / (n - 1) (a 180-degree fan).
//!     The line has no maximum range: it is the log's PARAM robot_front_laser_max when the log has
//!     one before the line, else kDefaultCarmenMaxRange_m (50 m, the Radish logs' SICK setting).
//!   ROBOTLASER1 laser_type start_angle field_of_view angular_resolution maximum_range accuracy
//!     remission_mode n r_1 ... r_n m remission_1 ... remission_m laser_pose_x laser_pose_y
//!     laser_pose_theta robot_pose_x robot_pose_y robot_pose_theta laser_tv laser_rv
//!     forward_safety_dist side_safety_dist turn_axis ipc_timestamp hostname logger_timestamp
//!     Beam i at laser_pose_theta + start_angle + i * angular_resolution; the laser pose is the
//!     sensor pose; maximum_range is the scan's range max.
//!   Other messages (ODOM, PARAM, NEFF, RAWLASER*, TRUEPOS, SYNC, ...) are skipped and counted.
//!   A range at or above the maximum, or inf / nan, is "no return"; a negative range is an error.
//!   Poses must be finite. Scan time: ipc_timestamp.
//!
//! latnav scan CSV (format_version 1), one scan per row after a version comment and a header:
//!   # latnav scan csv format_version 1
//!   t,x,y,theta,angle_min,angle_increment,range_max,ranges
//!   12.5,1.25,-3,0.7853981633974483,-1.5707963267948966,0.017453292519943295,50,2.5;2.51;inf
//! t [s]; x, y [m], theta [rad]: the sensor's world pose; angle_min [rad]: first beam relative to
//! theta (counter-clockwise); angle_increment [rad]; range_max [m]; ranges [m] separated by ';'
//! (empty for a scan without beams; inf or nan: no return). Numbers are written in the shortest
//! form that reads back to the same double (pose, angles) or float (ranges): a write and a read
//! give the identical log. Blank lines and further '#' lines are ignored.
#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

#include "latnav/core/Expected.hpp"
#include "latnav/core/Pose2.hpp"

namespace latnav::io {

//! The FLASER maximum range when the log has no PARAM robot_front_laser_max [m].
inline constexpr double kDefaultCarmenMaxRange_m = 50.0;
//! First line of a latnav scan CSV (the version it writes and the only one it reads).
inline constexpr std::string_view kScanCsvVersionLine = "# latnav scan csv format_version 1";
inline constexpr std::string_view kScanCsvHeader = "t,x,y,theta,angle_min,angle_increment,range_max,ranges";

//! One planar laser scan: a fan of beams from the sensor pose.
struct LaserScan {
  double time_s = 0.0;              //!< [s]
  core::Pose2 sensorPose{};         //!< [m, rad] the sensor's pose in the world frame
  double angleMin_rad = 0.0;        //!< [rad] first beam, relative to sensorPose.theta (counter-clockwise)
  double angleIncrement_rad = 0.0;  //!< [rad] between consecutive beams (may be negative)
  double rangeMax_m = 0.0;          //!< [m] readings >= this, inf or nan are "no return"
  std::vector<float> ranges_m;      //!< [m] one reading per beam

  //! World-frame direction of beam i [rad].
  double beamAngle(std::size_t i) const {
    return sensorPose.theta + angleMin_rad + static_cast<double>(i) * angleIncrement_rad;
  }
  bool operator==(const LaserScan&) const;  //!< bitwise on ranges (nan == nan), exact on the rest
};

struct Point3f {
  float x = 0.0f, y = 0.0f, z = 0.0f;  //!< [m]
};

//! A 3D point cloud: every point is a return seen from the sensor.
struct PointCloud {
  enum class Frame {
    World,   //!< points are in the world frame (z above the ground)
    Sensor,  //!< points are in the sensor frame: rotated by sensorPose.theta, shifted by (x, y, sensorHeight_m)
  };
  double time_s = 0.0;           //!< [s]
  core::Pose2 sensorPose{};      //!< [m, rad] origin of every ray (its x, y) and the sensor frame
  double sensorHeight_m = 0.0;   //!< [m] sensor height above the ground (Frame::Sensor only)
  Frame frame = Frame::World;
  std::vector<Point3f> points;
};

struct ScanLogData {
  std::string source;               //!< the file it was read from
  std::vector<LaserScan> scans;     //!< in file order
  std::size_t skippedLines = 0;     //!< messages of other types (ODOM, PARAM, NEFF, ...)
};

struct CarmenReadOptions {
  //! > 0: every scan's range max [m], overriding the log; 0: the log's (see the header).
  double maxRange_m = 0.0;
};

//! Reads a CARMEN log, plain or gzip-compressed (detected by content, not by name).
core::Expected<ScanLogData> readCarmenLog(const std::string& path, const CarmenReadOptions& options = {});
//! Parses CARMEN text; `source` names it in messages.
core::Expected<ScanLogData> parseCarmenLog(std::string_view text, const std::string& source,
                                           const CarmenReadOptions& options = {});

core::Expected<ScanLogData> readScanCsv(const std::string& path);
core::Expected<ScanLogData> parseScanCsv(std::string_view text, const std::string& source);
std::string formatScanCsv(const ScanLogData& log);
//! Writes the scan CSV atomically. Errors: non-finite pose or angles, a file system error.
core::Status writeScanCsv(const ScanLogData& log, const std::string& path);

//! A scan CSV (first line kScanCsvVersionLine) or a CARMEN log, plain or .gz. `options` apply
//! to CARMEN logs; for a CSV, options.maxRange_m > 0 replaces every scan's range max.
core::Expected<ScanLogData> readScanLog(const std::string& path, const CarmenReadOptions& options = {});
//! Several logs (each read by readScanLog) as one, their scans in the order given: the first
//! log's, then the second's, ... (what a robot that drove them one after the other logged).
//! source = the paths joined by " + "; skippedLines summed. No paths: an empty log. Errors: the
//! first log that cannot be read (its error names it).
core::Expected<ScanLogData> readScanLogs(const std::vector<std::string>& paths, const CarmenReadOptions& options = {});

//! The whole file, gunzipped when it is gzip data; the error names the path and the reason.
core::Expected<std::string> readMaybeCompressedFile(const std::string& path);

}  // namespace latnav::io
