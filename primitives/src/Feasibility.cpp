#include "latnav/primitives/Feasibility.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <optional>
#include <sstream>

#include "latnav/core/Format.hpp"

namespace latnav::primitives {

namespace {

using Type = FeasibilityViolation::Type;
using core::kPi;
using core::normalizeAngle;

constexpr std::size_t kTypeCount = 7;
constexpr std::size_t kSummaryLines = 10;
//! A yaw change smaller than this at one point is not a turn in place [rad].
constexpr double kSameHeading_rad = 1e-9;
//! Travel direction vs heading: within pi / 4 is forward, beyond 3 pi / 4 backward, else sideways.
constexpr double kSidewaysFrom_rad = kPi / 4;
constexpr double kBackwardFrom_rad = 3 * kPi / 4;
//! A turn of the travel direction by more than this between segments is a cusp (paths without theta).
constexpr double kCusp_rad = kPi / 2;

bool finite(const core::Pose2& p, bool hasTheta) {
  return std::isfinite(p.x) && std::isfinite(p.y) && (!hasTheta || std::isfinite(p.theta));
}

//! Heading halfway from a to b along the shorter way.
double midAngle(double a, double b) { return a + 0.5 * normalizeAngle(b - a); }

struct Checker {
  const VehicleLimits& limits;
  std::vector<FeasibilityViolation>& out;
  double maxCurvature = 0.0;  // 0: unlimited

  void add(Type type, std::size_t index, const core::Pose2& pose, double value, double limit) {
    FeasibilityViolation v;
    v.type = type;
    v.poseIndex = index;
    v.pose = pose;
    v.value = value;
    v.limit = limit;
    out.push_back(v);
  }

  //! Checks segment (k-1 -> k) with headings ha, hb at its ends. `reversing` is known for paths
  //! without theta (from cusps); with theta it comes from the geometry.
  void segment(const std::vector<core::Pose2>& poses, std::size_t k, double ha, double hb, bool hasTheta,
               bool reversing) {
    const core::Pose2& a = poses[k - 1];
    const core::Pose2& b = poses[k];
    const double ds = std::hypot(b.x - a.x, b.y - a.y);
    const double dtheta = normalizeAngle(hb - ha);
    if (ds <= kSamePoint_m) {
      if (hasTheta && std::fabs(dtheta) > kSameHeading_rad && !limits.turnInPlaceAllowed)
        add(Type::TurnInPlace, k, b, std::fabs(dtheta), 0.0);
      return;
    }
    const double travel = std::atan2(b.y - a.y, b.x - a.x);
    const double mid = midAngle(ha, hb);
    const double offset = std::fabs(normalizeAngle(travel - mid));  // in [0, pi]
    bool sideways = false;
    if (hasTheta) {
      reversing = offset > kBackwardFrom_rad;
      sideways = !reversing && offset >= kSidewaysFrom_rad;
    }
    if (reversing && !limits.reverseAllowed) add(Type::Reverse, k, b, offset, kPi / 2);
    if (sideways && !limits.sidewaysAllowed) add(Type::Sideways, k, b, offset, kSidewaysFrom_rad);
    const double deviation = reversing ? kPi - offset : offset;
    if (!sideways && deviation > limits.headingTolerance_rad) {
      add(Type::HeadingDiscontinuity, k, b, deviation, limits.headingTolerance_rad);
    } else if (hasTheta && maxCurvature > 0) {
      const double allowedTurn = ds * maxCurvature * (1 + limits.curvatureTolerance) + limits.headingTolerance_rad;
      if (std::fabs(dtheta) > allowedTurn) add(Type::HeadingDiscontinuity, k, b, std::fabs(dtheta), allowedTurn);
    }
    if (hasTheta && maxCurvature > 0) {
      const double curvature = std::fabs(dtheta) / ds;
      if (curvature > maxCurvature * (1 + limits.curvatureTolerance)) add(Type::Curvature, k, b, curvature, maxCurvature);
    }
  }
};

//! Appends the violations of one pose sequence (without messages) to `out`.
void checkPoses(const std::vector<core::Pose2>& poses, bool hasTheta, const VehicleLimits& limits,
                std::vector<FeasibilityViolation>& out) {
  Checker checker{limits, out};
  if (limits.minTurningRadius_m > 0) checker.maxCurvature = 1.0 / limits.minTurningRadius_m;
  const std::size_t n = poses.size();
  std::vector<bool> valid(n);
  for (std::size_t i = 0; i < n; ++i) {
    valid[i] = finite(poses[i], hasTheta);
    if (!valid[i]) checker.add(Type::InvalidPose, i, poses[i], 0.0, 0.0);
  }
  if (hasTheta) {
    for (std::size_t k = 1; k < n; ++k)
      if (valid[k - 1] && valid[k]) checker.segment(poses, k, poses[k - 1].theta, poses[k].theta, true, false);
    return;
  }

  // Without theta: the heading of segment k (poses k-1 -> k) is its travel direction, plus pi
  // while reversing; a cusp toggles reversing.
  std::vector<std::optional<double>> segmentHeading(n);
  std::vector<bool> segmentReversing(n, false);
  std::vector<bool> cuspAt(n, false);
  std::optional<double> previousTravel;
  bool reversing = false;
  for (std::size_t k = 1; k < n; ++k) {
    if (!valid[k - 1] || !valid[k]) {
      previousTravel.reset();
      continue;
    }
    const double dx = poses[k].x - poses[k - 1].x;
    const double dy = poses[k].y - poses[k - 1].y;
    if (std::hypot(dx, dy) <= kSamePoint_m) continue;
    const double travel = std::atan2(dy, dx);
    if (previousTravel && std::fabs(normalizeAngle(travel - *previousTravel)) > kCusp_rad) {
      reversing = !reversing;
      cuspAt[k - 1] = true;
    }
    previousTravel = travel;
    segmentHeading[k] = reversing ? travel + kPi : travel;
    segmentReversing[k] = reversing;
  }
  // Pose heading: the mean of the headings of the segments ending and starting there.
  auto poseHeading = [&](std::size_t i) -> double {
    const bool hasBefore = i > 0 && segmentHeading[i].has_value();
    const bool hasAfter = i + 1 < n && segmentHeading[i + 1].has_value();
    if (hasBefore && hasAfter) return midAngle(segmentHeading[i].value(), segmentHeading[i + 1].value());
    if (hasBefore) return segmentHeading[i].value();
    if (hasAfter) return segmentHeading[i + 1].value();
    return poses[i].theta;  // isolated pose: no travel direction to go by
  };
  for (std::size_t k = 1; k < n; ++k)
    if (segmentHeading[k]) checker.segment(poses, k, poseHeading(k - 1), poseHeading(k), false, segmentReversing[k]);

  if (checker.maxCurvature <= 0) return;
  for (std::size_t i = 1; i + 1 < n; ++i) {
    if (!segmentHeading[i] || !segmentHeading[i + 1] || cuspAt[i]) continue;
    const core::Pose2& a = poses[i - 1];
    const core::Pose2& b = poses[i];
    const core::Pose2& c = poses[i + 1];
    const double ab = std::hypot(b.x - a.x, b.y - a.y);
    const double bc = std::hypot(c.x - b.x, c.y - b.y);
    const double ac = std::hypot(c.x - a.x, c.y - a.y);
    const double cross = (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);  // twice the area
    const double curvature = 2.0 * std::fabs(cross) / (ab * bc * ac);
    if (curvature > checker.maxCurvature * (1 + limits.curvatureTolerance))
      checker.add(Type::Curvature, i, b, curvature, checker.maxCurvature);
  }
}

//! "curvature 2 1/m exceeds the limit 0.5 1/m (...)" and the like.
std::string describe(const FeasibilityViolation& v, const VehicleLimits& limits) {
  switch (v.type) {
    case Type::Curvature:
      return "curvature " + core::formatG(v.value, 4) + " 1/m (radius " + core::formatG(1.0 / v.value, 4) + " m) exceeds the limit " +
             core::formatG(v.limit, 4) + " 1/m (min turning radius " + core::formatG(limits.minTurningRadius_m, 4) + " m, tolerance " +
             core::formatG(100 * limits.curvatureTolerance, 4) + "%)";
    case Type::Reverse:
      return "moves backwards (travel direction " + core::formatG(v.value, 4) + " rad from the heading, more than " + core::formatG(v.limit, 4) +
             ") but reverse is not allowed";
    case Type::TurnInPlace:
      return "turns in place by " + core::formatG(v.value, 4) + " rad but turn in place is not allowed";
    case Type::Sideways:
      return "moves sideways (travel direction " + core::formatG(v.value, 4) + " rad from the heading, more than " + core::formatG(v.limit, 4) +
             ") but sideways motion is not allowed";
    case Type::HeadingDiscontinuity:
      return "heading discontinuity: " + core::formatG(v.value, 4) + " rad exceeds " + core::formatG(v.limit, 4) +
             " rad (yaw vs direction of travel, or yaw change the turning radius allows plus the heading tolerance)";
    case Type::InvalidPose:
      return "pose is not finite";
    case Type::Collision:
      return "the footprint collides";
  }
  return "unknown violation";
}

std::string poseText(const FeasibilityViolation& v) {
  return "pose " + std::to_string(v.poseIndex) + " (x=" + core::formatG(v.pose.x, 4) + ", y=" + core::formatG(v.pose.y, 4) + ")";
}

}  // namespace

const char* toString(FeasibilityViolation::Type type) {
  switch (type) {
    case Type::Curvature: return "curvature";
    case Type::Reverse: return "reverse";
    case Type::TurnInPlace: return "turn_in_place";
    case Type::Sideways: return "sideways";
    case Type::HeadingDiscontinuity: return "heading_discontinuity";
    case Type::InvalidPose: return "invalid_pose";
    case Type::Collision: return "collision";
  }
  return "unknown";
}

std::string FeasibilityReport::summary() const {
  if (violations.empty()) return "feasible: no violations";
  std::array<std::size_t, kTypeCount> counts{};
  for (const auto& v : violations) ++counts[static_cast<std::size_t>(v.type)];
  std::string s = std::to_string(violations.size()) + (violations.size() == 1 ? " violation (" : " violations (");
  bool first = true;
  for (std::size_t t = 0; t < kTypeCount; ++t) {
    if (counts[t] == 0) continue;
    if (!first) s += ", ";
    s += std::string(toString(static_cast<Type>(t))) + " " + std::to_string(counts[t]);
    first = false;
  }
  s += ")";
  for (std::size_t i = 0; i < violations.size() && i < kSummaryLines; ++i) s += "\n  " + violations[i].message;
  if (violations.size() > kSummaryLines) s += "\n  ... and " + std::to_string(violations.size() - kSummaryLines) + " more";
  return s;
}

FeasibilityReport checkPrimitiveSet(const MotionPrimitiveSet& set, const VehicleLimits& limits) {
  FeasibilityReport report;
  std::vector<FeasibilityViolation> found;
  for (const MotionPrimitive& p : set.all()) {
    found.clear();
    checkPoses(p.poses, true, limits, found);
    // One violation per type: the worst segment, and how many segments had that type.
    std::array<std::optional<FeasibilityViolation>, kTypeCount> worst;
    std::array<std::size_t, kTypeCount> counts{};
    for (const auto& v : found) {
      const auto t = static_cast<std::size_t>(v.type);
      ++counts[t];
      if (!worst[t] || v.value > worst[t]->value) worst[t] = v;
    }
    for (std::size_t t = 0; t < kTypeCount; ++t) {
      if (!worst[t]) continue;
      FeasibilityViolation v = *worst[t];
      v.primitiveId = p.id;
      v.startHeading = p.startHeading;
      const std::size_t segments = p.poses.size() > 1 ? p.poses.size() - 1 : 0;
      v.message = "primitive " + std::to_string(p.id) + " (start heading " + std::to_string(p.startHeading) +
                  ", end heading " + std::to_string(p.endHeading) + ", " + toString(p.kind) + "), " + poseText(v) +
                  ": " + describe(v, limits);
      if (v.type != Type::InvalidPose)
        v.message += " [on " + std::to_string(counts[t]) + " of " + std::to_string(segments) + " segments]";
      report.violations.push_back(std::move(v));
    }
  }
  return report;
}

FeasibilityReport checkPath(const std::vector<core::Pose2>& path, bool hasTheta, const VehicleLimits& limits) {
  FeasibilityReport report;
  checkPoses(path, hasTheta, limits, report.violations);
  std::stable_sort(report.violations.begin(), report.violations.end(),
                   [](const FeasibilityViolation& a, const FeasibilityViolation& b) { return a.poseIndex < b.poseIndex; });
  for (auto& v : report.violations) v.message = "path " + poseText(v) + ": " + describe(v, limits);
  return report;
}

}  // namespace latnav::primitives
