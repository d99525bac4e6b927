#pragma once
// The log-odds layer's scan integration as it was before the split per-cell storage (commit
// 643ef67): 12-byte interleaved CellEvidence cells, the same column walk. Kept here, frozen, as
// the in-run reference of RayCastBenchmark: BM_IntegrateGeneratedLog reports its time as a
// ratio to BM_ReferenceIntegrateGeneratedLogOld measured in the same run. Not a library API.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "latnav/core/Grid.hpp"
#include "latnav/costlayers/LogOddsLayer.hpp"
#include "latnav/io/ScanLog.hpp"

namespace latnav::bench {

class ReferenceLogOddsLayer {
 public:
  struct Cell {
    std::uint32_t hits = 0;
    std::uint32_t passes = 0;
    float logOdds = 0.0f;
  };

  ReferenceLogOddsLayer(const core::GridGeometry& g, const costlayers::LogOddsLayer::Params& p)
      : params_(p), cells_(g, Cell{}) {}
  void clearEvidence() {
    cells_.fill(Cell{});
    beams_ = visits_ = 0;
  }
  const core::Grid<Cell>& cells() const { return cells_; }
  std::uint64_t cellVisits() const { return visits_; }
  std::uint64_t beams() const { return beams_; }

  void integrateScan(const io::LaserScan& scan) {
    const core::Pose2& p = scan.sensorPose;
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.theta) || !std::isfinite(scan.angleMin_rad) ||
        !std::isfinite(scan.angleIncrement_rad))
      return;
    castFan(p.x, p.y, p.theta + scan.angleMin_rad, scan.angleIncrement_rad, scan.ranges_m.data(), scan.ranges_m.size(),
            scan.rangeMax_m);
  }

 private:
  static bool clipEdge(double p, double q, double& t0, double& t1) {
    if (p == 0.0) return q >= 0.0;
    const double r = q / p;
    if (p < 0.0) {
      if (r > t1) return false;
      if (r > t0) t0 = r;
    } else {
      if (r < t0) return false;
      if (r < t1) t1 = r;
    }
    return true;
  }
  static int cellOf(double c, int maxIndex) {
    const int i = static_cast<int>(std::floor(c));
    return i < 0 ? 0 : (i > maxIndex ? maxIndex : i);
  }
  static int lastRow(double hi, int firstRow) {
    const int t = static_cast<int>(hi);
    const int r = t - (hi == static_cast<double>(t) ? 1 : 0);
    return r < firstRow ? firstRow : r;
  }
  static constexpr std::int64_t kFixed = std::int64_t{1} << 32;
  static constexpr double kFixedOne = 4294967296.0;
  static std::int64_t toFixed(double v) { return static_cast<std::int64_t>(v * kFixedOne); }

  struct WalkArgs {
    Cell* cells;
    std::ptrdiff_t column, columnStep, sv;
    std::int64_t vIn, vOut, dv;
    int columns, vMax;
    float miss, floorLogOdds;
  };

  template <bool kRising, bool kClamp>
  static std::uint64_t walkColumns(const WalkArgs& w) {
    Cell* const cells = w.cells;
    const std::ptrdiff_t columnStep = w.columnStep, sv = w.sv;
    const std::int64_t dv = w.dv;
    const float miss = w.miss, floorLogOdds = w.floorLogOdds;
    const float missIf[2] = {0.0f, miss};
    std::ptrdiff_t column = w.column;
    std::int64_t vIn = w.vIn, vOut = w.vOut;
    std::uint64_t seconds = 0;
    constexpr int kAhead = 24;
    const std::uintptr_t base = reinterpret_cast<std::uintptr_t>(cells);
    const std::int64_t aheadDv = kAhead * dv;
    const std::ptrdiff_t aheadColumns = kAhead * columnStep;
    for (int k = 0; k < w.columns; ++k) {
      const std::ptrdiff_t ahead = column + aheadColumns + ((vOut + aheadDv) >> 32) * sv;
      __builtin_prefetch(reinterpret_cast<const void*>(base + static_cast<std::uintptr_t>(ahead) * sizeof(Cell)), 1);
      const std::int64_t lo = kRising ? vIn : vOut, hi = kRising ? vOut : vIn;
      std::int64_t r1 = lo >> 32;
      std::int64_t r2 = (hi - 1) >> 32;
      if constexpr (kClamp) {
        r1 = std::clamp<std::int64_t>(r1, 0, w.vMax);
        r2 = std::min<std::int64_t>(r2, w.vMax);
      }
      const std::uint32_t second = r2 > r1 ? 1u : 0u;
      Cell* const a = cells + column + r1 * sv;
      a->passes += 1;
      a->logOdds = std::max(a->logOdds + miss, floorLogOdds);
      Cell* const b = a + (second != 0 ? sv : 0);
      b->passes += second;
      b->logOdds = std::max(b->logOdds + missIf[second], floorLogOdds);
      seconds += second;
      vIn = vOut;
      vOut += dv;
      column += columnStep;
    }
    return static_cast<std::uint64_t>(w.columns) + seconds;
  }

  void castGrid(double x0, double y0, double x1, double y1, bool hit) {
    const int width = cells_.width();
    const int height = cells_.height();
    const double fw = width, fh = height;
    const bool startInside = x0 >= 0.0 && x0 < fw && y0 >= 0.0 && y0 < fh;
    const bool endInside = x1 >= 0.0 && x1 < fw && y1 >= 0.0 && y1 < fh;
    hit = hit && endInside;
    double ax = x0, ay = y0, bx = x1, by = y1;
    if (!startInside || !endInside) {
      const double dx = x1 - x0, dy = y1 - y0;
      double t0 = 0.0, t1 = 1.0;
      if (!clipEdge(-dx, x0, t0, t1) || !clipEdge(dx, fw - x0, t0, t1) || !clipEdge(-dy, y0, t0, t1) ||
          !clipEdge(dy, fh - y0, t0, t1))
        return;
      if (!(t1 > t0)) return;
      if (!startInside) {
        ax = x0 + t0 * dx;
        ay = y0 + t0 * dy;
      }
      if (!endInside) {
        bx = x0 + t1 * dx;
        by = y0 + t1 * dy;
      }
    }
    const bool xMajor = std::fabs(bx - ax) >= std::fabs(by - ay);
    const double ua = xMajor ? ax : ay, va = xMajor ? ay : ax;
    const double ub = xMajor ? bx : by, vb = xMajor ? by : bx;
    const int uMax = (xMajor ? width : height) - 1;
    const int vMax = (xMajor ? height : width) - 1;
    const std::ptrdiff_t su = xMajor ? 1 : width;
    const std::ptrdiff_t sv = xMajor ? width : 1;
    const int cu0 = cellOf(ua, uMax), cu1 = cellOf(ub, uMax);
    const int cv1 = cellOf(vb, vMax);
    Cell* const cells = cells_.data();
    const float miss = params_.missLogOdds;
    const float floorLogOdds = params_.minLogOdds;
    const int step = cu1 >= cu0 ? 1 : -1;
    const int columns = (cu1 - cu0) * step;
    std::uint64_t visits = 0;
    double vIn = va;
    std::ptrdiff_t column = static_cast<std::ptrdiff_t>(cu0) * su;
    if (columns > 0) {
      const double slope = (vb - va) / (ub - ua);
      const double firstBorder = static_cast<double>(cu0 + (step > 0 ? 1 : 0));
      const std::int64_t vStart = toFixed(va);
      const std::int64_t vFirst = toFixed(va + slope * (firstBorder - ua));
      const std::int64_t dv = static_cast<std::int64_t>(slope * step * kFixedOne);
      const std::int64_t vLast = vFirst + static_cast<std::int64_t>(columns - 1) * dv;
      const std::int64_t lo = std::min({vStart, vFirst, vLast}), hi = std::max({vStart, vFirst, vLast});
      const bool inside = lo >= 0 && hi < (static_cast<std::int64_t>(vMax) + 1) * kFixed;
      const std::ptrdiff_t columnStep = step * su;
      const WalkArgs w{cells, column, columnStep, sv, vStart, vFirst, dv, columns, vMax, miss, floorLogOdds};
      if (dv >= 0) visits += inside ? walkColumns<true, false>(w) : walkColumns<true, true>(w);
      else visits += inside ? walkColumns<false, false>(w) : walkColumns<false, true>(w);
      vIn = static_cast<double>(vLast) / kFixedOne;
      column += static_cast<std::ptrdiff_t>(columns) * columnStep;
    }
    const double lo = std::min(vIn, vb), hi = std::max(vIn, vb);
    const int rA = std::min(std::min(static_cast<int>(lo), vMax), cv1);
    const int rB = std::max(std::min(lastRow(hi, rA), vMax), cv1);
    for (int r = rA; r <= rB; ++r) {
      if (r == cv1) continue;
      Cell& c = cells[column + r * sv];
      c.passes += 1;
      c.logOdds = std::max(c.logOdds + miss, floorLogOdds);
      ++visits;
    }
    Cell& e = cells[column + cv1 * sv];
    if (hit) {
      e.hits += 1;
      e.logOdds = std::min(e.logOdds + params_.hitLogOdds, params_.maxLogOdds);
    } else {
      e.passes += 1;
      e.logOdds = std::max(e.logOdds + miss, floorLogOdds);
    }
    ++visits;
    beams_ += 1;
    visits_ += visits;
  }

  void castFan(double sx, double sy, double firstAngle, double increment, const float* ranges, std::size_t count,
               double rangeMax) {
    if (cells_.size() == 0 || count == 0) return;
    const double maxRange = std::min(rangeMax, params_.maxRange_m);
    if (!(maxRange > 0)) return;
    const double clearLength = std::min(params_.clearingRange_m, maxRange);
    const auto& g = cells_.geometry();
    const double inv = 1.0 / g.resolution_m;
    const double gx = (sx - g.origin.x) * inv, gy = (sy - g.origin.y) * inv;
    double c = std::cos(firstAngle), s = std::sin(firstAngle);
    const double ci = std::cos(increment), si = std::sin(increment);
    for (std::size_t i = 0; i < count; ++i) {
      const float r = ranges[i];
      const bool isReturn = r < maxRange;
      if (!isReturn || r > 0.0f) {
        const double length = isReturn ? static_cast<double>(r) : clearLength;
        if (length > 0.0) castGrid(gx, gy, gx + length * c * inv, gy + length * s * inv, isReturn);
      }
      const double cn = c * ci - s * si;
      s = s * ci + c * si;
      c = cn;
    }
  }

  costlayers::LogOddsLayer::Params params_;
  core::Grid<Cell> cells_;
  std::uint64_t beams_ = 0, visits_ = 0;
};

}  // namespace latnav::bench
