// ROS 1 bags (latnav::rosbag): bags written here with Debian's rosbag writer (odometry, laser scans,
// a joystick) are read back into trajectories, demonstrations cut by the trigger or a window, and
// scans with interpolated poses; errors name the bag, the topic and what the bag has. Also
// `latnav demos extract`, `latnav bag scans` and `latnav features build --bag` end to end (LATNAV_BIN).
#include <gtest/gtest.h>
#include <unistd.h>

#include <array>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>

#include "../app/CliRun.hpp"
#include "RosMessages.hpp"
#include "latnav/core/Trajectory.hpp"
#include "latnav/io/LayerStack.hpp"
#include "latnav/io/RosBag.hpp"
#include "latnav/io/RosMap.hpp"

namespace fs = std::filesystem;
using latnav::io::ros1::Joy;
using latnav::io::ros1::LaserScan;
using latnav::io::ros1::Odometry;

namespace {

constexpr int kPoses = 51;  // odometry at 100.0, 100.1, ..., 105.0 s
double poseX(int i) { return 0.1 * i; }
double poseY(int i) { return 0.05 * i; }
double poseYaw(int i) { return 0.05 * i - 1.0; }
ros::Time poseTime(int i) { return ros::Time(static_cast<std::uint32_t>(100 + i / 10), static_cast<std::uint32_t>((i % 10) * 100000000)); }

Odometry odometry(ros::Time t, double x, double y, double yaw) {
  Odometry o;
  o.header.stamp = t;
  o.header.frame_id = "odom";
  o.child_frame_id = "base_link";
  o.pose.pose.position.x = x;
  o.pose.pose.position.y = y;
  o.pose.pose.orientation.z = std::sin(yaw / 2);
  o.pose.pose.orientation.w = std::cos(yaw / 2);
  return o;
}

Joy joy(ros::Time t, bool b4, bool b5) {
  Joy j;
  j.header.stamp = t;
  j.buttons = {0, 0, 0, 0, b4 ? 1 : 0, b5 ? 1 : 0};
  return j;
}

LaserScan scan(ros::Time t) {
  LaserScan s;
  s.header.stamp = t;
  s.angle_min = -0.5f;
  s.angle_increment = 0.25f;
  s.range_min = 0.05f;
  s.range_max = 30.0f;
  s.ranges = {1.0f, 2.5f, 0.01f, std::numeric_limits<float>::infinity()};
  return s;
}

class RosBagTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = fs::temp_directory_path() / ("latnav_rosbag_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    bag_ = (dir_ / "drive.bag").string();
    rosbag::Bag bag;
    bag.open(bag_, rosbag::bagmode::Write);
    // Trigger: both buttons 4 and 5 held from 101 to 102 s, and from 103 s to the end; at 102.5 s
    // only button 4 is held (not recording).
    bag.write("/joy", ros::Time(100, 0), joy(ros::Time(100, 0), false, false));
    for (int i = 0; i < kPoses; ++i) {
      bag.write("/odom", poseTime(i), odometry(poseTime(i), poseX(i), poseY(i), poseYaw(i)));
      if (i == 10) bag.write("/joy", poseTime(i), joy(poseTime(i), true, true));
      if (i == 20) bag.write("/joy", poseTime(i), joy(poseTime(i), true, false));
      if (i == 25) bag.write("/joy", poseTime(i), joy(poseTime(i), true, false));
      if (i == 30) bag.write("/joy", poseTime(i), joy(poseTime(i), true, true));
      if (i == 2) bag.write("/scan", ros::Time(100, 250000000), scan(ros::Time(100, 250000000)));
      if (i == 16) bag.write("/scan", ros::Time(101, 550000000), scan(ros::Time(101, 550000000)));
    }
    bag.write("/scan", ros::Time(106, 0), scan(ros::Time(106, 0)));  // after the odometry: skipped
    bag.close();

    nanBag_ = (dir_ / "nan.bag").string();
    rosbag::Bag nan;
    nan.open(nanBag_, rosbag::bagmode::Write);
    for (int i = 0; i < 4; ++i)
      nan.write("/odom", poseTime(i),
                odometry(poseTime(i), i == 2 ? std::numeric_limits<double>::quiet_NaN() : poseX(i), 0.0, 0.0));
    nan.close();
  }
  static void TearDownTestSuite() { fs::remove_all(dir_); }

  static inline fs::path dir_;
  static inline std::string bag_, nanBag_;
};

TEST_F(RosBagTest, TopicsAreListedWithTypesAndCounts) {
  auto topics = latnav::io::listBagTopics(bag_);
  ASSERT_TRUE(topics) << topics.error().message;
  ASSERT_EQ(topics->size(), 3u);
  EXPECT_EQ((*topics)[0].topic, "/joy");
  EXPECT_EQ((*topics)[0].type, "sensor_msgs/Joy");
  EXPECT_EQ((*topics)[0].messageCount, 5u);
  EXPECT_EQ((*topics)[1].topic, "/odom");
  EXPECT_EQ((*topics)[1].type, "nav_msgs/Odometry");
  EXPECT_EQ((*topics)[1].messageCount, static_cast<std::size_t>(kPoses));
  EXPECT_EQ((*topics)[2].type, "sensor_msgs/LaserScan");
}

TEST_F(RosBagTest, OdometryPosesYawAndTimesAreWhatWasWritten) {
  auto t = latnav::io::readBagOdometry(bag_, "/odom");
  ASSERT_TRUE(t) << t.error().message;
  ASSERT_EQ(t->poses.size(), static_cast<std::size_t>(kPoses));
  ASSERT_EQ(t->times.size(), t->poses.size());
  EXPECT_TRUE(t->hasTheta);
  for (int i = 0; i < kPoses; ++i) {
    EXPECT_DOUBLE_EQ(t->poses[i].x, poseX(i));
    EXPECT_DOUBLE_EQ(t->poses[i].y, poseY(i));
    EXPECT_NEAR(t->poses[i].theta, poseYaw(i), 1e-12) << i;
    EXPECT_DOUBLE_EQ(t->times[i], poseTime(i).toSec());
  }
}

TEST_F(RosBagTest, TriggerCutsSegmentsFromPressToRelease) {
  auto d = latnav::io::extractBagDemonstrations(bag_, {.odomTopic = "/odom", .triggerTopic = "/joy",
                                                       .triggerButtons = {4, 5}});
  ASSERT_TRUE(d) << d.error().message;
  ASSERT_EQ(d->segments.size(), 2u);
  EXPECT_DOUBLE_EQ(d->bagStart_s, 100.0);
  EXPECT_DOUBLE_EQ(d->segments[0].start_s, 101.0);
  EXPECT_DOUBLE_EQ(d->segments[0].end_s, 102.0);
  EXPECT_EQ(d->segments[0].trajectory.poses.size(), 11u);
  EXPECT_DOUBLE_EQ(d->segments[0].trajectory.times.front(), 101.0);
  EXPECT_DOUBLE_EQ(d->segments[0].trajectory.poses.front().x, poseX(10));
  // Held to the end of the bag: the segment runs to the last pose.
  EXPECT_DOUBLE_EQ(d->segments[1].start_s, 103.0);
  EXPECT_DOUBLE_EQ(d->segments[1].end_s, 105.0);
  EXPECT_EQ(d->segments[1].trajectory.poses.size(), 21u);

  // Any button: button 4 alone keeps recording from 101 s to the end.
  auto any = latnav::io::extractBagDemonstrations(bag_, {.odomTopic = "/odom", .triggerTopic = "/joy"});
  ASSERT_TRUE(any) << any.error().message;
  ASSERT_EQ(any->segments.size(), 1u);
  EXPECT_DOUBLE_EQ(any->segments[0].start_s, 101.0);
  EXPECT_DOUBLE_EQ(any->segments[0].end_s, 105.0);
}

TEST_F(RosBagTest, TimeWindowCutsAndIntersectsTheTrigger) {
  auto w = latnav::io::extractBagDemonstrations(bag_, {.odomTopic = "/odom", .from_s = 1.5, .to_s = 3.5});
  ASSERT_TRUE(w) << w.error().message;
  ASSERT_EQ(w->segments.size(), 1u);
  EXPECT_DOUBLE_EQ(w->segments[0].start_s, 101.5);
  EXPECT_DOUBLE_EQ(w->segments[0].end_s, 103.5);
  EXPECT_EQ(w->segments[0].trajectory.poses.size(), 21u);

  auto both = latnav::io::extractBagDemonstrations(
      bag_, {.odomTopic = "/odom", .triggerTopic = "/joy", .triggerButtons = {4, 5}, .from_s = 1.5, .to_s = 4.0});
  ASSERT_TRUE(both) << both.error().message;
  ASSERT_EQ(both->segments.size(), 2u);
  EXPECT_DOUBLE_EQ(both->segments[0].start_s, 101.5);
  EXPECT_DOUBLE_EQ(both->segments[0].end_s, 102.0);
  EXPECT_DOUBLE_EQ(both->segments[1].start_s, 103.0);
  EXPECT_DOUBLE_EQ(both->segments[1].end_s, 104.0);

  auto empty = latnav::io::extractBagDemonstrations(bag_, {.odomTopic = "/odom", .from_s = 3.0, .to_s = 2.0});
  ASSERT_FALSE(empty);
  EXPECT_NE(empty.error().message.find("time window is empty"), std::string::npos) << empty.error().message;
}

TEST_F(RosBagTest, ScansCarryInterpolatedPosesAndRanges) {
  auto log = latnav::io::readBagScans(bag_, {.scanTopic = "/scan", .odomTopic = "/odom"});
  ASSERT_TRUE(log) << log.error().message;
  EXPECT_EQ(log->source, bag_);
  ASSERT_EQ(log->scans.size(), 2u);
  EXPECT_EQ(log->skippedLines, 1u);  // the scan after the last odometry message
  const auto& s = log->scans[0];
  EXPECT_DOUBLE_EQ(s.time_s, 100.25);
  EXPECT_NEAR(s.sensorPose.x, 0.25, 1e-9);
  EXPECT_NEAR(s.sensorPose.y, 0.125, 1e-9);
  EXPECT_NEAR(s.sensorPose.theta, 0.05 * 2.5 - 1.0, 1e-9);
  EXPECT_DOUBLE_EQ(s.angleMin_rad, -0.5);
  EXPECT_DOUBLE_EQ(s.angleIncrement_rad, 0.25);
  EXPECT_DOUBLE_EQ(s.rangeMax_m, 30.0);
  ASSERT_EQ(s.ranges_m.size(), 4u);
  EXPECT_EQ(s.ranges_m[0], 1.0f);
  EXPECT_EQ(s.ranges_m[1], 2.5f);
  EXPECT_TRUE(std::isnan(s.ranges_m[2]));  // below range_min
  EXPECT_TRUE(std::isinf(s.ranges_m[3]));
  EXPECT_NEAR(log->scans[1].sensorPose.x, 1.55, 1e-9);
  EXPECT_NEAR(log->scans[1].sensorPose.theta, 0.05 * 15.5 - 1.0, 1e-9);

  // A laser 0.5 m ahead of the robot.
  auto mounted = latnav::io::readBagScans(bag_, {.scanTopic = "/scan", .odomTopic = "/odom",
                                                 .sensorOffset = {0.5, 0.0, 0.1}});
  ASSERT_TRUE(mounted) << mounted.error().message;
  const double yaw = 0.05 * 2.5 - 1.0;
  EXPECT_NEAR(mounted->scans[0].sensorPose.x, 0.25 + 0.5 * std::cos(yaw), 1e-9);
  EXPECT_NEAR(mounted->scans[0].sensorPose.y, 0.125 + 0.5 * std::sin(yaw), 1e-9);
  EXPECT_NEAR(mounted->scans[0].sensorPose.theta, yaw + 0.1, 1e-9);
}

TEST_F(RosBagTest, MissingTopicNamesBagTopicAndListsTheTopics) {
  auto t = latnav::io::readBagOdometry(bag_, "/nope");
  ASSERT_FALSE(t);
  const std::string& m = t.error().message;
  EXPECT_NE(m.find(bag_), std::string::npos) << m;
  EXPECT_NE(m.find("no topic '/nope'"), std::string::npos) << m;
  EXPECT_NE(m.find("/odom (nav_msgs/Odometry, 51 messages)"), std::string::npos) << m;
  EXPECT_NE(m.find("/joy (sensor_msgs/Joy"), std::string::npos) << m;
  EXPECT_NE(m.find("/scan (sensor_msgs/LaserScan"), std::string::npos) << m;

  auto scans = latnav::io::readBagScans(bag_, {.scanTopic = "/laser", .odomTopic = "/odom"});
  ASSERT_FALSE(scans);
  EXPECT_NE(scans.error().message.find("no topic '/laser' (expected sensor_msgs/LaserScan)"), std::string::npos)
      << scans.error().message;
}

TEST_F(RosBagTest, WrongTypeNamesBagTopicAndTypes) {
  auto t = latnav::io::readBagOdometry(bag_, "/joy");
  ASSERT_FALSE(t);
  const std::string& m = t.error().message;
  EXPECT_NE(m.find("bag '" + bag_ + "': topic '/joy' has type sensor_msgs/Joy, expected nav_msgs/Odometry"),
            std::string::npos)
      << m;
  EXPECT_NE(m.find("/odom (nav_msgs/Odometry"), std::string::npos) << m;

  auto trigger = latnav::io::extractBagDemonstrations(bag_, {.odomTopic = "/odom", .triggerTopic = "/scan"});
  ASSERT_FALSE(trigger);
  EXPECT_NE(trigger.error().message.find("topic '/scan' has type sensor_msgs/LaserScan, expected sensor_msgs/Joy"),
            std::string::npos)
      << trigger.error().message;
}

TEST_F(RosBagTest, BadMessagesAndFilesAreNamed) {
  auto nan = latnav::io::readBagOdometry(nanBag_, "/odom");
  ASSERT_FALSE(nan);
  EXPECT_NE(nan.error().message.find("bag '" + nanBag_ + "': topic '/odom' message 2 (t = 100.2 s): pose is not finite"),
            std::string::npos)
      << nan.error().message;

  auto button = latnav::io::extractBagDemonstrations(bag_, {.odomTopic = "/odom", .triggerTopic = "/joy",
                                                            .triggerButtons = {9}});
  ASSERT_FALSE(button);
  EXPECT_NE(button.error().message.find("topic '/joy' message 0 (t = 100 s): trigger button 9 does not exist"),
            std::string::npos)
      << button.error().message;

  const std::string notBag = (dir_ / "not.bag").string();
  std::ofstream(notBag) << "t,x,y\n0,1,2\n";
  auto bad = latnav::io::listBagTopics(notBag);
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.error().message.find("bag '" + notBag + "': cannot open as a ROS 1 bag"), std::string::npos)
      << bad.error().message;
}

TEST_F(RosBagTest, InterpolationStaysOnTheShorterArc) {
  latnav::core::Trajectory t;
  t.poses = {{0, 0, 3.0}, {1, 0, -3.0}};
  t.times = {0.0, 1.0};
  const auto mid = latnav::io::interpolatePose(t, 0.5);
  ASSERT_TRUE(mid);
  EXPECT_NEAR(std::fabs(mid->theta), M_PI, 1e-9);  // through pi, not through 0
  EXPECT_FALSE(latnav::io::interpolatePose(t, 1.5));
  EXPECT_FALSE(latnav::io::interpolatePose(t, -0.1));
}

TEST_F(RosBagTest, CliDemosExtractWritesOneCsvPerSegment) {
  const fs::path out = dir_ / "demos";
  const auto r = latnav::testing::runLatnav("demos extract --bag " + bag_ +
                                            " --topic /odom --trigger-topic /joy --trigger-buttons 4,5 --out " +
                                            out.string());
  ASSERT_EQ(r.code, 0) << r.out;
  auto first = latnav::core::readTrajectoryCsv((out / "demo_000.csv").string());
  ASSERT_TRUE(first) << first.error().message;
  ASSERT_EQ(first->poses.size(), 11u);
  EXPECT_TRUE(first->hasTheta);
  EXPECT_DOUBLE_EQ(first->times.front(), 101.0);
  EXPECT_DOUBLE_EQ(first->poses[3].x, poseX(13));
  EXPECT_NEAR(first->poses[3].theta, poseYaw(13), 1e-12);
  auto second = latnav::core::readTrajectoryCsv((out / "demo_001.csv").string());
  ASSERT_TRUE(second) << second.error().message;
  EXPECT_EQ(second->poses.size(), 21u);
  EXPECT_FALSE(fs::exists(out / "demo_002.csv"));

  const auto window = latnav::testing::runLatnav("demos extract --bag " + bag_ + " --from 1.5 --to 3.5 --prefix win --out " +
                                                 out.string());
  ASSERT_EQ(window.code, 0) << window.out;
  auto w = latnav::core::readTrajectoryCsv((out / "win_000.csv").string());
  ASSERT_TRUE(w) << w.error().message;
  EXPECT_EQ(w->poses.size(), 21u);

  const auto missing = latnav::testing::runLatnav("demos extract --bag " + bag_ + " --topic /odometry --out " +
                                                  out.string());
  EXPECT_EQ(missing.code, 2) << missing.out;
  EXPECT_NE(missing.out.find("no topic '/odometry'"), std::string::npos) << missing.out;
  EXPECT_NE(missing.out.find("/odom (nav_msgs/Odometry"), std::string::npos) << missing.out;
}

TEST_F(RosBagTest, CliBagScansWritesTheScanCsvMapBuildReads) {
  const std::string csv = (dir_ / "scans.csv").string();
  const auto r = latnav::testing::runLatnav("bag scans --bag " + bag_ + " --scan-topic /scan --odom-topic /odom --out " + csv);
  ASSERT_EQ(r.code, 0) << r.out;
  auto log = latnav::io::readScanCsv(csv);
  ASSERT_TRUE(log) << log.error().message;
  ASSERT_EQ(log->scans.size(), 2u);
  EXPECT_NEAR(log->scans[0].sensorPose.x, 0.25, 1e-9);
  EXPECT_EQ(log->scans[0].ranges_m[1], 2.5f);

  const std::string map = (dir_ / "map.yaml").string();
  const auto m = latnav::testing::runLatnav("map build --scans " + csv + " --resolution 0.1 --out " + map);
  EXPECT_EQ(m.code, 0) << m.out;
  EXPECT_TRUE(fs::exists(map));

  // map build --bag reads the bag directly (issue 20): the same map, cell for cell.
  const std::string direct = (dir_ / "direct.yaml").string();
  const auto b = latnav::testing::runLatnav("map build --bag " + bag_ + " --scan-topic /scan --odom-topic /odom "
                                            "--resolution 0.1 --out " + direct);
  ASSERT_EQ(b.code, 0) << b.out;
  auto viaCsv = latnav::io::readRosMap(map);
  auto viaBag = latnav::io::readRosMap(direct);
  ASSERT_TRUE(viaCsv) << viaCsv.error().message;
  ASSERT_TRUE(viaBag) << viaBag.error().message;
  EXPECT_EQ(viaCsv->occupancy.geometry().width, viaBag->occupancy.geometry().width);
  EXPECT_EQ(viaCsv->occupancy.geometry().height, viaBag->occupancy.geometry().height);
  std::size_t o1 = 0, f1 = 0, u1 = 0, o2 = 0, f2 = 0, u2 = 0;
  viaCsv->countTrinary(o1, f1, u1);
  viaBag->countTrinary(o2, f2, u2);
  EXPECT_GT(o1 + f1, 0u);
  EXPECT_EQ(o1, o2);
  EXPECT_EQ(f1, f2);
  EXPECT_EQ(u1, u2);
  const auto both = latnav::testing::runLatnav("map build --bag " + bag_ + " --scans " + csv + " --out " + direct);
  EXPECT_EQ(both.code, 2) << both.out;
  EXPECT_NE(both.out.find("expected one laser source, got both"), std::string::npos) << both.out;
  const auto wrongTopic = latnav::testing::runLatnav("features build --set " + std::string(LATNAV_SOURCE_DIR) +
                                                     "/features/standard.yaml --bag " + bag_ +
                                                     " --scan-topic /nope --missing-empty --out " + (dir_ / "site").string());
  EXPECT_EQ(wrongTopic.code, 2) << wrongTopic.out;
  EXPECT_NE(wrongTopic.out.find("/nope"), std::string::npos) << wrongTopic.out;
}

}  // namespace

// Issue 20: GPS (sensor_msgs/NavSatFix) as the trajectory topic, and point clouds
// (sensor_msgs/PointCloud2) into the log-odds map, in bags written here.
namespace {

using latnav::io::ros1::NavSatFix;
using latnav::io::ros1::PointCloud2;
using latnav::io::ros1::PointField;

// Due east at about 1.1 m per fix near 40 N (1e-5 degrees of longitude is about 0.85 m there).
NavSatFix fix(ros::Time t, double lat, double lon, bool hasFix = true) {
  NavSatFix f;
  f.header.stamp = t;
  f.status.status = hasFix ? NavSatFix::_status_type::STATUS_FIX : NavSatFix::_status_type::STATUS_NO_FIX;
  f.latitude = lat;
  f.longitude = lon;
  return f;
}

PointCloud2 cloud(ros::Time t, const std::vector<std::array<float, 3>>& points, bool withZ = true) {
  PointCloud2 c;
  c.header.stamp = t;
  c.height = 1;
  c.width = static_cast<std::uint32_t>(points.size());
  const char* names[] = {"x", "y", "z"};
  for (int k = 0; k < (withZ ? 3 : 2); ++k) {
    PointField f;
    f.name = names[k];
    f.offset = static_cast<std::uint32_t>(4 * k);
    f.datatype = PointField::FLOAT32;
    f.count = 1;
    c.fields.push_back(f);
  }
  c.point_step = 16;  // x y z and 4 bytes of padding (intensity in a real sensor)
  c.row_step = c.point_step * c.width;
  c.data.resize(c.row_step);
  for (std::size_t i = 0; i < points.size(); ++i) std::memcpy(&c.data[i * 16], points[i].data(), 12);
  return c;
}

std::string writeGpsCloudBag(const fs::path& dir) {
  const std::string path = (dir / "gps_cloud.bag").string();
  rosbag::Bag bag;
  bag.open(path, rosbag::bagmode::Write);
  for (int i = 0; i < 11; ++i) {
    const ros::Time t(200 + i, 0);
    bag.write("/fix", t, fix(t, 40.0, -80.0 + 1.3e-5 * i, i != 5));
    bag.write("/odom", t, odometry(t, 1.0 * i, 0.0, 0.0));
  }
  bag.write("/fix_nan", ros::Time(200, 0), fix(ros::Time(200, 0), std::numeric_limits<double>::quiet_NaN(), -80.0));
  const float nan = std::numeric_limits<float>::quiet_NaN();
  // A wall 3 m ahead of the sensor, seen from x = 2.5 m (interpolated between odometry poses).
  bag.write("/points", ros::Time(202, 500000000),
            cloud(ros::Time(202, 500000000), {{3.0f, -0.2f, 0.5f}, {3.0f, 0.0f, 0.5f}, {3.0f, 0.2f, 0.5f}, {nan, 0.0f, 0.5f}}));
  bag.write("/points_flat", ros::Time(203, 0), cloud(ros::Time(203, 0), {{1.0f, 0.0f, 0.0f}}, false));
  bag.close();
  return path;
}

}  // namespace

TEST_F(RosBagTest, NavSatFixIsATrajectoryInMetresWithHeadingsFromTravel) {
  const std::string path = writeGpsCloudBag(dir_);
  latnav::core::UtmFrame frame;
  auto gps = latnav::io::readBagTrajectory(path, "/fix", latnav::io::kGpsFromFirstFix, &frame);
  ASSERT_TRUE(gps) << gps.error().message;
  ASSERT_EQ(gps->poses.size(), 10u);  // the NO_FIX message is left out
  EXPECT_EQ(frame.zone, 17);
  EXPECT_DOUBLE_EQ(gps->poses[0].x, 0.0);
  EXPECT_DOUBLE_EQ(gps->poses[0].y, 0.0);
  for (std::size_t i = 1; i < gps->poses.size(); ++i) {
    const double step = gps->poses[i].x - gps->poses[i - 1].x;
    EXPECT_NEAR(step, (i == 5 ? 2.0 : 1.0) * 1.107, 0.02) << i;  // 1.3e-5 deg at 40 N; fix 5 missing
    // Due east is not quite +x: UTM's grid north turns from true north by the meridian convergence,
    // about (lon - central meridian) sin(lat) = 1 deg x sin(40 deg) = 0.0112 rad here (zone 17, -81 deg).
    EXPECT_NEAR(gps->poses[i].y, gps->poses[i].x * 0.0112, 0.01) << i;
    EXPECT_NEAR(gps->poses[i].theta, 0.0112, 0.003) << i;
  }
  EXPECT_EQ(gps->times[5], 206.0);
  // Demonstrations cut from the GPS topic as from odometry.
  latnav::io::DemoExtractOptions o;
  o.odomTopic = "/fix";
  o.from_s = 2.0;
  auto demos = latnav::io::extractBagDemonstrations(path, o);
  ASSERT_TRUE(demos) << demos.error().message;
  ASSERT_EQ(demos->segments.size(), 1u);
  EXPECT_EQ(demos->segments[0].trajectory.poses.size(), 8u);
  // A NaN latitude names the bag, topic and message.
  auto bad = latnav::io::readBagTrajectory(path, "/fix_nan");
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.error().message.find("topic '/fix_nan' message 0 (t = 200 s)"), std::string::npos) << bad.error().message;
  // Another type on the trajectory topic: both accepted types named.
  auto wrong = latnav::io::readBagTrajectory(path, "/points");
  ASSERT_FALSE(wrong);
  EXPECT_NE(wrong.error().message.find("expected nav_msgs/Odometry or sensor_msgs/NavSatFix"), std::string::npos)
      << wrong.error().message;
}

TEST_F(RosBagTest, PointCloud2MessagesAreCloudsAtTheInterpolatedSensorPose) {
  const std::string path = writeGpsCloudBag(dir_);
  latnav::io::BagCloudOptions o;
  o.cloudTopic = "/points";
  o.sensorOffset = {0.5, 0.0, 0.0};
  o.sensorHeight_m = 0.8;
  auto clouds = latnav::io::readBagClouds(path, o);
  ASSERT_TRUE(clouds) << clouds.error().message;
  ASSERT_EQ(clouds->size(), 1u);
  const auto& c = (*clouds)[0];
  EXPECT_EQ(c.points, 4u);
  EXPECT_EQ(c.skippedPoints, 1u);  // the NaN point
  ASSERT_EQ(c.cloud.points.size(), 3u);
  EXPECT_EQ(c.cloud.points[1].x, 3.0f);
  EXPECT_EQ(c.cloud.frame, latnav::io::PointCloud::Frame::Sensor);
  EXPECT_NEAR(c.cloud.sensorPose.x, 2.5 + 0.5, 1e-9);  // odometry at 2.5 s, then the mount offset
  EXPECT_DOUBLE_EQ(c.cloud.sensorHeight_m, 0.8);
  EXPECT_EQ(c.source, path + ":/points:0");
  o.cloudTopic = "/points_flat";
  auto flat = latnav::io::readBagClouds(path, o);
  ASSERT_FALSE(flat);
  EXPECT_NE(flat.error().message.find("topic '/points_flat' message 0 (t = 203 s): no field 'z' (expected fields x, y and z)"),
            std::string::npos)
      << flat.error().message;

  // latnav map build --bag with the cloud topic alone: the wall's cells are occupied.
  const std::string map = (dir_ / "cloud_map.yaml").string();
  const auto r = latnav::testing::runLatnav("map build --bag " + path + " --scan-topic '' --cloud-topic /points "
                                            "--sensor-offset 0.5,0,0 --sensor-height 0.8 --resolution 0.1 --out " + map);
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("1 point clouds (3 points, 1 NaN points skipped)"), std::string::npos) << r.out;
  auto m = latnav::io::readRosMap(map);
  ASSERT_TRUE(m) << m.error().message;
  std::size_t occupied = 0, free = 0, unknown = 0;
  m->countTrinary(occupied, free, unknown);
  EXPECT_GE(occupied, 3u);
  EXPECT_GT(free, 0u);
}

// Issue 20: label images (sensor_msgs/Image) with their sensor_msgs/CameraInfo, at the trajectory
// pose interpolated to each stamp, into keyframes for the ground projection; and `latnav features
// build --bag --image-topic` against the same image and pose given as files.
namespace {

using latnav::io::ros1::CameraInfo;
using latnav::io::ros1::Image;

constexpr int kImageW = 40, kImageH = 30;
// Road (id 1) in the left half of the image, grass (id 2) in the right half, one void (0) column.
std::uint16_t labelAt(int u) { return u == 0 ? 0 : u < kImageW / 2 ? 1 : 2; }

CameraInfo cameraInfo(ros::Time t, const std::string& model = "plumb_bob", std::vector<double> d = {0, 0, 0, 0, 0}) {
  CameraInfo c;
  c.header.stamp = t;
  c.header.frame_id = "camera_optical";
  c.width = kImageW;
  c.height = kImageH;
  c.distortion_model = model.c_str();
  c.D.assign(d.begin(), d.end());
  c.K = {20.0, 0.0, 19.5, 0.0, 20.0, 14.5, 0.0, 0.0, 1.0};
  c.R = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  c.P = {20.0, 0.0, 19.5, 0.0, 0.0, 20.0, 14.5, 0.0, 0.0, 0.0, 1.0, 0.0};
  return c;
}

//! The pattern in `encoding`: mono8 / 8UC1 / mono16 (little-endian, pixel (1, 1) = 65535
//! unlabelled) / bgr8 (through the colour table below) / anything else as 4-byte pixels.
Image labelImage(ros::Time t, const std::string& encoding, int width = kImageW) {
  Image im;
  im.header.stamp = t;
  im.width = static_cast<std::uint32_t>(width);
  im.height = kImageH;
  im.encoding = encoding.c_str();
  const int bytes = encoding == "mono16"                        ? 2
                    : encoding == "bgr8"                        ? 3
                    : encoding == "mono8" || encoding == "8UC1" ? 1
                                                                : 4;
  im.step = static_cast<std::uint32_t>(width * bytes + 3);  // padded rows
  im.data.assign(static_cast<std::size_t>(im.step) * kImageH, 0);
  const std::uint8_t bgr[3][3] = {{0, 0, 0}, {64, 64, 64}, {0, 102, 0}};
  for (int v = 0; v < kImageH; ++v)
    for (int u = 0; u < width; ++u) {
      std::uint8_t* p = &im.data[static_cast<std::size_t>(v) * im.step + static_cast<std::size_t>(u * bytes)];
      const std::uint16_t id = labelAt(u);
      if (bytes == 1) *p = static_cast<std::uint8_t>(id);
      if (bytes == 2) {
        const std::uint16_t value = u == 1 && v == 1 ? 0xFFFF : id;
        p[0] = static_cast<std::uint8_t>(value & 0xFF);
        p[1] = static_cast<std::uint8_t>(value >> 8);
      }
      if (bytes == 3) std::memcpy(p, bgr[id], 3);
    }
  return im;
}

// Robot poses at 300, 301, ..., 304 s: x = 5.03, y = 2 + i, facing +y. The image at 301.5 s sees
// from (5.03, 3.5) with a camera 0.5 m ahead, 2 m up, looking straight down: its 4 m x 3 m view is
// centred on (5.03, 4.0), the robot's left (-x, road) in the image's left half.
const latnav::perception::CameraPose kMount{0.5, 0.0, 2.0, 0.0, M_PI / 2, 0.0};
const ros::Time kImageTime(301, 500000000);

std::string writeLabelBag(const fs::path& dir) {
  const std::string path = (dir / "labels.bag").string();
  rosbag::Bag bag;
  bag.open(path, rosbag::bagmode::Write);
  for (int i = 0; i < 5; ++i) {
    const ros::Time t(300 + i, 0);
    bag.write("/odom", t, odometry(t, 5.03, 2.0 + i, M_PI / 2));
  }
  bag.write("/camera_info", kImageTime, cameraInfo(kImageTime));
  bag.write("/camera_info", ros::Time(303, 0), cameraInfo(ros::Time(303, 0)));
  bag.write("/labels", ros::Time(299, 0), labelImage(ros::Time(299, 0), "mono8"));  // before the odometry
  bag.write("/labels", kImageTime, labelImage(kImageTime, "mono8"));
  bag.write("/labels16", kImageTime, labelImage(kImageTime, "mono16"));
  bag.write("/labels_bgr", kImageTime, labelImage(kImageTime, "bgr8"));
  bag.write("/labels_float", kImageTime, labelImage(kImageTime, "32FC1"));
  bag.write("/labels_wide", kImageTime, labelImage(kImageTime, "mono8", kImageW + 2));
  bag.write("/info_fisheye", kImageTime, cameraInfo(kImageTime, "equidistant", {0.1, 0.01, 0.0, 0.0}));
  bag.write("/info_fisheye_zero", kImageTime, cameraInfo(kImageTime, "equidistant", {0.0, 0.0, 0.0, 0.0}));
  bag.write("/info_plumb", kImageTime, cameraInfo(kImageTime, "plumb_bob", {-0.05, 0.01, 0.001, 0.002, 0.0}));
  CameraInfo nanK = cameraInfo(kImageTime);
  nanK.K[0] = std::numeric_limits<double>::quiet_NaN();
  bag.write("/info_nan", kImageTime, nanK);
  CameraInfo changed = cameraInfo(ros::Time(302, 0));
  changed.K[2] = 20.0;
  bag.write("/info_changing", kImageTime, cameraInfo(kImageTime));
  bag.write("/info_changing", ros::Time(302, 0), changed);
  bag.close();
  return path;
}

latnav::io::BagLabelImageOptions labelOptions(const std::string& imageTopic,
                                              const std::string& infoTopic = "/camera_info") {
  latnav::io::BagLabelImageOptions o;
  o.imageTopic = imageTopic;
  o.cameraInfoTopic = infoTopic;
  o.odomTopic = "/odom";
  o.cameraMount = kMount;
  return o;
}

const latnav::core::GridGeometry kLabelGrid{40, 40, 0.25, {0.0, 0.0}};

latnav::perception::TerrainClassTable roadGrass() {
  return latnav::perception::TerrainClassTable::create({"road", "grass"}, {{1, 0}, {2, 1}}).value();
}

}  // namespace

TEST_F(RosBagTest, LabelImagesProjectOntoTheCellsTheyShow) {
  const std::string path = writeLabelBag(dir_);
  auto read = latnav::io::readBagLabelImages(path, labelOptions("/labels"));
  ASSERT_TRUE(read) << read.error().message;
  EXPECT_EQ(read->images, 2u);
  EXPECT_EQ(read->outsideTrajectory, 1u);  // the image at 299 s
  EXPECT_DOUBLE_EQ(read->trajectoryStart_s, 300.0);
  EXPECT_DOUBLE_EQ(read->trajectoryEnd_s, 304.0);
  const auto& k = read->camera.intrinsics;
  EXPECT_EQ(k.width, kImageW);
  EXPECT_EQ(k.height, kImageH);
  EXPECT_EQ(k.fx, 20.0);
  EXPECT_EQ(k.fy, 20.0);
  EXPECT_EQ(k.cx, 19.5);
  EXPECT_EQ(k.cy, 14.5);
  EXPECT_FALSE(k.hasDistortion());
  ASSERT_TRUE(read->camera.mounting);
  EXPECT_FALSE(read->camera.maxRange_m);
  ASSERT_EQ(read->keyframes.size(), 1u);
  const auto& kf = read->keyframes[0];
  EXPECT_EQ(kf.timestamp_s, 301.5);
  EXPECT_NE(kf.where.find("topic '/labels' message 1 (t = 301.5 s)"), std::string::npos) << kf.where;
  ASSERT_EQ(kf.image.width, kImageW);
  EXPECT_EQ(kf.image(0, 5), 0);
  EXPECT_EQ(kf.image(7, 5), 1);
  EXPECT_EQ(kf.image(30, 29), 2);
  // Robot (5.03, 3.5) facing +y (interpolated), camera 0.5 m ahead and 2 m up, looking down.
  EXPECT_NEAR(kf.pose.x, 5.03, 1e-9);
  EXPECT_NEAR(kf.pose.y, 4.0, 1e-9);
  EXPECT_NEAR(kf.pose.z, 2.0, 1e-12);
  EXPECT_NEAR(kf.pose.pitch, M_PI / 2, 1e-6);
  const auto expected = latnav::perception::composePose({5.03, 3.5, 0.0, 0.0, 0.0, M_PI / 2}, kMount);
  EXPECT_NEAR(kf.pose.yaw, expected.yaw, 1e-9);
  EXPECT_NEAR(kf.pose.roll, expected.roll, 1e-9);
  // The ROS optical frame: z (the view) straight down, x (the image's right) the robot's right (+x).
  const latnav::perception::PosedCamera camera(k, kf.pose);
  const double* r = camera.rotation();  // R_world_optical, row-major: columns are the optical axes
  EXPECT_NEAR(r[2], 0.0, 1e-9);
  EXPECT_NEAR(r[5], 0.0, 1e-9);
  EXPECT_NEAR(r[8], -1.0, 1e-9);
  EXPECT_NEAR(r[0], 1.0, 1e-9);
  EXPECT_NEAR(r[3], 0.0, 1e-9);

  auto terrain = latnav::perception::terrainFromLabelImages(kLabelGrid, read->camera, read->keyframes, roadGrass());
  ASSERT_TRUE(terrain) << terrain.error().message;
  const auto& road = terrain->maps.at("road");
  const auto& grass = terrain->maps.at("grass");
  // The view: x in [3.03, 7.03] (left image edge at x = 3.03: the robot's left is -x), y in [2.5, 5.5].
  std::size_t roadCells = 0, grassCells = 0;
  for (int cy = 0; cy < kLabelGrid.height; ++cy)
    for (int cx = 0; cx < kLabelGrid.width; ++cx) {
      const double x = (cx + 0.5) * 0.25, y = (cy + 0.5) * 0.25;
      roadCells += road(cx, cy);
      grassCells += grass(cx, cy);
      const bool insideY = y > 2.5 + 0.25 && y < 5.5 - 0.25;
      if (insideY && x > 3.03 + 0.4 && x < 5.03 - 0.25) {
        EXPECT_EQ(road(cx, cy), 1) << x << " " << y;
      }
      if (insideY && x > 5.03 + 0.25 && x < 7.03 - 0.25) {
        EXPECT_EQ(grass(cx, cy), 1) << x << " " << y;
      }
      if (x < 3.03 - 0.25 || x > 7.03 + 0.25 || y < 2.5 - 0.25 || y > 5.5 + 0.25) {
        EXPECT_EQ(road(cx, cy), 0) << x << " " << y;
        EXPECT_EQ(grass(cx, cy), 0) << x << " " << y;
      }
      if (x > 5.03 + 0.25) {
        EXPECT_EQ(road(cx, cy), 0) << x << " " << y;
      }
      if (x < 5.03 - 0.25) {
        EXPECT_EQ(grass(cx, cy), 0) << x << " " << y;
      }
    }
  EXPECT_GT(roadCells, 60u);  // 2 m x 3 m at 0.25 m: about 96 cells, less the void column's edge
  EXPECT_GT(grassCells, 80u);

  // mono16 (pixel (1, 1) unlabelled) and bgr8 through a colour table give the same ids.
  auto wide = latnav::io::readBagLabelImages(path, labelOptions("/labels16"));
  ASSERT_TRUE(wide) << wide.error().message;
  ASSERT_EQ(wide->keyframes.size(), 1u);
  auto ids = kf.image.ids;
  ids[1 * kImageW + 1] = latnav::perception::LabelImage::kUnlabelled;
  EXPECT_EQ(wide->keyframes[0].image.ids, ids);
  const auto colours =
      latnav::perception::parseColourTable("0 void 0 0 0\n1 asphalt 64 64 64\n2 grass 0 102 0\n", "colours").value();
  auto o = labelOptions("/labels_bgr");
  o.colours = &colours;
  auto colour = latnav::io::readBagLabelImages(path, o);
  ASSERT_TRUE(colour) << colour.error().message;
  ASSERT_EQ(colour->keyframes.size(), 1u);
  EXPECT_EQ(colour->keyframes[0].image.ids, kf.image.ids);
  EXPECT_EQ(colour->unknownPixels, 0u);
}

TEST_F(RosBagTest, LabelImageEncodingsAndCameraModelsTheProjectionCannotUseAreRefused) {
  const std::string path = writeLabelBag(dir_);
  const auto message = [&](const latnav::io::BagLabelImageOptions& o) {
    auto r = latnav::io::readBagLabelImages(path, o);
    return r ? std::string("(read)") : r.error().message;
  };
  std::string m = message(labelOptions("/labels_bgr"));
  EXPECT_NE(m.find("topic '/labels_bgr' message 0 (t = 301.5 s): encoding 'bgr8' is a colour-coded label image and "
                   "needs a colour table"),
            std::string::npos)
      << m;
  m = message(labelOptions("/labels_float"));
  EXPECT_NE(m.find("encoding '32FC1' is not a label image; expected mono8 / 8UC1 or mono16 / 16UC1"), std::string::npos)
      << m;
  m = message(labelOptions("/labels_wide"));
  EXPECT_NE(
      m.find("topic '/labels_wide' message 0 (t = 301.5 s): image of 42 x 30 px, but /camera_info says 40 x 30 px"),
      std::string::npos)
      << m;
  m = message(labelOptions("/labels", "/info_fisheye"));
  EXPECT_NE(m.find("topic '/info_fisheye' message 0 (t = 301.5 s): distortion model 'equidistant' with D = [0.1, 0.01, "
                   "0, 0] is not supported"),
            std::string::npos)
      << m;
  EXPECT_NE(m.find("expected plumb_bob (5 coefficients k1 k2 p1 p2 k3)"), std::string::npos) << m;
  m = message(labelOptions("/labels", "/info_nan"));
  EXPECT_NE(m.find("topic '/info_nan' message 0 (t = 301.5 s): K is not finite (K = [nan, 0, 19.5"), std::string::npos)
      << m;
  m = message(labelOptions("/labels", "/info_changing"));
  EXPECT_NE(m.find("topic '/info_changing' message 1 (t = 302 s): the calibration differs from message 0's"),
            std::string::npos)
      << m;
  // Missing topics list what the bag has.
  m = message(labelOptions("/camera/labels"));
  EXPECT_NE(m.find("no topic '/camera/labels' (expected sensor_msgs/Image); the bag has:"), std::string::npos) << m;
  EXPECT_NE(m.find("/labels (sensor_msgs/Image, 2 messages)"), std::string::npos) << m;
  EXPECT_NE(m.find("/camera_info (sensor_msgs/CameraInfo, 2 messages)"), std::string::npos) << m;
  m = message(labelOptions("/labels", "/info"));
  EXPECT_NE(m.find("no topic '/info' (expected sensor_msgs/CameraInfo)"), std::string::npos) << m;
  m = message(labelOptions("/labels", "/odom"));
  EXPECT_NE(m.find("topic '/odom' has type nav_msgs/Odometry, expected sensor_msgs/CameraInfo"), std::string::npos)
      << m;

  // Zero coefficients of any model are a pinhole; plumb_bob's are latnav's own distortion.
  auto zero = latnav::io::readBagLabelImages(path, labelOptions("/labels", "/info_fisheye_zero"));
  ASSERT_TRUE(zero) << zero.error().message;
  EXPECT_FALSE(zero->camera.intrinsics.hasDistortion());
  auto plumb = latnav::io::readBagLabelImages(path, labelOptions("/labels", "/info_plumb"));
  ASSERT_TRUE(plumb) << plumb.error().message;
  EXPECT_EQ(plumb->camera.intrinsics.k1, -0.05);
  EXPECT_EQ(plumb->camera.intrinsics.k2, 0.01);
  EXPECT_EQ(plumb->camera.intrinsics.p1, 0.001);
  EXPECT_EQ(plumb->camera.intrinsics.p2, 0.002);
  EXPECT_EQ(plumb->camera.intrinsics.k3, 0.0);
}

TEST_F(RosBagTest, CliFeaturesBuildFromBagImagesMatchesTheSameImageAndPoseAsFiles) {
  const std::string path = writeLabelBag(dir_);
  // The same image as a class-id PGM, the same robot pose (the trajectory interpolated to the
  // stamp, written exactly) and mount as camera.yaml + keyframes.yaml.
  const fs::path site = dir_ / "label_site";
  fs::create_directories(site);
  {
    std::ofstream pgm(site / "kf.pgm", std::ios::binary);
    pgm << "P5\n" << kImageW << " " << kImageH << "\n255\n";
    for (int v = 0; v < kImageH; ++v)
      for (int u = 0; u < kImageW; ++u) pgm.put(static_cast<char>(labelAt(u)));
  }
  auto trajectory = latnav::io::readBagTrajectory(path, "/odom");
  ASSERT_TRUE(trajectory) << trajectory.error().message;
  const auto robot = latnav::io::interpolatePose(*trajectory, kImageTime.toSec());
  ASSERT_TRUE(robot);
  char pose[200];
  std::snprintf(pose, sizeof pose, "{x: %.17g, y: %.17g, yaw: %.17g}", robot->x, robot->y, robot->theta);
  std::ofstream(site / "camera.yaml")
      << "width: 40\nheight: 30\nfx: 20.0\nfy: 20.0\ncx: 19.5\ncy: 14.5\n"
         "mounting: {x: 0.5, y: 0.0, z: 2.0, roll: 0.0, pitch: 1.5707963267948966, yaw: 0.0}\n";
  std::ofstream(site / "keyframes.yaml") << "keyframes:\n  - image: kf.pgm\n    robot: " << pose << "\n";
  std::ofstream(site / "classes.yaml") << "classes:\n  - {name: road, labels: [1]}\n  - {name: grass, labels: [2]}\n"
                                          "ignore: [0]\n";
  const std::string common = "features build --set " + std::string(LATNAV_SOURCE_DIR) +
                             "/features/standard.yaml --grid 40,40,0.25,0,0 --missing-empty --classes " +
                             (site / "classes.yaml").string() + " ";
  const std::string files = (dir_ / "stack_files").string(), fromBag = (dir_ / "stack_bag").string();
  auto r = latnav::testing::runLatnav(common + "--camera " + (site / "camera.yaml").string() + " --keyframes " +
                                      (site / "keyframes.yaml").string() + " --out " + files);
  ASSERT_EQ(r.code, 0) << r.out;
  r = latnav::testing::runLatnav("--json " + common + "--bag " + path +
                                 " --image-topic /labels --camera-info-topic "
                                 "/camera_info --camera-mount 0.5,0,2,0,1.5707963267948966,0 --out " +
                                 fromBag);
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("\"images_outside_trajectory\": 1"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("1 of 2 images skipped: their stamps lie outside the trajectory's time span"), std::string::npos)
      << r.out;
  const auto a = latnav::io::readLayerStack(files), b = latnav::io::readLayerStack(fromBag);
  ASSERT_TRUE(a) << a.error().message;
  ASSERT_TRUE(b) << b.error().message;
  for (const char* layer : {"road", "grass", "road_blur3"}) {
    ASSERT_TRUE(a->find(layer) && b->find(layer)) << layer;
    EXPECT_EQ(a->find(layer)->values(), b->find(layer)->values()) << layer;
  }
  double road = 0;
  for (const float v : b->find("road")->values()) road += v;
  EXPECT_GT(road, 60);  // not two empty maps

  // Clear errors: a colour topic without --colours, no --classes, --camera with --image-topic, a
  // missing topic, and every image outside the trajectory.
  r = latnav::testing::runLatnav(common + "--bag " + path + " --image-topic /labels_bgr --out " + fromBag);
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("encoding 'bgr8' is a colour-coded label image"), std::string::npos) << r.out;
  r = latnav::testing::runLatnav("features build --set " + std::string(LATNAV_SOURCE_DIR) +
                                 "/features/standard.yaml "
                                 "--grid 40,40,0.25,0,0 --bag " +
                                 path + " --image-topic /labels --out " + fromBag);
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("--image-topic needs --classes"), std::string::npos) << r.out;
  r = latnav::testing::runLatnav(common + "--bag " + path + " --image-topic /labels --camera " +
                                 (site / "camera.yaml").string() + " --out " + fromBag);
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("--camera and --keyframes are for label images as files"), std::string::npos) << r.out;
  r = latnav::testing::runLatnav(common + "--bag " + path + " --image-topic /labels --camera-mount 0.5,0,2,0,90,0 --out " +
                                 fromBag);
  EXPECT_EQ(r.code, 2) << r.out;  // the pitch in degrees
  EXPECT_NE(r.out.find("--camera-mount: pitch: expected an angle in radians within +-2 pi (6.283), got 90 in "
                       "'0.5,0,2,0,90,0': it looks like degrees (90 deg = 1.5708 rad)"),
            std::string::npos)
      << r.out;
  r = latnav::testing::runLatnav(common + "--bag " + path + " --image-topic /labels --camera-info-topic /info --out " +
                                 fromBag);
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("no topic '/info' (expected sensor_msgs/CameraInfo); the bag has:"), std::string::npos) << r.out;
  r = latnav::testing::runLatnav(common + "--bag " + path + " --image-topic /labels --scan-topic /scan --out " +
                                 fromBag);
  EXPECT_EQ(r.code, 2) << r.out;  // --scan-topic given: the bag's scans are read too, and it has none
  EXPECT_NE(r.out.find("no topic '/scan'"), std::string::npos) << r.out;
  const std::string early = (dir_ / "early.bag").string();
  {
    rosbag::Bag bag;
    bag.open(early, rosbag::bagmode::Write);
    bag.write("/odom", ros::Time(300, 0), odometry(ros::Time(300, 0), 0, 0, 0));
    bag.write("/odom", ros::Time(301, 0), odometry(ros::Time(301, 0), 1, 0, 0));
    bag.write("/camera_info", ros::Time(299, 0), cameraInfo(ros::Time(299, 0)));
    bag.write("/labels", ros::Time(299, 0), labelImage(ros::Time(299, 0), "mono8"));
    bag.close();
  }
  r = latnav::testing::runLatnav(common + "--bag " + early + " --image-topic /labels --out " + fromBag);
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("none of the 1 images on /labels in " + early +
                       " lies within the trajectory's time span (/odom, "
                       "300 to 301 s)"),
            std::string::npos)
      << r.out;
}
