// A robot's control loop around latnav::navstack::Navigator, using only the installed latnav:
// a profile (written here, as a vehicle integrator would ship one), a map built from the robot's
// own LiDAR as it drives (no map file), a goal, then at 10 Hz: a scan in, a command out, the
// robot moved. The robot's world (a room with a wall and a box the robot does not know about until
// it sees them) and its sensor stand in for the vehicle's own drivers; everything else is what a
// robot runs. The navigator replans when a newly seen obstacle lands on its path.
//
//   embed_navigator            prints one line per event and exits 0 when the goal is reached
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <vector>

#include <latnav/navstack/Navigator.hpp>
#include <latnav/navstack/Profile.hpp>

namespace {

using namespace latnav;

// The robot's world: 20 m x 12 m, walls around, a wall across x = 10 m with a gap at the top, and
// a box at (14.5, 2) right on the straight line to the goal.
struct Room {
  static constexpr double kW = 20.0, kH = 12.0;
  bool occupied(double x, double y) const {
    if (x < 0.2 || y < 0.2 || x > kW - 0.2 || y > kH - 0.2) return true;
    if (x > 9.8 && x < 10.2 && y < 8.0) return true;
    return x > 14.0 && x < 15.0 && y > 1.0 && y < 3.0;
  }
};

// A 360-degree LiDAR: 180 beams, 8 m, ray-marched at 2 cm.
io::LaserScan scan(const Room& room, const core::Pose2& pose, double t) {
  io::LaserScan s;
  s.time_s = t;
  s.sensorPose = pose;
  s.angleMin_rad = -M_PI;
  s.angleIncrement_rad = 2.0 * M_PI / 180.0;
  s.rangeMax_m = 8.0;
  for (int i = 0; i < 180; ++i) {
    const double a = s.beamAngle(static_cast<std::size_t>(i));
    float range = std::numeric_limits<float>::infinity();
    for (double r = 0.05; r < s.rangeMax_m; r += 0.02)
      if (room.occupied(pose.x + r * std::cos(a), pose.y + r * std::sin(a))) {
        range = static_cast<float>(r);
        break;
      }
    s.ranges_m.push_back(range);
  }
  return s;
}

constexpr const char* kProfile = R"(format_version: 1
name: embedded
description: a small differential-drive robot, LiDAR obstacles only, no prior map
vehicle:
  footprint_box: [0.6, 0.45]
primitives:
  generate: {model: diff, headings: 16, turning_radius: 0.5, turn_in_place_cost: 2.0}
layers:
  - {name: obstacles, type: log_odds, lethal_opacity: 0.35, min_hits_lethal: 2, max_cost: 100}
  - {name: inflation, type: inflation, inflation_radius_m: 0.7, cost_scaling_factor: 3.0, max_cost: 50}
cost:
  mode: integral
  base_cost_per_m: 1.0
  unknown_cost: 2
planner:
  algorithm: arastar
  epsilon: 2.0
  final_epsilon: 1.0
  epsilon_step: 0.5
  time_limit_s: 2.0
)";

}  // namespace

int main() {
  const auto profileFile = std::filesystem::temp_directory_path() / "latnav_embed_profile.yaml";
  std::ofstream(profileFile) << kProfile;
  auto profile = navstack::loadProfile(profileFile.string());
  if (!profile) {
    std::cerr << profile.error().message << "\n";
    return 1;
  }
  navstack::StackOptions options;
  options.geometry = core::GridGeometry{200, 120, 0.1, {0.0, 0.0}};  // the robot's map: no file, from sensors
  navstack::NavigatorParams params;
  params.minReplanInterval_s = 0.5;
  auto nav = navstack::Navigator::create(*profile, options, params);
  if (!nav) {
    std::cerr << nav.error().message << "\n";
    return 1;
  }
  const Room room;
  core::Pose2 robot{2.0, 2.0, 0.0};
  const core::Pose2 goal{18.0, 2.0, 0.0};
  double t = 0.0, speed = 0.0;
  const double dt = 0.1;
  if (auto s = nav->addScan(scan(room, robot, t)); !s) {
    std::cerr << s.error().message << "\n";
    return 1;
  }
  const navstack::NavStatus first = nav->setGoal(robot, goal);
  std::cout << "setGoal: " << navstack::toString(first) << ", path " << nav->path().size() << " poses\n";
  if (!nav->hasPath()) return 1;
  for (int step = 0; step < 3000; ++step) {
    t += dt;
    if (auto s = nav->addScan(scan(room, robot, t)); !s) {
      std::cerr << s.error().message << "\n";
      return 1;
    }
    const navstack::Navigator::Command c = nav->tick(robot, speed, dt);
    if (c.status == navstack::NavStatus::Replanned || c.status == navstack::NavStatus::ReplanFailed)
      std::printf("t = %5.1f s: %s at (%.1f, %.1f)\n", t, navstack::toString(c.status), robot.x, robot.y);
    if (c.done) {
      const double miss = std::hypot(robot.x - goal.x, robot.y - goal.y);
      std::printf("t = %5.1f s: %s, %.2f m from the goal, %zu replans\n", t, navstack::toString(c.status), miss,
                  nav->replanCount());
      return c.status == navstack::NavStatus::GoalReached ? 0 : 1;
    }
    // The vehicle: a unicycle following the command exactly.
    speed = c.v_mps;
    robot.x += c.v_mps * std::cos(robot.theta) * dt;
    robot.y += c.v_mps * std::sin(robot.theta) * dt;
    robot.theta = std::remainder(robot.theta + c.omega_radps * dt, 2.0 * M_PI);
    if (room.occupied(robot.x, robot.y)) {
      std::printf("t = %5.1f s: collision at (%.2f, %.2f)\n", t, robot.x, robot.y);
      return 1;
    }
  }
  std::cout << "goal not reached in 300 s\n";
  return 1;
}
