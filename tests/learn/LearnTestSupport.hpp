#pragma once
// Generated worlds for the learner's tests: binary maps of smooth random blobs on a grid.
#include <cmath>
#include <cstdint>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "latnav/costlayers/FeatureStack.hpp"

namespace latnav::learn::testing {

//! A binary map of random blobs covering about `fraction` of the grid.
inline core::Grid<std::uint8_t> blobs(const core::GridGeometry& g, std::uint64_t seed, double fraction, double radius) {
  std::mt19937_64 rng(seed);
  core::Grid<float> noise(g, 0.0f);
  std::uniform_real_distribution<float> uni(0.0f, 1.0f);
  for (auto& v : noise.values()) v = uni(rng);
  const auto smooth = costlayers::gaussianBlur(noise, radius);
  std::vector<float> sorted = smooth.values();
  std::sort(sorted.begin(), sorted.end());
  const float threshold = sorted[static_cast<std::size_t>((1.0 - fraction) * static_cast<double>(sorted.size() - 1))];
  core::Grid<std::uint8_t> out(g, 0);
  for (std::size_t i = 0; i < g.cellCount(); ++i) out[i] = smooth[i] > threshold ? 1 : 0;
  return out;
}

inline costlayers::FeatureSet featureSet(const std::string& name,
                                         const std::vector<std::pair<std::string, std::vector<double>>>& maps,
                                         bool includeMaps = true) {
  costlayers::FeatureSet set;
  set.name = name;
  for (const auto& [source, radii] : maps) {
    costlayers::FeatureMapSpec spec;
    spec.source = source;
    spec.radii = radii;
    spec.includeMap = includeMaps;
    set.maps.push_back(spec);
  }
  return set;
}

inline std::shared_ptr<const costlayers::FeatureStack> makeStack(const costlayers::FeatureSet& set,
                                                                 const costlayers::BinaryMaps& maps) {
  return std::make_shared<const costlayers::FeatureStack>(costlayers::buildFeatureStack(set, maps).value());
}

}  // namespace latnav::learn::testing
