#include "latnav/navstack/Navigator.hpp"

#include "latnav/learn/Behaviour.hpp"
#include "latnav/learn/SiteFeatures.hpp"

#include <gtest/gtest.h>

#include <thread>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

namespace latnav::navstack {
namespace {

const std::string kProfiles = std::string(LATNAV_SOURCE_DIR) + "/profiles/";
constexpr float kInf = std::numeric_limits<float>::infinity();

//! The baseline profile on an open 30 m x 20 m map at 0.2 m (no static layer: every other layer
//! starts empty), planned without a time budget so the test never depends on the clock.
Navigator makeNavigator(NavigatorParams params = {}) {
  Profile profile = loadProfile(kProfiles + "baseline.yaml").value();
  profile.planner.timeLimit_s = 0.0;
  StackOptions options;
  options.geometry = core::GridGeometry{150, 100, 0.2, {0.0, 0.0}};
  return Navigator::create(profile, options, params).value();
}

//! A fan of beams from `pose`; each ends on the wall segment x = wallX, y in [y0, y1] when it
//! meets it there, otherwise it is a no-return (inf).
io::LaserScan wallScan(const core::Pose2& pose, double wallX, double y0, double y1) {
  io::LaserScan scan;
  scan.sensorPose = pose;
  scan.angleMin_rad = -core::kPi / 3;
  scan.angleIncrement_rad = core::kPi / 720;  // 0.25 degrees
  scan.rangeMax_m = 20.0;
  for (int i = 0; i <= 480; ++i) {
    const double a = pose.theta + scan.angleMin_rad + i * scan.angleIncrement_rad;
    const double c = std::cos(a);
    float r = kInf;
    if (c > 1e-9) {
      const double t = (wallX - pose.x) / c;
      const double y = pose.y + t * std::sin(a);
      if (t > 0 && y >= y0 && y <= y1) r = static_cast<float>(t);
    }
    scan.ranges_m.push_back(r);
  }
  return scan;
}

//! A perfect unicycle following the navigator's commands; `hook(step, pose)` runs before each tick.
struct DriveLog {
  std::vector<core::Pose2> poses;
  std::vector<NavStatus> statuses;
  bool done = false;
  core::Pose2 last{};
};
template <class Hook>
DriveLog drive(Navigator& nav, core::Pose2 pose, Hook hook, double dt = 0.05, int maxSteps = 4000) {
  DriveLog log;
  double v = 0.0;
  for (int k = 0; k < maxSteps; ++k) {
    hook(k, pose);
    const Navigator::Command c = nav.tick(pose, v, dt);
    log.statuses.push_back(c.status);
    if (c.done) {
      log.done = true;
      break;
    }
    const double mid = pose.theta + 0.5 * c.omega_radps * dt;
    pose.x += c.v_mps * std::cos(mid) * dt;
    pose.y += c.v_mps * std::sin(mid) * dt;
    pose.theta = core::normalizeAngle(pose.theta + c.omega_radps * dt);
    v = c.v_mps;
    log.poses.push_back(pose);
  }
  log.last = pose;
  return log;
}

bool crossesWall(const std::vector<core::Pose2>& path, double wallX, double y0, double y1, double margin) {
  for (const auto& p : path)
    if (std::fabs(p.x - wallX) < margin && p.y > y0 - margin && p.y < y1 + margin) return true;
  return false;
}

TEST(Navigator, PlansAndDrivesToTheGoalInTheOpen) {
  Navigator nav = makeNavigator();
  const core::Pose2 start{3.1, 10.1, 0.0}, goal{25.1, 10.1, 0.0};
  ASSERT_EQ(nav.setGoal(start, goal), NavStatus::Following) << nav.lastResult().message;
  ASSERT_TRUE(nav.hasPath());
  EXPECT_EQ(nav.lastResult().status, lattice::PlannerStatus::Solved);
  EXPECT_NEAR(nav.path().front().x, 3.1, 0.2);
  EXPECT_NEAR(nav.path().back().x, 25.1, 0.2);
  EXPECT_NEAR(nav.tracker().pathLength(), 22.0, 1.0);  // straight across open ground
  // Scans of open space (no returns) along the way only make cells cheaper: no replan.
  const DriveLog log = drive(nav, start, [&](int k, const core::Pose2& p) {
    if (k % 20 == 0) {
      ASSERT_TRUE(nav.addScan(wallScan(p, 1e9, 0, 0)).hasValue());
    }
  });
  ASSERT_TRUE(log.done);
  EXPECT_EQ(log.statuses.back(), NavStatus::GoalReached);
  EXPECT_NEAR(log.last.x, goal.x, 0.35);
  EXPECT_NEAR(log.last.y, goal.y, 0.35);
  EXPECT_EQ(nav.replanCount(), 0u);
  EXPECT_EQ(nav.planCount(), 1u);
  EXPECT_FALSE(nav.goal().has_value());
  // After the goal: stop commands.
  const auto c = nav.tick(log.last, 0.0, 0.05);
  EXPECT_TRUE(c.done);
  EXPECT_EQ(c.v_mps, 0.0);
  // The scans cleared the cells along the way: free space costs less than unknown (20).
  const auto master = nav.master();
  const auto cell = master->geometry().worldToCell({10.0, 10.0}).value();
  EXPECT_LT((*master)(cell.x, cell.y), 20.0f);
}

TEST(Navigator, AWallAcrossThePathTriggersAReplanAroundIt) {
  Navigator nav = makeNavigator();
  const core::Pose2 start{3.1, 10.1, 0.0}, goal{25.1, 10.1, 0.0};
  const double wallX = 15.1, y0 = 6.0, y1 = 14.0;  // through cell centres
  ASSERT_EQ(nav.setGoal(start, goal), NavStatus::Following);
  ASSERT_TRUE(crossesWall(nav.path(), wallX, y0, y1, 0.1));  // the first plan runs straight through
  bool injected = false;
  std::size_t replannedAt = 0;
  const DriveLog log = drive(nav, start, [&](int k, const core::Pose2& p) {
    if (!injected && p.x > 7.0) {
      for (int i = 0; i < 5; ++i) ASSERT_TRUE(nav.addScan(wallScan(p, wallX, y0, y1)).hasValue());
      injected = true;
      EXPECT_TRUE(nav.mapDirty());
      replannedAt = static_cast<std::size_t>(k);
    }
  });
  ASSERT_TRUE(injected);
  // The tick right after the scans replanned.
  ASSERT_GT(log.statuses.size(), replannedAt);
  EXPECT_EQ(log.statuses[replannedAt], NavStatus::Replanned);
  EXPECT_EQ(nav.replanCount(), 1u);
  EXPECT_EQ(nav.failedReplanCount(), 0u);
  ASSERT_TRUE(nav.lastTrigger().has_value());
  EXPECT_NEAR(nav.lastTrigger()->x, wallX, 0.3);
  // The wall is lethal in the master, and the new path and the drive keep off it.
  const auto master = nav.master();
  const auto wc = master->geometry().worldToCell({wallX, 10.0}).value();
  EXPECT_EQ((*master)(wc.x, wc.y), kInf);
  EXPECT_FALSE(crossesWall(nav.plan().densePoses, wallX, y0, y1, 0.3));
  ASSERT_TRUE(log.done);
  EXPECT_EQ(log.statuses.back(), NavStatus::GoalReached);
  EXPECT_FALSE(crossesWall(log.poses, wallX, y0, y1, 0.3));
  EXPECT_NEAR(log.last.x, goal.x, 0.35);
  EXPECT_NEAR(log.last.y, goal.y, 0.35);
}

TEST(Navigator, GoalOrStartInCollisionIsAClearStatus) {
  Navigator nav = makeNavigator();
  const core::Pose2 robot{7.1, 10.1, 0.0};
  for (int i = 0; i < 5; ++i) ASSERT_TRUE(nav.addScan(wallScan(robot, 15.1, 6.0, 14.0)).hasValue());
  EXPECT_EQ(nav.setGoal(robot, {15.1, 10.1, 0.0}), NavStatus::GoalInCollision);
  EXPECT_EQ(nav.lastResult().status, lattice::PlannerStatus::GoalInCollision);
  EXPECT_FALSE(nav.hasPath());
  EXPECT_FALSE(nav.goal().has_value());
  const auto c = nav.tick(robot, 0.0, 0.05);
  EXPECT_TRUE(c.done);
  EXPECT_EQ(c.status, NavStatus::Idle);
  EXPECT_EQ(nav.setGoal({15.1, 10.1, 0.0}, {20.1, 10.1, 0.0}), NavStatus::StartInCollision);
  EXPECT_EQ(nav.setGoal(robot, {100.0, 10.0, 0.0}), NavStatus::InvalidInput);  // off the map
  EXPECT_EQ(toString(NavStatus::GoalInCollision), std::string("goal in collision"));
  // From the last pose given: none yet on a fresh navigator, then the one set.
  Navigator fresh = makeNavigator();
  EXPECT_EQ(fresh.setGoal(core::Pose2{20.1, 10.1, 0.0}), NavStatus::InvalidInput);
  EXPECT_NE(fresh.lastResult().message.find("no robot pose yet"), std::string::npos);
  fresh.setPose(robot);
  EXPECT_EQ(fresh.setGoal(core::Pose2{12.1, 10.1, 0.0}), NavStatus::Following);
  EXPECT_NEAR(fresh.path().front().x, robot.x, 0.2);
}

//! The IOC profile on an open 20 m x 20 m map at 0.2 m with the standard feature set: weight 3 on
//! every avoidance feature, -1 on every road feature, 0 elsewhere; features start all empty.
Navigator makeIocNavigator() {
  Profile profile = loadProfile(kProfiles + "ioc.yaml").value();
  profile.planner.timeLimit_s = 0.0;
  const core::GridGeometry g{100, 100, 0.2, {0.0, 0.0}};
  auto behaviour = std::make_shared<learn::Behaviour>();
  behaviour->featureSet = perception::FeatureSet::load(std::string(LATNAV_SOURCE_DIR) + "/features/standard.yaml").value();
  for (const std::string& n : behaviour->featureNames())
    behaviour->weights.push_back(n.rfind("avoidance", 0) == 0 ? 3.0 : n.rfind("road", 0) == 0 ? -1.0 : 0.0);
  perception::BinaryMaps empty;
  empty["obstacle"] = core::Grid<std::uint8_t>(g, 0);
  auto site = learn::siteFeaturesFromMaps(behaviour->featureSet, empty, {.lethalMap = "", .missingMapsEmpty = true});
  StackOptions options;
  options.geometry = g;
  options.behaviour = behaviour;
  options.features = site.value().stack;
  Navigator nav = Navigator::create(profile, options).value();
  perception::CameraIntrinsics cam{.width = 64, .height = 48, .fx = 50, .fy = 50, .cx = 31.5, .cy = 23.5};
  auto classes = perception::TerrainClassTable::identity({"road", "grass"}).value();
  auto proj = perception::GroundProjection::create(g, cam, classes).value();
  EXPECT_TRUE(nav.enablePerception(std::move(proj), behaviour->featureSet).hasValue());
  return nav;
}

float costAt(const Navigator& nav, double x, double y) {
  const auto m = nav.master();
  const auto c = m->geometry().worldToCell({x, y}).value();
  return (*m)(c.x, c.y);
}

TEST(Navigator, IntelAndLabelImagesRebuildTheRewardFeatures) {
  Navigator nav = makeIocNavigator();
  ASSERT_TRUE(nav.refresh().hasValue());
  const float open = costAt(nav, 10.1, 10.1);
  EXPECT_FLOAT_EQ(costAt(nav, 3.1, 3.1), open);  // nothing known yet: the same cost everywhere
  // A zone of danger on the straight line: its cells cost more, and the plan goes around it.
  perception::Intel intel;
  intel.circles.push_back({{10.0, 10.0}, 1.5, "avoidance", "zod"});
  ASSERT_TRUE(nav.setIntel(intel).hasValue());
  EXPECT_TRUE(nav.mapDirty());
  ASSERT_EQ(nav.setGoal({3.1, 10.1, 0.0}, {17.1, 10.1, 0.0}), NavStatus::Following) << nav.lastResult().message;
  EXPECT_GT(costAt(nav, 10.1, 10.1), 5.0f * open);
  EXPECT_FLOAT_EQ(costAt(nav, 3.1, 3.1), open);
  for (const auto& p : nav.path()) EXPECT_GT(std::hypot(p.x - 10.0, p.y - 10.0), 1.5) << p.x << ", " << p.y;
  // A camera looking along +x labels the ground ahead road (id 0): cheaper there, not behind.
  perception::LabelImage road(64, 48, 0);
  ASSERT_TRUE(nav.addLabelImage(road, {2.0, 3.0, 1.5, 0.0, 30.0 * core::kPi / 180.0, 0.0}).hasValue());
  ASSERT_TRUE(nav.refresh().hasValue());
  EXPECT_LT(costAt(nav, 6.1, 3.1), open);
  EXPECT_FLOAT_EQ(costAt(nav, 1.1, 3.1), open);
  // A label image of another size is an error naming the projection's complaint.
  EXPECT_FALSE(nav.addLabelImage(perception::LabelImage(8, 8, 0), {2.0, 3.0, 1.5, 0.0, 0.5, 0.0}).hasValue());
}

TEST(Navigator, WeightsDeployedFromAnotherThreadReachThePlannerThroughTheSwap) {
  Navigator nav = makeIocNavigator();
  perception::Intel intel;
  intel.circles.push_back({{10.0, 10.0}, 1.5, "avoidance", "zod"});
  ASSERT_TRUE(nav.setIntel(intel).hasValue());
  ASSERT_TRUE(nav.refresh().hasValue());
  const auto features = nav.features()->stack();
  const float zoneBefore = costAt(nav, 10.1, 10.1);
  auto deploy = nav.weightDeployer();
  ASSERT_TRUE(deploy.hasValue()) << deploy.error().message;
  // The avoidance weights drop to 0 on another thread (as OnlineTrainer's callback does).
  std::vector<double> w(nav.rewardWeights()->size(), 0.0);
  std::thread trainer([&] { EXPECT_TRUE((*deploy)(w).hasValue()); });
  trainer.join();
  EXPECT_TRUE(nav.mapDirty());
  EXPECT_EQ(*nav.rewardWeights(), w);
  ASSERT_TRUE(nav.refresh().hasValue());
  EXPECT_EQ(nav.deployedWeightCount(), 1u);
  // The zone is no dearer than open ground now, and the features were not rebuilt: same stack.
  EXPECT_LT(costAt(nav, 10.1, 10.1), zoneBefore);
  EXPECT_FLOAT_EQ(costAt(nav, 10.1, 10.1), costAt(nav, 3.1, 3.1));
  EXPECT_EQ(nav.features()->stack(), features);
  // A wrong count is refused by the swap and changes nothing.
  EXPECT_FALSE((*deploy)({1.0, 2.0}).hasValue());
  EXPECT_EQ(nav.deployedWeightCount(), 1u);
}

TEST(Navigator, ErrorsNameWhatIsMissing) {
  Navigator nav = makeNavigator();
  auto w = nav.setWeights({1.0, 2.0});
  ASSERT_FALSE(w.hasValue());
  EXPECT_NE(w.error().message.find("no ioc_reward layer"), std::string::npos) << w.error().message;
  auto l = nav.addLabelImage(perception::LabelImage(4, 4), perception::CameraPose{});
  ASSERT_FALSE(l.hasValue());
  EXPECT_NE(l.error().message.find("no perception enabled"), std::string::npos) << l.error().message;
  auto r = nav.setRewardFeatures(nullptr);
  ASSERT_FALSE(r.hasValue());

  NavigatorParams bad;
  bad.costRiseThreshold = 0.0;
  Profile profile = loadProfile(kProfiles + "baseline.yaml").value();
  auto n = Navigator::create(profile, {.mapFile = "", .geometry = core::GridGeometry{10, 10, 0.2, {}}}, bad);
  ASSERT_FALSE(n.hasValue());
  EXPECT_NE(n.error().message.find("costRiseThreshold"), std::string::npos) << n.error().message;
}

}  // namespace
}  // namespace latnav::navstack
