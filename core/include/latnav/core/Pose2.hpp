#pragma once
//! Planar poses and angle helpers. World frame in metres, heading counter-clockwise from +x.
//!
//!   Pose2 p{1.0, 2.0, M_PI / 2};
//!   double d = normalizeAngle(p.theta - 3 * M_PI);  // in (-pi, pi]
#include <cmath>
#include <numbers>

namespace latnav::core {

inline constexpr double kPi = std::numbers::pi;
inline constexpr double kTwoPi = 2.0 * std::numbers::pi;

struct Point2 {
  double x = 0.0;  //!< [m]
  double y = 0.0;  //!< [m]
};

struct Pose2 {
  double x = 0.0;      //!< [m]
  double y = 0.0;      //!< [m]
  double theta = 0.0;  //!< [rad]
};

//! Angle in (-pi, pi].
inline double normalizeAngle(double a) {
  a = std::fmod(a, kTwoPi);
  if (a <= -kPi) a += kTwoPi;
  if (a > kPi) a -= kTwoPi;
  return a;
}

//! Angle in [0, 2 pi).
inline double normalizeAnglePositive(double a) {
  a = std::fmod(a, kTwoPi);
  if (a < 0) a += kTwoPi;
  if (a >= kTwoPi) a -= kTwoPi;
  return a;
}

//! Smallest absolute difference between two angles, in [0, pi].
inline double angleDistance(double a, double b) { return std::fabs(normalizeAngle(a - b)); }

inline double distance(const Point2& a, const Point2& b) { return std::hypot(a.x - b.x, a.y - b.y); }

}  // namespace latnav::core
