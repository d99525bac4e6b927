#include "latnav/sim/Drive.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

namespace latnav::sim {
namespace {

World field(double w_m = 40.0, double h_m = 20.0) {
  World w;
  w.terrain = core::Grid<std::uint8_t>(
      core::GridGeometry{static_cast<int>(w_m / 0.1), static_cast<int>(h_m / 0.1), 0.1, {0.0, 0.0}},
      static_cast<std::uint8_t>(Terrain::Grass));
  return w;
}

std::vector<core::Pose2> straight(double x0, double x1, double y) {
  std::vector<core::Pose2> p;
  for (double x = x0; x <= x1 + 1e-9; x += 0.25) p.push_back({x, y, 0.0});
  return p;
}

TEST(DriveTest, SameSeedSameTrajectoryBitForBitDifferentSeedsDiffer) {
  const World w = field();
  const auto path = straight(2.0, 35.0, 10.0);
  DriveParams p;
  p.steeringNoise_radps = 0.1;
  const DriveResult a = drive(w, path, p, 11).value();
  const DriveResult b = drive(w, path, p, 11).value();
  const DriveResult c = drive(w, path, p, 12).value();
  ASSERT_TRUE(a.reachedGoal) << a.status;
  ASSERT_EQ(a.trajectory.poses.size(), b.trajectory.poses.size());
  for (std::size_t i = 0; i < a.trajectory.poses.size(); ++i) {
    EXPECT_EQ(a.trajectory.poses[i].x, b.trajectory.poses[i].x);
    EXPECT_EQ(a.trajectory.poses[i].y, b.trajectory.poses[i].y);
    EXPECT_EQ(a.trajectory.poses[i].theta, b.trajectory.poses[i].theta);
    EXPECT_EQ(a.trajectory.times[i], b.trajectory.times[i]);
  }
  bool differ = a.trajectory.poses.size() != c.trajectory.poses.size();
  for (std::size_t i = 0; !differ && i < a.trajectory.poses.size(); ++i)
    differ = a.trajectory.poses[i].y != c.trajectory.poses[i].y;
  EXPECT_TRUE(differ);
}

TEST(DriveTest, LogsAtTheFixedRateAndReachesTheGoal) {
  const World w = field();
  const auto path = straight(2.0, 20.0, 10.0);
  DriveParams p;
  p.logRate_hz = 4.0;
  const DriveResult r = drive(w, path, p, 1).value();
  ASSERT_TRUE(r.reachedGoal) << r.status;
  const auto& t = r.trajectory.times;
  ASSERT_GT(t.size(), 10u);
  for (std::size_t i = 1; i + 1 < t.size(); ++i) EXPECT_NEAR(t[i] - t[i - 1], 0.25, 1e-9);
  EXPECT_LE(t.back() - t[t.size() - 2], 0.25 + 1e-9);
  const auto& end = r.trajectory.poses.back();
  EXPECT_LE(std::hypot(end.x - 20.0, end.y - 10.0), p.tracker.goalTolerance_m);
  EXPECT_NEAR(r.length_m, 18.0, 0.5);
  EXPECT_EQ(r.zoneSamples, 0u);
  EXPECT_EQ(r.collisionSamples, 0u);
  // The noisy vehicle stays near a straight path.
  for (const auto& q : r.trajectory.poses) EXPECT_NEAR(q.y, 10.0, 0.3);
}

TEST(DriveTest, CountsZoneAndCollisionSamples) {
  World w = field();
  for (int y = 90; y < 110; ++y)
    for (int x = 150; x < 160; ++x) w.terrain(x, y) = static_cast<std::uint8_t>(Terrain::Building);
  w.zones.push_back({{25.0, 10.0}, 2.0});
  const DriveResult r = drive(w, straight(2.0, 35.0, 10.0), DriveParams{}, 3).value();
  EXPECT_GT(r.collisionSamples, 0u);  // drives straight through the building: the executor does not check
  EXPECT_GT(r.zoneSamples, 5u);
}

TEST(DriveTest, TimeLimitGivesAPartialTrajectoryAndAStatus) {
  const World w = field();
  DriveParams p;
  p.timeLimit_s = 5.0;
  const DriveResult r = drive(w, straight(2.0, 35.0, 10.0), p, 3).value();
  EXPECT_FALSE(r.reachedGoal);
  EXPECT_NE(r.status.find("time limit 5 s"), std::string::npos) << r.status;
  EXPECT_GE(r.trajectory.poses.size(), 25u);
  EXPECT_NEAR(r.trajectory.times.back(), 5.0, 1e-9);
}

TEST(DriveTest, BadInputNamesTheProblem) {
  const World w = field();
  DriveParams p;
  p.dt_s = 0.0;
  auto a = drive(w, straight(2.0, 5.0, 10.0), p, 1);
  ASSERT_FALSE(a.hasValue());
  EXPECT_NE(a.error().message.find("dt_s"), std::string::npos) << a.error().message;
  auto b = drive(w, {}, DriveParams{}, 1);
  ASSERT_FALSE(b.hasValue());
  EXPECT_NE(b.error().message.find("empty"), std::string::npos) << b.error().message;
  p = DriveParams{};
  p.tracker.goalTolerance_m = -1;
  auto c = drive(w, straight(2.0, 5.0, 10.0), p, 1);
  ASSERT_FALSE(c.hasValue());
  EXPECT_NE(c.error().message.find("goalTolerance_m"), std::string::npos) << c.error().message;
}

TEST(DriveTest, TrajectoryCsvRoundTripsExactly) {
  const World w = field();
  const DriveResult r = drive(w, straight(2.0, 10.0, 10.0), DriveParams{}, 5).value();
  const std::string file = (std::filesystem::temp_directory_path() / "latnav_drive_test.csv").string();
  ASSERT_TRUE(writeTrajectoryCsv(r.trajectory, file).hasValue());
  const core::Trajectory back = core::readTrajectoryCsv(file).value();
  ASSERT_EQ(back.poses.size(), r.trajectory.poses.size());
  EXPECT_TRUE(back.hasTheta);
  for (std::size_t i = 0; i < back.poses.size(); ++i) {
    EXPECT_EQ(back.poses[i].x, r.trajectory.poses[i].x);
    EXPECT_EQ(back.poses[i].theta, r.trajectory.poses[i].theta);
    EXPECT_EQ(back.times[i], r.trajectory.times[i]);
  }
  std::filesystem::remove(file);
}

}  // namespace
}  // namespace latnav::sim
