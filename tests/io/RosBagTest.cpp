// ROS 1 bags (latnav::io): bags written here with Debian's rosbag writer (odometry, laser scans,
// a joystick) are read back into trajectories, demonstrations cut by the trigger or a window, and
// scans with interpolated poses; errors name the bag, the topic and what the bag has. Also
// `latnav demos extract` and `latnav bag scans` end to end (LATNAV_BIN).
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>

#include "../navstack/CliRun.hpp"
#include "RosMessages.hpp"
#include "latnav/core/Trajectory.hpp"
#include "latnav/costlayers/RosMap.hpp"
#include "latnav/io/RosBag.hpp"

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
  auto log = latnav::costlayers::readScanCsv(csv);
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
  auto viaCsv = latnav::costlayers::readRosMap(map);
  auto viaBag = latnav::costlayers::readRosMap(direct);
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
