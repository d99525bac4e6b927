#include "latnav/primitives/MotionPrimitiveSet.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "latnav/core/Format.hpp"

namespace latnav::primitives {

const char* toString(PrimitiveKind kind) {
  switch (kind) {
    case PrimitiveKind::Straight: return "straight";
    case PrimitiveKind::Turn: return "turn";
    case PrimitiveKind::TurnInPlace: return "turn_in_place";
    case PrimitiveKind::Reverse: return "reverse";
    case PrimitiveKind::Sideways: return "sideways";
  }
  return "unknown";
}

void computeDerivedFields(MotionPrimitive& p) {
  double length = 0.0;
  double turn = 0.0;
  bool anyBackward = false;
  bool anySideways = false;
  for (std::size_t i = 1; i < p.poses.size(); ++i) {
    const auto& a = p.poses[i - 1];
    const auto& b = p.poses[i];
    const double dx = b.x - a.x;
    const double dy = b.y - a.y;
    const double seg = std::sqrt(dx * dx + dy * dy);
    length += seg;
    turn += core::angleDistance(b.theta, a.theta);
    if (seg > 1e-9) {
      // Motion direction relative to the heading at the segment's midpoint.
      const double heading = a.theta + 0.5 * core::normalizeAngle(b.theta - a.theta);
      const double along = dx * std::cos(heading) + dy * std::sin(heading);
      const double across = -dx * std::sin(heading) + dy * std::cos(heading);
      if (along < -0.5 * seg) anyBackward = true;
      if (std::fabs(across) > 0.7 * seg) anySideways = true;
    }
  }
  p.length_m = length;
  p.turn_rad = turn;
  if (length < 1e-9) {
    p.kind = turn > 1e-9 ? PrimitiveKind::TurnInPlace : PrimitiveKind::Straight;
  } else if (anyBackward) {
    p.kind = PrimitiveKind::Reverse;
  } else if (anySideways) {
    p.kind = PrimitiveKind::Sideways;
  } else {
    p.kind = turn > 1e-6 ? PrimitiveKind::Turn : PrimitiveKind::Straight;
  }
}

MotionPrimitiveSet::MotionPrimitiveSet(double resolution_m, HeadingSet headings, std::vector<MotionPrimitive> primitives)
    : resolution_m_(resolution_m), headings_(std::move(headings)), primitives_(std::move(primitives)) {
  const int n = headings_.count();
  for (auto& p : primitives_) {
    p.startHeading = n > 0 ? headings_.wrap(p.startHeading) : p.startHeading;
    p.endHeading = n > 0 ? headings_.wrap(p.endHeading) : p.endHeading;
  }
  std::stable_sort(primitives_.begin(), primitives_.end(),
                   [](const MotionPrimitive& a, const MotionPrimitive& b) { return a.startHeading < b.startHeading; });
  offsets_.assign(static_cast<std::size_t>(n) + 1, 0);
  std::size_t i = 0;
  for (int h = 0; h <= n; ++h) {
    while (i < primitives_.size() && primitives_[i].startHeading < h) ++i;
    offsets_[static_cast<std::size_t>(h)] = i;
  }
  if (n > 0) offsets_[static_cast<std::size_t>(n)] = primitives_.size();
}

std::span<const MotionPrimitive> MotionPrimitiveSet::primitivesFrom(int heading) const {
  const auto h = static_cast<std::size_t>(headings_.wrap(heading));
  return {primitives_.data() + offsets_[h], offsets_[h + 1] - offsets_[h]};
}

core::Status MotionPrimitiveSet::validate(double headingTolerance_rad) const {
  const std::string where = source.empty() ? std::string("primitive set") : source;
  if (!(resolution_m_ > 0) || !std::isfinite(resolution_m_))
    return core::makeError(where + ": resolution must be > 0, got " + std::to_string(resolution_m_));
  if (headings_.count() == 0) return core::makeError(where + ": no headings");
  for (int h = 0; h < headings_.count(); ++h)
    if (primitivesFrom(h).empty())
      return core::makeError(where + ": heading " + std::to_string(h) + " has no primitives (every heading needs at least one)");
  for (const MotionPrimitive& p : primitives_) {
    const std::string name = where + ": primitive " + std::to_string(p.id) + " (start heading " +
                             std::to_string(p.startHeading) + ")";
    if (p.poses.size() < 2)
      return core::makeError(name + ": expected at least 2 poses, got " + std::to_string(p.poses.size()));
    for (std::size_t i = 0; i < p.poses.size(); ++i) {
      const auto& q = p.poses[i];
      if (!std::isfinite(q.x) || !std::isfinite(q.y) || !std::isfinite(q.theta))
        return core::makeError(name + ": pose " + std::to_string(i) + " is not finite");
    }
    // Every pose near the start: within 4 x (the end offset + 8 cells), far more than any arc or
    // turn of a lattice primitive. A corrupt pose (x = -1e308) made the planner's swept-cell
    // rasterisation run without end (issue 19, found by scripts/mutate-cli.py).
    const double reach = 4.0 * (std::hypot(p.dx, p.dy) + 8.0) * resolution_m_;
    for (std::size_t i = 0; i < p.poses.size(); ++i)
      if (const double d = std::hypot(p.poses[i].x, p.poses[i].y); !(d <= reach))
        return core::makeError(name + ": pose " + std::to_string(i) + " (" + core::formatG(p.poses[i].x) + ", " +
                               core::formatG(p.poses[i].y) + ") is " + core::formatG(d) + " m from the start, expected at most 4 x (end "
                               "offset + 8 cells) = " + core::formatG(reach) + " m");
    const auto& first = p.poses.front();
    if (std::hypot(first.x, first.y) > 1e-3)
      return core::makeError(name + ": first pose expected at (0, 0), got (" + core::formatG(first.x) + ", " + core::formatG(first.y) + ")");
    const double startAngle = headings_.angle(p.startHeading);
    if (core::angleDistance(first.theta, startAngle) > headingTolerance_rad)
      return core::makeError(name + ": first pose heading expected " + core::formatG(startAngle) + " (bin " +
                             std::to_string(p.startHeading) + "), got " + core::formatG(first.theta));
    const auto& last = p.poses.back();
    const double ex = p.dx * resolution_m_;
    const double ey = p.dy * resolution_m_;
    if (std::hypot(last.x - ex, last.y - ey) > 1e-3)
      return core::makeError(name + ": last pose expected on the end offset (" + std::to_string(p.dx) + ", " +
                             std::to_string(p.dy) + ") cells = (" + core::formatG(ex) + ", " + core::formatG(ey) + ") m, got (" +
                             core::formatG(last.x) + ", " + core::formatG(last.y) + ")");
    const double endAngle = headings_.angle(p.endHeading);
    if (core::angleDistance(last.theta, endAngle) > headingTolerance_rad)
      return core::makeError(name + ": last pose heading expected " + core::formatG(endAngle) + " (end bin " +
                             std::to_string(p.endHeading) + ") within " + core::formatG(headingTolerance_rad) + " rad, got " +
                             core::formatG(last.theta));
    double length = 0.0;
    for (std::size_t i = 1; i < p.poses.size(); ++i) {
      const auto& a = p.poses[i - 1];
      const auto& b = p.poses[i];
      const double seg = std::hypot(b.x - a.x, b.y - a.y);
      length += seg;
      const double dtheta = core::angleDistance(b.theta, a.theta);
      // Heading continuity: a jump larger than the segment could turn at a tight radius, and
      // larger than a quarter turn between samples, means the poses are corrupt.
      if (dtheta > core::kPi / 2 + 1e-9)
        return core::makeError(name + ": heading jumps by " + core::formatG(dtheta) + " rad between poses " + std::to_string(i - 1) +
                               " and " + std::to_string(i) + " (expected continuous headings, at most pi/2 per step)");
    }
    if (std::fabs(length - p.length_m) > 1e-6 + 1e-6 * length)
      return core::makeError(name + ": stored length " + core::formatG(p.length_m) + " m disagrees with the poses' length " +
                             core::formatG(length) + " m");
    if (!(p.costMultiplier > 0) || !(p.costMultiplier <= 10000.0))
      return core::makeError(name + ": cost multiplier must be in (0, 10000], got " + core::formatG(p.costMultiplier));
  }
  return core::Ok{};
}

}  // namespace latnav::primitives
