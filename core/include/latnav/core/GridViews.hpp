#pragma once
//! Zero-copy Eigen views of a Grid (row = y). OpenCV views live with the image I/O in
//! costlayers/ so that OpenCV stays out of widely included headers.
//!
//!   Grid<float> g(geom, 0.f);
//!   auto m = eigenView(g);   // Eigen::Map, m(y, x) == g(x, y)
//!   m.setConstant(1.f);
#include <Eigen/Core>

#include "latnav/core/Grid.hpp"

namespace latnav::core {

template <typename T>
using GridMatrix = Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

template <typename T>
Eigen::Map<GridMatrix<T>> eigenView(Grid<T>& g) {
  return Eigen::Map<GridMatrix<T>>(g.data(), g.height(), g.width());
}
template <typename T>
Eigen::Map<const GridMatrix<T>> eigenView(const Grid<T>& g) {
  return Eigen::Map<const GridMatrix<T>>(g.data(), g.height(), g.width());
}

}  // namespace latnav::core
