// ROS 1 bag reading (RosBag.hpp): odometry into trajectories, cut by a joystick trigger or a
// time window, and laser scans with interpolated poses. rosbag / ROS exceptions are caught here
// and re-said with the bag file, the topic and the message index.
#include "latnav/io/RosBag.hpp"

#include <algorithm>
#include <cmath>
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

Expected<BagDemonstrations> extractBagDemonstrations(const std::string& bagPath, const DemoExtractOptions& o) {
  if (o.from_s && o.to_s && !(*o.from_s < *o.to_s))
    return makeError("bag '" + bagPath + "': time window is empty (from " + formatTime(*o.from_s) + " s to " +
                     formatTime(*o.to_s) + " s)");
  return withBag<BagDemonstrations>(
      bagPath, "extracting demonstrations", [&](rosbag::Bag& bag, const std::vector<BagTopic>& topics)
                                                -> Expected<BagDemonstrations> {
        auto odom = readOdometry(bag, topics, bagPath, o.odomTopic);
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

Expected<costlayers::ScanLogData> readBagScans(const std::string& bagPath, const BagScanOptions& o) {
  return withBag<costlayers::ScanLogData>(
      bagPath, "reading scans", [&](rosbag::Bag& bag, const std::vector<BagTopic>& topics)
                                    -> Expected<costlayers::ScanLogData> {
        auto odom = readOdometry(bag, topics, bagPath, o.odomTopic);
        if (!odom) return odom.error();
        if (auto ok = checkTopic(topics, bagPath, o.scanTopic, kLaserScanType); !ok) return ok.error();
        costlayers::ScanLogData log;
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
          costlayers::LaserScan scan;
          scan.time_s = t;
          const double c = std::cos(robot->theta), s = std::sin(robot->theta);
          scan.sensorPose = {robot->x + c * o.sensorOffset.x - s * o.sensorOffset.y,
                             robot->y + s * o.sensorOffset.x + c * o.sensorOffset.y,
                             core::normalizeAngle(robot->theta + o.sensorOffset.theta)};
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

}  // namespace latnav::io
