// latnav costmap export: builds the stack exactly as `plan --profile` does (the same profile, map,
// scans, clouds, behaviour and site options) and writes its master cost, some of its layers or
// its ioc_reward layers alone in Nav2's costmap codes (costlayers/Nav2Costmap.hpp).
#include "CostmapCommands.hpp"

#include "CliSupport.hpp"

#include <nlohmann/json.hpp>

#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

#include "latnav/core/Version.hpp"
#include "latnav/costlayers/Nav2Costmap.hpp"
#include "latnav/learn/Behaviour.hpp"
#include "latnav/learn/SiteFeatures.hpp"
#include "latnav/navstack/Profile.hpp"

namespace latnav::app {

using json = nlohmann::json;

struct CostmapCommands {
  CLI::App* costmap = nullptr;
  CLI::App* exportCommand = nullptr;
  std::string profile, map, behaviour, site, out;
  std::vector<std::string> scans;  // laser logs, fused in order
  std::vector<std::string> clouds, layers;
  bool learnedOnly = false;
  double maxCost = 0.0;
};

std::shared_ptr<CostmapCommands> addCostmapCommands(CLI::App& app) {
  auto c = std::make_shared<CostmapCommands>();
  c->costmap = app.add_subcommand("costmap", "cost maps for other stacks");
  c->costmap->require_subcommand(1);
  auto* e = c->exportCommand = c->costmap->add_subcommand(
      "export",
      "a profile's master cost (what plan --profile searches) as a map_server YAML + PGM in Nav2's "
      "costmap codes: 0 free, 1..252 scaled, 253 inscribed, 254 lethal, 255 unknown (docs/nav2.md)");
  e->add_option("--profile", c->profile, "navigation profile YAML")->required();
  e->add_option("--map", c->map, "ROS map_server YAML that fills the profile's static layer (as plan --map)");
  e->add_option("--scans", c->scans, "laser logs (CARMEN .log[.gz] or scan CSV) fed into the profile's log_odds layer, in the order given");
  e->add_option("--clouds", c->clouds, "point clouds (PCD files) fed into the profile's log_odds layer after --scans");
  e->add_option("--behaviour", c->behaviour, "the weights of the profile's ioc_reward layers (latnav train --out)");
  e->add_option("--site", c->site, "with --behaviour: the feature maps (layer stack) the weights apply to");
  e->add_option("--layer", c->layers,
                "export these layers (repeatable), combined by their rules, instead of the master; "
                "cells they leave unknown are 255");
  e->add_flag("--learned-only", c->learnedOnly, "export the profile's ioc_reward layers alone (the learned cost)");
  e->add_option("--max-cost", c->maxCost,
                "the cost written as 252; higher costs saturate (default: the largest exported)")
      ->check(CLI::NonNegativeNumber);
  e->add_option("--out", c->out, "YAML to write (.yaml); the PGM is written beside it with the same stem")->required();
  return c;
}

int runCostmapCommands(const CostmapCommands& c, bool jsonOut) {
  if (!c.exportCommand || !*c.exportCommand) return -1;
  namespace fs = std::filesystem;
  const std::string extension = fs::path(c.out).extension().string();
  if (extension != ".yaml" && extension != ".yml")
    return fail("--out: expected a .yaml file (the PGM is written beside it), got '" + c.out + "'");
  if (c.learnedOnly && !c.layers.empty()) return fail("--learned-only and --layer: give one of them");
  auto profile = navstack::loadProfile(c.profile);
  if (!profile) return fail(profile.error().message);

  // The stack as `plan --profile` builds it (main.cpp), so the master is the one the planner sees.
  navstack::StackOptions so{c.map, c.scans};
  so.cloudFiles = c.clouds;
  if (!c.site.empty() && c.behaviour.empty()) return fail("--site needs --behaviour (its feature set)");
  if (!c.behaviour.empty()) {
    auto b = learn::Behaviour::load(c.behaviour);
    if (!b) return fail("--behaviour: " + b.error().message);
    so.behaviour = std::make_shared<const learn::Behaviour>(*b);
    if (!c.site.empty()) {
      auto site = learn::loadSiteFeatures(b->featureSet, c.site, {.lethalMap = ""});
      if (!site) return fail("--site: " + site.error().message);
      so.features = site->stack;
    }
  }

  costlayers::Nav2ExportOptions options;
  options.maxCost = c.maxCost;
  options.layers = c.layers;
  if (c.learnedOnly) {
    std::string types;
    for (const auto& l : profile->layers) {
      if (l.type == "ioc_reward") options.layers.push_back(l.name);
      types += (types.empty() ? "" : ", ") + l.name + " (" + l.type + ")";
    }
    if (options.layers.empty())
      return fail("--learned-only: profile '" + profile->name + "' (" + c.profile +
                  ") has no ioc_reward layer; its layers: " + types);
  }
  auto stack = navstack::buildStack(*profile, so);
  if (!stack) return fail(stack.error().message);
  auto costmap = costlayers::toNav2Costmap(stack->costMap(), options);
  if (!costmap) return fail((c.layers.empty() ? "" : "--layer: ") + costmap.error().message);
  if (auto s = costlayers::writeNav2Costmap(*costmap, c.out); !s) return fail(s.error().message);

  const std::string pgm = fs::path(c.out).replace_extension(".pgm").string();
  const auto& g = costmap->codes.geometry();
  std::size_t finite = 0;
  for (int v = 1; v <= io::kNav2MaxNonObstacle; ++v) finite += costmap->counts[v];
  const std::size_t freeCells = costmap->counts[io::kNav2FreeSpace];
  const std::size_t inscribed = costmap->counts[io::kNav2InscribedInflatedObstacle];
  const std::size_t lethal = costmap->counts[io::kNav2LethalObstacle];
  const std::size_t unknown = costmap->counts[io::kNav2NoInformation];
  if (jsonOut) {
    printJson(json{{"yaml", c.out},
                      {"image", pgm},
                      {"profile", profile->name},
                      {"source", costmap->source},
                      {"width", g.width},
                      {"height", g.height},
                      {"resolution", g.resolution_m},
                      {"cost_per_level", costmap->scale.costPerLevel},
                      {"cost_max", costmap->maxCost},
                      {"saturated", costmap->saturated},
                      {"cells",
                       {{"free", freeCells},
                        {"scaled", finite},
                        {"inscribed", inscribed},
                        {"lethal", lethal},
                        {"unknown", unknown}}}});
    return kExitOk;
  }
  std::cout << c.out << " + " << pgm << ": " << costmap->source << " of profile '" << profile->name << "', " << g.width
            << " x " << g.height << " cells at " << g.resolution_m << " m/cell\n"
            << "  free (0) " << freeCells << ", scaled (1..252) " << finite << ", inscribed (253) " << inscribed
            << ", lethal (254) " << lethal << ", unknown (255) " << unknown << "\n"
            << "  level v = cost / " << costmap->scale.costPerLevel << " (cost " << costmap->maxCost << " is 252)";
  if (costmap->saturated > 0) std::cout << "; " << costmap->saturated << " cells above it written as 252";
  std::cout << "\n";
  return kExitOk;
}

}  // namespace latnav::app
