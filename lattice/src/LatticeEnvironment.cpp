#include "latnav/lattice/LatticeEnvironment.hpp"

#include <algorithm>
#include <cstdint>
#include <cmath>
#include <limits>
#include <map>
#include <set>

namespace latnav::lattice {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kSbplPi = 3.141592653589793;  // SBPL's PI_CONST

// SBPL's CONTXY2DISC: truncation, minus one for negative values.
int sbplContToDisc(double x, double cellSize) {
  return x >= 0 ? static_cast<int>(x / cellSize) : static_cast<int>(x / cellSize) - 1;
}
double sbplNormalize(double a) {
  if (std::fabs(a) > 2 * kSbplPi) a -= static_cast<int>(a / (2 * kSbplPi)) * 2 * kSbplPi;
  if (a < 0) a += 2 * kSbplPi;
  return a;
}
double sbplMinAngleDiff(double a, double b) {
  a = sbplNormalize(a);
  b = sbplNormalize(b);
  double d = std::fabs(a - b);
  if (d > kSbplPi) d = std::fabs(d - 2 * kSbplPi);
  return d;
}
double sbplAngle(const primitives::HeadingSet& h, int bin) {
  if (h.isUniform()) return bin * (2.0 * kSbplPi / h.count());
  return h.angle(bin);
}
}  // namespace

struct LatticeEnvironment::OffsetBounds {
  struct Bound {
    double lengthCost = 0.0;
    std::map<std::pair<int, int>, double> cells;  //!< cell -> weight (SBPL: presence; integral: mult * length)
  };
  std::map<std::pair<int, int>, Bound> byOffset;
  double minRate = kInf;  //!< the smallest length cost per metre of chord
};

namespace {

//! Every input create() refuses, with why.
core::Status checkInputs(const std::shared_ptr<const core::CostGrid>& grid, const primitives::MotionPrimitiveSetPtr& prims,
                         const core::Polygon& footprint, const CostMode& mode) {
  if (!grid) return core::makeError("lattice environment: no cost grid");
  if (!prims) return core::makeError("lattice environment: no primitive set");
  if (grid->width() <= 0 || grid->height() <= 0)
    return core::makeError("lattice environment: cost grid is empty (" + std::to_string(grid->width()) + " x " +
                           std::to_string(grid->height()) + " cells)");
  if (std::fabs(grid->resolution() - prims->resolution()) > 1e-9 * std::max(1.0, prims->resolution()))
    return core::makeError("lattice environment: grid resolution " + std::to_string(grid->resolution()) +
                           " m/cell differs from the primitive set's resolution " + std::to_string(prims->resolution()) +
                           " m/cell" + (prims->source.empty() ? "" : " (" + prims->source + ")"));
  if (prims->size() > 65535) return core::makeError("lattice environment: more than 65535 primitives");
  if (static_cast<double>(grid->width()) * grid->height() * prims->headingCount() > 4.0e9)
    return core::makeError("lattice environment: " + std::to_string(grid->width()) + " x " +
                           std::to_string(grid->height()) + " cells x " + std::to_string(prims->headingCount()) +
                           " headings exceeds 4e9 states");
  if (mode.kind == CostMode::Kind::Integral) {
    if (!(mode.integral.baseCostPerMeter > 0) || !std::isfinite(mode.integral.baseCostPerMeter))
      return core::makeError("integral cost mode: baseCostPerMeter must be > 0, got " +
                             std::to_string(mode.integral.baseCostPerMeter));
    if (!(mode.integral.turnInPlaceCostPerRad > 0) || !std::isfinite(mode.integral.turnInPlaceCostPerRad))
      return core::makeError("integral cost mode: turnInPlaceCostPerRad must be > 0, got " +
                             std::to_string(mode.integral.turnInPlaceCostPerRad));
  } else {
    if (!(mode.sbpl.nominalVelocity_mps > 0))
      return core::makeError("SBPL cost mode: nominal velocity must be > 0, got " +
                             std::to_string(mode.sbpl.nominalVelocity_mps));
    if (!(mode.sbpl.timeToTurn45_s > 0))
      return core::makeError("SBPL cost mode: time to turn 45 degrees must be > 0, got " +
                             std::to_string(mode.sbpl.timeToTurn45_s));
  }
  for (const float c : grid->values())
    if (std::isnan(c) || c < 0) return core::makeError("lattice environment: cost grid holds a NaN or negative cost");
  if (auto fits = checkFootprintFits(footprint, grid->geometry(), "lattice environment"); !fits) return fits.error();
  return core::Ok{};
}

}  // namespace

core::Expected<LatticeEnvironment> LatticeEnvironment::create(std::shared_ptr<const core::CostGrid> grid,
                                                              primitives::MotionPrimitiveSetPtr prims,
                                                              const core::Polygon& footprint, const CostMode& mode) {
  if (auto ok = checkInputs(grid, prims, footprint, mode); !ok) return ok.error();
  LatticeEnvironment env;
  env.grid_ = std::move(grid);
  env.primitives_ = std::move(prims);
  env.footprint_ = footprint;
  env.mode_ = mode;
  env.headingCount_ = env.primitives_->headingCount();
  env.width_ = env.grid_->width();
  env.height_ = env.grid_->height();
  const double res = env.primitives_->resolution();
  for (int h = 0; h < env.headingCount_; ++h)
    env.stateFootprints_.push_back(footprintCells(footprint, {0.0, 0.0, env.primitives_->headings().angle(h)}, res));
  env.actionOffsets_.assign(static_cast<std::size_t>(env.headingCount_) + 1, 0);
  OffsetBounds bounds;
  const auto& all = env.primitives_->all();
  for (std::size_t pi = 0; pi < all.size(); ++pi) env.addAction(pi, bounds);
  for (std::size_t h = 1; h < env.actionOffsets_.size(); ++h) env.actionOffsets_[h] += env.actionOffsets_[h - 1];
  env.indexIncomingActions();
  env.buildOffsetBounds(bounds);
  for (const CellOffset& c : env.centerCells_) env.centerFlat_.push_back(c.dy * env.width_ + c.dx);
  for (const CellOffset& c : env.footprintCellTable_) env.footprintFlat_.push_back(c.dy * env.width_ + c.dx);
  env.minCostPerMeter_ = std::isfinite(bounds.minRate) ? bounds.minRate : 0.0;
  env.minMultiplier_ = 1.0;
  for (const auto& p : all) env.minMultiplier_ = std::min(env.minMultiplier_, p.costMultiplier);
  return env;
}

void LatticeEnvironment::addAction(std::size_t index, OffsetBounds& bounds) {
  const double res = primitives_->resolution();
  const auto& headings = primitives_->headings();
  const bool sbpl = mode_.kind == CostMode::Kind::SbplCompatible;
  const core::Polygon& footprint = footprint_;
  const CostMode& mode = mode_;
  const auto& p = primitives_->all()[index];
  // A motion that goes nowhere costs nothing and would let the search loop: skip it.
  if (p.dx == 0 && p.dy == 0 && p.startHeading == p.endHeading) return;
  Action a;
  a.dx = p.dx;
  a.dy = p.dy;
  a.startHeading = p.startHeading;
  a.endHeading = p.endHeading;
  a.primitive = static_cast<std::uint16_t>(index);
  a.multiplier = p.costMultiplier;
  a.centerBegin = static_cast<std::uint32_t>(centerCells_.size());
  if (sbpl) {
    // SBPL: discretised intermediate poses, consecutive duplicates merged.
    bool first = true;
    CellOffset prev{};
    for (const auto& q : p.poses) {
      const CellOffset c{sbplContToDisc(q.x + res / 2.0, res), sbplContToDisc(q.y + res / 2.0, res)};
      if (first || !(c == prev))
        centerCells_.push_back(c), centerLengths_.push_back(0.0f),
            centerBins_.push_back(static_cast<std::uint16_t>(p.startHeading));
      prev = c;
      first = false;
    }
    double linear = 0.0;
    for (std::size_t i = 1; i < p.poses.size(); ++i) {
      const double dx = p.poses[i].x - p.poses[i - 1].x;
      const double dy = p.poses[i].y - p.poses[i - 1].y;
      linear += std::sqrt(dx * dx + dy * dy);
    }
    const double linearTime = linear / mode.sbpl.nominalVelocity_mps;
    const double angular = std::fabs(sbplMinAngleDiff(sbplAngle(headings, p.endHeading), sbplAngle(headings, p.startHeading)));
    const double angularTime = angular / ((kSbplPi / 4.0) / mode.sbpl.timeToTurn45_s);
    const int base = static_cast<int>(std::ceil(1000.0 * std::max(linearTime, angularTime)));
    a.baseCost = static_cast<double>(base) * static_cast<double>(static_cast<int>(p.costMultiplier));
  } else {
    for (const auto& cl : centerlineCells(p.poses, res)) {
      centerCells_.push_back(cl.cell);
      centerLengths_.push_back(static_cast<float>(cl.length_m));
      const bool moving = cl.direction.x != 0.0 || cl.direction.y != 0.0;
      centerBins_.push_back(static_cast<std::uint16_t>(
          moving ? headings.nearestBin(std::atan2(cl.direction.y, cl.direction.x)) : p.startHeading));
    }
    // In-place part of the turn: heading change not accounted for by driving.
    const double inPlace = p.length_m < 1e-9 ? p.turn_rad : 0.0;
    a.baseCost = p.costMultiplier * mode.integral.turnInPlaceCostPerRad * inPlace;
  }
  a.centerEnd = static_cast<std::uint32_t>(centerCells_.size());
  a.footprintBegin = static_cast<std::uint32_t>(footprintCellTable_.size());
  if (footprint.size() >= 3) {
    const auto swept = sweptCells(footprint, p.poses, res);
    const auto& startCells = stateFootprints_[static_cast<std::size_t>(p.startHeading)];
    for (const auto& c : swept)
      if (!std::binary_search(startCells.begin(), startCells.end(), c)) footprintCellTable_.push_back(c);
  }
  a.footprintEnd = static_cast<std::uint32_t>(footprintCellTable_.size());
  a.minX = std::min(0, a.dx);
  a.maxX = std::max(0, a.dx);
  a.minY = std::min(0, a.dy);
  a.maxY = std::max(0, a.dy);
  for (std::uint32_t i = a.centerBegin; i < a.centerEnd; ++i) {
    a.minX = std::min(a.minX, centerCells_[i].dx);
    a.maxX = std::max(a.maxX, centerCells_[i].dx);
    a.minY = std::min(a.minY, centerCells_[i].dy);
    a.maxY = std::max(a.maxY, centerCells_[i].dy);
  }
  for (std::uint32_t i = a.footprintBegin; i < a.footprintEnd; ++i) {
    a.minX = std::min(a.minX, footprintCellTable_[i].dx);
    a.maxX = std::max(a.maxX, footprintCellTable_[i].dx);
    a.minY = std::min(a.minY, footprintCellTable_[i].dy);
    a.maxY = std::max(a.maxY, footprintCellTable_[i].dy);
  }
  actions_.push_back(a);
  ++actionOffsets_[static_cast<std::size_t>(p.startHeading) + 1];

  if (a.dx != 0 || a.dy != 0) {
    const double chord = std::hypot(a.dx * res, a.dy * res);
    double lengthCost;
    // Cell -> weight for this primitive (SBPL: presence; Integral: mult * length in the cell).
    std::map<std::pair<int, int>, double> cells;
    for (std::uint32_t i = a.centerBegin; i < a.centerEnd; ++i) {
      auto& w = cells[{centerCells_[i].dx, centerCells_[i].dy}];
      w += sbpl ? 0.0 : p.costMultiplier * centerLengths_[i];
    }
    if (sbpl) {
      lengthCost = a.baseCost;
      // SBPL's cost also takes the source and end cells.
      cells[{0, 0}];
      cells[{a.dx, a.dy}];
    } else {
      lengthCost = p.costMultiplier * mode.integral.baseCostPerMeter * p.length_m;
    }
    bounds.minRate = std::min(bounds.minRate, lengthCost / chord);
    auto key = std::make_pair(a.dx, a.dy);
    auto it = bounds.byOffset.find(key);
    if (it == bounds.byOffset.end()) {
      bounds.byOffset[key] = {lengthCost, std::move(cells)};
    } else {
      it->second.lengthCost = std::min(it->second.lengthCost, lengthCost);
      // Keep only cells every primitive with this offset passes, at the smaller weight.
      std::map<std::pair<int, int>, double> common;
      for (const auto& [c, w] : it->second.cells) {
        auto f = cells.find(c);
        if (f != cells.end()) common[c] = std::min(w, f->second);
      }
      it->second.cells = std::move(common);
    }
  }
}

void LatticeEnvironment::indexIncomingActions() {
  incomingOffsets_.assign(static_cast<std::size_t>(headingCount_) + 1, 0);
  for (const Action& a : actions_) ++incomingOffsets_[static_cast<std::size_t>(a.endHeading) + 1];
  for (std::size_t h = 1; h < incomingOffsets_.size(); ++h) incomingOffsets_[h] += incomingOffsets_[h - 1];
  incoming_.assign(actions_.size(), 0);
  {
    std::vector<std::uint32_t> fill(incomingOffsets_.begin(), incomingOffsets_.end() - 1);
    for (std::uint32_t i = 0; i < actions_.size(); ++i)
      incoming_[fill[static_cast<std::size_t>(actions_[i].endHeading)]++] = i;
  }
}

void LatticeEnvironment::buildOffsetBounds(const OffsetBounds& bounds) {
  const bool sbpl = mode_.kind == CostMode::Kind::SbplCompatible;
  for (const auto& [key, off] : bounds.byOffset) {
    Offset o;
    o.dx = key.first;
    o.dy = key.second;
    o.lengthCost = off.lengthCost;
    o.cellBegin = static_cast<std::uint32_t>(offsetCells_.size());
    // At most kMaxBoundCells cells per offset keep the heuristic's Dijkstra cheap; any subset of
    // the common cells still gives a lower bound. Keep the end cell, the source cell and the
    // heaviest (Integral) or evenly spread (SBPL) others.
    constexpr std::size_t kMaxBoundCells = 6;
    std::vector<std::pair<std::pair<int, int>, double>> chosen(off.cells.begin(), off.cells.end());
    if (chosen.size() > kMaxBoundCells) {
      // A copy of the binding: clang 14 (the fuzz build's compiler) cannot capture a structured
      // binding in a lambda (C++20 P1091, clang 16).
      const std::pair<int, int> endOffset = key;
      auto endsFirst = [&](const auto& a, const auto& b) {
        auto rank = [&](const auto& c) {
          if (c.first == endOffset) return 0;
          if (c.first == std::make_pair(0, 0)) return 1;
          return 2;
        };
        if (rank(a) != rank(b)) return rank(a) < rank(b);
        return a.second > b.second;
      };
      if (sbpl) {
        std::vector<std::pair<std::pair<int, int>, double>> spread;
        for (const auto& c : chosen)
          if (c.first == key || c.first == std::make_pair(0, 0)) spread.push_back(c);
        std::vector<std::pair<std::pair<int, int>, double>> rest;
        for (const auto& c : chosen)
          if (!(c.first == key || c.first == std::make_pair(0, 0))) rest.push_back(c);
        const std::size_t want = kMaxBoundCells - spread.size();
        for (std::size_t k = 0; k < want && !rest.empty(); ++k) spread.push_back(rest[(k * rest.size()) / want]);
        chosen = std::move(spread);
      } else {
        std::sort(chosen.begin(), chosen.end(), endsFirst);
        chosen.resize(kMaxBoundCells);
      }
    }
    for (const auto& [c, w] : chosen) {
      float wf = static_cast<float>(w);
      if (static_cast<double>(wf) > w) wf = std::nextafter(wf, 0.0f);  // a bound must not round up
      offsetCells_.push_back({c.first, c.second, wf});
    }
    o.cellEnd = static_cast<std::uint32_t>(offsetCells_.size());
    offsets_.push_back(o);
  }
}

core::Status LatticeEnvironment::setLearnedActionCosts(const std::vector<double>& perPrimitive) {
  if (mode_.kind != CostMode::Kind::Integral)
    return core::makeError("learned per-primitive costs need the integral cost mode (SBPL-compatible costs are SBPL's)");
  if (!perPrimitive.empty() && perPrimitive.size() != primitives_->size())
    return core::makeError("learned per-primitive costs: expected " + std::to_string(primitives_->size()) +
                           " (one per primitive), got " + std::to_string(perPrimitive.size()));
  for (std::size_t i = 0; i < perPrimitive.size(); ++i)
    if (!(perPrimitive[i] >= 0.0) || !std::isfinite(perPrimitive[i]))
      return core::makeError("learned per-primitive costs: primitive " + std::to_string(i) +
                             ": expected a finite cost >= 0, got " + std::to_string(perPrimitive[i]));
  if (plannerBaseCost_.empty()) {
    plannerBaseCost_.reserve(actions_.size());
    for (const Action& a : actions_) plannerBaseCost_.push_back(a.baseCost);
  }
  for (std::size_t i = 0; i < actions_.size(); ++i)
    actions_[i].baseCost = plannerBaseCost_[i] + (perPrimitive.empty() ? 0.0 : perPrimitive[actions_[i].primitive]);
  return core::Ok{};
}

core::Status LatticeEnvironment::setHeadingCosts(std::shared_ptr<const std::vector<float>> costs) {
  if (!costs) {
    headingCosts_.reset();
    return core::Ok{};
  }
  if (mode_.kind != CostMode::Kind::Integral)
    return core::makeError("heading-dependent cell costs need the integral cost mode (SBPL-compatible costs are SBPL's)");
  const std::size_t want = static_cast<std::size_t>(headingCount_) * grid_->size();
  if (costs->size() != want)
    return core::makeError("heading-dependent cell costs: expected " + std::to_string(want) + " values (" +
                           std::to_string(headingCount_) + " headings x " + std::to_string(grid_->size()) +
                           " cells), got " + std::to_string(costs->size()));
  for (std::size_t i = 0; i < costs->size(); ++i)
    if (!((*costs)[i] >= 0.0f) || !std::isfinite((*costs)[i]))
      return core::makeError("heading-dependent cell costs: value " + std::to_string(i) + ": expected a finite cost >= 0, got " +
                             std::to_string((*costs)[i]));
  headingCosts_ = std::move(costs);
  return core::Ok{};
}

core::Status LatticeEnvironment::setCostGrid(std::shared_ptr<const core::CostGrid> grid) {
  if (!grid || !(grid->geometry() == grid_->geometry()))
    return core::makeError("lattice environment: new cost grid must have the same geometry as the old one");
  for (const float c : grid->values())
    if (std::isnan(c) || c < 0) return core::makeError("lattice environment: cost grid holds a NaN or negative cost");
  grid_ = std::move(grid);
  return core::Ok{};
}

std::vector<std::uint64_t> LatticeEnvironment::actionValidity() const {
  const std::size_t cells = grid_->size(), words = validityWords();
  std::vector<std::uint64_t> bits(cells * words, 0);
  if (mode_.kind != CostMode::Kind::Integral) {
    for (std::size_t ai = 0; ai < actions_.size(); ++ai)
      for (int y = 0; y < height_; ++y)
        for (int x = 0; x < width_; ++x)
          if (std::isfinite(actionCost(x, y, actions_[ai])))
            bits[(static_cast<std::size_t>(y) * width_ + x) * words + ai / 64] |= std::uint64_t{1} << (ai % 64);
    return bits;
  }
  // Integral: valid where the action's cells (centre line and swept footprint) are all inside the
  // map and finite: the free map eroded by the action's cells, a row at a time.
  const float* g = grid_->data();
  std::vector<std::uint8_t> freeCell(cells), ok(cells);
  for (std::size_t i = 0; i < cells; ++i) freeCell[i] = g[i] != std::numeric_limits<float>::infinity() ? 1 : 0;
  for (std::size_t ai = 0; ai < actions_.size(); ++ai) {
    const Action& a = actions_[ai];
    // Sources whose bounding box stays inside the map (where every cell of the action is).
    const int x0 = -a.minX, x1 = width_ - 1 - a.maxX, y0 = -a.minY, y1 = height_ - 1 - a.maxY;
    if (x0 > x1 || y0 > y1) continue;
    const std::size_t span = static_cast<std::size_t>(x1 - x0 + 1);
    for (int y = y0; y <= y1; ++y) std::fill_n(ok.data() + static_cast<std::size_t>(y) * width_ + x0, span, 1);
    const auto erode = [&](std::int32_t offset) {
      for (int y = y0; y <= y1; ++y) {
        const std::size_t row = static_cast<std::size_t>(y) * width_ + static_cast<std::size_t>(x0);
        std::uint8_t* o = ok.data() + row;
        const std::uint8_t* f = freeCell.data() + static_cast<std::ptrdiff_t>(row) + offset;
        for (std::size_t i = 0; i < span; ++i) o[i] &= f[i];
      }
    };
    for (std::uint32_t i = a.centerBegin; i < a.centerEnd; ++i) erode(centerFlat_[i]);
    for (std::uint32_t i = a.footprintBegin; i < a.footprintEnd; ++i) erode(footprintFlat_[i]);
    const std::uint64_t bit = std::uint64_t{1} << (ai % 64);
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) {
        const std::size_t c = static_cast<std::size_t>(y) * width_ + x;
        if (ok[c]) bits[c * words + ai / 64] |= bit;
        ok[c] = 0;
      }
  }
  return bits;
}

double LatticeEnvironment::turnCostLowerBound(int fromHeading, int toHeading) const {
  if (mode_.kind != CostMode::Kind::SbplCompatible) return 0.0;
  const auto& h = primitives_->headings();
  const double angle = sbplMinAngleDiff(sbplAngle(h, fromHeading), sbplAngle(h, toHeading));
  // Angular time in ms, cell factor >= 1; shaved by 1e-9 so rounding never overestimates.
  const double omega = (kSbplPi / 4.0) / mode_.sbpl.timeToTurn45_s;
  const double mult = std::max(1.0, std::floor(minMultiplier_));
  return std::max(0.0, 1000.0 * angle / omega * mult * (1.0 - 1e-9) - 1e-6);
}

bool LatticeEnvironment::stateValid(int x, int y, int heading) const {
  if (x < 0 || y < 0 || x >= width_ || y >= height_) return false;
  const float* g = grid_->data();
  const float centre = g[static_cast<std::size_t>(y) * width_ + x];
  if (mode_.kind == CostMode::Kind::SbplCompatible) {
    if (centre >= mode_.sbpl.obstacleThreshold || centre >= mode_.sbpl.inscribedThreshold) return false;
  } else if (!std::isfinite(centre)) {
    return false;
  }
  if (footprint_.size() < 3) return true;
  for (const CellOffset& c : stateFootprints_[static_cast<std::size_t>(heading)]) {
    const int cx = x + c.dx, cy = y + c.dy;
    if (cx < 0 || cy < 0 || cx >= width_ || cy >= height_) return false;
    const float v = g[static_cast<std::size_t>(cy) * width_ + cx];
    if (mode_.kind == CostMode::Kind::SbplCompatible ? v >= mode_.sbpl.obstacleThreshold : !std::isfinite(v)) return false;
  }
  return true;
}

}  // namespace latnav::lattice
