#include "latnav/costlayers/Nav2Costmap.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <memory>

#include "latnav/costlayers/InflationLayer.hpp"
#include "latnav/io/RosMap.hpp"
#include "latnav/core/Format.hpp"

namespace latnav::costlayers {

namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();

//! Shortest text that reads back as the same double; YAML's .inf for infinity.
std::string yamlNumber(double v) {
  if (std::isinf(v)) return v > 0 ? ".inf" : "-.inf";
  return core::formatExact(v);
}

std::string yamlQuoted(const std::string& text) {
  std::string out = "\"";
  for (const char c : text) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

//! Cells within the inflation layer's inscribed radius of a cell that is lethal in `input` (the
//! layers below it), lethal cells excluded: the same distance test the layer's own table makes,
//! by a probe inflation layer whose radius is the inscribed radius.
core::Status markInscribed(const InflationLayer& layer, const core::CostGrid& input, core::Grid<std::uint8_t>& mask) {
  InflationLayer::Params probe;
  probe.inscribedRadius_m = layer.params().inscribedRadius_m;
  probe.inflationRadius_m = layer.params().inscribedRadius_m;
  probe.costScalingFactor = 0.0;
  probe.maxCost = 1.0f;
  probe.inscribedLethal = false;
  InflationLayer inscribed("inscribed", probe);
  if (auto s = inscribed.configure(input.geometry()); !s) return s;
  inscribed.update(input, CellWindow::all(input.geometry()));
  const core::CostGrid& c = inscribed.costs();
  for (std::size_t i = 0; i < mask.size(); ++i)
    if (c[i] == 1.0f) mask[i] = 1;
  return core::Ok{};
}

}  // namespace

core::Expected<Nav2Costmap> toNav2Costmap(const LayeredCostMap& map, const Nav2ExportOptions& options) {
  if (!(options.maxCost >= 0) || !std::isfinite(options.maxCost))
    return core::makeError("max cost: expected a finite cost > 0 (0: the largest exported), got " +
                           yamlNumber(options.maxCost));
  const std::size_t n = map.layerCount();
  std::vector<bool> selected(n, options.layers.empty());
  std::string names;
  for (std::size_t i = 0; i < n; ++i) names += (i ? ", " : "") + map.layer(i).name();
  for (const std::string& name : options.layers) {
    std::size_t i = 0;
    while (i < n && map.layer(i).name() != name) ++i;
    if (i == n) return core::makeError("layer '" + name + "': no such layer (expected one of: " + names + ")");
    if (selected[i]) return core::makeError("layer '" + name + "': given twice");
    selected[i] = true;
  }

  const core::GridGeometry& g = map.geometry();
  const CellWindow all = CellWindow::all(g);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  // Replays the combination of a full update: `below` holds every layer before the current one
  // (an inflation layer's input), `combined` the exported layers.
  core::CostGrid below(g, nan), combined(g, nan);
  core::Grid<std::uint8_t> inscribed(g, 0), lethalOther(g, 0);
  float inscribedCost = -1.0f;  // none exported
  Nav2Costmap out;
  for (std::size_t i = 0; i < n; ++i) {
    const CostLayer& layer = map.layer(i);
    if (selected[i]) {
      if (const auto* inflation = dynamic_cast<const InflationLayer*>(&layer)) {
        if (auto s = markInscribed(*inflation, below, inscribed); !s)
          return core::makeError("layer '" + layer.name() + "': " + s.error().message);
        inscribedCost =
            std::max(inscribedCost, inflation->params().inscribedLethal ? kInf : inflation->params().maxCost);
      } else {
        const core::CostGrid& c = layer.costs();
        for (std::size_t k = 0; k < c.size(); ++k)
          if (c[k] == kInf) lethalOther[k] = 1;
      }
      combineInto(combined, layer.costs(), layer.combineRule(), all);
      out.source += std::string(out.source.empty() ? "layers " : ", ") + layer.name();
    }
    combineInto(below, layer.costs(), layer.combineRule(), all);
  }
  // The master's own values where a layer knows the cell: exactly what the planner searches.
  std::shared_ptr<const core::CostGrid> master;
  if (options.layers.empty()) {
    master = map.master();
    out.source = "master";
  }

  out.codes = core::Grid<std::uint8_t>(g, io::kNav2NoInformation);
  out.unknownCost = map.params().unknownCost;
  out.scale.inscribedCost = inscribedCost < 0 ? kInf : inscribedCost;
  // Classes first; finite positive cells are marked 1 and levelled once the scale is known.
  double largest = 0.0;
  for (std::size_t k = 0; k < combined.size(); ++k) {
    if (std::isnan(combined[k])) continue;  // 255
    const float c = master ? (*master)[k] : combined[k];
    if (inscribed[k] && !lethalOther[k]) {
      out.codes[k] = io::kNav2InscribedInflatedObstacle;
    } else if (c == kInf) {
      out.codes[k] = io::kNav2LethalObstacle;
    } else if (c > 0) {
      out.codes[k] = 1;
      largest = std::max(largest, static_cast<double>(c));
    } else {
      out.codes[k] = io::kNav2FreeSpace;
    }
  }
  out.maxCost = options.maxCost > 0 ? options.maxCost : (largest > 0 ? largest : 1.0);
  out.scale.costPerLevel = out.maxCost / io::kNav2MaxNonObstacle;
  for (std::size_t k = 0; k < combined.size(); ++k) {
    if (out.codes[k] == 1) {
      const float c = master ? (*master)[k] : combined[k];
      out.codes[k] = io::encodeNav2Cost(c, out.scale.costPerLevel);
      if (c > out.maxCost) ++out.saturated;
    }
    ++out.counts[out.codes[k]];
  }
  return out;
}

core::Status writeNav2Costmap(const Nav2Costmap& costmap, const std::string& yamlPath) {
  std::string extra;
  extra += "# Nav2 costmap_2d codes, not occupancy: 0 free, 1..252 = latnav cost / latnav_cost_per_level,\n";
  extra += "# 253 inscribed, 254 lethal, 255 unknown (docs/nav2.md)\n";
  extra += std::string("latnav_costmap: ") + io::kNav2CostmapConvention + "\n";
  extra += "latnav_costmap_source: " + yamlQuoted(costmap.source) + "\n";
  extra += "latnav_cost_per_level: " + yamlNumber(costmap.scale.costPerLevel) + "\n";
  extra += "latnav_cost_max: " + yamlNumber(costmap.maxCost) + "\n";
  extra += "latnav_inscribed_cost: " + yamlNumber(costmap.scale.inscribedCost) + "\n";
  extra += "latnav_unknown_cost: " + yamlNumber(costmap.unknownCost) + "\n";
  return io::writeRosMapImage(costmap.codes, yamlPath, io::RosMapMode::Raw, extra);
}

}  // namespace latnav::costlayers
