#pragma once
//! Grid<T>: a value type for 2D rasters: geometry (size, resolution [m/cell], origin [m] of the
//! lower-left corner of cell (0, 0)) plus contiguous row-major storage, row = y (ROS map_server
//! convention). Cost grids are Grid<float> with costs >= 0 and +inf lethal.
//!
//!   Grid<float> costs(GridGeometry{200, 100, 0.05, {-5.0, -2.5}}, 0.0f);
//!   costs(10, 20) = std::numeric_limits<float>::infinity();
//!   auto [cx, cy] = costs.geometry().worldToCell({1.0, 0.5});
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <vector>

#include "latnav/core/Pose2.hpp"

namespace latnav::core {

struct CellIndex {
  int x = 0;
  int y = 0;
  bool operator==(const CellIndex&) const = default;
};

struct GridGeometry {
  int width = 0;               //!< cells along x
  int height = 0;              //!< cells along y
  double resolution_m = 1.0;   //!< [m/cell]
  Point2 origin{};             //!< [m] world position of the lower-left corner of cell (0, 0)

  std::size_t cellCount() const { return static_cast<std::size_t>(width) * static_cast<std::size_t>(height); }
  bool contains(int x, int y) const { return x >= 0 && y >= 0 && x < width && y < height; }
  bool contains(CellIndex c) const { return contains(c.x, c.y); }
  std::size_t index(int x, int y) const {
    return static_cast<std::size_t>(y) * static_cast<std::size_t>(width) + static_cast<std::size_t>(x);
  }
  //! Cell containing a world point (floor), whether or not it lies inside the grid.
  CellIndex worldToCellUnchecked(Point2 p) const {
    return {static_cast<int>(std::floor((p.x - origin.x) / resolution_m)),
            static_cast<int>(std::floor((p.y - origin.y) / resolution_m))};
  }
  std::optional<CellIndex> worldToCell(Point2 p) const {
    if (!std::isfinite(p.x) || !std::isfinite(p.y)) return std::nullopt;
    // Far beyond any grid: the cast to int below would be undefined.
    const double fx = (p.x - origin.x) / resolution_m, fy = (p.y - origin.y) / resolution_m;
    if (!(std::abs(fx) < 2e9) || !(std::abs(fy) < 2e9)) return std::nullopt;
    CellIndex c = worldToCellUnchecked(p);
    if (!contains(c)) return std::nullopt;
    return c;
  }
  //! World position of a cell's centre.
  Point2 cellCenter(int x, int y) const {
    return {origin.x + (x + 0.5) * resolution_m, origin.y + (y + 0.5) * resolution_m};
  }
  double widthMeters() const { return width * resolution_m; }
  double heightMeters() const { return height * resolution_m; }
  bool operator==(const GridGeometry& o) const {
    return width == o.width && height == o.height && resolution_m == o.resolution_m &&
           origin.x == o.origin.x && origin.y == o.origin.y;
  }
};

template <typename T>
class Grid {
 public:
  Grid() = default;
  explicit Grid(const GridGeometry& geometry, T fill = T{})
      : geometry_(geometry), data_(geometry.cellCount(), fill) {}

  const GridGeometry& geometry() const { return geometry_; }
  int width() const { return geometry_.width; }
  int height() const { return geometry_.height; }
  double resolution() const { return geometry_.resolution_m; }
  std::size_t size() const { return data_.size(); }

  T& operator()(int x, int y) { return data_[geometry_.index(x, y)]; }
  const T& operator()(int x, int y) const { return data_[geometry_.index(x, y)]; }
  T& operator[](std::size_t i) { return data_[i]; }
  const T& operator[](std::size_t i) const { return data_[i]; }

  T* data() { return data_.data(); }
  const T* data() const { return data_.data(); }
  std::vector<T>& values() { return data_; }
  const std::vector<T>& values() const { return data_; }

  void fill(T v) { std::fill(data_.begin(), data_.end(), v); }
  bool operator==(const Grid& o) const { return geometry_ == o.geometry_ && data_ == o.data_; }

 private:
  GridGeometry geometry_{};
  std::vector<T> data_;
};

using CostGrid = Grid<float>;

}  // namespace latnav::core
