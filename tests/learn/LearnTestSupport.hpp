#pragma once
// Generated worlds for the learner's tests: binary maps of smooth random blobs on a grid.
#include <cmath>
#include <cstdint>
#include <fstream>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "latnav/core/Expected.hpp"
#include "latnav/core/Trajectory.hpp"
#include "latnav/io/LayerStack.hpp"
#include "latnav/learn/MaxEntIoc.hpp"
#include "latnav/perception/FeatureStack.hpp"

namespace latnav::learn::testing {

//! A binary map of random blobs covering about `fraction` of the grid.
inline core::Grid<std::uint8_t> blobs(const core::GridGeometry& g, std::uint64_t seed, double fraction, double radius) {
  std::mt19937_64 rng(seed);
  core::Grid<float> noise(g, 0.0f);
  std::uniform_real_distribution<float> uni(0.0f, 1.0f);
  for (auto& v : noise.values()) v = uni(rng);
  const auto smooth = perception::gaussianBlur(noise, radius);
  std::vector<float> sorted = smooth.values();
  std::sort(sorted.begin(), sorted.end());
  const float threshold = sorted[static_cast<std::size_t>((1.0 - fraction) * static_cast<double>(sorted.size() - 1))];
  core::Grid<std::uint8_t> out(g, 0);
  for (std::size_t i = 0; i < g.cellCount(); ++i) out[i] = smooth[i] > threshold ? 1 : 0;
  return out;
}

inline perception::FeatureSet featureSet(const std::string& name,
                                         const std::vector<std::pair<std::string, std::vector<double>>>& maps,
                                         bool includeMaps = true) {
  perception::FeatureSet set;
  set.name = name;
  for (const auto& [source, radii] : maps) {
    perception::FeatureMapSpec spec;
    spec.source = source;
    spec.radii = radii;
    spec.includeMap = includeMaps;
    set.maps.push_back(spec);
  }
  return set;
}

inline std::shared_ptr<const perception::FeatureStack> makeStack(const perception::FeatureSet& set,
                                                                 const perception::BinaryMaps& maps) {
  return std::make_shared<const perception::FeatureStack>(perception::buildFeatureStack(set, maps).value());
}

struct World {
  std::shared_ptr<const perception::FeatureStack> stack;
  core::Grid<std::uint8_t> lethal;
};

inline World smallWorld(int size, std::uint64_t seed) {
  const core::GridGeometry g{size, size, 0.5, {0, 0}};
  perception::BinaryMaps maps;
  maps["road"] = blobs(g, seed, 0.35, 3.0);
  maps["grass"] = blobs(g, seed + 1, 0.4, 2.0);
  World w;
  w.stack = makeStack(featureSet("t", {{"road", {2.0}}, {"grass", {3.0}}}), maps);
  w.lethal = core::Grid<std::uint8_t>(g, 0);
  return w;
}

//! The paper's standard feature set (features/standard.yaml, 21 features) on a size x size grid
//! at 0.5 m: obstacle, road, grass and avoidance blobs from seeds seed+1 .. seed+4; obstacles
//! lethal or not.
inline World standardSetWorld(int size, std::uint64_t seed, bool obstaclesLethal) {
  const core::GridGeometry g{size, size, 0.5, {0, 0}};
  perception::BinaryMaps maps;
  maps["obstacle"] = blobs(g, seed + 1, 0.06, 2.0);
  maps["road"] = blobs(g, seed + 2, 0.3, 3.0);
  maps["grass"] = blobs(g, seed + 3, 0.4, 2.5);
  maps["avoidance"] = blobs(g, seed + 4, 0.1, 4.0);
  World w;
  w.stack = makeStack(perception::FeatureSet::load(LATNAV_SOURCE_DIR "/features/standard.yaml").value(), maps);
  w.lethal = obstaclesLethal ? maps["obstacle"] : core::Grid<std::uint8_t>(g, 0);
  return w;
}

// Demonstrations sampled from the model with known weights.
struct Sampled {
  std::vector<Demonstration> demos;
  std::vector<double> thetaStar;
};

inline Sampled sampleDemos(const World& w, const std::vector<double>& thetaStar, int count, std::uint64_t seed) {
  Sampled out;
  out.thetaStar = thetaStar;
  const auto& g = w.stack->geometry();
  const auto costs = cellCosts(thetaStar, *w.stack).value();
  std::vector<double> cost(costs.values().begin(), costs.values().end());
  std::mt19937_64 rng(seed);
  std::uniform_int_distribution<int> ux(0, g.width - 1), uy(0, g.height - 1);
  IocWorkspace ws;
  core::Grid<std::uint8_t> passable(g, 1);
  for (std::size_t i = 0; i < g.cellCount(); ++i) passable[i] = w.lethal[i] != 0 ? 0 : 1;
  while (static_cast<int>(out.demos.size()) < count) {
    const core::CellIndex s{ux(rng), uy(rng)}, t{ux(rng), uy(rng)};
    if (std::hypot(s.x - t.x, s.y - t.y) < g.width / 2.0) continue;
    if (solveSoftValues(cost, passable, t, ws) < 0) continue;
    auto path = samplePath(ws, s, t, rng);
    if (!(path.back() == t)) continue;
    auto demo = makeDemonstrationFromCells("s" + std::to_string(out.demos.size()), path, w.stack, w.lethal);
    if (demo) out.demos.push_back(std::move(*demo));
  }
  return out;
}

//! The binary maps as a layer stack folder (one "binary" layer each), what `latnav train --site` reads.
inline core::Status writeBinaryMapsStack(const perception::BinaryMaps& maps, const core::GridGeometry& g,
                                         const std::string& folder) {
  io::LayerStack stack(g);
  for (const auto& [name, grid] : maps) {
    core::Grid<float> f(g, 0.0f);
    for (std::size_t i = 0; i < g.cellCount(); ++i) f[i] = grid[i];
    if (auto s = stack.add({name, "binary", "1"}, std::move(f)); !s) return s;
  }
  return io::writeLayerStack(stack, folder);
}

//! A demonstration CSV (t,x,y,theta) at 2 poses per second.
inline void writeTrajectoryCsv(const std::string& path, const core::Trajectory& t) {
  std::ofstream f(path);
  f << "t,x,y,theta\n";
  for (std::size_t i = 0; i < t.poses.size(); ++i)
    f << i * 0.5 << "," << t.poses[i].x << "," << t.poses[i].y << "," << t.poses[i].theta << "\n";
}

//! Demonstrations drawn from MaxEnt's own policy under known weights `theta` on `set` over `maps`
//! ("obstacle" impassable), one per (start, goal) pair, written as DIR/demoN.csv; their paths.
inline std::vector<std::string> writeSampledDemos(const perception::FeatureSet& set, const perception::BinaryMaps& maps,
                                                  const std::vector<double>& theta,
                                                  const std::vector<std::pair<core::CellIndex, core::CellIndex>>& ends,
                                                  const std::string& dir, std::uint64_t seed) {
  const auto stack = makeStack(set, maps);
  const auto costs = cellCosts(theta, *stack).value();
  std::vector<double> cost(costs.values().begin(), costs.values().end());
  const core::GridGeometry& g = costs.geometry();
  core::Grid<std::uint8_t> passable(g, 1);
  const auto& obstacle = maps.at("obstacle");
  for (std::size_t i = 0; i < g.cellCount(); ++i) passable[i] = obstacle[i] ? 0 : 1;
  std::mt19937_64 rng(seed);
  IocWorkspace ws;
  std::vector<std::string> files;
  for (std::size_t i = 0; i < ends.size(); ++i) {
    if (solveSoftValues(cost, passable, ends[i].second, ws) <= 0) return {};
    const auto path = samplePath(ws, ends[i].first, ends[i].second, rng);
    files.push_back(dir + "/demo" + std::to_string(i) + ".csv");
    writeTrajectoryCsv(files.back(), cellsToTrajectory(path, g));
  }
  return files;
}

}  // namespace latnav::learn::testing
