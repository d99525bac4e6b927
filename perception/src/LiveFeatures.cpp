#include "latnav/perception/LiveFeatures.hpp"

#include <algorithm>
#include <cstring>

#include "latnav/costlayers/LogOddsLayer.hpp"

namespace latnav::perception {

namespace {

costlayers::CellWindow unite(const costlayers::CellWindow& a, const costlayers::CellWindow& b) {
  if (a.empty()) return b;
  if (b.empty()) return a;
  return {std::min(a.x0, b.x0), std::min(a.y0, b.y0), std::max(a.x1, b.x1), std::max(a.y1, b.y1)};
}

std::string size(const core::GridGeometry& g) { return std::to_string(g.width) + " x " + std::to_string(g.height); }

}  // namespace

core::Expected<int> featureReach(const FeatureSet& set, double resolution_m) {
  auto infos = set.resolve(resolution_m);
  if (!infos) return infos.error();
  int reach = 0;
  for (const auto& f : *infos)
    if (f.kind == FeatureKind::Blurred) reach = std::max(reach, gaussianKernelRadius(f.radius_cells));
  return reach;
}

core::Expected<costlayers::CellWindow> rebuildFeatureStackWindow(FeatureStack& stack, const FeatureSet& set, const BinaryMaps& maps,
                                                     const costlayers::CellWindow& changed, const BuildOptions& options) {
  const core::GridGeometry& g = stack.geometry();
  const auto reach = featureReach(set, g.resolution_m);
  if (!reach) return reach.error();
  // The features of a cell read the maps within `reach` of it: the cells to rebuild are those
  // within reach of a change, and they read the maps within reach of themselves.
  const costlayers::CellWindow out = changed.grown(*reach).clipped(g);
  if (out.empty()) return costlayers::CellWindow{};
  const costlayers::CellWindow in = out.grown(*reach).clipped(g);
  const core::GridGeometry sub{in.x1 - in.x0, in.y1 - in.y0, g.resolution_m,
                               {g.origin.x + in.x0 * g.resolution_m, g.origin.y + in.y0 * g.resolution_m}};
  BinaryMaps subMaps;
  for (const auto& source : set.sources()) {
    const auto it = maps.find(source);
    if (it == maps.end()) continue;  // buildFeatureStack reports it (or takes zeros)
    if (!(it->second.geometry() == g))
      return core::makeError("feature map '" + source + "' is " + size(it->second.geometry()) +
                             " cells, the feature stack " + size(g));
    core::Grid<std::uint8_t> part(sub, 0);
    for (int y = in.y0; y < in.y1; ++y)
      std::memcpy(&part(0, y - in.y0), &it->second(in.x0, y), static_cast<std::size_t>(in.x1 - in.x0));
    subMaps.emplace(source, std::move(part));
  }
  auto built = buildFeatureStack(set, subMaps, options);
  if (!built) return built.error();
  if (built->info() != stack.info())
    return core::makeError("rebuildFeatureStackWindow: the stack's features (" + std::to_string(stack.count()) +
                           ") are not the feature set's (" + std::to_string(built->count()) + ")");
  const std::size_t nf = stack.count();
  const std::size_t rowFloats = static_cast<std::size_t>(out.x1 - out.x0) * nf;
  for (int y = out.y0; y < out.y1; ++y)
    std::memcpy(stack.features(g.index(out.x0, y)), built->features(out.x0 - in.x0, y - in.y0), rowFloats * sizeof(float));
  return out;
}

std::vector<std::string> fuseSolidClasses(BinaryMaps& maps, const std::vector<std::string>& solidClasses,
                                          const std::string& obstacle) {
  std::vector<std::string> fused;
  for (const auto& name : solidClasses) {
    if (name == obstacle) continue;
    const auto it = maps.find(name);
    if (it == maps.end()) continue;
    auto [ob, inserted] = maps.try_emplace(obstacle, core::Grid<std::uint8_t>(it->second.geometry(), 0));
    (void)inserted;
    if (!(ob->second.geometry() == it->second.geometry())) continue;
    auto& o = ob->second.values();
    const auto& v = it->second.values();
    for (std::size_t i = 0; i < o.size(); ++i) o[i] = (o[i] || v[i]) ? 1 : 0;
    fused.push_back(name);
  }
  return fused;
}

core::Expected<LiveFeatures> LiveFeatures::create(FeatureSet set, GroundProjection projection,
                                                 const LiveFeaturesOptions& options) {
  const core::GridGeometry g = projection.geometry();
  LiveFeatures live;
  for (const auto& name : options.solidClasses)
    if (const int c = projection.classes().classIndex(name); c >= 0) live.solid_.push_back(c);
  live.lidar_ = core::Grid<std::uint8_t>(g, 0);
  live.observed_ = std::make_shared<core::Grid<std::uint8_t>>(g, 0);
  live.solidMap_ = std::make_shared<core::Grid<std::uint8_t>>(g, 0);
  live.set_ = std::move(set);
  live.projection_ = std::make_unique<GroundProjection>(std::move(projection));
  for (const auto& name : live.set_.sources()) live.maps_.emplace(name, core::Grid<std::uint8_t>(g, 0));
  BuildOptions bo;
  bo.missingMapsEmpty = true;
  auto built = buildFeatureStack(live.set_, live.maps_, bo);
  if (!built) return built.error();
  live.stack_ = std::make_shared<FeatureStack>(std::move(*built));
  return live;
}

void LiveFeatures::mark(const costlayers::CellWindow& w) { changed_ = unite(changed_, w.clipped(geometry())); }

core::Status LiveFeatures::addKeyframe(const LabelImage& labels, const CameraPose& pose) {
  auto id = projection_->addKeyframe(labels, pose);
  if (!id) return id.error();
  const auto* votes = projection_->keyframeVotes(*id);
  if (!votes || votes->empty()) return core::Ok{};
  const auto& g = geometry();
  costlayers::CellWindow w{g.width, g.height, 0, 0};
  for (const auto& v : *votes) {
    const int x = static_cast<int>(v.cell % static_cast<std::uint32_t>(g.width));
    const int y = static_cast<int>(v.cell / static_cast<std::uint32_t>(g.width));
    w = {std::min(w.x0, x), std::min(w.y0, y), std::max(w.x1, x + 1), std::max(w.y1, y + 1)};
  }
  // Terrain classes of those cells, from the projection's majority labels (the set's maps only).
  const auto& labelsGrid = projection_->labels();
  const auto& names = projection_->classes().classNames();
  for (std::size_t c = 0; c < names.size(); ++c) {
    if (names[c] == "obstacle") continue;  // the fused obstacle map (fuseObstacles)
    const auto it = maps_.find(names[c]);
    if (it == maps_.end()) continue;
    auto& m = it->second;
    for (int y = w.y0; y < w.y1; ++y)
      for (int x = w.x0; x < w.x1; ++x) m(x, y) = labelsGrid(x, y) == static_cast<int>(c) ? 1 : 0;
  }
  fuseObstacles(w);
  mark(w);
  return core::Ok{};
}

void LiveFeatures::fuseObstacles(const costlayers::CellWindow& w) {
  const auto& labelsGrid = projection_->labels();
  auto& seen = *observed_;
  const auto it = maps_.find("obstacle");
  core::Grid<std::uint8_t>* obstacle = it == maps_.end() ? nullptr : &it->second;
  for (int y = w.y0; y < w.y1; ++y)
    for (int x = w.x0; x < w.x1; ++x) {
      const int label = labelsGrid(x, y);
      const bool solid = label >= 0 && std::find(solid_.begin(), solid_.end(), label) != solid_.end();
      const std::uint8_t v = (lidar_(x, y) || solid) ? 1 : 0;
      (*solidMap_)(x, y) = v;
      if (obstacle) (*obstacle)(x, y) = v;
      if (label >= 0 || lidar_(x, y)) seen(x, y) = 1;
    }
}

core::Status LiveFeatures::updateObstacles(const costlayers::LogOddsLayer& layer, const costlayers::CellWindow& window) {
  const auto& g = geometry();
  if (!(layer.geometry() == g))
    return core::makeError("LiveFeatures: the log-odds layer is " + size(layer.geometry()) + " cells, the features " +
                           size(g));
  costlayers::CellWindow w = window.clipped(g);
  if (!lidarObstacles_) {
    lidarObstacles_ = true;
    w = costlayers::CellWindow::all(g);
  }
  if (w.empty()) return core::Ok{};
  layer.occupancyInto(lidar_, w);
  fuseObstacles(w);
  mark(w);
  return core::Ok{};
}

core::Status LiveFeatures::setIntel(const Intel& intel) {
  const auto& g = geometry();
  BinaryMaps fresh;
  for (const auto& name : intel.features())
    if (maps_.count(name)) fresh.emplace(name, core::Grid<std::uint8_t>(g, 0));
  Intel used;
  for (const auto& c : intel.circles)
    if (fresh.count(c.feature)) used.circles.push_back(c);
  for (const auto& p : intel.polygons)
    if (fresh.count(p.feature)) used.polygons.push_back(p);
  if (auto s = addIntel(used, g, fresh); !s) return s;
  // The maps the old intel wrote are cleared, the new ones drawn.
  for (const auto& name : intelNames_)
    if (!fresh.count(name)) {
      auto& m = maps_.at(name);
      std::fill(m.values().begin(), m.values().end(), std::uint8_t{0});
    }
  intelNames_.clear();
  for (auto& [name, grid] : fresh) {
    maps_.at(name) = std::move(grid);
    intelNames_.push_back(name);
  }
  mark(costlayers::CellWindow::all(g));
  return core::Ok{};
}

core::Expected<costlayers::CellWindow> LiveFeatures::update() {
  if (changed_.empty()) return costlayers::CellWindow{};
  BuildOptions bo;
  bo.missingMapsEmpty = true;
  auto w = rebuildFeatureStackWindow(*stack_, set_, maps_, changed_, bo);
  if (!w) return w.error();
  changed_ = {};
  return *w;
}

}  // namespace latnav::perception
