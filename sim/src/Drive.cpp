#include "latnav/sim/Drive.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <random>
#include <sstream>

#include "latnav/core/AtomicFile.hpp"
#include "latnav/core/Format.hpp"

namespace latnav::sim {
namespace {

void appendNumber(std::string& out, double v) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, r.ptr);
}

core::Pose2 interpolate(const core::Pose2& a, const core::Pose2& b, double t) {
  return {a.x + t * (b.x - a.x), a.y + t * (b.y - a.y),
          core::normalizeAngle(a.theta + t * core::normalizeAngle(b.theta - a.theta))};
}

}  // namespace

core::Status DriveParams::validate() const {
  auto bad = [](const char* key, const char* expected, double v) {
    return core::makeError(std::string("DriveParams.") + key + ": expected " + expected + ", got " + core::formatG(v));
  };
  if (!(std::isfinite(dt_s) && dt_s > 0.0)) return bad("dt_s", "a finite step > 0 [s]", dt_s);
  if (!(std::isfinite(logRate_hz) && logRate_hz > 0.0 && logRate_hz <= 1.0 / dt_s + 1e-9))
    return bad("logRate_hz", "a rate > 0 and <= 1 / dt_s [Hz]", logRate_hz);
  if (!(std::isfinite(steeringNoise_radps) && steeringNoise_radps >= 0.0))
    return bad("steeringNoise_radps", "a finite sigma >= 0 [rad/s]", steeringNoise_radps);
  if (!(std::isfinite(speedNoise_mps) && speedNoise_mps >= 0.0))
    return bad("speedNoise_mps", "a finite sigma >= 0 [m/s]", speedNoise_mps);
  if (!(std::isfinite(noiseCorrelation_s) && noiseCorrelation_s > 0.0))
    return bad("noiseCorrelation_s", "a finite time > 0 [s]", noiseCorrelation_s);
  if (!(std::isfinite(timeLimit_s) && timeLimit_s > 0.0)) return bad("timeLimit_s", "a finite time > 0 [s]", timeLimit_s);
  return tracker.validate();
}

void countSamples(const World& world, const std::vector<core::Pose2>& poses, std::size_t& zoneSamples,
                  std::size_t& collisionSamples) {
  zoneSamples = 0;
  collisionSamples = 0;
  for (const auto& p : poses) {
    const core::Point2 q{p.x, p.y};
    if (world.inZone(q)) ++zoneSamples;
    const auto t = world.terrainAt(q);
    if (!t || !isDrivable(*t)) ++collisionSamples;
  }
}

core::Expected<DriveResult> driveClosedLoop(const World& world, const core::Pose2& start, core::Point2 goal,
                                            const DriveParams& params, std::uint64_t seed,
                                            const DriveController& controller, const DriveObserver& observer) {
  if (auto s = params.validate(); !s) return s.error();
  if (!std::isfinite(start.x) || !std::isfinite(start.y) || !std::isfinite(start.theta))
    return core::makeError("drive: expected a finite start pose, got (" + core::formatG(start.x) + ", " + core::formatG(start.y) + ", " +
                           core::formatG(start.theta) + ")");
  core::Pose2 pose = start;
  pose.theta = core::normalizeAngle(pose.theta);

  const double dt = params.dt_s;
  const double logPeriod = 1.0 / params.logRate_hz;
  const auto maxSteps = static_cast<std::uint64_t>(std::ceil(params.timeLimit_s / dt));
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  const double decay = std::exp(-dt / params.noiseCorrelation_s);
  const double diffusion = std::sqrt(std::max(0.0, 1.0 - decay * decay));
  double biasOmega = 0.0, biasSpeed = 0.0, v = 0.0;

  DriveResult result;
  auto& traj = result.trajectory;
  traj.hasTheta = true;
  const auto expected = static_cast<std::size_t>(params.timeLimit_s / logPeriod) + 2;
  traj.poses.reserve(std::min<std::size_t>(expected, 1u << 20));
  traj.times.reserve(traj.poses.capacity());
  traj.poses.push_back(pose);
  traj.times.push_back(0.0);
  std::uint64_t nextLog = 1;
  if (observer)
    if (auto s = observer(pose, 0.0); !s) return s.error();

  double t = 0.0;
  bool stopped = false, reached = false;
  for (std::uint64_t step = 1; step <= maxSteps; ++step) {
    const double tPrev = static_cast<double>(step - 1) * dt;
    const DriveCommand cmd = controller(pose, v, tPrev, dt);
    if (cmd.done) {
      stopped = true;
      reached = cmd.reached;
      break;
    }
    // Two draws every step whatever the command: the random stream does not depend on it.
    biasOmega = decay * biasOmega + params.steeringNoise_radps * diffusion * normal(rng);
    biasSpeed = decay * biasSpeed + params.speedNoise_mps * diffusion * normal(rng);
    const bool moving = cmd.v_mps > 0.0 || cmd.omega_radps != 0.0;
    const double vAct = cmd.v_mps > 0.0 ? std::max(0.0, cmd.v_mps + biasSpeed) : 0.0;
    const double wAct = moving ? cmd.omega_radps + biasOmega : 0.0;
    const core::Pose2 prev = pose;
    const double mid = pose.theta + 0.5 * wAct * dt;
    pose.x += vAct * std::cos(mid) * dt;
    pose.y += vAct * std::sin(mid) * dt;
    pose.theta = core::normalizeAngle(pose.theta + wAct * dt);
    result.length_m += vAct * dt;
    v = vAct;
    t = static_cast<double>(step) * dt;
    for (double tk = static_cast<double>(nextLog) * logPeriod; tk <= t + 1e-9;
         tk = static_cast<double>(++nextLog) * logPeriod) {
      traj.poses.push_back(interpolate(prev, pose, std::clamp((tk - tPrev) / dt, 0.0, 1.0)));
      traj.times.push_back(tk);
    }
    if (observer)
      if (auto s = observer(pose, t); !s) return s.error();
  }
  if (t > traj.times.back() + 1e-9) {
    traj.poses.push_back(pose);
    traj.times.push_back(t);
  }
  result.reachedGoal = stopped && reached;
  result.duration_s = t;
  countSamples(world, traj.poses, result.zoneSamples, result.collisionSamples);
  const double left = std::hypot(pose.x - goal.x, pose.y - goal.y);
  if (result.reachedGoal)
    result.status = "reached the goal after " + core::formatG(t) + " s, " + core::formatG(result.length_m) + " m, " + core::formatG(left) + " m from it";
  else if (stopped)
    result.status = "the controller stopped after " + core::formatG(t) + " s, " + core::formatG(left) + " m from the goal";
  else
    result.status = "time limit " + core::formatG(params.timeLimit_s) + " s reached " + core::formatG(left) + " m from the goal";
  return result;
}

core::Expected<DriveResult> drive(const World& world, const std::vector<core::Pose2>& path, const DriveParams& params,
                                  std::uint64_t seed, const DriveObserver& observer) {
  if (auto s = params.validate(); !s) return s.error();
  navstack::PathTracker tracker(params.tracker);
  if (auto s = tracker.setPath(path); !s) return core::makeError("drive: " + s.error().message);

  core::Pose2 pose = path.front();
  if (!std::isfinite(pose.theta)) {
    pose.theta = 0.0;
    for (std::size_t i = 1; i < path.size(); ++i)
      if (std::hypot(path[i].x - pose.x, path[i].y - pose.y) > 1e-9) {
        pose.theta = std::atan2(path[i].y - pose.y, path[i].x - pose.x);
        break;
      }
  }
  const core::Pose2& goal = path.back();
  auto result = driveClosedLoop(world, pose, {goal.x, goal.y}, params, seed,
                                [&](const core::Pose2& p, double speed, double, double dt) {
                                  const navstack::PathTracker::Command c = tracker.update(p, speed, dt);
                                  return DriveCommand{c.v_mps, c.omega_radps, c.done, true};
                                },
                                observer);
  if (result && !result->reachedGoal) result->status += " (" + core::formatG(tracker.remaining()) + " m of path left)";
  return result;
}

std::string formatTrajectoryCsv(const core::Trajectory& trajectory) {
  const bool withT = !trajectory.times.empty();
  std::string out = withT ? "t,x,y" : "x,y";
  if (trajectory.hasTheta) out += ",theta";
  out += '\n';
  for (std::size_t i = 0; i < trajectory.poses.size(); ++i) {
    const auto& p = trajectory.poses[i];
    if (withT) {
      appendNumber(out, i < trajectory.times.size() ? trajectory.times[i] : 0.0);
      out += ',';
    }
    appendNumber(out, p.x);
    out += ',';
    appendNumber(out, p.y);
    if (trajectory.hasTheta) {
      out += ',';
      appendNumber(out, p.theta);
    }
    out += '\n';
  }
  return out;
}

core::Status writeTrajectoryCsv(const core::Trajectory& trajectory, const std::string& path) {
  if (!trajectory.times.empty() && trajectory.times.size() != trajectory.poses.size())
    return core::makeError("writeTrajectoryCsv: " + path + ": " + std::to_string(trajectory.times.size()) +
                           " times for " + std::to_string(trajectory.poses.size()) + " poses (expected equal counts)");
  return core::writeFileAtomic(path, formatTrajectoryCsv(trajectory));
}

}  // namespace latnav::sim
