#include "latnav/core/PathTracker.hpp"
#include "latnav/core/Format.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <string>

namespace latnav::navstack {
namespace {

core::Status positive(const char* key, double v) {
  if (std::isfinite(v) && v > 0.0) return core::Ok{};
  return core::makeError(std::string("PathTrackerParams.") + key + ": expected a finite value > 0, got " + core::formatG(v));
}

}  // namespace

core::Status PathTrackerParams::validate() const {
  const std::pair<const char*, double> pos[] = {
      {"lookahead_m", lookahead_m},         {"maxLookahead_m", maxLookahead_m},
      {"maxSpeed_mps", maxSpeed_mps},       {"maxAccel_mps2", maxAccel_mps2},
      {"maxDecel_mps2", maxDecel_mps2},     {"maxYawRate_radps", maxYawRate_radps},
      {"maxLateralAccel_mps2", maxLateralAccel_mps2}, {"goalTolerance_m", goalTolerance_m},
      {"stopSpeed_mps", stopSpeed_mps},     {"searchWindow_m", searchWindow_m},
      {"curvatureWindow_m", curvatureWindow_m}};
  for (const auto& [k, v] : pos)
    if (auto s = positive(k, v); !s) return s;
  if (!(std::isfinite(lookaheadGain_s) && lookaheadGain_s >= 0.0))
    return core::makeError("PathTrackerParams.lookaheadGain_s: expected a finite value >= 0, got " + core::formatG(lookaheadGain_s));
  if (maxLookahead_m < lookahead_m)
    return core::makeError("PathTrackerParams.maxLookahead_m: expected >= lookahead_m (" + core::formatG(lookahead_m) + "), got " +
                           core::formatG(maxLookahead_m));
  if (!(std::isfinite(minSpeed_mps) && minSpeed_mps >= 0.0 && minSpeed_mps <= maxSpeed_mps))
    return core::makeError("PathTrackerParams.minSpeed_mps: expected a value in [0, maxSpeed_mps = " + core::formatG(maxSpeed_mps) +
                           "], got " + core::formatG(minSpeed_mps));
  if (!(std::isfinite(rotateInPlace_rad) && rotateInPlace_rad >= 0.0 && rotateInPlace_rad <= core::kPi))
    return core::makeError("PathTrackerParams.rotateInPlace_rad: expected a value in [0, pi] (0: never), got " +
                           core::formatG(rotateInPlace_rad));
  return core::Ok{};
}

core::Status PathTracker::setPath(const std::vector<core::Pose2>& path) {
  if (auto s = params_.validate(); !s) return s;
  pts_.clear();
  s_.clear();
  vProfile_.clear();
  progressSeg_ = 0;
  progressS_ = 0.0;
  crossTrack_ = 0.0;
  done_ = false;
  if (path.empty()) return core::makeError("PathTracker::setPath: the path is empty (expected at least one pose)");
  for (std::size_t i = 0; i < path.size(); ++i)
    if (!std::isfinite(path[i].x) || !std::isfinite(path[i].y))
      return core::makeError("PathTracker::setPath: pose " + std::to_string(i) + " is not finite (x = " + core::formatG(path[i].x) +
                             ", y = " + core::formatG(path[i].y) + ")");
  pts_.reserve(path.size());
  for (const auto& p : path) {
    const core::Point2 q{p.x, p.y};
    if (!pts_.empty() && core::distance(pts_.back(), q) < 1e-9) continue;
    pts_.push_back(q);
  }
  const std::size_t n = pts_.size();
  s_.assign(n, 0.0);
  for (std::size_t i = 1; i < n; ++i) s_[i] = s_[i - 1] + core::distance(pts_[i - 1], pts_[i]);

  // Curvature per point (Menger curvature of the points curvatureWindow_m behind and ahead),
  // speed limit from it, then a backward pass that decelerates to a stop at the goal.
  std::vector<double> vCurve(n, params_.maxSpeed_mps);
  std::size_t j = 0, k = 0;
  for (std::size_t i = 0; i < n; ++i) {
    while (j + 1 < i && s_[i] - s_[j + 1] >= params_.curvatureWindow_m) ++j;
    if (k < i) k = i;
    while (k + 1 < n && s_[k] - s_[i] < params_.curvatureWindow_m) ++k;
    if (j >= i || k <= i) continue;
    const core::Point2 a = pts_[j], b = pts_[i], c = pts_[k];
    const double ab = core::distance(a, b), bc = core::distance(b, c), ca = core::distance(c, a);
    const double cross = (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
    const double denom = ab * bc * ca;
    if (denom <= 1e-12) continue;
    const double kappa = 2.0 * std::fabs(cross) / denom;
    if (kappa <= 1e-9) continue;
    vCurve[i] = std::min({params_.maxSpeed_mps, std::sqrt(params_.maxLateralAccel_mps2 / kappa),
                          params_.maxYawRate_radps / kappa});
  }
  vProfile_.assign(n, 0.0);
  for (std::size_t i = n - 1; i-- > 0;) {
    const double ds = s_[i + 1] - s_[i];
    vProfile_[i] = std::min(vCurve[i], std::sqrt(vProfile_[i + 1] * vProfile_[i + 1] + 2.0 * params_.maxDecel_mps2 * ds));
  }
  return core::Ok{};
}

core::Point2 PathTracker::pointAt(double s, std::size_t hint) const {
  const std::size_t n = pts_.size();
  if (n == 1) return pts_[0];
  std::size_t i = std::min(hint, n - 2);
  while (i + 2 < n && s_[i + 1] < s) ++i;
  const double len = s_[i + 1] - s_[i];
  const double t = len > 0.0 ? std::clamp((s - s_[i]) / len, 0.0, 1.0) : 0.0;
  return {pts_[i].x + t * (pts_[i + 1].x - pts_[i].x), pts_[i].y + t * (pts_[i + 1].y - pts_[i].y)};
}

double PathTracker::profileAt(double s, std::size_t seg) const {
  const std::size_t n = pts_.size();
  if (n == 1) return 0.0;
  const std::size_t i = std::min(seg, n - 2);
  const double len = s_[i + 1] - s_[i];
  const double t = len > 0.0 ? std::clamp((s - s_[i]) / len, 0.0, 1.0) : 0.0;
  return vProfile_[i] + t * (vProfile_[i + 1] - vProfile_[i]);
}

PathTracker::Command PathTracker::update(const core::Pose2& robot, double currentSpeed_mps, double dt_s) {
  if (pts_.empty() || done_) return {0.0, 0.0, true};
  if (!(std::isfinite(dt_s) && dt_s > 0.0) || !std::isfinite(robot.x) || !std::isfinite(robot.y) ||
      !std::isfinite(robot.theta))
    return {0.0, 0.0, false};
  const PathTrackerParams& p = params_;
  const double v = std::isfinite(currentSpeed_mps) ? std::max(0.0, currentSpeed_mps) : 0.0;
  const std::size_t n = pts_.size();
  const core::Point2 r{robot.x, robot.y};
  const core::Point2 goal = pts_.back();
  const double total = s_.back();

  // Closest point ahead of the progress point, within the search window (monotone progress).
  if (n == 1) {
    crossTrack_ = core::distance(r, goal);
  } else {
    double best = std::numeric_limits<double>::infinity(), bestS = progressS_;
    std::size_t bestSeg = progressSeg_;
    for (std::size_t i = progressSeg_; i + 1 < n && s_[i] <= progressS_ + p.searchWindow_m; ++i) {
      const core::Point2 a = pts_[i], b = pts_[i + 1];
      const double len = s_[i + 1] - s_[i];
      double t = ((r.x - a.x) * (b.x - a.x) + (r.y - a.y) * (b.y - a.y)) / (len * len);
      t = std::clamp(t, 0.0, 1.0);
      double sp = s_[i] + t * len;
      if (sp < progressS_) {  // never behind the progress point
        sp = progressS_;
        t = (sp - s_[i]) / len;
      }
      const double d = std::hypot(r.x - (a.x + t * (b.x - a.x)), r.y - (a.y + t * (b.y - a.y)));
      if (d < best) {
        best = d;
        bestS = sp;
        bestSeg = i;
      }
    }
    crossTrack_ = best;
    progressSeg_ = bestSeg;
    progressS_ = std::max(progressS_, bestS);
  }

  const double distGoal = core::distance(r, goal);
  const double remainingS = total - progressS_;
  // Past the end: the progress point is the goal and the robot lies beyond it.
  bool past = false;
  if (remainingS <= 1e-9) {
    if (n == 1) {
      past = true;
    } else {
      const core::Point2 a = pts_[n - 2];
      past = (r.x - goal.x) * (goal.x - a.x) + (r.y - goal.y) * (goal.y - a.y) >= 0.0;
    }
  }
  if (distGoal <= p.goalTolerance_m && remainingS <= p.goalTolerance_m && (v <= p.stopSpeed_mps || past)) {
    done_ = true;
    return {0.0, 0.0, true};
  }

  // Lookahead point; beyond the goal it continues along the last segment (steady approach),
  // unless the robot already passed the end, then it is the goal itself.
  const double L = std::clamp(p.lookaheadGain_s * v, p.lookahead_m, p.maxLookahead_m);
  core::Point2 target;
  if (past || n == 1) {
    target = goal;
  } else if (progressS_ + L <= total) {
    target = pointAt(progressS_ + L, progressSeg_);
  } else {
    const core::Point2 a = pts_[n - 2];
    const double len = s_[n - 1] - s_[n - 2];
    const double extra = progressS_ + L - total;
    target = {goal.x + extra * (goal.x - a.x) / len, goal.y + extra * (goal.y - a.y) / len};
  }
  const double dx = target.x - r.x, dy = target.y - r.y;
  const double c = std::cos(robot.theta), sn = std::sin(robot.theta);
  const double xl = c * dx + sn * dy, yl = -sn * dx + c * dy;
  const double ld = std::hypot(xl, yl);
  const double alpha = ld > 1e-9 ? std::atan2(yl, xl) : 0.0;
  const double kappa = ld > 1e-9 ? 2.0 * std::sin(alpha) / ld : 0.0;

  const double vLow = std::max(0.0, v - p.maxDecel_mps2 * dt_s);
  const double vHigh = std::min(p.maxSpeed_mps, v + p.maxAccel_mps2 * dt_s);
  auto limitOmega = [&](double vCmd, double omega) {
    double lim = p.maxYawRate_radps;
    if (vCmd > 0.0) lim = std::min(lim, p.maxLateralAccel_mps2 / vCmd);
    return std::clamp(omega, -lim, lim);
  };

  if (p.rotateInPlace_rad > 0.0 && std::fabs(alpha) > p.rotateInPlace_rad) {
    const double vCmd = std::min(vLow, vHigh);
    return {vCmd, limitOmega(vCmd, alpha > 0.0 ? p.maxYawRate_radps : -p.maxYawRate_radps), false};
  }

  double vTarget = std::max(profileAt(progressS_, progressSeg_), p.minSpeed_mps);
  vTarget = std::min(vTarget, p.maxSpeed_mps);
  const double ak = std::fabs(kappa);
  if (ak > 1e-9) vTarget = std::min({vTarget, std::sqrt(p.maxLateralAccel_mps2 / ak), p.maxYawRate_radps / ak});
  const double vCmd = std::clamp(vTarget, std::min(vLow, vHigh), vHigh);
  return {vCmd, limitOmega(vCmd, vCmd * kappa), false};
}

}  // namespace latnav::navstack
