// latnav profile check: loads a profile as plan --profile does and says what it composes (layers,
// planner, vehicle, generated primitives, notes), or the first problem by file, line and key.
#include "ProfileCommands.hpp"

#include "CliSupport.hpp"

#include <nlohmann/json.hpp>

#include <cstddef>
#include <iostream>
#include <string>

#include "latnav/core/Format.hpp"
#include "latnav/core/Version.hpp"
#include "latnav/lattice/PlannerTypes.hpp"
#include "latnav/navstack/Profile.hpp"
#include "latnav/primitives/PrimitiveGenerator.hpp"
#include "latnav/primitives/Vehicle.hpp"

namespace latnav::app {

using json = nlohmann::json;

struct ProfileCommands {
  CLI::App* check = nullptr;
  std::string file;
};

std::shared_ptr<ProfileCommands> addProfileCommands(CLI::App& app) {
  auto c = std::make_shared<ProfileCommands>();
  auto* prof = app.add_subcommand("profile", "navigation profiles");
  prof->require_subcommand(1);
  c->check = prof->add_subcommand("check", "validate a profile; names every problem by file, line and key");
  c->check->add_option("file", c->file, "profile YAML")->required();
  return c;
}

namespace {

int runProfileCheck(const ProfileCommands& c, bool jsonOut) {
  auto p = navstack::loadProfile(c.file);
  if (!p) return fail(p.error().message);
  if (jsonOut) {
    json layers = json::array();
    for (const auto& l : p->layers) layers.push_back({{"name", l.name}, {"type", l.type}});
    json j{{"latnav_version", kVersion}, {"profile", p->name}, {"valid", true}, {"layers", layers},
           {"notes", p->notes}, {"footprint_vertices", p->footprint.vertices().size()}};
    if (p->vehicle)
      j["vehicle"] = {{"name", p->vehicle->name}, {"urdf", p->vehicle->urdfPath},
                      {"limits", p->vehicle->limitsPath}, {"drive", primitives::toString(p->vehicle->drive)}};
    if (p->generate)
      j["primitives"] = {{"model", primitives::toString(p->generate->model)},
                         {"turning_radius_m", p->generate->turningRadius_m}};
    printJson(j);
    return kExitOk;
  }
  std::cout << c.file << ": profile '" << p->name << "' is valid: " << p->layers.size() << " layers (";
  for (std::size_t i = 0; i < p->layers.size(); ++i) std::cout << (i ? ", " : "") << p->layers[i].name;
  std::cout << "), planner " << lattice::toString(p->planner.algorithm) << "\n";
  if (p->vehicle)
    std::cout << "vehicle: " << p->vehicle->name << " (" << primitives::toString(p->vehicle->drive) << ", from "
              << p->vehicle->urdfPath << "): footprint of " << p->footprint.vertices().size() << " vertices"
              << (p->generate ? std::string(", primitives ") + primitives::toString(p->generate->model) +
                                    " at turning radius " + core::formatG(p->generate->turningRadius_m) + " m"
                              : std::string())
              << "\n";
  for (const std::string& note : p->notes) std::cout << "note: " << note << "\n";
  return kExitOk;
}

}  // namespace

int runProfileCommands(const ProfileCommands& c, bool jsonOut) {
  if (*c.check) return runProfileCheck(c, jsonOut);
  return -1;
}

}  // namespace latnav::app
