#include "latnav/learn/RewardLayer.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>

#include "latnav/costlayers/LayerRegistry.hpp"
#include "latnav/learn/LatticeMaxEnt.hpp"
#include "latnav/learn/MaxEntIoc.hpp"
#include "latnav/learn/SiteFeatures.hpp"

namespace latnav::learn {

IocRewardLayer::IocRewardLayer(std::string name, costlayers::CombineRule rule, double scale)
    : CostLayer(std::move(name), rule), scale_(scale) {}

core::Status IocRewardLayer::configure(const core::GridGeometry& geometry) {
  costs_ = core::CostGrid(geometry, std::numeric_limits<float>::quiet_NaN());
  rebuildIndex();
  dirty_ = true;
  return core::Ok{};
}

void IocRewardLayer::rebuildIndex() {
  const auto& g = costs_.geometry();
  featureCell_.assign(g.cellCount(), -1);
  if (!features_) return;
  const auto& fg = features_->geometry();
  for (int y = 0; y < g.height; ++y)
    for (int x = 0; x < g.width; ++x)
      if (const auto c = fg.worldToCell(g.cellCenter(x, y)))
        featureCell_[g.index(x, y)] = static_cast<std::int64_t>(fg.index(c->x, c->y));
}

core::Status IocRewardLayer::setFeatures(std::shared_ptr<const perception::FeatureStack> features) {
  if (!features) return core::makeError("reward layer " + name() + ": no feature stack");
  if (auto w = weights_.load(); w && w->size() != features->count())
    return core::makeError("reward layer " + name() + ": the feature stack has " + std::to_string(features->count()) +
                           " features but the weights are " + std::to_string(w->size()));
  featureCount_.store(features->count());
  features_ = std::move(features);
  ++featureVersion_;
  rebuildIndex();
  dirty_ = true;
  partialDirty_ = {};
  return core::Ok{};
}

core::Status IocRewardLayer::setWeights(std::vector<double> weights) {
  // Any thread: only atomics are read or written here.
  const std::size_t n = featureCount_.load();
  if (n > 0 && weights.size() != n)
    return core::makeError("reward layer " + name() + ": expected " + std::to_string(n) +
                           " weights (one per feature), got " + std::to_string(weights.size()));
  for (std::size_t i = 0; i < weights.size(); ++i)
    if (!std::isfinite(weights[i]))
      return core::makeError("reward layer " + name() + ": weight " + std::to_string(i) + " is not finite");
  weights_.store(std::make_shared<const std::vector<double>>(std::move(weights)));
  dirty_ = true;
  return core::Ok{};
}

core::Status IocRewardLayer::setBehaviour(const Behaviour& behaviour) {
  if (auto v = behaviour.validate(); !v) return v;
  if (features_ && features_->names() != behaviour.featureNames())
    return core::makeError("reward layer " + name() + ": behaviour " + behaviour.name +
                           " has other features than the layer's feature stack");
  if (auto s = setWeights(behaviour.weights); !s) return s;
  std::shared_ptr<const PrimitiveTerms> terms;
  if (behaviour.model == "lattice")
    terms = std::make_shared<const PrimitiveTerms>(PrimitiveTerms{behaviour.primitiveTerms, behaviour.minTurnInPlaceCost,
                                                                   behaviour.headingFeatures, behaviour.headingTerms,
                                                                   behaviour.minStepCost});
  terms_.store(std::move(terms));
  dirty_ = true;
  return core::Ok{};
}

std::vector<double> IocRewardLayer::primitiveCosts(const primitives::MotionPrimitiveSet& primitives) const {
  const auto terms = terms_.load();
  if (!terms || !features_) return {};
  const double rf = features_->geometry().resolution_m;
  std::vector<double> out;
  out.reserve(primitives.size());
  for (const auto& p : primitives.all()) {
    // The model's measures on the feature grid's cells: the lattice may have another resolution.
    out.push_back(scale_ * primitiveFixedCost(primitiveMeasures(p, rf), terms->values.data(), terms->minTurnInPlaceCost));
  }
  return out;
}

std::shared_ptr<const std::vector<float>> IocRewardLayer::headingCosts(const primitives::HeadingSet& headings) const {
  const auto terms = terms_.load();
  const auto weights = weights_.load();
  if (!terms || terms->headingFeatures.empty() || !features_ || !weights || weights->size() != features_->count())
    return nullptr;
  std::shared_ptr<const HeadingFeatures> hf;
  {
    std::lock_guard<std::mutex> lock(headingMutex_);
    std::vector<double> angles;
    for (int b = 0; b < headings.count(); ++b) angles.push_back(headings.angle(b));
    auto& c = headingCache_;
    if (!c.features || c.featureVersion != featureVersion_ || c.headingAngles != angles ||
        c.specs != terms->headingFeatures) {
      auto computed = computeHeadingFeatures(*features_, terms->headingFeatures, headings);
      ++c.computations;
      c.features = computed ? std::make_shared<const HeadingFeatures>(std::move(*computed)) : nullptr;
      c.featureVersion = featureVersion_;
      c.headingAngles = std::move(angles);
      c.specs = terms->headingFeatures;
    }
    hf = c.features;
  }
  const auto& g = costs_.geometry();
  const std::size_t cells = g.cellCount(), nb = static_cast<std::size_t>(headings.count());
  auto out = std::make_shared<std::vector<float>>(nb * cells, 0.0f);
  if (!hf) return out;
  const std::size_t nh = hf->count();
  const double perMetre = scale_ / features_->geometry().resolution_m;
  for (std::size_t m = 0; m < cells; ++m) {
    const std::int64_t fc = featureCell_[m];
    if (fc < 0 || !std::isfinite(costs_[m])) continue;
    const auto cell = static_cast<std::size_t>(fc);
    if (observed_ && observed_->geometry() == features_->geometry() && !(*observed_)[cell]) continue;
    for (std::size_t b = 0; b < nb; ++b) {
      double extra = 0.0;
      for (std::size_t f = 0; f < nh; ++f)
        extra += terms->headingTerms[f] * static_cast<double>(hf->at(f, static_cast<int>(b), cell));
      (*out)[b * cells + m] = static_cast<float>(perMetre * extra);
    }
  }
  return out;
}

std::uint64_t IocRewardLayer::headingFeatureComputations() const {
  std::lock_guard<std::mutex> lock(headingMutex_);
  return headingCache_.computations;
}

void IocRewardLayer::setObservedMask(std::shared_ptr<const core::Grid<std::uint8_t>> mask, float unobservedCost_per_m) {
  observed_ = std::move(mask);
  unobservedCost_ = unobservedCost_per_m;
  dirty_ = true;
}

void IocRewardLayer::setLethalMask(std::shared_ptr<const core::Grid<std::uint8_t>> mask) {
  lethal_ = std::move(mask);
  dirty_ = true;
}

costlayers::CellWindow IocRewardLayer::dirtyWindow() const {
  return dirty_.load() ? costlayers::CellWindow::all(costs_.geometry()) : partialDirty_;
}

void IocRewardLayer::markFeaturesChanged(const costlayers::CellWindow& fw) {
  if (!features_ || fw.empty()) return;
  ++featureVersion_;
  const auto& g = costs_.geometry();
  const auto& fg = features_->geometry();
  // The master cells whose centres fall in the feature window (one cell of slack per side).
  const double r = g.resolution_m;
  const int x0 = static_cast<int>(std::floor((fg.origin.x + fw.x0 * fg.resolution_m - g.origin.x) / r)) - 1;
  const int y0 = static_cast<int>(std::floor((fg.origin.y + fw.y0 * fg.resolution_m - g.origin.y) / r)) - 1;
  const int x1 = static_cast<int>(std::ceil((fg.origin.x + fw.x1 * fg.resolution_m - g.origin.x) / r)) + 1;
  const int y1 = static_cast<int>(std::ceil((fg.origin.y + fw.y1 * fg.resolution_m - g.origin.y) / r)) + 1;
  const costlayers::CellWindow w = costlayers::CellWindow{x0, y0, x1, y1}.clipped(g);
  if (w.empty()) return;
  partialDirty_ = partialDirty_.empty() ? w
                                        : costlayers::CellWindow{std::min(partialDirty_.x0, w.x0), std::min(partialDirty_.y0, w.y0),
                                                                 std::max(partialDirty_.x1, w.x1), std::max(partialDirty_.y1, w.y1)};
}

void IocRewardLayer::update(const core::CostGrid& /*master*/, const costlayers::CellWindow& window) {
  const auto& g = costs_.geometry();
  const auto w = window.clipped(g);
  const auto weights = weights_.load();
  const float nan = std::numeric_limits<float>::quiet_NaN();
  if (!features_ || !weights || weights->size() != features_->count()) {
    for (int y = w.y0; y < w.y1; ++y)
      for (int x = w.x0; x < w.x1; ++x) costs_(x, y) = nan;
    return;
  }
  const std::size_t nf = features_->count();
  const double* theta = weights->data();
  const double perMetre = scale_ / features_->geometry().resolution_m;
  const auto terms = terms_.load();
  const double floor = terms ? terms->minStepCost : kMinStepCost;
  const float* values = features_->values().data();
  const std::uint8_t* seen =
      observed_ && observed_->geometry() == features_->geometry() ? observed_->values().data() : nullptr;
  const std::uint8_t* solid =
      lethal_ && lethal_->geometry() == features_->geometry() ? lethal_->values().data() : nullptr;
  const float inf = std::numeric_limits<float>::infinity();
  for (int y = w.y0; y < w.y1; ++y) {
    const std::size_t row = g.index(0, y);
    for (int x = w.x0; x < w.x1; ++x) {
      const std::int64_t fc = featureCell_[row + static_cast<std::size_t>(x)];
      if (fc < 0) {
        costs_[row + static_cast<std::size_t>(x)] = nan;
        continue;
      }
      if (solid && solid[fc]) {
        costs_[row + static_cast<std::size_t>(x)] = inf;
        continue;
      }
      if (seen && !seen[fc]) {
        costs_[row + static_cast<std::size_t>(x)] = unobservedCost_;
        continue;
      }
      const double u = rewardExponent(theta, values + static_cast<std::size_t>(fc) * nf, nf);
      costs_[row + static_cast<std::size_t>(x)] = static_cast<float>(perMetre * modelCellCost(u, floor));
    }
  }
  if (w == costlayers::CellWindow::all(g)) dirty_ = false;
  const auto& p = partialDirty_;
  if (w.x0 <= p.x0 && w.y0 <= p.y0 && w.x1 >= p.x1 && w.y1 >= p.y1) partialDirty_ = {};
}

void registerLearnLayers(costlayers::LayerRegistry& registry) {
  registry.add("ioc_reward", costlayers::CombineRule::Sum,
               [](const std::string& name, costlayers::CombineRule combine, core::ParamReader& params,
                  const costlayers::LayerContext& context) -> core::Expected<std::unique_ptr<costlayers::CostLayer>> {
                 std::string behaviourFile, siteFolder;
                 double scale = 1.0;
                 params.get("behaviour", behaviourFile, "a behaviour YAML file (latnav train --out)")
                     .get("site", siteFolder, "a layer-stack folder with the site's binary maps")
                     .get("scale", scale, "a scale > 0", [](double v) { return v > 0.0 && std::isfinite(v); });
                 if (auto s = params.finish(); !s) return s.error();
                 const auto resolve = [&](const std::string& p) {
                   return std::filesystem::path(p).is_absolute() ? p : (std::filesystem::path(context.baseDir) / p).string();
                 };
                 auto layer = std::make_unique<IocRewardLayer>(name, combine, scale);
                 // Without a behaviour file the weights (and maps) come from the caller (buildStack's
                 // options, `latnav plan --behaviour --site`), which checks that they did.
                 if (behaviourFile.empty()) {
                   if (!siteFolder.empty())
                     return core::makeError(context.file + ": layer " + name + ": `site:` needs `behaviour:` (its feature set)");
                   return std::unique_ptr<costlayers::CostLayer>(std::move(layer));
                 }
                 auto behaviour = Behaviour::load(resolve(behaviourFile));
                 if (!behaviour) return core::makeError(context.file + ": layer " + name + ": " + behaviour.error().message);
                 if (!siteFolder.empty()) {
                   auto site = loadSiteFeatures(behaviour->featureSet, resolve(siteFolder), {.lethalMap = ""});
                   if (!site) return core::makeError(context.file + ": layer " + name + ": " + site.error().message);
                   if (auto s = layer->setFeatures(site->stack); !s) return s.error();
                 }
                 if (auto s = layer->setBehaviour(*behaviour); !s) return s.error();
                 return std::unique_ptr<costlayers::CostLayer>(std::move(layer));
               });
}

}  // namespace latnav::learn
