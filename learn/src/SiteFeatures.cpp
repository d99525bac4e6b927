#include "latnav/learn/SiteFeatures.hpp"

#include "latnav/io/LayerStack.hpp"

namespace latnav::learn {

core::Expected<SiteFeatures> siteFeaturesFromMaps(const perception::FeatureSet& set, perception::BinaryMaps maps,
                                                  const SiteOptions& options) {
  if (maps.empty()) return core::makeError("site: no binary maps");
  perception::BuildOptions bo;
  bo.missingMapsEmpty = options.missingMapsEmpty;
  auto built = perception::buildFeatureStack(set, maps, bo);
  if (!built) {
    std::string have;
    for (const auto& [name, grid] : maps) have += (have.empty() ? "" : ", ") + name;
    return core::makeError(built.error().message + " (the site has: " + have + ")");
  }
  SiteFeatures site;
  site.stack = std::make_shared<const perception::FeatureStack>(std::move(*built));
  site.lethal = core::Grid<std::uint8_t>(site.stack->geometry(), 0);
  if (!options.lethalMap.empty()) {
    const auto it = maps.find(options.lethalMap);
    if (it != maps.end()) {
      site.lethal = it->second;
    } else if (options.lethalRequired) {
      return core::makeError("site: no binary map '" + options.lethalMap + "' for the lethal cells");
    }
  }
  site.maps = std::move(maps);
  return site;
}

core::Expected<SiteFeatures> loadSiteFeatures(const perception::FeatureSet& set, const std::string& folder,
                                              const SiteOptions& options) {
  auto stack = io::readLayerStack(folder);
  if (!stack) return stack.error();
  perception::BinaryMaps maps;
  bool anyBinary = false;
  for (const auto& l : stack->layers()) anyBinary = anyBinary || l.type == "binary";
  for (const auto& l : stack->layers())
    if (!anyBinary || l.type == "binary") maps.emplace(l.name, perception::binaryFromLayer(*stack->find(l.name)));
  auto site = siteFeaturesFromMaps(set, std::move(maps), options);
  if (!site) return core::makeError(folder + ": " + site.error().message);
  site->folder = folder;
  return site;
}

}  // namespace latnav::learn
