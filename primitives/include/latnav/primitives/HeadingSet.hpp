#pragma once
//! HeadingSet: the discrete headings of a lattice: any count, uniform (2 pi k / n) or an explicit
//! table such as the grid-aligned non-uniform set SBPL and Nav2 use (atan2(1, 2), pi/4, ...).
//!
//!   HeadingSet h = HeadingSet::gridAligned16();
//!   int bin = h.nearestBin(0.47);   // 1
//!   double a = h.angle(bin);        // 0.4636...
#include <vector>

#include "latnav/core/Expected.hpp"

namespace latnav::primitives {

class HeadingSet {
 public:
  HeadingSet() = default;
  static HeadingSet uniform(int count);
  //! The angles of lattice directions; count must be a multiple of 8 (8: the compass
  //! directions; 16: adds atan2(1,2) and its mirror images; 32: atan2(1,4), atan2(1,2),
  //! atan2(3,4) per octant: atan2(j, count/8), j = 0..count/8-1, mirrored).
  static core::Expected<HeadingSet> gridAligned(int count);
  static HeadingSet gridAligned16() { return gridAligned(16).value(); }
  //! Angles in [0, 2 pi), strictly increasing. Errors say which entry is out of order.
  static core::Expected<HeadingSet> fromAngles(std::vector<double> angles);

  int count() const { return static_cast<int>(angles_.size()); }
  double angle(int bin) const { return angles_[static_cast<std::size_t>(wrap(bin))]; }
  const std::vector<double>& angles() const { return angles_; }
  bool isUniform() const { return uniform_; }
  //! Bin whose angle is nearest to `theta` (any real angle).
  int nearestBin(double theta) const;
  int wrap(int bin) const {
    const int n = count();
    int b = bin % n;
    return b < 0 ? b + n : b;
  }
  bool operator==(const HeadingSet& o) const { return angles_ == o.angles_; }

 private:
  std::vector<double> angles_;
  bool uniform_ = false;
};

}  // namespace latnav::primitives
