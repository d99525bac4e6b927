#pragma once
//! CostLayer: one source of traversal cost on the master grid's geometry (static map, log-odds
//! obstacles, inflation, unknown space, later the learned reward). A layer keeps its own float
//! grid: cost >= 0, +inf lethal, NaN unknown ("no information"). LayeredCostMap combines the
//! layers, in order, into the master grid by each layer's rule; lethal always wins and NaN
//! never overwrites anything, so unknown stays explicit until the master resolves it.
//!
//!   class MyLayer : public CostLayer { ... void update(const CostGrid& master, const CellWindow& w) override; };
//!   map.addLayer(std::make_unique<MyLayer>("mine", CombineRule::Max));
//!   map.update();   // every layer recomputes its window, then the master is recombined
#include <algorithm>
#include <memory>
#include <string>

#include "latnav/core/Expected.hpp"
#include "latnav/core/Grid.hpp"

namespace latnav::costlayers {

enum class CombineRule { Max, Sum, Overwrite };
const char* toString(CombineRule r);
core::Expected<CombineRule> parseCombineRule(const std::string& text);  //!< "max", "sum", "overwrite"

//! A half-open window of cells [x0, x1) x [y0, y1) on the master grid.
struct CellWindow {
  int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  static CellWindow all(const core::GridGeometry& g) { return {0, 0, g.width, g.height}; }
  bool empty() const { return x1 <= x0 || y1 <= y0; }
  bool contains(int x, int y) const { return x >= x0 && x < x1 && y >= y0 && y < y1; }
  CellWindow clipped(const core::GridGeometry& g) const {
    return {std::max(0, x0), std::max(0, y0), std::min(g.width, x1), std::min(g.height, y1)};
  }
  CellWindow grown(int cells) const { return {x0 - cells, y0 - cells, x1 + cells, y1 + cells}; }
  bool operator==(const CellWindow&) const = default;
};

class CostLayer {
 public:
  CostLayer(std::string name, CombineRule rule) : name_(std::move(name)), rule_(rule) {}
  virtual ~CostLayer() = default;
  CostLayer(const CostLayer&) = delete;
  CostLayer& operator=(const CostLayer&) = delete;

  const std::string& name() const { return name_; }
  CombineRule combineRule() const { return rule_; }
  //! The registry's type name ("static", "log_odds", "inflation", "unknown", ...).
  virtual std::string type() const = 0;

  //! Sets the geometry (the master's). Called once before any update and again if the master
  //! is resized; the layer resets its grid.
  virtual core::Status configure(const core::GridGeometry& geometry) = 0;
  //! Recomputes the layer's costs inside `window` (clipped to the grid), and only there. It may
  //! read `master`: the combination of the layers before it (inflation reads the lethal cells).
  virtual void update(const core::CostGrid& master, const CellWindow& window) = 0;
  //! The layer's costs: >= 0, +inf lethal, NaN unknown.
  const core::CostGrid& costs() const { return costs_; }
  //! The window changed since the last update (e.g. by new scans); empty when nothing changed.
  virtual CellWindow dirtyWindow() const { return {}; }
  //! How far [cells, in x and y] update() reads the master around a cell of its window: a cell's
  //! cost depends only on the master within this distance (0: only on the cell itself; the
  //! inflation radius for inflation). Valid after configure(). LayeredCostMap uses it to give
  //! each layer correct inputs and to grow dirty windows, so windowed updates are exact.
  virtual int influenceRadiusCells() const { return 0; }

 protected:
  core::CostGrid costs_;

 private:
  std::string name_;
  CombineRule rule_;
};

//! Combines one layer's costs into the master inside the window by the layer's rule:
//! NaN in the layer changes nothing; NaN in the master takes the layer's value; +inf in the
//! master stays (lethal wins); Max keeps the larger, Sum adds, Overwrite replaces.
void combineInto(core::CostGrid& master, const core::CostGrid& layer, CombineRule rule, const CellWindow& window);

}  // namespace latnav::costlayers
