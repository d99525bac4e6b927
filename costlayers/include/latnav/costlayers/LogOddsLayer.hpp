#pragma once
//! LogOddsLayer (type "log_odds"): obstacles from range sensors. Every beam is cast exactly
//! through the grid from the sensor's cell to the cell it ends in: each cell whose interior the
//! beam crosses gets a pass and l_miss, the end cell a hit and l_hit (log-odds clamped to
//! [minLogOdds, maxLogOdds]). Each cell keeps its hit count, pass count and log-odds.
//!
//!   LogOddsLayer layer("obstacles", LogOddsLayer::Params{});
//!   layer.configure(master.geometry());  layer.integrateScan(scan);
//!   layer.update(master, layer.dirtyWindow());   // costs from the counts, only where scans fell
//!
//! Cost: the evidence of laser opacity, unthresholded. With h hits and p passes,
//!   opacity = (h + alpha) / (h + p + 2 alpha)          (alpha > 0: the prior count)
//!   cost    = NaN                                       if h + p == 0 (never observed: unknown)
//!             +inf                                      if opacity >= lethalOpacity and h >= minHitsLethal
//!             maxCost * opacity                         otherwise
//! so the cost rises monotonically from maxCost * alpha / (p + 2 alpha) (free, p passes) towards
//! maxCost (opaque), and a cell that stops half the beams that reach it (h == p) costs exactly
//! maxCost / 2 whether it saw 10 beams or 1000. The log-odds are kept apart: they give the
//! thresholded obstacle map (occupancy()) and the ROS map written by `latnav map build`.
//!
//! Beams: a reading r with 0 < r < min(scan range max, maxRange_m) is a return (passes up to its
//! end cell, a hit there). A reading at or beyond that maximum, or inf / nan, is no return: it
//! only clears (passes, no hit) up to min(clearingRange_m, that maximum). A reading <= 0 carries
//! no information and is skipped. Beams are clipped to the grid: a beam whose end lies off the
//! grid passes up to the border and hits nothing; a sensor off the grid casts from where its beam
//! enters. Point clouds: a point whose z is outside [minZ_m, maxZ_m] is ignored; the others are
//! projected to the ground and cast like a scan return at their planar distance.
//! Cell convention: a point on a cell border belongs to the cell above / to the right (floor).
//! A beam exactly through a cell corner crosses diagonally, touching neither side cell.
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>

#include "latnav/core/Grid.hpp"
#include "latnav/costlayers/CostLayer.hpp"
#include "latnav/io/ScanLog.hpp"

namespace latnav::costlayers {

//! The evidence one cell holds (a value: the layer stores the parts apart, see Storage below).
struct CellEvidence {
  std::uint32_t hits = 0;    //!< beams that ended in the cell
  std::uint32_t passes = 0;  //!< beams that crossed it
  float logOdds = 0.0f;      //!< log(p / (1 - p)) of occupancy, clamped
};

namespace detail {
//! Zero-filled storage for a layer's cells: 2 MiB-aligned and advised for transparent huge pages
//! (Linux madvise; elsewhere plain aligned memory). A beam along y steps a whole row (kilobytes)
//! per cell: with 4 KiB pages nearly every such cell would need its own TLB entry.
class HugePageBuffer {
 public:
  HugePageBuffer() = default;
  //! `bytes` zero bytes (the old contents are dropped). Throws std::bad_alloc like a vector.
  void reset(std::size_t bytes);
  void zero();
  void* data() { return data_.get(); }
  const void* data() const { return data_.get(); }

 private:
  struct Free {
    void operator()(void* p) const;
  };
  std::unique_ptr<void, Free> data_;
  std::size_t bytes_ = 0;
};
}  // namespace detail

class LogOddsLayer : public CostLayer {
 public:
  //! Defaults: OctoMap's sensor model (p_hit 0.7, p_miss 0.4, clamp 0.12 .. 0.97).
  struct Params {
    float hitLogOdds = 0.85f;        //!< l_hit, added in the end cell of a return (> 0)
    float missLogOdds = -0.4f;       //!< l_miss, added in every cell a beam crosses (< 0)
    float minLogOdds = -2.0f;        //!< clamp (< 0)
    float maxLogOdds = 3.5f;         //!< clamp (> 0)
    float occupiedLogOdds = 0.619f;  //!< occupancy(): observed cells with log-odds >= this (p >= 0.65, ROS's occupied_thresh)
    float alpha = 1.0f;              //!< prior count of the opacity ratio (> 0)
    float lethalOpacity = 0.8f;      //!< opacity from which a cell with minHitsLethal hits is lethal, in (0, 1]
    std::uint32_t minHitsLethal = 3; //!< hits a cell needs to be lethal
    float maxCost = 100.0f;          //!< cost of opacity 1 (finite cost = maxCost * opacity), >= 0
    double maxRange_m = 25.0;        //!< [m] returns at or beyond min(this, the scan's range max) are no return (> 0, inf allowed)
    double clearingRange_m = 10.0;   //!< [m] how far a no-return beam clears (>= 0)
    double minZ_m = 0.05;            //!< [m] point clouds: lowest obstacle point above the ground
    double maxZ_m = 2.0;             //!< [m] point clouds: highest obstacle point (>= minZ_m)
    CombineRule combine = CombineRule::Max;
    //! The first invalid value, named by its YAML key in the registry (l_hit, clamp_min, max_range_m, ...).
    core::Status validate() const;
  };

  //! Totals since configure(), for benchmarks and logs.
  struct Counters {
    std::uint64_t beams = 0;       //!< beams cast (after skipping readings <= 0 and beams off the grid)
    std::uint64_t cellVisits = 0;  //!< cell updates: passes + hits
  };

  LogOddsLayer(std::string name, const Params& params);
  std::string type() const override { return "log_odds"; }
  //! Validates the parameters and the geometry; resets all evidence (unknown everywhere).
  core::Status configure(const core::GridGeometry& geometry) override;
  //! Recomputes costs in `window` (clipped) from the counts; `master` is not read. Only the part
  //! inside the dirty window is computed: elsewhere the costs already are the counts' (every
  //! change of a count grows the dirty window). Clears the dirty window when `window` covers it
  //! (otherwise the dirty window stays as it was).
  void update(const core::CostGrid& master, const CellWindow& window) override;
  //! Bounding window of the cells touched by beams since the last update that covered it.
  CellWindow dirtyWindow() const override { return dirty_; }

  void integrateScan(const io::LaserScan& scan);
  void integratePointCloud(const io::PointCloud& cloud);
  //! One beam between world points [m]: hit: `to` is a return (its cell gets the hit); otherwise
  //! the beam only clears up to and including the cell of `to`.
  void integrateBeam(core::Point2 from, core::Point2 to, bool hit);
  //! Forgets all evidence (as configure() with the same geometry).
  void clearEvidence();

  const Params& params() const { return params_; }
  const core::GridGeometry& geometry() const { return geometry_; }
  //! All evidence as one grid, row-major like every grid (a copy: the layer stores the parts apart).
  core::Grid<CellEvidence> evidence() const;
  //! The evidence of the cell with row-major index i (i < geometry().cellCount()).
  CellEvidence cell(std::size_t i) const { return {hits_[i], cells_[i].passes, cells_[i].logOdds}; }
  std::uint32_t hits(int x, int y) const { return hits_[geometry_.index(x, y)]; }
  std::uint32_t passes(int x, int y) const { return cells_[geometry_.index(x, y)].passes; }
  float logOdds(int x, int y) const { return cells_[geometry_.index(x, y)].logOdds; }
  core::Grid<float> logOddsGrid() const;
  //! The thresholded obstacle map: 1 where the cell was observed and logOdds >= occupiedLogOdds.
  core::Grid<std::uint8_t> occupancy() const;
  //! occupancy() inside `window` (clipped) written into `out` (on the layer's geometry); the rest
  //! of `out` is left as it is.
  void occupancyInto(core::Grid<std::uint8_t>& out, const CellWindow& window) const;
  //! (h + alpha) / (h + p + 2 alpha); NaN when never observed.
  float opacity(int x, int y) const;
  //! The documented cost of a cell with these counts.
  float costFor(std::uint32_t hitCount, std::uint32_t passCount) const;
  const Counters& counters() const { return counters_; }

 private:
  // Casts the segment between grid coordinates (cells, origin at the grid's lower-left corner).
  void castGrid(double x0, double y0, double x1, double y1, bool hit);
  void touch(int x0, int y0, int x1, int y1);
  void castFan(double sx, double sy, double firstAngle, double increment, const float* ranges, std::size_t count,
               double rangeMax);

  // Storage: what every crossing beam updates, the pass count and the log-odds, 8 bytes per
  // cell (8 cells per cache line, never straddling two), row-major; the hit counts, updated once
  // per beam, in their own array. Both on huge pages.
  struct PassCell {
    std::uint32_t passes;
    float logOdds;
  };
  void allocate();

  Params params_;
  core::GridGeometry geometry_{};
  detail::HugePageBuffer cellBuffer_, hitBuffer_;
  PassCell* cells_ = nullptr;
  std::uint32_t* hits_ = nullptr;
  CellWindow dirty_{};
  Counters counters_{};
};


}  // namespace latnav::costlayers
