#pragma once
//! PCL's PCD point-cloud files (format 0.7), read into the PointCloud the log-odds layer
//! integrates, and written back (so clouds can be saved and round-tripped). Readers never throw:
//! a malformed file gives an error naming the file, the header line or the point, the key or
//! field, what was expected and what was found.
//!
//!   auto pcd = readPcd("cloud.pcd");
//!   if (!pcd) { std::cerr << pcd.error().message << "\n"; return 2; }
//!   layer.integratePointCloud(pcd->cloud);
//!
//! Supported: VERSION 0.7 (also written ".7"); DATA ascii and binary (little-endian, points
//! packed in field order); binary_compressed is rejected with an error. Header keys, one per line
//! ('#' lines are comments), DATA last: VERSION, FIELDS, SIZE, TYPE, COUNT (optional: all 1),
//! WIDTH, HEIGHT, VIEWPOINT (optional: 0 0 0 1 0 0 0), POINTS. Each key once; another key is an
//! error; WIDTH * HEIGHT must equal POINTS. Fields: x, y and z are required, once each, TYPE F,
//! SIZE 4 or 8, COUNT 1; any other field (rgb, intensity, normals, '_' padding, ...) is skipped
//! by its SIZE (1, 2, 4, 8), TYPE (I, U, F) and COUNT (>= 1). Ascii data: one point per line,
//! as many values as the COUNTs add up to (blank lines are skipped); x, y and z must be numbers
//! (nan allowed), the other values are not parsed.
//!
//! Points are in the sensor frame; VIEWPOINT tx ty tz qw qx qy qz is the sensor's pose in the
//! world (PCL's sensor_origin_ and sensor_orientation_). The cloud comes back in
//! PointCloud::Frame::Sensor: sensorPose = (tx, ty, yaw of the quaternion), sensorHeight_m = tz.
//! A quaternion with roll or pitch (qx or qy != 0) is applied to the points as far as it is not
//! yaw, so they are in the level, yawed frame the layer expects; a pure yaw leaves them exactly as
//! stored. The quaternion must have unit length within 1e-3 (it is normalised). A point with a
//! NaN or infinite coordinate is skipped and counted (PCL marks invalid points of organised
//! clouds so). time_s is 0: PCD has no time.
#include <cstddef>
#include <string>
#include <string_view>

#include "latnav/core/Expected.hpp"
#include "latnav/io/ScanLog.hpp"

namespace latnav::io {

//! First line of the PCD files written (a comment, as PCL writes it).
inline constexpr std::string_view kPcdCommentLine = "# .PCD v0.7 - Point Cloud Data file format";

struct PcdCloud {
  std::string source;            //!< the file it was read from
  PointCloud cloud;              //!< the finite points, Frame::Sensor (see the header)
  std::size_t points = 0;        //!< POINTS of the header
  std::size_t skippedPoints = 0; //!< points with a NaN, infinite or beyond-1e7 m coordinate
};

enum class PcdData {
  Ascii,   //!< DATA ascii: one point per line, shortest round-trip decimal text
  Binary,  //!< DATA binary: float32 x y z, little-endian
};

//! Reads a PCD file (plain or gzip-compressed, detected by content).
core::Expected<PcdCloud> readPcd(const std::string& path);
//! Parses a PCD file's bytes; `source` names it in messages.
core::Expected<PcdCloud> parsePcd(std::string_view bytes, const std::string& source);
//! The PCD text of a cloud: fields x y z (float32), WIDTH = POINTS, HEIGHT 1, VIEWPOINT from the
//! sensor pose (tx, ty = its x, y; tz = sensorHeight_m; a quaternion about z by its theta). A
//! Frame::World cloud is written in the sensor frame (its points rotated and shifted, to float
//! rounding); a Frame::Sensor cloud is written exactly and reads back to the same points.
std::string formatPcd(const PointCloud& cloud, PcdData data);
//! Writes the cloud atomically. Errors: a non-finite sensor pose or height, a file system error.
core::Status writePcd(const PointCloud& cloud, const std::string& path, PcdData data = PcdData::Binary);

}  // namespace latnav::io
