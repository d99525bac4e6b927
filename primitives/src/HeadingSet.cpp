#include "latnav/primitives/HeadingSet.hpp"

#include <algorithm>
#include <cmath>
#include <iterator>

#include "latnav/core/Pose2.hpp"

namespace latnav::primitives {

using core::kPi;
using core::kTwoPi;

HeadingSet HeadingSet::uniform(int count) {
  HeadingSet h;
  h.uniform_ = true;
  h.angles_.reserve(static_cast<std::size_t>(count));
  for (int i = 0; i < count; ++i) h.angles_.push_back(kTwoPi * i / count);
  return h;
}

core::Expected<HeadingSet> HeadingSet::gridAligned(int count) {
  if (count < 8 || count % 8 != 0)
    return core::makeError("grid-aligned headings: count must be a positive multiple of 8, got " + std::to_string(count));
  // First octant [0, pi/4): the lattice directions (k, j), j = 0..k-1, with k = count / 8.
  const int k = count / 8;
  std::vector<double> octant;
  for (int j = 0; j < k; ++j) octant.push_back(std::atan2(static_cast<double>(j), static_cast<double>(k)));
  std::vector<double> quadrant = octant;
  quadrant.push_back(kPi / 4);
  for (int j = k - 1; j >= 1; --j) quadrant.push_back(kPi / 2 - octant[static_cast<std::size_t>(j)]);
  std::vector<double> angles;
  for (int q = 0; q < 4; ++q)
    for (double a : quadrant) angles.push_back(a + q * kPi / 2);
  // Eight headings are the compass directions: that set is also uniform.
  return fromAngles(std::move(angles));
}

core::Expected<HeadingSet> HeadingSet::fromAngles(std::vector<double> angles) {
  if (angles.empty()) return core::makeError("heading table is empty");
  for (std::size_t i = 0; i < angles.size(); ++i) {
    if (!std::isfinite(angles[i]) || angles[i] < -1e-9 || angles[i] >= kTwoPi + 1e-9)
      return core::makeError("heading " + std::to_string(i) + ": expected an angle in [0, 2pi), got " +
                             std::to_string(angles[i]));
    if (i > 0 && angles[i] <= angles[i - 1])
      return core::makeError("heading " + std::to_string(i) + ": angles must increase, got " +
                             std::to_string(angles[i]) + " after " + std::to_string(angles[i - 1]));
  }
  HeadingSet h;
  const int n = static_cast<int>(angles.size());
  bool uniform = true;
  for (int i = 0; i < n; ++i)
    if (std::fabs(angles[static_cast<std::size_t>(i)] - kTwoPi * i / n) > 1e-6) uniform = false;
  h.uniform_ = uniform;
  h.angles_ = std::move(angles);
  return h;
}

int HeadingSet::nearestBin(double theta) const {
  const double t = core::normalizeAnglePositive(theta);
  if (uniform_) {
    const int n = count();
    return wrap(static_cast<int>(std::floor(t / (kTwoPi / n) + 0.5)));
  }
  int best = 0;
  double bestDist = 1e9;
  for (int i = 0; i < count(); ++i) {
    const double d = core::angleDistance(t, angles_[static_cast<std::size_t>(i)]);
    if (d < bestDist - 1e-12) {
      bestDist = d;
      best = i;
    }
  }
  return best;
}

}  // namespace latnav::primitives
