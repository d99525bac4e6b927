#pragma once
//! The feature stack of a site for a behaviour's feature set, from a layer-stack folder (what
//! `latnav features build` or `latnav map build` writes): its "binary" layers (or, when it has
//! none, every layer thresholded at 0.5) are the binary maps, and the features are built from
//! them with the set, so a behaviour's features never depend on how the folder was made.
//!
//!   auto site = loadSiteFeatures(set, "sites/a", {.lethalMap = "obstacle"}).value();
//!   // site.stack: the features; site.lethal: cells the learner and the planner never enter
#include <memory>
#include <string>

#include "latnav/core/Expected.hpp"
#include "latnav/perception/FeatureStack.hpp"

namespace latnav::learn {

struct SiteOptions {
  //! The binary map whose cells are lethal; "" none. When the map is absent, no cell is lethal
  //! unless `lethalRequired`.
  std::string lethalMap = "obstacle";
  bool lethalRequired = false;
  bool missingMapsEmpty = false;  //!< maps the set needs but the folder lacks are all zeros
};

struct SiteFeatures {
  std::shared_ptr<const perception::FeatureStack> stack;
  core::Grid<std::uint8_t> lethal;  //!< on the stack's geometry; all 0 when there is no lethal map
  perception::BinaryMaps maps;
  std::string folder;
};

core::Expected<SiteFeatures> loadSiteFeatures(const perception::FeatureSet& set, const std::string& folder,
                                              const SiteOptions& options = {});
//! The same from binary maps already in memory (the simulator, tests).
core::Expected<SiteFeatures> siteFeaturesFromMaps(const perception::FeatureSet& set, perception::BinaryMaps maps,
                                                  const SiteOptions& options = {});

}  // namespace latnav::learn
