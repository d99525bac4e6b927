#pragma once
// The 800 x 800 site of the training-budget tests (issue 19): its maps and feature set, three
// straight demonstrations across it, a scratch folder per test. Shared by learn_tests'
// TrainBudgetTest and the CLI's (tests/app/TrainBudgetCliTest.cpp).
#include <unistd.h>

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "LearnTestSupport.hpp"

namespace latnav::learn::budget {

inline constexpr int kSize = 800;  // cells a side, at 0.5 m: the 800 x 800 site

inline const core::GridGeometry& grid() {
  static const core::GridGeometry g{kSize, kSize, 0.5, {0.0, 0.0}};
  return g;
}

inline const perception::BinaryMaps& maps() {
  static const perception::BinaryMaps m = [] {
    perception::BinaryMaps out;
    out["road"] = testing::blobs(grid(), 71, 0.35, 3.0);
    out["grass"] = testing::blobs(grid(), 72, 0.4, 2.0);
    return out;
  }();
  return m;
}

inline const perception::FeatureSet& set() {
  static const perception::FeatureSet s = testing::featureSet("budget", {{"road", {2.0}}, {"grass", {3.0}}});
  return s;
}

//! Straight 8-connected cell lines across the grid (no solve needed to make them).
inline std::vector<core::CellIndex> line(core::CellIndex a, core::CellIndex b) {
  std::vector<core::CellIndex> cells{a};
  while (!(cells.back() == b)) {
    core::CellIndex c = cells.back();
    c.x += (b.x > c.x) - (b.x < c.x);
    c.y += (b.y > c.y) - (b.y < c.y);
    cells.push_back(c);
  }
  return cells;
}

inline const std::vector<std::pair<core::CellIndex, core::CellIndex>>& ends() {
  static const std::vector<std::pair<core::CellIndex, core::CellIndex>> e{
      {{5, 5}, {kSize - 6, kSize - 6}}, {{5, kSize / 2}, {kSize - 6, kSize / 2}}, {{kSize - 6, 5}, {5, kSize - 6}}};
  return e;
}

//! A scratch folder per test and process (ctest runs the tests of this file in parallel processes),
//! removed by the test when it is done.
inline std::filesystem::path scratch(const std::string& test) {
  auto d = std::filesystem::temp_directory_path() / ("latnav_train_budget_" + test + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

}  // namespace latnav::learn::budget
