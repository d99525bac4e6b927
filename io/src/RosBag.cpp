// ROS 1 bag reading (RosBag.hpp): odometry into trajectories, cut by a joystick trigger or a
// time window; laser scans, point clouds and label images with interpolated poses. rosbag / ROS
// exceptions are caught here and re-said with the bag file, the topic and the message index.
#include "latnav/io/RosBag.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <optional>
#include <limits>
#include <map>
#include <sstream>
#include <utility>

#include "RosMessages.hpp"

namespace latnav::io {

using core::Error;
using core::Expected;
using core::makeError;

namespace {

std::string formatTime(double t_s) {
  std::ostringstream s;
  s.precision(15);
  s << t_s;
  return s.str();
}

std::string where(const std::string& bagPath, const std::string& topic) {
  return "bag '" + bagPath + "': topic '" + topic + "'";
}

std::string where(const std::string& bagPath, const std::string& topic, std::size_t index, double t_s) {
  return where(bagPath, topic) + " message " + std::to_string(index) + " (t = " + formatTime(t_s) + " s)";
}

Expected<std::vector<BagTopic>> topicsOf(rosbag::Bag& bag) {
  std::map<std::string, BagTopic> byName;
  rosbag::View all(bag);
  for (const rosbag::ConnectionInfo* c : all.getConnections()) {
    BagTopic& t = byName[c->topic];
    t.topic = c->topic;
    t.type = c->datatype;
  }
  for (auto& [name, t] : byName) {
    rosbag::View one(bag, rosbag::TopicQuery(name));
    t.messageCount = one.size();
  }
  std::vector<BagTopic> topics;
  for (auto& [name, t] : byName) topics.push_back(std::move(t));
  return topics;
}

std::string describe(const std::vector<BagTopic>& topics) {
  if (topics.empty()) return "the bag has no topics";
  std::string s = "the bag has:";
  for (const BagTopic& t : topics)
    s += " " + t.topic + " (" + t.type + ", " + std::to_string(t.messageCount) + " messages);";
  s.pop_back();
  return s;
}

//! The topic exists, has the expected type and at least one message.
core::Status checkTopic(const std::vector<BagTopic>& topics, const std::string& bagPath, const std::string& topic,
                        const std::string& expectedType) {
  const auto it = std::find_if(topics.begin(), topics.end(), [&](const BagTopic& t) { return t.topic == topic; });
  if (it == topics.end())
    return makeError("bag '" + bagPath + "': no topic '" + topic + "' (expected " + expectedType + "); " +
                     describe(topics));
  if (it->type != expectedType)
    return makeError(where(bagPath, topic) + " has type " + it->type + ", expected " + expectedType + "; " +
                     describe(topics));
  if (it->messageCount == 0) return makeError(where(bagPath, topic) + " (" + expectedType + ") has no messages");
  return core::Ok{};
}

template <class Stamped>
double stampOf(const Stamped& message, const rosbag::MessageInstance& instance) {
  const ros::Time stamp = message.header.stamp;
  return stamp.isZero() ? instance.getTime().toSec() : stamp.toSec();
}

//! Opens the bag and runs body(bag, topics); every rosbag / ROS exception becomes an error that
//! names the bag and what was being read.
template <class T, class Body>
Expected<T> withBag(const std::string& bagPath, const std::string& doing, Body&& body) {
  rosbag::Bag bag;
  try {
    bag.open(bagPath, rosbag::bagmode::Read);
  } catch (const std::exception& e) {
    return makeError("bag '" + bagPath + "': cannot open as a ROS 1 bag: " + e.what());
  }
  try {
    auto topics = topicsOf(bag);
    if (!topics) return topics.error();
    return body(bag, *topics);
  } catch (const std::exception& e) {
    return makeError("bag '" + bagPath + "': " + doing + ": " + e.what());
  }
}

Expected<core::Trajectory> readOdometry(rosbag::Bag& bag, const std::vector<BagTopic>& topics,
                                        const std::string& bagPath, const std::string& topic) {
  if (auto ok = checkTopic(topics, bagPath, topic, kOdometryType); !ok) return ok.error();
  core::Trajectory trajectory;
  trajectory.hasTheta = true;
  rosbag::View view(bag, rosbag::TopicQuery(topic));
  std::size_t index = 0;
  for (const rosbag::MessageInstance& m : view) {
    const auto msg = m.instantiate<ros1::Odometry>();
    if (!msg)
      return makeError(where(bagPath, topic, index, m.getTime().toSec()) + ": not a " + kOdometryType + " (" +
                       m.getDataType() + ")");
    const double t = stampOf(*msg, m);
    const auto& p = msg->pose.pose.position;
    const auto& q = msg->pose.pose.orientation;
    const double norm2 = q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w;
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(norm2))
      return makeError(where(bagPath, topic, index, t) + ": pose is not finite (x = " + std::to_string(p.x) +
                       ", y = " + std::to_string(p.y) + ", quaternion x y z w = " + std::to_string(q.x) + " " +
                       std::to_string(q.y) + " " + std::to_string(q.z) + " " + std::to_string(q.w) + ")");
    if (norm2 < 1e-12) return makeError(where(bagPath, topic, index, t) + ": orientation quaternion is zero");
    if (!trajectory.times.empty() && t < trajectory.times.back())
      return makeError(where(bagPath, topic, index, t) + ": time goes backwards (previous message at " +
                       formatTime(trajectory.times.back()) + " s)");
    // Yaw of a (possibly unnormalised) quaternion: rotation about z of its x axis.
    const double yaw = std::atan2(2.0 * (q.w * q.z + q.x * q.y), q.w * q.w + q.x * q.x - q.y * q.y - q.z * q.z);
    trajectory.poses.push_back({p.x, p.y, yaw});
    trajectory.times.push_back(t);
    ++index;
  }
  return trajectory;
}

//! Headings from the direction of travel: each pose faces the next pose at least 5 cm away; the
//! poses after the last move keep the heading before them (a trajectory that never moves faces +x).
void headingsFromTravel(core::Trajectory& t) {
  const std::size_t n = t.poses.size();
  std::vector<std::optional<double>> heading(n);
  std::size_t j = 0;
  for (std::size_t i = 0; i < n; ++i) {
    j = std::max(j, i + 1);
    while (j < n && std::hypot(t.poses[j].x - t.poses[i].x, t.poses[j].y - t.poses[i].y) < 0.05) ++j;
    if (j < n) heading[i] = std::atan2(t.poses[j].y - t.poses[i].y, t.poses[j].x - t.poses[i].x);
  }
  double last = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    if (heading[i]) last = *heading[i];
    t.poses[i].theta = last;
  }
  t.hasTheta = true;
}

Expected<core::Trajectory> readNavSatFix(rosbag::Bag& bag, const std::string& bagPath, const std::string& topic,
                                         const core::GpsOptions& gps, core::UtmFrame* frameOut) {
  core::Trajectory trajectory;
  std::optional<core::UtmFrame> frame;
  rosbag::View view(bag, rosbag::TopicQuery(topic));
  std::size_t index = 0, noFix = 0;
  for (const rosbag::MessageInstance& m : view) {
    const auto msg = m.instantiate<ros1::NavSatFix>();
    if (!msg)
      return makeError(where(bagPath, topic, index, m.getTime().toSec()) + ": not a " + kNavSatFixType + " (" +
                       m.getDataType() + ")");
    const double t = stampOf(*msg, m);
    const std::string at = where(bagPath, topic, index, t);
    ++index;
    if (msg->status.status < ros1::NavSatFix::_status_type::STATUS_FIX) {
      ++noFix;  // the receiver had no fix: no position
      continue;
    }
    const core::LatLon ll{msg->latitude, msg->longitude};
    if (auto ok = core::checkLatLon(ll, at); !ok) return ok.error();
    if (!frame) {
      auto f = core::makeUtmFrame(ll, gps);
      if (!f) return makeError(at + ": " + f.error().message);
      frame = *f;
      if (gps.origin == core::GpsOptions::Origin::FirstPoint) {
        core::UtmFrame absolute = *frame;
        absolute.origin = {0.0, 0.0};
        auto first = core::latLonToLocal(ll, absolute);
        if (!first) return makeError(at + ": " + first.error().message);
        frame->origin = *first;
      }
    }
    auto p = core::latLonToLocal(ll, *frame);
    if (!p) return makeError(at + ": " + p.error().message);
    if (!trajectory.times.empty() && t < trajectory.times.back())
      return makeError(at + ": time goes backwards (previous fix at " + formatTime(trajectory.times.back()) + " s)");
    trajectory.poses.push_back({p->x, p->y, 0.0});
    trajectory.times.push_back(t);
  }
  if (trajectory.poses.empty())
    return makeError(where(bagPath, topic) + ": no fix in " + std::to_string(index) + " messages (every status was NO_FIX)");
  headingsFromTravel(trajectory);
  if (frameOut) *frameOut = *frame;
  (void)noFix;
  return trajectory;
}

//! Odometry or NavSatFix, by the topic's type.
Expected<core::Trajectory> readTrajectory(rosbag::Bag& bag, const std::vector<BagTopic>& topics,
                                          const std::string& bagPath, const std::string& topic,
                                          const core::GpsOptions& gps, core::UtmFrame* frameOut = nullptr) {
  const auto it = std::find_if(topics.begin(), topics.end(), [&](const BagTopic& t) { return t.topic == topic; });
  if (it != topics.end() && it->type == kNavSatFixType) {
    if (auto ok = checkTopic(topics, bagPath, topic, kNavSatFixType); !ok) return ok.error();
    return readNavSatFix(bag, bagPath, topic, gps, frameOut);
  }
  if (it != topics.end() && it->type != kOdometryType)
    return makeError(where(bagPath, topic) + " has type " + it->type + ", expected " + kOdometryType + " or " +
                     kNavSatFixType + "; " + describe(topics));
  return readOdometry(bag, topics, bagPath, topic);
}

//! The sensor's pose: the robot's pose at t, then the mount offset.
core::Pose2 mounted(const core::Pose2& robot, const core::Pose2& offset) {
  const double c = std::cos(robot.theta), s = std::sin(robot.theta);
  return {robot.x + c * offset.x - s * offset.y, robot.y + s * offset.x + c * offset.y,
          core::normalizeAngle(robot.theta + offset.theta)};
}

//! Press-to-release intervals [s] of the trigger; a press held at the end runs to +inf.
Expected<std::vector<std::pair<double, double>>> triggerIntervals(rosbag::Bag& bag, const std::vector<BagTopic>& topics,
                                                                  const std::string& bagPath,
                                                                  const DemoExtractOptions& o) {
  if (auto ok = checkTopic(topics, bagPath, o.triggerTopic, kJoyType); !ok) return ok.error();
  std::vector<std::pair<double, double>> intervals;
  bool held = false;
  double pressed_s = 0.0;
  rosbag::View view(bag, rosbag::TopicQuery(o.triggerTopic));
  std::size_t index = 0;
  for (const rosbag::MessageInstance& m : view) {
    const auto msg = m.instantiate<ros1::Joy>();
    if (!msg)
      return makeError(where(bagPath, o.triggerTopic, index, m.getTime().toSec()) + ": not a " + kJoyType + " (" +
                       m.getDataType() + ")");
    const double t = stampOf(*msg, m);
    bool now = false;
    if (o.triggerButtons.empty()) {
      now = std::any_of(msg->buttons.begin(), msg->buttons.end(), [](int b) { return b != 0; });
    } else {
      now = true;
      for (const int b : o.triggerButtons) {
        if (b < 0 || static_cast<std::size_t>(b) >= msg->buttons.size())
          return makeError(where(bagPath, o.triggerTopic, index, t) + ": trigger button " + std::to_string(b) +
                           " does not exist (the message has " + std::to_string(msg->buttons.size()) + " buttons)");
        now = now && msg->buttons[static_cast<std::size_t>(b)] != 0;
      }
    }
    if (now && !held) pressed_s = t;
    if (!now && held) intervals.emplace_back(pressed_s, t);
    held = now;
    ++index;
  }
  if (held) intervals.emplace_back(pressed_s, std::numeric_limits<double>::infinity());
  return intervals;
}

}  // namespace

std::optional<core::Pose2> interpolatePose(const core::Trajectory& trajectory, double t_s) {
  const std::vector<double>& times = trajectory.times;
  if (times.empty() || times.size() != trajectory.poses.size() || !(t_s >= times.front()) || !(t_s <= times.back()))
    return std::nullopt;
  const auto hi = std::upper_bound(times.begin(), times.end(), t_s);
  if (hi == times.end()) return trajectory.poses.back();
  const std::size_t j = static_cast<std::size_t>(hi - times.begin());
  const std::size_t i = j - 1;  // times[i] <= t_s < times[j]
  const double a = (t_s - times[i]) / (times[j] - times[i]);
  const core::Pose2& p = trajectory.poses[i];
  const core::Pose2& q = trajectory.poses[j];
  return core::Pose2{p.x + a * (q.x - p.x), p.y + a * (q.y - p.y),
                     core::normalizeAngle(p.theta + a * core::normalizeAngle(q.theta - p.theta))};
}

Expected<std::vector<BagTopic>> listBagTopics(const std::string& bagPath) {
  return withBag<std::vector<BagTopic>>(bagPath, "listing topics",
                                        [](rosbag::Bag&, const std::vector<BagTopic>& topics) { return topics; });
}

Expected<core::Trajectory> readBagOdometry(const std::string& bagPath, const std::string& odomTopic) {
  return withBag<core::Trajectory>(bagPath, "reading topic '" + odomTopic + "'",
                                   [&](rosbag::Bag& bag, const std::vector<BagTopic>& topics) {
                                     return readOdometry(bag, topics, bagPath, odomTopic);
                                   });
}

Expected<core::Trajectory> readBagTrajectory(const std::string& bagPath, const std::string& topic,
                                             const core::GpsOptions& gps, core::UtmFrame* frameOut) {
  return withBag<core::Trajectory>(bagPath, "reading topic '" + topic + "'",
                                   [&](rosbag::Bag& bag, const std::vector<BagTopic>& topics) {
                                     return readTrajectory(bag, topics, bagPath, topic, gps, frameOut);
                                   });
}

Expected<BagDemonstrations> extractBagDemonstrations(const std::string& bagPath, const DemoExtractOptions& o) {
  if (o.from_s && o.to_s && !(*o.from_s < *o.to_s))
    return makeError("bag '" + bagPath + "': time window is empty (from " + formatTime(*o.from_s) + " s to " +
                     formatTime(*o.to_s) + " s)");
  return withBag<BagDemonstrations>(
      bagPath, "extracting demonstrations", [&](rosbag::Bag& bag, const std::vector<BagTopic>& topics)
                                                -> Expected<BagDemonstrations> {
        auto odom = readTrajectory(bag, topics, bagPath, o.odomTopic, o.gps);
        if (!odom) return odom.error();
        BagDemonstrations result;
        result.bagStart_s = rosbag::View(bag).getBeginTime().toSec();
        constexpr double kInf = std::numeric_limits<double>::infinity();
        const double lo = o.from_s ? result.bagStart_s + *o.from_s : -kInf;
        const double hi = o.to_s ? result.bagStart_s + *o.to_s : kInf;

        std::vector<std::pair<double, double>> intervals;
        if (o.triggerTopic.empty()) {
          intervals.emplace_back(-kInf, kInf);
        } else {
          auto t = triggerIntervals(bag, topics, bagPath, o);
          if (!t) return t.error();
          intervals = std::move(*t);
        }
        const double first = odom->times.front(), last = odom->times.back();
        for (const auto& [a, b] : intervals) {
          BagSegment s;
          s.start_s = std::max({a, lo, first});
          s.end_s = std::min({b, hi, last});
          if (!(s.start_s <= s.end_s)) continue;  // outside the window or the odometry
          s.trajectory.hasTheta = true;
          for (std::size_t i = 0; i < odom->times.size(); ++i) {
            if (odom->times[i] < s.start_s || odom->times[i] > s.end_s) continue;
            s.trajectory.poses.push_back(odom->poses[i]);
            s.trajectory.times.push_back(odom->times[i]);
          }
          if (s.trajectory.poses.size() < std::max<std::size_t>(o.minPoses, 1)) {
            ++result.dropped;
            continue;
          }
          result.segments.push_back(std::move(s));
        }
        return result;
      });
}

Expected<io::ScanLogData> readBagScans(const std::string& bagPath, const BagScanOptions& o) {
  return withBag<io::ScanLogData>(
      bagPath, "reading scans", [&](rosbag::Bag& bag, const std::vector<BagTopic>& topics)
                                    -> Expected<io::ScanLogData> {
        auto odom = readTrajectory(bag, topics, bagPath, o.odomTopic, o.gps);
        if (!odom) return odom.error();
        if (auto ok = checkTopic(topics, bagPath, o.scanTopic, kLaserScanType); !ok) return ok.error();
        io::ScanLogData log;
        log.source = bagPath;
        rosbag::View view(bag, rosbag::TopicQuery(o.scanTopic));
        std::size_t index = 0;
        for (const rosbag::MessageInstance& m : view) {
          const auto msg = m.instantiate<ros1::LaserScan>();
          if (!msg)
            return makeError(where(bagPath, o.scanTopic, index, m.getTime().toSec()) + ": not a " + kLaserScanType +
                             " (" + m.getDataType() + ")");
          const double t = stampOf(*msg, m);
          if (!std::isfinite(msg->angle_min) || !std::isfinite(msg->angle_increment) || !std::isfinite(msg->range_max))
            return makeError(where(bagPath, o.scanTopic, index, t) +
                             ": angle_min, angle_increment and range_max must be finite (got " +
                             std::to_string(msg->angle_min) + ", " + std::to_string(msg->angle_increment) + ", " +
                             std::to_string(msg->range_max) + ")");
          const auto robot = interpolatePose(*odom, t);
          ++index;
          if (!robot) {
            ++log.skippedLines;  // before the first or after the last odometry message
            continue;
          }
          io::LaserScan scan;
          scan.time_s = t;
          scan.sensorPose = mounted(*robot, o.sensorOffset);
          scan.angleMin_rad = msg->angle_min;
          scan.angleIncrement_rad = msg->angle_increment;
          scan.rangeMax_m = msg->range_max;
          scan.ranges_m.reserve(msg->ranges.size());
          for (const float r : msg->ranges)
            scan.ranges_m.push_back(r < msg->range_min ? std::numeric_limits<float>::quiet_NaN() : r);
          log.scans.push_back(std::move(scan));
        }
        return log;
      });
}

namespace {

//! One PointCloud2 into points in its own frame; `skipped` counts the non-finite and far ones.
core::Status cloudPoints(const ros1::PointCloud2& msg, const std::string& at, std::vector<io::Point3f>& out,
                         std::size_t& skipped) {
  struct Field {
    std::uint32_t offset = 0;
    std::uint8_t type = 0;
    bool found = false;
  } fields[3];
  const char* names[3] = {"x", "y", "z"};
  for (const auto& f : msg.fields)
    for (int k = 0; k < 3; ++k)
      if (f.name == names[k]) fields[k] = {f.offset, f.datatype, true};
  for (int k = 0; k < 3; ++k) {
    if (!fields[k].found) return makeError(at + ": no field '" + names[k] + "' (expected fields x, y and z)");
    if (fields[k].type != ros1::PointField::FLOAT32 && fields[k].type != ros1::PointField::FLOAT64)
      return makeError(at + ": field '" + names[k] + "' has datatype " + std::to_string(fields[k].type) +
                       ", expected FLOAT32 (7) or FLOAT64 (8)");
    const std::uint32_t size = fields[k].type == ros1::PointField::FLOAT32 ? 4 : 8;
    if (msg.point_step < size || fields[k].offset > msg.point_step - size)
      return makeError(at + ": field '" + names[k] + "' at offset " + std::to_string(fields[k].offset) +
                       " does not fit in point_step " + std::to_string(msg.point_step));
  }
  if (msg.is_bigendian) return makeError(at + ": big-endian data (is_bigendian true) is not read; expected little-endian");
  const std::uint64_t rowBytes = static_cast<std::uint64_t>(msg.width) * msg.point_step;
  if (msg.height > 0 && msg.width > 0 && (msg.row_step < rowBytes ||
                                          static_cast<std::uint64_t>(msg.height - 1) * msg.row_step + rowBytes > msg.data.size()))
    return makeError(at + ": data holds " + std::to_string(msg.data.size()) + " bytes, expected " +
                     std::to_string(msg.height) + " rows of " + std::to_string(msg.width) + " points (row_step " +
                     std::to_string(msg.row_step) + ", point_step " + std::to_string(msg.point_step) + ")");
  auto read = [&](std::size_t base, const Field& f) {
    if (f.type == ros1::PointField::FLOAT32) {
      float v;
      std::memcpy(&v, &msg.data[base + f.offset], 4);
      return static_cast<double>(v);
    }
    double v;
    std::memcpy(&v, &msg.data[base + f.offset], 8);
    return v;
  };
  for (std::uint32_t r = 0; r < msg.height; ++r)
    for (std::uint32_t c = 0; c < msg.width; ++c) {
      const std::size_t base = static_cast<std::size_t>(r) * msg.row_step + static_cast<std::size_t>(c) * msg.point_step;
      const double x = read(base, fields[0]), y = read(base, fields[1]), z = read(base, fields[2]);
      if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z) || std::abs(x) > 1e7 || std::abs(y) > 1e7 ||
          std::abs(z) > 1e7) {
        ++skipped;
        continue;
      }
      out.push_back({static_cast<float>(x), static_cast<float>(y), static_cast<float>(z)});
    }
  return core::Ok{};
}

}  // namespace

Expected<std::vector<io::PcdCloud>> readBagClouds(const std::string& bagPath, const BagCloudOptions& o) {
  if (!std::isfinite(o.sensorHeight_m) || std::abs(o.sensorHeight_m) > 1000.0)
    return makeError("bag '" + bagPath + "': sensor height: expected metres within 1000, got " +
                     std::to_string(o.sensorHeight_m));
  return withBag<std::vector<io::PcdCloud>>(
      bagPath, "reading point clouds", [&](rosbag::Bag& bag, const std::vector<BagTopic>& topics)
                                           -> Expected<std::vector<io::PcdCloud>> {
        auto odom = readTrajectory(bag, topics, bagPath, o.odomTopic, o.gps);
        if (!odom) return odom.error();
        if (auto ok = checkTopic(topics, bagPath, o.cloudTopic, kPointCloud2Type); !ok) return ok.error();
        std::vector<io::PcdCloud> clouds;
        rosbag::View view(bag, rosbag::TopicQuery(o.cloudTopic));
        std::size_t index = 0;
        for (const rosbag::MessageInstance& m : view) {
          const auto msg = m.instantiate<ros1::PointCloud2>();
          if (!msg)
            return makeError(where(bagPath, o.cloudTopic, index, m.getTime().toSec()) + ": not a " + kPointCloud2Type +
                             " (" + m.getDataType() + ")");
          const double t = stampOf(*msg, m);
          const std::string at = where(bagPath, o.cloudTopic, index, t);
          const auto robot = interpolatePose(*odom, t);
          io::PcdCloud c;
          c.source = bagPath + ":" + o.cloudTopic + ":" + std::to_string(index);
          ++index;
          if (!robot) continue;  // outside the trajectory's span
          c.cloud.time_s = t;
          c.cloud.frame = io::PointCloud::Frame::Sensor;
          c.cloud.sensorPose = mounted(*robot, o.sensorOffset);
          c.cloud.sensorHeight_m = o.sensorHeight_m;
          c.points = static_cast<std::size_t>(msg->width) * msg->height;
          if (auto ok = cloudPoints(*msg, at, c.cloud.points, c.skippedPoints); !ok) return ok.error();
          clouds.push_back(std::move(c));
        }
        return clouds;
      });
}

}  // namespace latnav::io

// ---------------------------------------------------------------------------------------------
// Label images (sensor_msgs/Image) with their camera (sensor_msgs/CameraInfo)

namespace latnav::io {

namespace {

std::string numbers(const double* v, std::size_t n) {
  std::ostringstream s;
  s.precision(10);
  s << "[";
  for (std::size_t i = 0; i < n; ++i) s << (i ? ", " : "") << v[i];
  s << "]";
  return s.str();
}

//! A CameraInfo message as latnav intrinsics; `at` names the message.
Expected<perception::CameraIntrinsics> intrinsicsOf(const ros1::CameraInfo& info, const std::string& at) {
  const auto& K = info.K;
  const std::string k = "K = " + numbers(K.data(), K.size());
  for (const double v : K)
    if (!std::isfinite(v)) return makeError(at + ": K is not finite (" + k + ")");
  if (info.width == 0 || info.height == 0)
    return makeError(at + ": image size " + std::to_string(info.width) + " x " + std::to_string(info.height) +
                     " px (an uncalibrated camera); expected the calibrated width and height");
  if (K[1] != 0.0 || K[3] != 0.0 || K[6] != 0.0 || K[7] != 0.0 || K[8] != 1.0)
    return makeError(at + ": K is not a pinhole matrix [fx 0 cx; 0 fy cy; 0 0 1] (" + k +
                     "); latnav's camera has no skew");
  if (!(K[0] > 0) || !(K[4] > 0) || K[0] > 1e6 || K[4] > 1e6 || std::abs(K[2]) > 1e6 || std::abs(K[5]) > 1e6)
    return makeError(at + ": expected focal lengths K[0], K[4] in (0, 1e6] px and a principal point within +-1e6 px (" +
                     k + ")");
  if (info.binning_x > 1 || info.binning_y > 1)
    return makeError(at + ": binning " + std::to_string(info.binning_x) + " x " + std::to_string(info.binning_y) +
                     " is not supported; expected full-resolution images (binning 0 or 1)");
  const auto& roi = info.roi;
  const bool fullRoi = (roi.width == 0 && roi.height == 0) ||
                       (roi.x_offset == 0 && roi.y_offset == 0 && roi.width == info.width && roi.height == info.height);
  if (!fullRoi)
    return makeError(at + ": region of interest " + std::to_string(roi.width) + " x " + std::to_string(roi.height) +
                     " px at (" + std::to_string(roi.x_offset) + ", " + std::to_string(roi.y_offset) +
                     ") is not supported; expected full images");
  perception::CameraIntrinsics c;
  c.width = static_cast<int>(info.width);
  c.height = static_cast<int>(info.height);
  c.fx = K[0];
  c.cx = K[2];
  c.fy = K[4];
  c.cy = K[5];
  const std::vector<double> D(info.D.begin(), info.D.end());
  const std::string model(info.distortion_model.begin(), info.distortion_model.end());
  const std::string d = "D = " + numbers(D.data(), D.size());
  for (const double v : D)
    if (!std::isfinite(v)) return makeError(at + ": distortion is not finite (" + d + ")");
  const bool allZero = std::all_of(D.begin(), D.end(), [](double v) { return v == 0.0; });
  const bool plumbBob = model == "plumb_bob" && D.size() == 5;
  const bool rationalAsPlumbBob =
      model == "rational_polynomial" && D.size() == 8 && D[5] == 0.0 && D[6] == 0.0 && D[7] == 0.0;
  if (!allZero && (plumbBob || rationalAsPlumbBob)) {
    c.k1 = D[0];
    c.k2 = D[1];
    c.p1 = D[2];
    c.p2 = D[3];
    c.k3 = D[4];
  } else if (!allZero) {
    return makeError(at + ": distortion model '" + model + "' with " + d +
                     " is not supported: latnav's camera is a pinhole with OpenCV's plumb_bob distortion; expected "
                     "plumb_bob (5 coefficients k1 k2 p1 p2 k3), rational_polynomial with k4 = k5 = k6 = 0, or any "
                     "model with all-zero D (rectified images)");
  }
  if (auto ok = c.validate(); !ok) return makeError(at + ": " + ok.error().message);
  return c;
}

bool sameCalibration(const ros1::CameraInfo& a, const ros1::CameraInfo& b) {
  return a.width == b.width && a.height == b.height && a.K == b.K && a.distortion_model == b.distortion_model &&
         std::equal(a.D.begin(), a.D.end(), b.D.begin(), b.D.end()) && a.binning_x == b.binning_x &&
         a.binning_y == b.binning_y && a.roi.x_offset == b.roi.x_offset && a.roi.y_offset == b.roi.y_offset &&
         a.roi.width == b.roi.width && a.roi.height == b.roi.height;
}

//! How an encoding's pixels are laid out; bytes 0 for an encoding that is not read.
struct Encoding {
  int bytes = 0;           //!< per pixel
  bool colour = false;     //!< 3 or 4 channels of 8 bits
  bool blueFirst = false;  //!< bgr8 / bgra8
};

Encoding encodingOf(const std::string& e) {
  if (e == "mono8" || e == "8UC1") return {1, false, false};
  if (e == "mono16" || e == "16UC1") return {2, false, false};
  if (e == "rgb8") return {3, true, false};
  if (e == "bgr8") return {3, true, true};
  if (e == "rgba8") return {4, true, false};
  if (e == "bgra8") return {4, true, true};
  return {};
}

constexpr const char* kAcceptedEncodings =
    "mono8 / 8UC1 or mono16 / 16UC1 (one label id per pixel), or rgb8 / bgr8 / rgba8 / bgra8 with a colour table";

//! The image's label ids; `unknown` counts colour pixels in no table entry.
perception::LabelImage decodeLabels(const ros1::Image& msg, const Encoding& enc, const perception::ColourTable* colours,
                                    std::size_t& unknown) {
  const int w = static_cast<int>(msg.width), h = static_cast<int>(msg.height);
  perception::LabelImage out(w, h);
  if (enc.colour) {
    // R first, rows contiguous, as the decoder (and readColourLabelImage) wants.
    std::vector<std::uint8_t> rgb(static_cast<std::size_t>(w) * static_cast<std::size_t>(h) * enc.bytes);
    for (int v = 0; v < h; ++v) {
      const std::uint8_t* row = &msg.data[static_cast<std::size_t>(v) * msg.step];
      std::uint8_t* dst = &rgb[static_cast<std::size_t>(v) * static_cast<std::size_t>(w) * enc.bytes];
      std::memcpy(dst, row, static_cast<std::size_t>(w) * enc.bytes);
      if (enc.blueFirst)
        for (int u = 0; u < w; ++u) std::swap(dst[u * enc.bytes], dst[u * enc.bytes + 2]);
    }
    perception::LabelImageRead read =
        perception::decodeColourLabels(rgb.data(), w, h, enc.bytes, static_cast<std::size_t>(w) * enc.bytes, *colours);
    unknown += read.unknownPixels;
    return std::move(read.image);
  }
  for (int v = 0; v < h; ++v) {
    const std::uint8_t* row = &msg.data[static_cast<std::size_t>(v) * msg.step];
    if (enc.bytes == 1) {
      for (int u = 0; u < w; ++u) out(u, v) = row[u];
      continue;
    }
    for (int u = 0; u < w; ++u) {
      const std::uint8_t a = row[2 * u], b = row[2 * u + 1];
      out(u, v) = msg.is_bigendian ? static_cast<std::uint16_t>(a << 8 | b) : static_cast<std::uint16_t>(b << 8 | a);
    }
  }
  return out;
}

}  // namespace

Expected<BagLabelImages> readBagLabelImages(const std::string& bagPath, const BagLabelImageOptions& o) {
  return withBag<BagLabelImages>(
      bagPath, "reading label images",
      [&](rosbag::Bag& bag, const std::vector<BagTopic>& topics) -> Expected<BagLabelImages> {
        // Every topic first, so a wrong name is reported before anything is decoded.
        if (auto ok = checkTopic(topics, bagPath, o.imageTopic, kImageType); !ok) return ok.error();
        if (auto ok = checkTopic(topics, bagPath, o.cameraInfoTopic, kCameraInfoType); !ok) return ok.error();
        auto trajectory = readTrajectory(bag, topics, bagPath, o.odomTopic, o.gps);
        if (!trajectory) return trajectory.error();

        BagLabelImages result;
        result.trajectoryStart_s = trajectory->times.front();
        result.trajectoryEnd_s = trajectory->times.back();
        std::optional<ros1::CameraInfo> first;
        {
          rosbag::View view(bag, rosbag::TopicQuery(o.cameraInfoTopic));
          std::size_t index = 0;
          for (const rosbag::MessageInstance& m : view) {
            const auto msg = m.instantiate<ros1::CameraInfo>();
            if (!msg)
              return makeError(where(bagPath, o.cameraInfoTopic, index, m.getTime().toSec()) + ": not a " +
                               kCameraInfoType + " (" + m.getDataType() + ")");
            const std::string at = where(bagPath, o.cameraInfoTopic, index, stampOf(*msg, m));
            if (!first) {
              auto intrinsics = intrinsicsOf(*msg, at);
              if (!intrinsics) return intrinsics.error();
              result.camera.intrinsics = *intrinsics;
              first = *msg;
            } else if (!sameCalibration(*first, *msg)) {
              return makeError(
                  at + ": the calibration differs from message 0's (K = " + numbers(msg->K.data(), msg->K.size()) +
                  " vs " + numbers(first->K.data(), first->K.size()) + ", " + std::to_string(msg->width) + " x " +
                  std::to_string(msg->height) + " vs " + std::to_string(first->width) + " x " +
                  std::to_string(first->height) + " px); latnav uses one camera per topic");
            }
            ++index;
          }
          if (!first)
            return makeError(where(bagPath, o.cameraInfoTopic) + " (" + kCameraInfoType + ") has no messages");
        }
        result.camera.file = where(bagPath, o.cameraInfoTopic);
        result.camera.mounting = o.cameraMount;
        const perception::CameraIntrinsics& k = result.camera.intrinsics;

        rosbag::View view(bag, rosbag::TopicQuery(o.imageTopic));
        std::size_t index = 0;
        for (const rosbag::MessageInstance& m : view) {
          const auto msg = m.instantiate<ros1::Image>();
          if (!msg)
            return makeError(where(bagPath, o.imageTopic, index, m.getTime().toSec()) + ": not a " + kImageType + " (" +
                             m.getDataType() + ")");
          const double t = stampOf(*msg, m);
          const std::string at = where(bagPath, o.imageTopic, index, t);
          ++index;
          const std::string encoding(msg->encoding.begin(), msg->encoding.end());
          const Encoding enc = encodingOf(encoding);
          if (enc.bytes == 0)
            return makeError(at + ": encoding '" + encoding + "' is not a label image; expected " + kAcceptedEncodings);
          if (enc.colour && !o.colours)
            return makeError(at + ": encoding '" + encoding +
                             "' is a colour-coded label image and needs a colour table (features build --colours); "
                             "expected " +
                             kAcceptedEncodings);
          if (static_cast<int>(msg->width) != k.width || static_cast<int>(msg->height) != k.height)
            return makeError(at + ": image of " + std::to_string(msg->width) + " x " + std::to_string(msg->height) +
                             " px, but " + o.cameraInfoTopic + " says " + std::to_string(k.width) + " x " +
                             std::to_string(k.height) + " px");
          const std::uint64_t rowBytes = static_cast<std::uint64_t>(msg->width) * enc.bytes;
          if (msg->step < rowBytes ||
              static_cast<std::uint64_t>(msg->height - 1) * msg->step + rowBytes > msg->data.size())
            return makeError(at + ": data holds " + std::to_string(msg->data.size()) + " bytes, expected " +
                             std::to_string(msg->height) + " rows of " + std::to_string(rowBytes) + " bytes (step " +
                             std::to_string(msg->step) + ", encoding " + encoding + ")");
          const auto robot = interpolatePose(*trajectory, t);
          if (!robot) {
            ++result.outsideTrajectory;
            continue;
          }
          perception::LabelKeyframe kf;
          kf.image = decodeLabels(*msg, enc, o.colours, result.unknownPixels);
          // The keyframe list's `robot: {x, y, yaw}` composed with camera.yaml's mounting, the same way.
          kf.pose = perception::composePose({robot->x, robot->y, 0.0, 0.0, 0.0, robot->theta}, o.cameraMount);
          kf.timestamp_s = t;
          kf.where = at;
          result.keyframes.push_back(std::move(kf));
        }
        result.images = index;
        return result;
      });
}

}  // namespace latnav::io
