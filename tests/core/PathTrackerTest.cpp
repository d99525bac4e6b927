#include "latnav/core/PathTracker.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

namespace latnav::navstack {
namespace {

using core::Pose2;

std::vector<Pose2> line(double x0, double y0, double x1, double y1, double step = 0.25) {
  std::vector<Pose2> out;
  const double len = std::hypot(x1 - x0, y1 - y0);
  const int n = static_cast<int>(std::ceil(len / step));
  const double th = std::atan2(y1 - y0, x1 - x0);
  for (int i = 0; i <= n; ++i) {
    const double t = static_cast<double>(i) / n;
    out.push_back({x0 + t * (x1 - x0), y0 + t * (y1 - y0), th});
  }
  return out;
}

struct TrackRun {
  std::vector<Pose2> poses;
  std::vector<PathTracker::Command> commands;
  std::vector<double> crossTrack, progress;
  bool done = false;
};

//! A perfect unicycle following the tracker's commands.
TrackRun simulate(PathTracker& tracker, Pose2 pose, double dt = 0.05, double tMax = 200.0) {
  TrackRun r;
  double v = 0.0;
  for (double t = 0.0; t < tMax; t += dt) {
    const auto c = tracker.update(pose, v, dt);
    r.commands.push_back(c);
    r.crossTrack.push_back(tracker.crossTrackError());
    r.progress.push_back(tracker.progress());
    if (c.done) {
      r.done = true;
      break;
    }
    const double mid = pose.theta + 0.5 * c.omega_radps * dt;
    pose.x += c.v_mps * std::cos(mid) * dt;
    pose.y += c.v_mps * std::sin(mid) * dt;
    pose.theta = core::normalizeAngle(pose.theta + c.omega_radps * dt);
    v = c.v_mps;
    r.poses.push_back(pose);
  }
  return r;
}

TEST(PathTrackerTest, ConvergesToAStraightLineFromALateralOffset) {
  PathTracker tracker;
  ASSERT_TRUE(tracker.setPath(line(0, 0, 30, 0)).hasValue());
  TrackRun r = simulate(tracker, {0.0, 1.5, 0.0});
  ASSERT_TRUE(r.done);
  double worstLate = 0.0;
  for (const auto& p : r.poses)
    if (p.x > 10.0) worstLate = std::max(worstLate, std::fabs(p.y));
  EXPECT_LT(worstLate, 0.05);
}

TEST(PathTrackerTest, TracksACircleArcWithBoundedCrossTrackError) {
  const double R = 5.0;
  std::vector<Pose2> arc;
  for (int i = 0; i <= 200; ++i) {
    const double a = -core::kPi / 2 + core::kPi * 1.5 * i / 200.0;  // three quarters of a circle
    arc.push_back({R * std::cos(a), R * std::sin(a), a + core::kPi / 2});
  }
  PathTracker tracker;
  ASSERT_TRUE(tracker.setPath(arc).hasValue());
  TrackRun r = simulate(tracker, arc.front());
  ASSERT_TRUE(r.done);
  double worst = 0.0;
  for (const auto& p : r.poses) worst = std::max(worst, std::fabs(std::hypot(p.x, p.y) - R));
  EXPECT_LT(worst, 0.15);  // pure pursuit cuts inside by about L^2 / (2 R)
}

TEST(PathTrackerTest, StopsWithinGoalTolerance) {
  for (double startY : {0.0, 0.8, -1.2}) {
    PathTracker tracker;
    ASSERT_TRUE(tracker.setPath(line(0, 0, 12, 4)).hasValue());
    TrackRun r = simulate(tracker, {0.0, startY, 0.3});
    ASSERT_TRUE(r.done) << startY;
    const Pose2 end = r.poses.back();
    EXPECT_LE(std::hypot(end.x - 12.0, end.y - 4.0), tracker.params().goalTolerance_m) << startY;
    EXPECT_TRUE(tracker.update(end, 0.0, 0.05).done);  // stays done
  }
}

TEST(PathTrackerTest, CommandsNeverExceedTheLimits) {
  PathTrackerParams p;
  p.maxSpeed_mps = 1.5;
  p.maxAccel_mps2 = 0.4;
  p.maxDecel_mps2 = 0.8;
  p.maxYawRate_radps = 0.7;
  p.maxLateralAccel_mps2 = 0.3;
  // A zig-zag with sharp corners and a long straight, started facing away from it.
  std::vector<Pose2> path = line(0, 0, 20, 0);
  for (const auto& q : line(20, 0, 24, 6)) path.push_back(q);
  for (const auto& q : line(24, 6, 4, 8)) path.push_back(q);
  PathTracker tracker(p);
  ASSERT_TRUE(tracker.setPath(path).hasValue());
  TrackRun r = simulate(tracker, {0.0, 0.0, 2.5});
  ASSERT_TRUE(r.done);
  double vPrev = 0.0, vMax = 0.0;
  for (std::size_t i = 0; i < r.commands.size(); ++i) {
    const auto& c = r.commands[i];
    if (c.done) break;
    EXPECT_LE(c.v_mps, p.maxSpeed_mps + 1e-12);
    EXPECT_GE(c.v_mps, 0.0);
    EXPECT_LE(std::fabs(c.omega_radps), p.maxYawRate_radps + 1e-12);
    EXPECT_LE(std::fabs(c.v_mps * c.omega_radps), p.maxLateralAccel_mps2 + 1e-9);
    EXPECT_LE((c.v_mps - vPrev) / 0.05, p.maxAccel_mps2 + 1e-9) << i;
    EXPECT_GE((c.v_mps - vPrev) / 0.05, -p.maxDecel_mps2 - 1e-9) << i;
    vPrev = c.v_mps;
    vMax = std::max(vMax, c.v_mps);
  }
  EXPECT_GT(vMax, 1.4);  // it does reach top speed on the straight
}

TEST(PathTrackerTest, ProgressIsMonotoneOnAPathThatComesBack) {
  // Out along y = 0 and back along y = 1.2: the closest point on the way out is often on the
  // return leg's window-free part; progress must never jump ahead to it or back.
  std::vector<Pose2> path = line(0, 0, 15, 0);
  for (const auto& q : line(15, 0, 15, 1.2)) path.push_back(q);
  for (const auto& q : line(15, 1.2, 0, 1.2)) path.push_back(q);
  PathTracker tracker;
  ASSERT_TRUE(tracker.setPath(path).hasValue());
  TrackRun r = simulate(tracker, path.front());
  ASSERT_TRUE(r.done);
  for (std::size_t i = 1; i < r.progress.size(); ++i) ASSERT_GE(r.progress[i], r.progress[i - 1]);
  EXPECT_NEAR(r.poses.back().y, 1.2, 0.3);
  EXPECT_LT(r.poses.back().x, 0.4);
  double maxX = 0.0;
  for (const auto& q : r.poses) maxX = std::max(maxX, q.x);
  EXPECT_GT(maxX, 14.0);  // it went all the way out first
}

TEST(PathTrackerTest, BadInputIsAnErrorNotACrash) {
  PathTracker tracker;
  auto empty = tracker.setPath({});
  ASSERT_FALSE(empty.hasValue());
  EXPECT_NE(empty.error().message.find("empty"), std::string::npos);
  auto nan = tracker.setPath({{0, 0, 0}, {std::numeric_limits<double>::quiet_NaN(), 1, 0}});
  ASSERT_FALSE(nan.hasValue());
  EXPECT_NE(nan.error().message.find("pose 1"), std::string::npos) << nan.error().message;
  EXPECT_TRUE(tracker.update({0, 0, 0}, 0.0, 0.05).done);  // no path: stop

  PathTrackerParams p;
  p.maxSpeed_mps = -1.0;
  PathTracker bad(p);
  auto s = bad.setPath(line(0, 0, 1, 0));
  ASSERT_FALSE(s.hasValue());
  EXPECT_NE(s.error().message.find("maxSpeed_mps"), std::string::npos) << s.error().message;
  EXPECT_NE(s.error().message.find("-1"), std::string::npos);

  ASSERT_TRUE(tracker.setPath(line(0, 0, 5, 0)).hasValue());
  auto c = tracker.update({0, 0, 0}, 0.0, std::numeric_limits<double>::quiet_NaN());
  EXPECT_EQ(c.v_mps, 0.0);
  EXPECT_FALSE(c.done);
}

}  // namespace
}  // namespace latnav::navstack
