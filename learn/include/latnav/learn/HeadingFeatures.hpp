#pragma once
//! Heading-dependent features for the lattice learner (issue 23). The grid model's features say
//! what a cell is; these say what a cell is for a vehicle crossing it in a given direction, which
//! only a model with headings (LatticeMaxEnt) can use. One kind so far:
//!
//!   wrong_side:SOURCE   1 on a cell of SOURCE (a binary feature of the stack, e.g. road) whose
//!                       nearest edge of SOURCE lies on the LEFT of the direction of travel, 0
//!                       elsewhere: with right-hand traffic, the oncoming half of the road.
//!
//! The side is the sign of cross(u, grad d), u the unit direction of heading bin b and d the
//! exact Euclidean distance (in cells) from each SOURCE cell to the nearest cell that is not
//! SOURCE (the grid's border is not an edge). grad d points away from the nearest edge, so
//! cross < 0 means that edge is on the left. Cells where grad d vanishes (the centre line of a
//! road of even width) have no side (0 for every heading).
//!
//! A positive learned weight makes the oncoming half costly in the direction of travel: "keep
//! to the right", whichever way the road is driven. The grid model cannot say it: its cost of a
//! cell is the same in both directions.
//!
//!   auto hf = computeHeadingFeatures(stack, {{"wrong_side", "road"}}, primitives.headings()).value();
//!   float v = hf.at(0, bin, cell);
#include <cstddef>
#include <string>
#include <vector>

#include "latnav/core/Expected.hpp"
#include "latnav/perception/FeatureStack.hpp"
#include "latnav/primitives/HeadingSet.hpp"

namespace latnav::learn {

struct HeadingFeatureSpec {
  std::string kind = "wrong_side";
  std::string source = "road";
  std::string name() const { return kind + ":" + source; }  //!< "wrong_side:road" (behaviour YAML key)
  //! "wrong_side:road" -> {wrong_side, road}. Errors name the text and the kinds there are.
  static core::Expected<HeadingFeatureSpec> parse(const std::string& name);
  bool operator==(const HeadingFeatureSpec&) const = default;
};

struct HeadingFeatures {
  std::vector<HeadingFeatureSpec> specs;
  int headingCount = 0;
  std::size_t cells = 0;
  std::vector<float> values;  //!< [(f * headingCount + bin) * cells + cell]
  std::size_t count() const { return specs.size(); }
  float at(std::size_t f, int bin, std::size_t cell) const {
    return values[(f * static_cast<std::size_t>(headingCount) + static_cast<std::size_t>(bin)) * cells + cell];
  }
};

//! The features of `specs` on the stack's grid for the heading bins of `headings`. Errors: an
//! unknown kind, a source the stack does not have (naming the stack's features).
core::Expected<HeadingFeatures> computeHeadingFeatures(const perception::FeatureStack& stack,
                                                       const std::vector<HeadingFeatureSpec>& specs,
                                                       const primitives::HeadingSet& headings);

}  // namespace latnav::learn
