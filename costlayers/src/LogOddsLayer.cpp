#include "latnav/costlayers/LogOddsLayer.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <new>

#if defined(__linux__)
#include <sys/mman.h>
#endif

#include "latnav/core/Format.hpp"
#include "latnav/costlayers/CloudReturns.hpp"

namespace latnav::costlayers {

namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
constexpr float kInf = std::numeric_limits<float>::infinity();

core::Error paramError(const char* key, const std::string& expected, double actual) {
  return core::makeError("log_odds parameter '" + std::string(key) + "': expected " + expected + ", got " + core::formatTrimmed(actual));
}

// Liang-Barsky: keeps the part of the segment with p * t <= q, t in [t0, t1].
inline bool clipEdge(double p, double q, double& t0, double& t1) {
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

inline int cellOf(double c, int maxIndex) {
  const int i = static_cast<int>(std::floor(c));
  return i < 0 ? 0 : (i > maxIndex ? maxIndex : i);
}

// Last row (along the minor axis) whose interior the span [lo, hi] reaches: ceil(hi) - 1, but
// never before floor(lo) (a span along a grid line belongs to the row above it).
inline int lastRow(double hi, int firstRow) {
  const int t = static_cast<int>(hi);  // hi >= 0 (clipped): truncation is floor
  const int r = t - (hi == static_cast<double>(t) ? 1 : 0);
  return r < firstRow ? firstRow : r;
}

constexpr std::int64_t kFixed = std::int64_t{1} << 32;
constexpr double kFixedOne = 4294967296.0;
// v >= 0 up to rounding; truncation keeps -1e-17 at 0.
inline std::int64_t toFixed(double v) { return static_cast<std::int64_t>(v * kFixedOne); }

template <typename Cell>
struct WalkArgs {
  Cell* cells;
  std::ptrdiff_t column, columnStep, sv;
  std::int64_t vIn, vOut, dv;
  int columns, vMax;
  float miss, floorLogOdds;
};

// The whole columns of one beam (see castGrid). Per column the minor coordinate spans
// [lo, hi] = [v_in, v_out] (rising) or [v_out, v_in] (falling): rows floor(lo) and, when
// ceil(hi) - 1 > floor(lo), the one above it. kClamp: rows clamped to [0, vMax] for beams
// along the bottom or top border.
template <bool kRising, bool kClamp, typename Cell>
std::uint64_t walkColumns(const WalkArgs<Cell>& w) {
  Cell* const cells = w.cells;
  const std::ptrdiff_t columnStep = w.columnStep, sv = w.sv;
  const std::int64_t dv = w.dv;
  const float miss = w.miss, floorLogOdds = w.floorLogOdds;
  const float missIf[2] = {0.0f, miss};
  std::ptrdiff_t column = w.column;
  std::int64_t vIn = w.vIn, vOut = w.vOut;
  std::uint64_t seconds = 0;
  // Prefetch the cell kAhead columns on: along y the next cells are a row (kilobytes) apart,
  // which the hardware prefetchers do not follow. Address arithmetic in integers: the cell may
  // lie past the beam's end or off the grid, and a prefetch never faults.
  constexpr int kAhead = 24;
  const std::uintptr_t base = reinterpret_cast<std::uintptr_t>(cells);
  const std::int64_t aheadDv = kAhead * dv;
  const std::ptrdiff_t aheadColumns = kAhead * columnStep;
  for (int k = 0; k < w.columns; ++k) {
    const std::ptrdiff_t ahead = column + aheadColumns + ((vOut + aheadDv) >> 32) * sv;
    __builtin_prefetch(reinterpret_cast<const void*>(base + static_cast<std::uintptr_t>(ahead) * sizeof(Cell)), 1);
    const std::int64_t lo = kRising ? vIn : vOut, hi = kRising ? vOut : vIn;
    std::int64_t r1 = lo >> 32;       // floor
    std::int64_t r2 = (hi - 1) >> 32;  // ceil - 1
    if constexpr (kClamp) {
      r1 = std::clamp<std::int64_t>(r1, 0, w.vMax);
      r2 = std::min<std::int64_t>(r2, w.vMax);
    }
    const std::uint32_t second = r2 > r1 ? 1u : 0u;
    Cell* const a = cells + column + r1 * sv;
    a->passes += 1;
    a->logOdds = std::max(a->logOdds + miss, floorLogOdds);
    // The row above, always: with nothing added when the beam does not reach it, an update that
    // leaves it as it is (log-odds never lie below floorLogOdds, and x + 0.0f == x). Always a
    // different cell from a, so its load never waits for a's store, and there is nothing to
    // select: the compiler made a branch of "a + (second ? sv : 0)", mispredicted on about a
    // third of the columns. The row above the top row is the storage's padding row.
    Cell* const b = a + sv;
    b->passes += second;
    b->logOdds = std::max(b->logOdds + missIf[second], floorLogOdds);
    seconds += second;
    vIn = vOut;
    vOut += dv;
    column += columnStep;
  }
  return static_cast<std::uint64_t>(w.columns) + seconds;
}

}  // namespace

core::Status LogOddsLayer::Params::validate() const {
  if (!(hitLogOdds > 0) || !std::isfinite(hitLogOdds)) return paramError("l_hit", "a finite log-odds > 0", hitLogOdds);
  if (!(missLogOdds < 0) || !std::isfinite(missLogOdds)) return paramError("l_miss", "a finite log-odds < 0", missLogOdds);
  if (!(minLogOdds < 0) || !std::isfinite(minLogOdds)) return paramError("clamp_min", "a finite log-odds < 0", minLogOdds);
  if (!(maxLogOdds > 0) || !std::isfinite(maxLogOdds)) return paramError("clamp_max", "a finite log-odds > 0", maxLogOdds);
  if (!std::isfinite(occupiedLogOdds)) return paramError("occupied_log_odds", "a finite log-odds", occupiedLogOdds);
  if (!(alpha > 0) || !std::isfinite(alpha)) return paramError("alpha", "a finite prior count > 0", alpha);
  if (!(lethalOpacity > 0 && lethalOpacity <= 1)) return paramError("lethal_opacity", "an opacity in (0, 1]", lethalOpacity);
  if (!(maxCost >= 0) || !std::isfinite(maxCost)) return paramError("max_cost", "a finite cost >= 0", maxCost);
  if (!(maxRange_m > 0)) return paramError("max_range_m", "a range in metres > 0", maxRange_m);
  if (!(clearingRange_m >= 0) || !std::isfinite(clearingRange_m))
    return paramError("clearing_range_m", "a finite range in metres >= 0", clearingRange_m);
  if (!std::isfinite(minZ_m)) return paramError("min_z_m", "a finite height in metres", minZ_m);
  if (!(maxZ_m >= minZ_m) || !std::isfinite(maxZ_m))
    return paramError("max_z_m", "a finite height in metres >= min_z_m (" + core::formatTrimmed(minZ_m) + ")", maxZ_m);
  return core::Ok{};
}

namespace detail {

namespace {
constexpr std::size_t kHugePage = std::size_t{2} << 20;
}

void HugePageBuffer::Free::operator()(void* p) const { std::free(p); }

void HugePageBuffer::reset(std::size_t bytes) {
  data_.reset();
  bytes_ = 0;
  if (bytes == 0) return;
  // Whole huge pages (aligned_alloc wants a multiple of the alignment); small grids stay small.
  const bool huge = bytes >= kHugePage;
  const std::size_t alignment = huge ? kHugePage : 64;
  const std::size_t rounded = (bytes + alignment - 1) / alignment * alignment;
  void* p = std::aligned_alloc(alignment, rounded);
  if (p == nullptr) throw std::bad_alloc();
#if defined(MADV_HUGEPAGE)
  // Advice only: 4 KiB pages work the same, slower (RayCastBenchmark NewVsOld: 0.79 of the old
  // walk's time with huge pages, 0.82 without, same run and load).
  if (huge) (void)madvise(p, rounded, MADV_HUGEPAGE);
#endif
  data_.reset(p);
  bytes_ = rounded;
  zero();
}

void HugePageBuffer::zero() {
  if (bytes_ != 0) std::memset(data_.get(), 0, bytes_);
}

}  // namespace detail

LogOddsLayer::LogOddsLayer(std::string name, const Params& params)
    : CostLayer(std::move(name), params.combine), params_(params) {}

// The zero bytes are the empty evidence: 0 hits, 0 passes, log-odds +0.0f.
static_assert(sizeof(float) == 4 && std::numeric_limits<float>::is_iec559);

void LogOddsLayer::allocate() {
  const std::size_t n = geometry_.cellCount();
  // One padding row above the top row: the column walk updates "the row above" unconditionally
  // (walkColumns), with a no-op where the beam does not reach it.
  cellBuffer_.reset((n + static_cast<std::size_t>(geometry_.width)) * sizeof(PassCell));
  hitBuffer_.reset(n * sizeof(std::uint32_t));
  cells_ = static_cast<PassCell*>(cellBuffer_.data());
  hits_ = static_cast<std::uint32_t*>(hitBuffer_.data());
}

core::Status LogOddsLayer::configure(const core::GridGeometry& geometry) {
  if (auto s = params_.validate(); !s) return s;
  if (geometry.width <= 0 || geometry.height <= 0)
    return core::makeError("log_odds: expected a grid of at least 1 x 1 cells, got " + std::to_string(geometry.width) +
                           " x " + std::to_string(geometry.height));
  if (!(geometry.resolution_m > 0) || !std::isfinite(geometry.resolution_m) || !std::isfinite(geometry.origin.x) ||
      !std::isfinite(geometry.origin.y))
    return core::makeError("log_odds: expected a finite resolution > 0 and a finite origin, got resolution " +
                           core::formatTrimmed(geometry.resolution_m));
  geometry_ = geometry;
  allocate();
  costs_ = core::CostGrid(geometry, kNaN);
  dirty_ = {};
  counters_ = {};
  return core::Ok{};
}

void LogOddsLayer::clearEvidence() {
  cellBuffer_.zero();
  hitBuffer_.zero();
  costs_.fill(kNaN);
  dirty_ = {};
  counters_ = {};
}

namespace {
// The documented cost (header) of a cell with these counts; inline so update() computes a whole
// window without a call per cell (costFor() is exported, so calls to it go through the PLT).
inline float cellCost(const LogOddsLayer::Params& params, std::uint32_t hitCount, std::uint32_t passCount) {
  if (hitCount == 0 && passCount == 0) return kNaN;
  const double a = params.alpha;
  const double h = hitCount;
  const double o = (h + a) / (h + static_cast<double>(passCount) + 2.0 * a);
  if (o >= static_cast<double>(params.lethalOpacity) && hitCount >= params.minHitsLethal) return kInf;
  return static_cast<float>(static_cast<double>(params.maxCost) * o);
}
}  // namespace

float LogOddsLayer::costFor(std::uint32_t hitCount, std::uint32_t passCount) const {
  return cellCost(params_, hitCount, passCount);
}

float LogOddsLayer::opacity(int x, int y) const {
  const CellEvidence c = cell(geometry_.index(x, y));
  if (c.hits == 0 && c.passes == 0) return kNaN;
  const double a = params_.alpha;
  return static_cast<float>((c.hits + a) / (static_cast<double>(c.hits) + c.passes + 2.0 * a));
}

void LogOddsLayer::update(const core::CostGrid& /*master*/, const CellWindow& window) {
  const CellWindow w = window.clipped(geometry_);
  // Every change of the counts grows the dirty window, and the costs were computed from the
  // counts everywhere else (all NaN = no counts after configure / clearEvidence): only the part
  // of the window that is dirty can differ.
  const CellWindow r{std::max(w.x0, dirty_.x0), std::max(w.y0, dirty_.y0), std::min(w.x1, dirty_.x1),
                     std::min(w.y1, dirty_.y1)};
  const Params p = params_;
  for (int y = r.y0; y < r.y1 && r.x0 < r.x1; ++y) {
    const std::size_t i0 = geometry_.index(r.x0, y);
    const std::uint32_t* h = hits_ + i0;
    const PassCell* e = cells_ + i0;
    float* out = &costs_(r.x0, y);
    for (int x = 0; x < r.x1 - r.x0; ++x) out[x] = cellCost(p, h[x], e[x].passes);
  }
  if (!w.empty() && w.x0 <= dirty_.x0 && w.y0 <= dirty_.y0 && w.x1 >= dirty_.x1 && w.y1 >= dirty_.y1) dirty_ = {};
}

core::Grid<CellEvidence> LogOddsLayer::evidence() const {
  core::Grid<CellEvidence> out(geometry_, CellEvidence{});
  for (std::size_t i = 0; i < out.size(); ++i) out[i] = cell(i);
  return out;
}

core::Grid<float> LogOddsLayer::logOddsGrid() const {
  core::Grid<float> out(geometry_, 0.0f);
  for (std::size_t i = 0; i < out.size(); ++i) out[i] = cells_[i].logOdds;
  return out;
}

core::Grid<std::uint8_t> LogOddsLayer::occupancy() const {
  core::Grid<std::uint8_t> out(geometry_, 0);
  const float threshold = params_.occupiedLogOdds;
  for (std::size_t i = 0; i < out.size(); ++i) {
    const PassCell& c = cells_[i];
    out[i] = (hits_[i] + c.passes > 0 && c.logOdds >= threshold) ? 1 : 0;
  }
  return out;
}

void LogOddsLayer::occupancyInto(core::Grid<std::uint8_t>& out, const CellWindow& window) const {
  const CellWindow w = window.clipped(geometry_);
  const float threshold = params_.occupiedLogOdds;
  for (int y = w.y0; y < w.y1; ++y)
    for (int x = w.x0; x < w.x1; ++x) {
      const std::size_t i = geometry_.index(x, y);
      const PassCell& c = cells_[i];
      out[i] = (hits_[i] + c.passes > 0 && c.logOdds >= threshold) ? 1 : 0;
    }
}

void LogOddsLayer::touch(int x0, int y0, int x1, int y1) {
  const CellWindow b{std::min(x0, x1), std::min(y0, y1), std::max(x0, x1) + 1, std::max(y0, y1) + 1};
  dirty_ = dirty_.empty() ? b
                          : CellWindow{std::min(dirty_.x0, b.x0), std::min(dirty_.y0, b.y0), std::max(dirty_.x1, b.x1),
                                       std::max(dirty_.y1, b.y1)};
}

// The hot path. The segment is walked column by column along its major axis u (x or y): in
// each column its minor coordinate v spans [v_in, v_out], so it crosses the interiors of rows
// floor(min) .. ceil(max) - 1: one or two cells, since |dv/du| <= 1. Both the first row and the
// row above it are updated without a branch (the row above with zero increments when the beam
// does not reach it), so the loop has no data-dependent branches, a known trip count and no
// allocation; v is 32.32 fixed point and the cell a few columns ahead is prefetched
// (walkColumns). The end column is done apart, because its end cell gets the hit instead of a
// pass. Measured (RayCastBenchmark, BM_IntegrateGeneratedLogNewVsOld, shared 2-core VM, CPU
// time): about 1.5 ns per cell on the generated 5,000-scan log, 0.76 of the time of the
// previous walk (whose "same cell again" select GCC compiled into a mispredicted branch, 12-byte
// cells on 4 KiB pages); without the prefetch it is 1.3 times slower than that walk.
void LogOddsLayer::castGrid(double x0, double y0, double x1, double y1, bool hit) {
  const int width = geometry_.width;
  const int height = geometry_.height;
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
    if (!(t1 > t0)) return;  // touches the grid in a point at most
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
  const std::ptrdiff_t su = xMajor ? 1 : width;  // index stride of one step along u
  const std::ptrdiff_t sv = xMajor ? width : 1;  // ... along v
  const int cu0 = cellOf(ua, uMax), cu1 = cellOf(ub, uMax);
  const int cv0 = cellOf(va, vMax), cv1 = cellOf(vb, vMax);
  if (xMajor) touch(cu0, cv0, cu1, cv1);
  else touch(cv0, cu0, cv1, cu1);
  // The end cell's hit count lives apart from the cells the walk prefetches: fetch it now, so
  // it has arrived when the walk gets there.
  const std::ptrdiff_t endIndex = static_cast<std::ptrdiff_t>(cu1) * su + static_cast<std::ptrdiff_t>(cv1) * sv;
  __builtin_prefetch(hits_ + endIndex, 1);

  PassCell* const cells = cells_;
  const float miss = params_.missLogOdds;
  const float floorLogOdds = params_.minLogOdds;
  const int step = cu1 >= cu0 ? 1 : -1;
  const int columns = (cu1 - cu0) * step;  // whole columns before the end column
  std::uint64_t visits = 0;
  double vIn = va;
  std::ptrdiff_t column = static_cast<std::ptrdiff_t>(cu0) * su;
  if (columns > 0) {
    // The minor coordinate at the column borders, in 32.32 fixed point: exact integer steps, an
    // exact test for "on a row border", a shift for floor.
    const double slope = (vb - va) / (ub - ua);
    const double firstBorder = static_cast<double>(cu0 + (step > 0 ? 1 : 0));
    const std::int64_t vStart = toFixed(va);
    const std::int64_t vFirst = toFixed(va + slope * (firstBorder - ua));
    const std::int64_t dv = static_cast<std::int64_t>(slope * step * kFixedOne);
    const std::int64_t vLast = vFirst + static_cast<std::int64_t>(columns - 1) * dv;
    const std::int64_t lo = std::min({vStart, vFirst, vLast}), hi = std::max({vStart, vFirst, vLast});
    // Rows stay in [0, vMax] unless the beam runs along the bottom or top border (clipped there).
    const bool inside = lo >= 0 && hi < (static_cast<std::int64_t>(vMax) + 1) * kFixed;
    const std::ptrdiff_t columnStep = step * su;
    const WalkArgs<PassCell> w{cells, column, columnStep, sv, vStart, vFirst, dv, columns, vMax, miss, floorLogOdds};
    if (dv >= 0) visits += inside ? walkColumns<true, false>(w) : walkColumns<true, true>(w);
    else visits += inside ? walkColumns<false, false>(w) : walkColumns<false, true>(w);
    vIn = static_cast<double>(vLast) / kFixedOne;
    column += static_cast<std::ptrdiff_t>(columns) * columnStep;
  }
  // End column: rows from where the beam enters to its end cell, which takes the hit.
  const double lo = std::min(vIn, vb), hi = std::max(vIn, vb);
  const int rA = std::min(std::min(static_cast<int>(lo), vMax), cv1);
  const int rB = std::max(std::min(lastRow(hi, rA), vMax), cv1);
  for (int r = rA; r <= rB; ++r) {
    if (r == cv1) continue;
    PassCell& c = cells[column + r * sv];
    c.passes += 1;
    c.logOdds = std::max(c.logOdds + miss, floorLogOdds);
    ++visits;
  }
  PassCell& e = cells[endIndex];
  if (hit) {
    hits_[endIndex] += 1;
    e.logOdds = std::min(e.logOdds + params_.hitLogOdds, params_.maxLogOdds);
  } else {
    e.passes += 1;
    e.logOdds = std::max(e.logOdds + miss, floorLogOdds);
  }
  ++visits;
  counters_.beams += 1;
  counters_.cellVisits += visits;
}

void LogOddsLayer::integrateBeam(core::Point2 from, core::Point2 to, bool hit) {
  if (cells_ == nullptr) return;
  if (!std::isfinite(from.x) || !std::isfinite(from.y) || !std::isfinite(to.x) || !std::isfinite(to.y)) return;
  // Divides like GridGeometry::worldToCell, so the end cell is the one it names.
  const auto& g = geometry_;
  const double r = g.resolution_m;
  castGrid((from.x - g.origin.x) / r, (from.y - g.origin.y) / r, (to.x - g.origin.x) / r, (to.y - g.origin.y) / r, hit);
}

namespace {
//! [m] no sensor reaches farther: a sensor farther from the grid than this is ignored.
constexpr double kMaxBeam_m = 1e6;

//! The distance from (sx, sy) to the nearest point of the grid (0 inside it).
double distanceToGrid(const core::GridGeometry& g, double sx, double sy) {
  const double x0 = g.origin.x, x1 = x0 + g.width * g.resolution_m;
  const double y0 = g.origin.y, y1 = y0 + g.height * g.resolution_m;
  return std::hypot(std::max({x0 - sx, 0.0, sx - x1}), std::max({y0 - sy, 0.0, sy - y1}));
}
}  // namespace

void LogOddsLayer::castFan(double sx, double sy, double firstAngle, double increment, const float* ranges,
                           std::size_t count, double rangeMax) {
  if (cells_ == nullptr || count == 0) return;
  const double maxRange = std::min(rangeMax, params_.maxRange_m);
  if (!(maxRange > 0)) return;
  const double clearLength = std::min(params_.clearingRange_m, maxRange);
  const auto& g = geometry_;
  // A sensor that no beam of the fan can bring to the grid changes nothing (and one 1e308 m
  // away would overflow the cell arithmetic): the nearest and farthest points of the grid.
  if (!(distanceToGrid(g, sx, sy) <= std::min(maxRange, kMaxBeam_m))) return;
  const double x0 = g.origin.x, x1 = x0 + g.width * g.resolution_m;
  const double y0 = g.origin.y, y1 = y0 + g.height * g.resolution_m;
  // Beams longer than the farthest corner leave the grid: cast to just beyond it, a pass.
  const double farthest =
      std::hypot(std::max(std::abs(sx - x0), std::abs(sx - x1)), std::max(std::abs(sy - y0), std::abs(sy - y1))) +
      g.resolution_m;
  const double inv = 1.0 / g.resolution_m;
  const double gx = (sx - g.origin.x) * inv, gy = (sy - g.origin.y) * inv;
  // Beam directions by rotation (two multiplications per beam instead of sin and cos); the
  // accumulated error after n beams is about n ulps, far below a cell.
  double c = std::cos(firstAngle), s = std::sin(firstAngle);
  const double ci = std::cos(increment), si = std::sin(increment);
  for (std::size_t i = 0; i < count; ++i) {
    const float r = ranges[i];
    const bool isReturn = r < maxRange;  // false for inf and nan
    if (!isReturn || r > 0.0f) {
      const double length = isReturn ? static_cast<double>(r) : clearLength;
      if (length > farthest) castGrid(gx, gy, gx + farthest * c * inv, gy + farthest * s * inv, false);
      else if (length > 0.0) castGrid(gx, gy, gx + length * c * inv, gy + length * s * inv, isReturn);
    }
    const double cn = c * ci - s * si;
    s = s * ci + c * si;
    c = cn;
  }
}

void LogOddsLayer::integrateScan(const io::LaserScan& scan) {
  const core::Pose2& p = scan.sensorPose;
  if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.theta) || !std::isfinite(scan.angleMin_rad) ||
      !std::isfinite(scan.angleIncrement_rad))
    return;
  castFan(p.x, p.y, p.theta + scan.angleMin_rad, scan.angleIncrement_rad, scan.ranges_m.data(), scan.ranges_m.size(),
          scan.rangeMax_m);
}

void LogOddsLayer::integratePointCloud(const io::PointCloud& cloud) {
  if (cells_ == nullptr) return;
  const core::Pose2& p = cloud.sensorPose;
  if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.theta)) return;
  const auto& g = geometry_;
  const double inv = 1.0 / g.resolution_m;
  const double gx = (p.x - g.origin.x) * inv, gy = (p.y - g.origin.y) * inv;
  const double maxRange = params_.maxRange_m;
  // As in castFan: a sensor whose returns cannot reach the grid changes nothing.
  if (!(distanceToGrid(g, p.x, p.y) <= std::min(maxRange, kMaxBeam_m))) return;
  const double clearLength = std::min(params_.clearingRange_m, maxRange);
  detail::forEachCloudReturn(cloud, params_, [&](double wx, double wy, double dx, double dy, double d) {
    if (d < maxRange) {
      castGrid(gx, gy, (wx - g.origin.x) * inv, (wy - g.origin.y) * inv, true);
    } else if (clearLength > 0.0) {
      const double k = clearLength / d * inv;
      castGrid(gx, gy, gx + dx * k, gy + dy * k, false);
    }
  });
}

}  // namespace latnav::costlayers
