#include "latnav/costlayers/LayerRegistry.hpp"

#include <filesystem>

#include "latnav/costlayers/InflationLayer.hpp"
#include "latnav/costlayers/LogOddsLayer.hpp"
#include "latnav/costlayers/StaticLayer.hpp"
#include "latnav/costlayers/UnknownLayer.hpp"

namespace latnav::costlayers {

namespace {
std::string resolvePath(const std::string& base, const std::string& file) {
  const std::filesystem::path p(file);
  if (p.is_absolute() || base.empty()) return file;
  return (std::filesystem::path(base) / p).string();
}
}  // namespace

LayerRegistry LayerRegistry::withBuiltins() {
  LayerRegistry r;
  r.add("static", CombineRule::Max,
        [](const std::string& name, CombineRule combine, core::ParamReader& in,
           const LayerContext& ctx) -> core::Expected<std::unique_ptr<CostLayer>> {
          StaticLayer::Params p;
          p.combine = combine;
          in.require("file", p.file, "a ROS map YAML file name");
          in.get("scale_max_cost", p.scaleMaxCost, "a cost >= 0", [](float v) { return v >= 0; });
          if (auto s = in.finish(); !s) return s.error();
          p.file = resolvePath(ctx.baseDir, p.file);
          auto layer = StaticLayer::fromFile(name, p);
          if (!layer) return core::makeError(in.where(in.child("file"), "file") + ": " + layer.error().message);
          return std::unique_ptr<CostLayer>(std::move(*layer));
        });
  r.add("inflation", CombineRule::Max,
        [](const std::string& name, CombineRule combine, core::ParamReader& in,
           const LayerContext& ctx) -> core::Expected<std::unique_ptr<CostLayer>> {
          InflationLayer::Params p;
          p.combine = combine;
          auto nonNegative = [](double v) { return v >= 0; };
          auto radius = [](double v) { return v >= 0 && v <= 1000.0; };
          in.get("inflation_radius_m", p.inflationRadius_m, "a radius in metres in [0, 1000] (default: circumscribed)",
                 radius)
              .get("inscribed_radius_m", p.inscribedRadius_m,
                   "a radius in metres in [0, 1000] (default: from the footprint)", radius)
              .get("cost_scaling_factor", p.costScalingFactor, "a decay rate in 1/m >= 0", nonNegative)
              .get("max_cost", p.maxCost, "a cost >= 0", [](float v) { return v >= 0; })
              .get("inscribed_lethal", p.inscribedLethal, "true or false");
          if (auto s = in.finish(); !s) return s.error();
          return std::unique_ptr<CostLayer>(
              std::make_unique<InflationLayer>(name, InflationLayer::withFootprint(p, ctx.footprint)));
        });
  r.add("log_odds", CombineRule::Max,
        [](const std::string& name, CombineRule combine, core::ParamReader& in,
           const LayerContext&) -> core::Expected<std::unique_ptr<CostLayer>> {
          LogOddsLayer::Params p;
          p.combine = combine;
          in.get("l_hit", p.hitLogOdds, "a log-odds increment > 0", [](float v) { return v > 0; })
              .get("l_miss", p.missLogOdds, "a log-odds increment < 0", [](float v) { return v < 0; })
              .get("clamp_min", p.minLogOdds, "a log-odds bound < 0", [](float v) { return v < 0; })
              .get("clamp_max", p.maxLogOdds, "a log-odds bound > 0", [](float v) { return v > 0; })
              .get("occupied_log_odds", p.occupiedLogOdds, "a log-odds threshold")
              .get("alpha", p.alpha, "a prior count > 0", [](float v) { return v > 0; })
              .get("lethal_opacity", p.lethalOpacity, "an opacity in (0, 1]", [](float v) { return v > 0 && v <= 1; })
              .get("min_hits_lethal", p.minHitsLethal, "a hit count")
              .get("max_cost", p.maxCost, "a cost >= 0", [](float v) { return v >= 0; })
              .get("max_range_m", p.maxRange_m, "a range in metres > 0 (.inf: no limit)", [](double v) { return v > 0; })
              .get("clearing_range_m", p.clearingRange_m, "a range in metres >= 0", [](double v) { return v >= 0; })
              .get("min_z_m", p.minZ_m, "a height in metres")
              .get("max_z_m", p.maxZ_m, "a height in metres");
          if (auto s = in.finish(); !s) return s.error();
          if (auto s = p.validate(); !s) return core::makeError(in.where(YAML::Node()) + ": " + s.error().message);
          return std::unique_ptr<CostLayer>(std::make_unique<LogOddsLayer>(name, p));
        });
  r.add("unknown", CombineRule::Max,
        [](const std::string& name, CombineRule combine, core::ParamReader& in,
           const LayerContext&) -> core::Expected<std::unique_ptr<CostLayer>> {
          UnknownLayer::Params p;
          p.combine = combine;
          in.get("cost", p.cost, "a cost >= 0 (.inf: lethal)", [](float v) { return v >= 0; });
          if (auto s = in.finish(); !s) return s.error();
          return std::unique_ptr<CostLayer>(std::make_unique<UnknownLayer>(name, p));
        });
  return r;
}

void LayerRegistry::add(const std::string& type, CombineRule defaultCombine, LayerFactory factory) {
  factories_[type] = Entry{defaultCombine, std::move(factory)};
}

std::vector<std::string> LayerRegistry::types() const {
  std::vector<std::string> out;
  for (const auto& [k, v] : factories_) out.push_back(k);
  return out;
}

core::Expected<std::unique_ptr<CostLayer>> LayerRegistry::create(const YAML::Node& node, const LayerContext& context,
                                                                 const std::string& path) const {
  core::ParamReader in(node, context.file, path);
  std::string name, type, combine;
  in.require("name", name, "a layer name").require("type", type, "a layer type").get("combine", combine, "max, sum or overwrite");
  if (!in.ok()) return in.finish().error();
  auto it = factories_.find(type);
  if (it == factories_.end()) {
    std::string known;
    for (const auto& t : types()) known += (known.empty() ? "" : ", ") + t;
    return core::makeError(in.where(in.child("type"), "type") + ": unknown layer type '" + type +
                           "' (expected one of: " + known + ")");
  }
  CombineRule rule = it->second.defaultCombine;
  if (!combine.empty()) {
    auto r = parseCombineRule(combine);
    if (!r) return core::makeError(in.where(in.child("combine"), "combine") + ": " + r.error().message);
    rule = *r;
  }
  core::ParamReader params(node, context.file, path + " (" + name + ")");
  params.allow("name").allow("type").allow("combine");
  return it->second.factory(name, rule, params, context);
}

}  // namespace latnav::costlayers
