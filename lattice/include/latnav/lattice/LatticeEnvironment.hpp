#pragma once
//! LatticeEnvironment: the x-y-heading state lattice over a float cost grid: primitives turned
//! into actions with precomputed cells, and the edge cost of each action at each cell.
//!
//! Two cost modes:
//!  - Integral (every profile uses it): cost = multiplier * (sum over the centre line's cells of
//!    (baseCostPerMeter + cell cost) * length in cell [m] + turnInPlaceCostPerRad * in-place
//!    turn [rad]); the footprint's swept cells must not be lethal (+inf).
//!  - SbplCompatible: SBPL's x-y-theta environment exactly (integer time-based base cost times
//!    (max cell cost + 1) over the discretised intermediate poses, source and end cell; obsthresh,
//!    inscribed and possibly-circumscribed rules), so results compare 1:1 with SBPL.
//!
//!   auto env = LatticeEnvironment::create(grid, primitives, footprint, CostMode::integral()).value();
//!   double c = env.actionCost(x, y, actionIndex);   // +inf when invalid
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "latnav/core/Expected.hpp"
#include "latnav/core/Grid.hpp"
#include "latnav/core/Polygon.hpp"
#include "latnav/lattice/FootprintCells.hpp"
#include "latnav/primitives/MotionPrimitiveSet.hpp"

namespace latnav::lattice {

struct SbplCostParams {
  float obstacleThreshold = 1.0f;             //!< obsthresh: cell >= this is an obstacle
  float inscribedThreshold = 1.0f;            //!< cost_inscribed_thresh
  float possiblyCircumscribedThreshold = 0.0f;  //!< cost_possibly_circumscribed_thresh
  double nominalVelocity_mps = 1.0;           //!< nominalvel(mpersecs)
  double timeToTurn45_s = 2.0;                //!< timetoturn45degsinplace(secs)
};

struct IntegralCostParams {
  double baseCostPerMeter = 1.0;       //!< > 0, so no edge is free
  double turnInPlaceCostPerRad = 1.0;  //!< > 0
};

struct CostMode {
  enum class Kind { Integral, SbplCompatible };
  Kind kind = Kind::Integral;
  IntegralCostParams integral{};
  SbplCostParams sbpl{};
  static CostMode integralMode(IntegralCostParams p = {}) { return {Kind::Integral, p, {}}; }
  static CostMode sbplMode(SbplCostParams p) { return {Kind::SbplCompatible, {}, p}; }
};

//! One primitive from one start heading, ready for the search. Cells index into the tables of
//! the environment; the bounding box lets the hot loop skip per-cell bounds checks.
struct Action {
  int dx = 0, dy = 0;
  int startHeading = 0, endHeading = 0;
  std::uint16_t primitive = 0;  //!< index into MotionPrimitiveSet::all()
  double baseCost = 0.0;        //!< SBPL: integer base cost; Integral: multiplier * in-place turn cost
  double multiplier = 1.0;      //!< Integral: primitive cost multiplier
  std::uint32_t centerBegin = 0, centerEnd = 0;        //!< centre cells (Integral: with lengths; SBPL: discretised poses)
  std::uint32_t footprintBegin = 0, footprintEnd = 0;  //!< swept footprint cells
  int minX = 0, maxX = 0, minY = 0, maxY = 0;          //!< bounding box of every cell offset
};

class LatticeEnvironment {
 public:
  static core::Expected<LatticeEnvironment> create(std::shared_ptr<const core::CostGrid> grid,
                                                   primitives::MotionPrimitiveSetPtr primitives,
                                                   const core::Polygon& footprint, const CostMode& mode);

  //! Replaces the cost grid (same geometry), keeping the precomputed actions.
  core::Status setCostGrid(std::shared_ptr<const core::CostGrid> grid);
  //! Adds a cost per primitive (index into primitives().all(); finite, >= 0) to every action of
  //! it, replacing what an earlier call added; empty: none. A lattice behaviour's learned terms
  //! (learn::IocRewardLayer::primitiveCosts). Integral mode only. Costs only grow, so every
  //! heuristic's lower bound stays one.
  core::Status setLearnedActionCosts(const std::vector<double>& perPrimitive);
  //! Direction-dependent cell costs (issue 23: a lattice behaviour's heading features, e.g. the
  //! wrong side of the road): costs[b * cells + c] [per metre, finite, >= 0] is added to cell
  //! c's cost where an action's centre line crosses it travelling in heading bin b
  //! (centerTravelBins). Size headingCount() x the grid's cells; nullptr: none. Integral mode
  //! only. Costs only grow, so every heuristic's lower bound stays one.
  core::Status setHeadingCosts(std::shared_ptr<const std::vector<float>> costs);
  const std::shared_ptr<const std::vector<float>>& headingCosts() const { return headingCosts_; }

  const core::CostGrid& grid() const { return *grid_; }
  const core::GridGeometry& geometry() const { return grid_->geometry(); }
  const primitives::MotionPrimitiveSet& primitives() const { return *primitives_; }
  const primitives::MotionPrimitiveSetPtr& primitivesPtr() const { return primitives_; }
  const core::Polygon& footprint() const { return footprint_; }
  const CostMode& mode() const { return mode_; }
  int headingCount() const { return headingCount_; }
  int width() const { return width_; }
  int height() const { return height_; }

  //! Actions from a heading: indices [actionBegin(h), actionBegin(h + 1)).
  std::uint32_t actionBegin(int heading) const { return actionOffsets_[static_cast<std::size_t>(heading)]; }
  const Action& action(std::uint32_t i) const { return actions_[i]; }
  //! Actions ending in a heading (for backward search): incomingAction(k) for k in
  //! [incomingBegin(h), incomingBegin(h + 1)).
  std::uint32_t incomingBegin(int heading) const { return incomingOffsets_[static_cast<std::size_t>(heading)]; }
  std::uint32_t incomingAction(std::uint32_t k) const { return incoming_[k]; }
  const std::vector<Action>& actions() const { return actions_; }
  //! The centre line's cells of an action (offsets from its source cell) and, in Integral mode,
  //! the primitive's length in each [m] (what integralCost weighs the cell costs by).
  std::span<const CellOffset> centerCells(const Action& a) const {
    return {centerCells_.data() + a.centerBegin, a.centerEnd - a.centerBegin};
  }
  std::span<const float> centerLengths(const Action& a) const {
    return {centerLengths_.data() + a.centerBegin, a.centerEnd - a.centerBegin};
  }
  //! Per centre cell of an action: the heading bin of travel there (the direction the centre
  //! line crosses the cell, backwards for reverse primitives; the start heading's where it has
  //! no length). Integral mode; SBPL mode: the start heading.
  std::span<const std::uint16_t> centerTravelBins(const Action& a) const {
    return {centerBins_.data() + a.centerBegin, a.centerEnd - a.centerBegin};
  }

  //! Cost of taking action `a` from cell (x, y); +inf when it leaves the map or collides.
  [[gnu::always_inline]] double actionCost(int x, int y, const Action& a) const {
    return mode_.kind == CostMode::Kind::Integral ? integralCost(x, y, a) : sbplCost(x, y, a);
  }
  //! Which actions are valid from which cells, for callers that cost the same actions many times
  //! (the lattice learner): per cell, validityWords() words with bit ai % 64 of word ai / 64 set
  //! when actionCost(x, y, action(ai)) is finite, at bits[cell * validityWords() + ai / 64]
  //! (cell = y * width + x). Integral mode: the free cells eroded by each action's centre and
  //! footprint cells (no per-call cost sums); SBPL mode: actionCost itself. Costs grid cells x
  //! actions x cells per action byte operations; the learned terms and heading costs (always
  //! finite) do not change it, setCostGrid does.
  std::vector<std::uint64_t> actionValidity() const;
  std::size_t validityWords() const { return (actions_.size() + 63) / 64; }
  //! Whether the footprint at (x, y, heading) is free (Integral: no lethal cell; SBPL: below
  //! obsthresh, and the centre cell below the inscribed threshold).
  bool stateValid(int x, int y, int heading) const;

  //! Lower bound on the cost of turning from one heading to another along any path (SBPL:
  //! every action costs at least its angular time; Integral: 0, arcs turn for free).
  double turnCostLowerBound(int fromHeading, int toHeading) const;

  //! Lower bound on the cost per metre of any motion (for the Euclidean heuristic).
  double minCostPerMeter() const { return minCostPerMeter_; }

  //! Distinct (dx, dy) of moving actions with a lower bound on their cost, for the 2D heuristic:
  //! edge lower bound = lengthCost + cellCostFactor * f(source cell, end cell) (see Heuristic).
  //! Cells common to every primitive with the offset enter the bound: SBPL takes their maximum
  //! cost, Integral sums cost x (minimum multiplier x minimum length in the cell).
  struct Offset {
    int dx = 0, dy = 0;
    double lengthCost = 0.0;  //!< Integral: min over primitives of mult * base * length; SBPL: min integer base cost
    std::uint32_t cellBegin = 0, cellEnd = 0;  //!< into offsetCells()
  };
  struct WeightedCell {
    int dx = 0, dy = 0;
    float weight = 0.0f;  //!< Integral: min mult * min length in the cell [m]; SBPL: unused
  };
  const std::vector<Offset>& offsets() const { return offsets_; }
  const std::vector<WeightedCell>& offsetCells() const { return offsetCells_; }

 private:
  LatticeEnvironment() = default;
  double integralCost(int x, int y, const Action& a) const;
  double sbplCost(int x, int y, const Action& a) const;
  bool inside(int x, int y, const Action& a) const {
    return x + a.minX >= 0 && y + a.minY >= 0 && x + a.maxX < width_ && y + a.maxY < height_;
  }
  // The steps of create(), in order.
  struct OffsetBounds;  //!< per (dx, dy): the cells every primitive with that offset passes
  //! The action of primitive `index` (its centre cells, swept footprint cells and extent), and
  //! what it adds to the bounds of its offset.
  void addAction(std::size_t index, OffsetBounds& bounds);
  void indexIncomingActions();
  //! The heuristic's per-offset cost bounds from what addAction gathered.
  void buildOffsetBounds(const OffsetBounds& bounds);

  std::shared_ptr<const core::CostGrid> grid_;
  primitives::MotionPrimitiveSetPtr primitives_;
  core::Polygon footprint_;
  CostMode mode_;
  int headingCount_ = 0, width_ = 0, height_ = 0;
  std::vector<Action> actions_;
  std::vector<std::uint32_t> actionOffsets_;
  std::vector<std::uint32_t> incoming_, incomingOffsets_;
  std::vector<CellOffset> centerCells_;
  std::vector<float> centerLengths_;
  std::vector<std::uint16_t> centerBins_;
  std::shared_ptr<const std::vector<float>> headingCosts_;
  std::vector<CellOffset> footprintCellTable_;
  // The same offsets as flat index offsets (dy * width + dx), for actions that stay inside the map.
  std::vector<std::int32_t> centerFlat_, footprintFlat_;
  std::vector<std::vector<CellOffset>> stateFootprints_;  // per heading, at the cell centre
  std::vector<Offset> offsets_;
  std::vector<WeightedCell> offsetCells_;
  double minCostPerMeter_ = 0.0;
  double minMultiplier_ = 1.0;
  std::vector<double> plannerBaseCost_;  // per action: baseCost before learned costs (once set)
};

}  // namespace latnav::lattice

#include "latnav/lattice/LatticeEnvironment-inl.hpp"  // IWYU pragma: export
