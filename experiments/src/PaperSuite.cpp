#include "latnav/experiments/PaperSuite.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <limits>
#include <random>
#include <sstream>

#include "latnav/core/AtomicFile.hpp"
#include "latnav/core/Format.hpp"
#include "latnav/core/Metrics.hpp"
#include "latnav/core/Version.hpp"
#include "latnav/experiments/Online.hpp"
#include "latnav/learn/RewardMaps.hpp"
#include "latnav/perception/FeatureStack.hpp"
#include "latnav/sim/WorldGen.hpp"

namespace latnav::experiments {

namespace fs = std::filesystem;
using json = nlohmann::json;

namespace {

using Clock = std::chrono::steady_clock;
double secondsSince(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// The paper's numbers (Tables 2, 3, 4 and 6), from a real Husky in the field.
const std::vector<PaperRow> kPaperA = {{"(A,B)", 7, 4.114, 3.488, 1.447, 3.036, 2.827, 1.376}};
const std::vector<PaperRow> kPaperB = {
    {"(D,E)", 4, 5.908, 5.636, 4.122, 3.648, 3.460, 3.233}, {"(B,I)", 4, 3.222, 3.698, 1.713, 4.174, 3.597, 2.263},
    {"(A,J)", 4, 4.242, 3.786, 3.530, 3.626, 3.836, 1.025}, {"(F,G)", 4, 2.641, 2.413, 1.871, 1.738, 1.844, 1.018},
    {"(Q,R)", 4, 2.443, 2.470, 1.341, 2.003, 1.988, 0.723}, {"(L,M)", 4, 2.913, 3.169, 1.178, 1.748, 1.373, 1.344},
    {"(P,Q)", 2, 1.496, 1.496, 1.246, 1.130, 1.130, 1.086}, {"(L,O)", 1, kNaN, kNaN, 3.604, kNaN, kNaN, 1.993},
    {"(M,N)", 1, kNaN, kNaN, 4.682, kNaN, kNaN, 2.164}};
const std::vector<PaperRow> kPaperCovert = {{"(P,Q)", 4, 5.201, 4.457, 3.422, 1.415, 1.362, 1.160}};
const std::vector<PaperRow> kPaperZod = {{"(Q,U)", 4, 1.703, 1.703, 1.320, 1.682, 1.666, 1.381},
                                         {"(B,V)", 2, 1.047, 1.047, 0.904, 0.775, 0.775, 0.720},
                                         {"(C,V)", 4, 1.263, 1.251, 1.127, 1.100, 1.204, 0.677}};

//! A number in the report's tables and messages: 3 decimals, "--" for none (NaN, infinite).
std::string fmt(double v) { return core::formatFixed(v, 3, "--"); }

std::vector<std::string> trainingWaypoints(const sim::World& w) {
  std::vector<std::string> out;
  for (const auto& wp : w.waypoints)
    if (w.trainingArea && w.trainingArea->contains(wp.position)) out.push_back(wp.name);
  return out;
}

//! Ordered pairs of training waypoints at least minDistance apart, in a seeded order, repeated
//! (other seeds give other drives) until there are `count`.
std::vector<std::pair<std::string, std::string>> trainingPairs(const sim::World& w, int count, double minDistance,
                                                               double maxDistance, std::uint64_t seed) {
  const auto names = trainingWaypoints(w);
  std::vector<std::pair<std::string, std::string>> all;
  for (const auto& a : names)
    for (const auto& b : names) {
      if (a == b) continue;
      const auto pa = w.waypoint(a)->position, pb = w.waypoint(b)->position;
      const double d = std::hypot(pa.x - pb.x, pa.y - pb.y);
      if (d >= minDistance && d <= maxDistance) all.push_back({a, b});
    }
  std::mt19937_64 rng(seed);
  for (std::size_t i = all.size(); i > 1; --i) std::swap(all[i - 1], all[static_cast<std::size_t>(rng() % i)]);
  std::vector<std::pair<std::string, std::string>> out;
  for (int k = 0; !all.empty() && k < count; ++k) out.push_back(all[static_cast<std::size_t>(k) % all.size()]);
  return out;
}

//! [m] lane spacing of covert's training survey: the camera (15 m range, 83 degrees wide) labels
//! every cell between two lanes.
constexpr double kCovertSurvey_m = 8.0;

struct ExperimentPlan {
  std::string name, title, worldName, featureFile;
  sim::DemoBehaviour behaviour;
  int demos;
  int sites;
  int trials;
  std::vector<PaperRow> paper;
  bool reuseEdgeOfRoad = false;  //!< edge_of_road_b: the behaviour learned in A
  //! [m] the survey of each demonstration's area before it is driven (ExperimentSetup::
  //! surveyLaneSpacing_m; 0: none). Covert only: its cue, how far a building is, lies outside
  //! the camera's swath along the route; for zod the survey let IOC runs enter zones
  //! (docs/transfer.md). --survey overrides it for every experiment.
  double survey_m = 0.0;
};

//! A behaviour's cost per metre of a cell whose features are all zero but the bias (what cells
//! the camera never labelled had in training): (c_min + exp(theta_bias) + the length term) / r.
float unlabelledCost_per_m(const learn::Behaviour& b, double resolution_m) {
  const auto names = b.featureNames();
  double u = 0.0;
  for (std::size_t i = 0; i < names.size() && i < b.weights.size(); ++i)
    if (names[i] == "bias") u = b.weights[i];
  const double length = b.primitiveTerms.empty() ? 0.0 : b.primitiveTerms.front();
  return static_cast<float>((learn::modelCellCost(u, b.minStepCost) + length) / resolution_m);
}

//! Pixels per cell of a grid's picture: 2, or more (up to 6) for small grids, so that the short
//! side has at least 600 px and the picture's text stays readable (issue 18).
int pixelsPerCell(const core::GridGeometry& g) {
  const int shortSide = std::max(1, std::min(g.width, g.height));
  return std::clamp((600 + shortSide - 1) / shortSide, 2, 6);
}

void finishOutcome(ExperimentOutcome& out) {
  double si = 0.0, sb = 0.0;
  int ni = 0, nb = 0;
  bool iocInZone = false, baselineInZone = false;
  for (const auto& s : out.sites)
    for (const auto& r : s.runs) {
      if (r.step.driver == Driver::Ioc && std::isfinite(r.mhd_m)) si += r.mhd_m, ++ni;
      if (r.step.driver == Driver::Baseline && std::isfinite(r.mhd_m)) sb += r.mhd_m, ++nb;
      if (r.step.driver == Driver::Ioc && r.zoneSamples > 0) iocInZone = true;
      if (r.step.driver == Driver::Baseline && r.zoneSamples > 0) baselineInZone = true;
    }
  out.iocMeanAll = ni ? si / ni : kNaN;
  out.baselineMeanAll = nb ? sb / nb : kNaN;
  out.iocBetter = ni > 0 && nb > 0 && out.iocMeanAll < out.baselineMeanAll;
  out.iocAvoidsZones = !iocInZone;
  out.baselineEntersZone = baselineInZone;
  out.extraNames = out.sites.empty() ? std::vector<std::string>{} : out.sites.front().extraNames;
  out.extraMeanAll.assign(out.extraNames.size(), kNaN);
  for (std::size_t k = 0; k < out.extraNames.size(); ++k) {
    double sum = 0.0;
    int n = 0;
    for (const auto& s : out.sites)
      for (const auto& r : s.runs)
        if (r.step.driver == Driver::Extra && r.extra == static_cast<int>(k) && std::isfinite(r.mhd_m)) sum += r.mhd_m, ++n;
    if (n > 0) out.extraMeanAll[k] = sum / n;
  }
}

//! The drawing colour (BGR) of the k-th extra profile in the site figures (after GT white, IOC
//! blue, baseline red).
void extraColour(std::size_t k, std::uint8_t& b, std::uint8_t& g, std::uint8_t& r) {
  static const std::uint8_t colours[][3] = {{40, 180, 40}, {200, 40, 200}, {0, 200, 230}, {230, 200, 0}, {0, 120, 255}, {140, 140, 140}};
  const auto& c = colours[k % 6];
  b = c[0], g = c[1], r = c[2];
}
const char* extraColourName(std::size_t k) {
  static const char* names[] = {"green", "magenta", "yellow", "cyan", "orange", "grey"};
  return names[k % 6];
}

//! A world's overview picture: title, legend of zones and training area, scale bar.
sim::WorldImage annotatedWorld(const sim::World& world, const std::string& title) {
  sim::WorldImage img = renderWorld(world, 3.0);
  sim::annotateMap(img, title, sim::worldLegend(world));
  return img;
}

//! A name with every character but letters, digits, '-' and '_' replaced by '_' (for file names).
std::string fileSafe(std::string name) {
  for (char& ch : name)
    if (!std::isalnum(static_cast<unsigned char>(ch)) && ch != '-' && ch != '_') ch = '_';
  return name;
}

//! The profile name of a site's runs by a driver ("baseline" or "ioc"), the driver's word when none ran.
std::string setupName(const SiteResult& r, const std::string& driver) {
  for (const auto& run : r.runs)
    if (toString(run.step.driver) == driver && !run.profile.empty()) return run.profile;
  return driver;
}

std::string experimentMarkdown(const ExperimentOutcome& x) {
  std::ostringstream md;
  md << "## " << x.title << "\n\n";
  const auto& tr = x.trained.training;
  md << "Training: " << x.trained.demos.size() << " demonstrations (";
  for (std::size_t i = 0; i < x.trained.demos.size(); ++i) md << (i ? ", " : "") << x.trained.demos[i].name;
  md << "), " << x.trained.behaviour.featureSet.featureCount() << " features, status " << learn::toString(tr.status) << ", "
     << tr.evaluations << " evaluations, log-likelihood " << fmt(tr.initialLogLikelihood) << " -> " << fmt(tr.logLikelihood)
     << ", " << fmt(x.trained.seconds) << " s" << (x.name == "edge_of_road_b" ? " (the behaviour learned in environment A)" : "")
     << ".\n\n";
  if (x.trained.lattice && x.trained.latticeTraining) {
    const auto& lt = *x.trained.latticeTraining;
    md << "Lattice learner (learn/LatticeMaxEnt.hpp, the IOC profile's primitives) on the same demonstrations, warm "
          "started from the grid learner's weights: status "
       << learn::toString(lt.status) << ", " << lt.evaluations << " evaluations, log-likelihood " << fmt(lt.initialLogLikelihood)
       << " -> " << fmt(lt.logLikelihood) << ", " << fmt(x.trained.latticeSeconds) << " s; cost floor c_min "
       << fmt(x.trained.lattice->minStepCost) << " nats per cell length; primitive terms";
    for (std::size_t j = 0; j < x.trained.lattice->primitiveTerms.size(); ++j)
      md << (j ? ", " : " ") << learn::primitiveTermName(j) << " " << fmt(x.trained.lattice->primitiveTerms[j]) << " "
         << learn::primitiveTermUnit(j);
    for (std::size_t k = 0; k < x.trained.lattice->headingFeatures.size(); ++k)
      md << "; heading feature " << x.trained.lattice->headingFeatures[k].name() << " term "
         << fmt(x.trained.lattice->headingTerms[k]) << " nats per cell length"
         << (k < x.trained.headingDemonstrated.size()
                 ? " (the demonstrations' chains cross " + fmt(x.trained.headingDemonstrated[k]) +
                       " cell lengths of it, the trained model expects " + fmt(x.trained.headingExpected[k]) + ")"
                 : std::string());
    md << ". Its plans run as the profile `" << (x.extraNames.empty() ? std::string("?") : x.extraNames.back()) << "`.\n\n";
  }
  if (!x.rightSide.empty()) {
    md << "Executed samples on the right half of the road in the direction of travel (of those on a road cell with a "
          "side; the demonstrator's rule):\n\n| driver | samples | on the right |\n|---|---|---|\n";
    for (const auto& r : x.rightSide)
      md << "| " << r.driver << " | " << r.samples << " | " << fmt(100.0 * r.fraction()) << " % |\n";
    md << "\n";
  }
  if (std::isfinite(x.trained.plannedLogLikelihood))
    md << "With the learned weights, the executed demonstrations have log-likelihood " << fmt(x.trained.executedLogLikelihood)
       << " and the demonstrator's own planned paths (what it meant to drive, on the same maps) "
       << fmt(x.trained.plannedLogLikelihood) << " (summed over the demonstrations).\n\n";
  md << "| Test site (paper) | site here | length [m] | trials | Baseline mean | median | best | IOC mean | median | best | "
        "paper Baseline mean / median / best | paper IOC mean / median / best |\n";
  md << "|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (std::size_t s = 0; s < x.sites.size(); ++s) {
    const auto& r = x.sites[s];
    const int trials = static_cast<int>(
        std::count_if(r.runs.begin(), r.runs.end(), [](const RunRecord& run) { return run.step.driver == Driver::GroundTruth; }));
    md << "| " << (s < x.paper.size() ? x.paper[s].site + (x.paper[s].trials != trials ? " (" + std::to_string(x.paper[s].trials) + " trials in the paper)" : "") : "-")
       << " | (" << r.from << "," << r.to << ") | " << fmt(r.distance_m) << " | " << trials << " | " << fmt(r.baseline.mean)
       << " | " << fmt(r.baseline.median) << " | " << fmt(r.baseline.best) << " | " << fmt(r.ioc.mean) << " | "
       << fmt(r.ioc.median) << " | " << fmt(r.ioc.best) << " | ";
    if (s < x.paper.size())
      md << fmt(x.paper[s].baselineMean) << " / " << fmt(x.paper[s].baselineMedian) << " / " << fmt(x.paper[s].baselineBest)
         << " | " << fmt(x.paper[s].iocMean) << " / " << fmt(x.paper[s].iocMedian) << " / " << fmt(x.paper[s].iocBest) << " |\n";
    else
      md << "- | - |\n";
  }
  md << "\n";
  if (!x.extraNames.empty()) {
    md << "Further planners (per trial after the paper's three runs, in the ground truth's direction, on the maps "
          "built so far; MHD in m):\n\n";
    md << "| site here | planner | runs | failures | mean | median | best |\n|---|---|---|---|---|---|---|\n";
    for (const auto& r : x.sites) {
      md << "| (" << r.from << "," << r.to << ") | " << setupName(r, "baseline") << " (paper baseline) | " << r.baseline.runs
         << " | " << r.baseline.failures << " | " << fmt(r.baseline.mean) << " | " << fmt(r.baseline.median) << " | "
         << fmt(r.baseline.best) << " |\n";
      md << "| (" << r.from << "," << r.to << ") | " << setupName(r, "ioc") << " (IOC) | " << r.ioc.runs << " | "
         << r.ioc.failures << " | " << fmt(r.ioc.mean) << " | " << fmt(r.ioc.median) << " | " << fmt(r.ioc.best) << " |\n";
      for (std::size_t k = 0; k < r.extras.size() && k < r.extraNames.size(); ++k)
        md << "| (" << r.from << "," << r.to << ") | " << r.extraNames[k] << " | " << r.extras[k].runs << " | "
           << r.extras[k].failures << " | " << fmt(r.extras[k].mean) << " | " << fmt(r.extras[k].median) << " | "
           << fmt(r.extras[k].best) << " |\n";
    }
    md << "\nFurther planners over all sites:";
    for (std::size_t k = 0; k < x.extraNames.size(); ++k)
      md << (k ? "," : "") << " " << x.extraNames[k] << " mean MHD " << fmt(x.extraMeanAll[k]) << " m";
    md << ".\n\n";
  }
  int failures = 0, iocCollisions = 0, baselineCollisions = 0;
  for (const auto& r : x.sites) {
    failures += r.ioc.failures + r.baseline.failures;
    iocCollisions += r.ioc.runsColliding;
    baselineCollisions += r.baseline.runsColliding;
  }
  md << "Over all sites: baseline mean MHD " << fmt(x.baselineMeanAll) << " m, IOC " << fmt(x.iocMeanAll) << " m";
  if (failures > 0) md << "; " << failures << " planner run(s) failed (no plan or goal not reached; left out of the means)";
  md << ".\n";
  if (iocCollisions + baselineCollisions > 0)
    md << "Executed runs that touched a solid cell (tracking error and steering noise near obstacles): IOC "
       << iocCollisions << ", baseline " << baselineCollisions << ".\n";
  if (x.behaviour == sim::DemoBehaviour::ZoneAvoidance) {
    md << "Zones of danger: IOC trajectories " << (x.iocAvoidsZones ? "never enter a zone" : "**enter a zone**")
       << "; baseline trajectories " << (x.baselineEntersZone ? "enter at least one" : "enter none") << ".\n";
  }
  // Covert: the learned contrast between cover and open ground, beside the demonstrator's own.
  if (x.behaviour == sim::DemoBehaviour::Covert)
    for (const auto& r : x.sites)
      if (std::isfinite(r.nearSolidCost) && std::isfinite(r.farFromSolidCost))
        md << "Learned contrast at (" << r.from << "," << r.to << "): an observed cell 0.5 to 2.5 m from a building (the camera's map) costs "
           << fmt(r.nearSolidCost) << " per cell on average, one farther than 5.5 m from any " << fmt(r.farFromSolidCost)
           << " (ratio " << fmt(r.farFromSolidCost / r.nearSolidCost)
           << "); the demonstrator's own costs are 1 and 10 (ratio 10)."
           << (r.ioc.mean >= r.baseline.mean
                   ? " The learned ratio is too weak to keep IOC by the buildings across open stretches: it takes "
                     "the shorter open route the demonstrator avoids (docs/transfer.md)."
                   : "")
           << "\n";
  // Where the reproduction contradicts the paper at a site, say so (nothing is tuned to win).
  for (std::size_t s = 0; s < x.sites.size() && s < x.paper.size(); ++s) {
    const auto& r = x.sites[s];
    const auto& p = x.paper[s];
    const double paperB = std::isfinite(p.baselineMean) ? p.baselineMean : p.baselineBest;
    const double paperI = std::isfinite(p.iocMean) ? p.iocMean : p.iocBest;
    if (std::isfinite(r.ioc.mean) && std::isfinite(r.baseline.mean) && ((r.ioc.mean < r.baseline.mean) != (paperI < paperB)))
      md << "- At " << p.site << " (here (" << r.from << "," << r.to << ")) the reproduction disagrees with the paper: "
         << (r.ioc.mean < r.baseline.mean ? "IOC" : "the baseline") << " has the lower mean here.\n";
  }
  std::string extraLegend;
  for (std::size_t k = 0; k < x.extraNames.size(); ++k) extraLegend += std::string(", ") + x.extraNames[k] + " " + extraColourName(k);
  md << "\nFigures: `" << x.name << "_site*.png` (GT white on black, IOC blue, baseline red" << extraLegend
     << "; zones purple hatched circles; a legend and a scale bar on each), `" << x.name
     << "_cost*.png` (the learned cost per cell on the site's sensed maps as the IOC planner sees it, dark = cheap; solid cells and cells the camera never labelled (unknown cost) bright), `" << x.name
     << "_features.png` (the first demonstration's sensed binary maps). Time " << fmt(x.seconds) << " s.\n\n";
  return md.str();
}

core::Expected<json> writeExperimentFiles(const fs::path& out, const ExperimentOutcome& x, const sim::World& world) {
  json je{{"name", x.name}, {"world", x.worldName}, {"seconds", x.seconds}, {"ioc_mean_all", x.iocMeanAll},
          {"baseline_mean_all", x.baselineMeanAll}, {"ioc_better", x.iocBetter},
          {"ioc_avoids_zones", x.iocAvoidsZones}, {"baseline_enters_zone", x.baselineEntersZone}};
  je["extra_profiles"] = json::array();
  for (std::size_t k = 0; k < x.extraNames.size(); ++k)
    je["extra_profiles"].push_back({{"profile", x.extraNames[k]},
                                    {"mean_all", std::isfinite(x.extraMeanAll[k]) ? json(x.extraMeanAll[k]) : json(nullptr)}});
  je["weights"] = json::object();
  const auto names = x.trained.behaviour.featureNames();
  for (std::size_t f = 0; f < names.size(); ++f) je["weights"][names[f]] = x.trained.behaviour.weights[f];
  for (const auto& s : x.sites) {
    json js{{"from", s.from}, {"to", s.to}, {"distance_m", s.distance_m}};
    for (const auto& r : s.runs)
      js["runs"].push_back({{"trial", r.step.trial}, {"driver", toString(r.step.driver)}, {"profile", r.profile},
                            {"forward", r.step.forward},
                            {"cost", std::isfinite(r.cost) ? json(r.cost) : json(nullptr)},
                            {"length_m", std::isfinite(r.length_m) ? json(r.length_m) : json(nullptr)},
                            {"ok", r.ok}, {"mhd_m", std::isfinite(r.mhd_m) ? json(r.mhd_m) : json(nullptr)},
                            {"zone_samples", r.zoneSamples}, {"collision_samples", r.collisionSamples}, {"plan_seconds", r.planSeconds}, {"status", r.status}});
    je["sites"].push_back(js);
  }
  // Figures and the learned behaviour.
  if (auto s = x.trained.behaviour.save((out / (x.name + "_behaviour.yaml")).string()); !s) return s.error();
  if (x.trained.lattice)
    if (auto s = x.trained.lattice->save((out / (x.name + "_lattice_behaviour.yaml")).string()); !s) return s.error();
  if (!x.trained.firstDemoMaps.empty()) {
    const auto& g = x.trained.firstDemoMaps.begin()->second.geometry();
    if (auto s = perception::writeFeatureMapPng(x.trained.firstDemoMaps, (out / (x.name + "_features.png")).string(),
                                                pixelsPerCell(g));
        !s)
      return s.error();
  }
  const sim::WorldImage full = renderWorld(world, 6.0);
  for (std::size_t s = 0; s < x.sites.size(); ++s) {
    const auto& site = x.sites[s];
    // At least 600 px on the shorter side (issue 18), enlarged before the lines are drawn.
    sim::WorldImage img = enlargedTo(cropImage(full, site.geometry), 600);
    // Ground truth underneath (wider), then the extra profiles, the baseline, and IOC on top.
    for (const Driver who : {Driver::GroundTruth, Driver::Extra, Driver::Baseline, Driver::Ioc})
      for (const auto& r : site.runs) {
        if (r.trajectory.poses.empty() || r.step.driver != who) continue;
        if (who == Driver::GroundTruth) sim::drawGroundTruth(img, r.trajectory.poses, 4);
        if (who == Driver::Baseline) sim::drawPolyline(img, r.trajectory.poses, 40, 40, 230, 2);
        if (who == Driver::Ioc) sim::drawPolyline(img, r.trajectory.poses, 230, 120, 20, 2);
        if (who == Driver::Extra) {
          std::uint8_t b, g, rr;
          extraColour(static_cast<std::size_t>(std::max(0, r.extra)), b, g, rr);
          sim::drawPolyline(img, r.trajectory.poses, b, g, rr, 2);
        }
      }
    std::vector<sim::LegendEntry> legend{sim::groundTruthLegend(), {setupName(site, "ioc"), 230, 120, 20},
                                    {setupName(site, "baseline"), 40, 40, 230}};
    for (std::size_t k = 0; k < site.extraNames.size(); ++k) {
      sim::LegendEntry e{site.extraNames[k], 0, 0, 0};
      extraColour(k, e.b, e.g, e.r);
      legend.push_back(e);
    }
    for (auto& e : sim::worldLegend(world)) legend.push_back(std::move(e));
    const std::string tag = std::to_string(s + 1);
    sim::annotateMap(img, x.name + " site " + tag + ": " + site.from + " to " + site.to, legend);
    if (auto st = sim::writeWorldImage(img, (out / (x.name + "_site" + tag + ".png")).string()); !st) return st.error();
    if (site.iocCost.size() > 0)
      if (auto st = learn::writeCostPng(site.iocCost, (out / (x.name + "_cost" + tag + ".png")).string(),
                                        pixelsPerCell(site.iocCost.geometry()));
          !st)
        return st.error();
    for (const auto& r : site.runs) {
      const std::string who = r.step.driver == Driver::Extra
                                  ? "extra" + std::to_string(r.extra + 1) + "-" + fileSafe(r.profile)
                                  : std::string(toString(r.step.driver));
      const std::string f = x.name + "_site" + tag + "_trial" + std::to_string(r.step.trial) + "_" + who + ".csv";
      if (!r.trajectory.poses.empty())
        if (auto st = sim::writeTrajectoryCsv(r.trajectory, (out / f).string()); !st) return st.error();
    }
  }
  return je;
}

}  // namespace

std::vector<std::pair<std::string, std::string>> candidateSites(const sim::World& world, double minDistance_m,
                                                                double maxDistance_m, std::uint64_t seed) {
  std::vector<std::pair<std::string, std::string>> all;
  for (std::size_t i = 0; i < world.waypoints.size(); ++i)
    for (std::size_t j = i + 1; j < world.waypoints.size(); ++j) {
      const auto& a = world.waypoints[i];
      const auto& b = world.waypoints[j];
      if (world.trainingArea && (world.trainingArea->contains(a.position) || world.trainingArea->contains(b.position)))
        continue;
      const double d = std::hypot(a.position.x - b.position.x, a.position.y - b.position.y);
      if (d >= minDistance_m && d <= maxDistance_m) all.push_back({a.name, b.name});
    }
  std::mt19937_64 rng(seed);
  for (std::size_t i = all.size(); i > 1; --i) std::swap(all[i - 1], all[static_cast<std::size_t>(rng() % i)]);
  return all;
}

namespace {

// ---- The suite, section by section (runPaperSuite) ----

using WaypointPairs = std::vector<std::pair<std::string, std::string>>;

//! A progress line to SuiteOptions::progress, when it has one.
void say(const SuiteOptions& o, const std::string& s) {
  if (o.progress) o.progress(s);
}

//! The suite's progress count (SuiteOptions::progressCount): steps done of `total` (per experiment
//! its training and its test sites, then the on-line scenario).
struct SuiteProgress {
  const SuiteOptions& o;
  std::size_t total = 0, done = 0;
  void stepDone() {
    if (o.progressCount) o.progressCount(++done, total);
  }
};

//! Whether experiment `name` is asked for: keep_right only when named, the others when --only is
//! empty or names them.
bool isWanted(const SuiteOptions& o, const std::string& name) {
  const bool named = std::find(o.only.begin(), o.only.end(), name) != o.only.end();
  return name == "keep_right" ? named : (o.only.empty() || named);
}

//! Whether the plan's training runs: asked for, or edge_of_road_a's behaviour for edge_of_road_b.
bool trains(const SuiteOptions& o, const ExperimentPlan& plan) {
  return isWanted(o, plan.name) || (plan.name == "edge_of_road_a" && isWanted(o, "edge_of_road_b"));
}

//! The experiments' setup, bounded by iteration caps (the options' overrides applied), with the
//! options' extra profiles.
core::Expected<ExperimentSetup> suiteSetup(const SuiteOptions& o) {
  auto setup = loadExperimentSetup(o.root);
  if (!setup) return setup.error();
  // Iteration caps, not time, bound the suite's training (reproducible on any machine).
  setup->trainTimeLimit_s = 300.0;
  setup->trainMaxIterations = o.quick ? 40 : 150;
  // The same for planning: ARA* runs to its final epsilon (a 60 s safety limit instead of the
  // profiles' 5 s), so a loaded machine does not change which plans the suite scores.
  for (auto* p : {&setup->baseline, &setup->ioc}) {
    p->planner.timeLimit_s = 60.0;
    p->grid.timeLimit_s = 60.0;
  }
  if (o.trainTimeLimit_s) setup->trainTimeLimit_s = *o.trainTimeLimit_s;
  if (o.l2) setup->l2 = *o.l2;
  if (o.trainIterations) setup->trainMaxIterations = *o.trainIterations;
  for (const auto& file : o.extraProfiles) {
    auto p = loadTrialProfile(file);
    if (!p) return core::makeError("--profiles: " + p.error().message);
    setup->extraProfiles.push_back(std::move(*p));
  }
  return setup;
}

//! The suite's experiments: the paper's four tables, and keep_right beyond the paper.
std::vector<ExperimentPlan> suitePlans(const SuiteOptions& o) {
  return {
      {"edge_of_road_a", "Edge of road, environment A (paper Table 2)", "A", "edge_of_road.yaml", sim::DemoBehaviour::EdgeOfRoad,
       6, 1, o.quick ? 2 : 7, kPaperA, false},
      {"edge_of_road_b", "Edge of road, environment B (paper Table 3)", "B", "edge_of_road.yaml", sim::DemoBehaviour::EdgeOfRoad,
       6, o.quick ? 2 : 9, o.quick ? 2 : 4, kPaperB, true},
      {"covert", "Covert traversal, environment B (paper Table 4)", "B", "covert.yaml", sim::DemoBehaviour::Covert, 4, 1,
       o.quick ? 2 : 4, kPaperCovert, false, kCovertSurvey_m},
      {"zod", "Zone-of-danger avoidance, environment B (paper Table 6)", "B", "standard.yaml", sim::DemoBehaviour::ZoneAvoidance,
       o.quick ? 8 : 12, o.quick ? 1 : 3, o.quick ? 2 : 4, kPaperZod, false},
      // Beyond the paper (issue 23), run only when named (--only keep_right): the demonstrator
      // keeps to the right of the road in its direction of travel; the grid learner and the
      // lattice learner with the heading feature wrong_side:road are trained on the same drives.
      // Environment B: its training area has junctions, where keeping right costs path length
      // (at a left turn the inner, shorter side is the oncoming half). Environment A's training
      // area is one straight road whose waypoints lie on the centre line: there keeping right
      // costs nothing, so how strongly the demonstrator prefers it cannot be learned from it.
      {"keep_right", "Keep right, environment B (beyond the paper: issue 23)", "B", "edge_of_road.yaml",
       sim::DemoBehaviour::KeepRight, 6, o.quick ? 2 : 4, o.quick ? 2 : 4, {}, false},
  };
}

//! Errors: an --only name that is no experiment of the suite, a feature set for a behaviour it has not.
core::Status checkSuiteSelection(const SuiteOptions& o, const std::vector<ExperimentPlan>& plans) {
  for (const auto& name : o.only)
    if (name != "online" && std::none_of(plans.begin(), plans.end(), [&](const ExperimentPlan& p) { return p.name == name; }))
      return core::makeError("experiment '" + name + "' is not one of edge_of_road_a, edge_of_road_b, covert, zod, online, keep_right");
  for (const auto& [behaviour, file] : o.featureSets)
    if (behaviour != "edge_of_road" && behaviour != "covert" && behaviour != "zod")
      return core::makeError("feature set for '" + behaviour + "' (" + file +
                             "): expected a behaviour of the suite: edge_of_road, covert or zod");
  return core::Ok{};
}

//! The two worlds, generated once (seeded) as the experiments asked for need them.
struct SuiteWorlds {
  sim::WorldGenParams pa, pb;
  std::optional<sim::World> a, b;
  const sim::World& named(const std::string& worldName) const { return worldName == "A" ? *a : *b; }
};

//! Generates the worlds and, with an output folder, saves them (and their pictures) with the report.
core::Expected<SuiteWorlds> suiteWorlds(const SuiteOptions& o) {
  SuiteWorlds w;
  w.pa = sim::WorldGenParams{sim::WorldKind::Intersection, o.seed, o.quick ? 110.0 : 160.0, o.quick ? 0.2 : 0.1, 4};
  w.pb = sim::WorldGenParams{sim::WorldKind::Village, o.seed + 1, o.quick ? 150.0 : 220.0, o.quick ? 0.2 : 0.1, o.quick ? 8 : 12};
  const bool needA = isWanted(o, "edge_of_road_a") || isWanted(o, "edge_of_road_b");
  const bool needB = isWanted(o, "edge_of_road_b") || isWanted(o, "covert") || isWanted(o, "zod") || isWanted(o, "keep_right");
  if (needA) {
    auto g = sim::generateWorld(w.pa);
    if (!g) return g.error();
    w.a = std::move(*g);
  }
  if (needB) {
    auto g = sim::generateWorld(w.pb);
    if (!g) return g.error();
    w.b = std::move(*g);
  }
  if (!o.out.empty()) {
    std::error_code ec;
    fs::create_directories(o.out, ec);
    if (ec) return core::makeError(o.out + ": cannot create the report folder: " + ec.message());
    if (w.a) {
      if (auto s = sim::writeWorld(*w.a, (fs::path(o.out) / "world_a").string()); !s) return s.error();
      if (auto s = sim::writeWorldImage(annotatedWorld(*w.a, "world A"), (fs::path(o.out) / "world_a.png").string()); !s) return s.error();
    }
    if (w.b) {
      if (auto s = sim::writeWorld(*w.b, (fs::path(o.out) / "world_b").string()); !s) return s.error();
      if (auto s = sim::writeWorldImage(annotatedWorld(*w.b, "world B"), (fs::path(o.out) / "world_b.png").string()); !s) return s.error();
    }
  }
  return w;
}

//! The progress steps planned: per experiment its training and its test sites, then the on-line scenario.
std::size_t suiteSteps(const SuiteOptions& o, const std::vector<ExperimentPlan>& plans) {
  std::size_t steps = 0;
  for (const ExperimentPlan& plan : plans) {
    if (!trains(o, plan)) continue;
    ++steps;
    if (isWanted(o, plan.name)) steps += static_cast<std::size_t>(std::max(plan.sites, 1));
  }
  if (isWanted(o, "online")) ++steps;
  return steps;
}

//! Zone avoidance's demonstrations: pairs whose plain route meets a zone first (they show the avoidance).
core::Expected<WaypointPairs> zoneDemoPairs(const ExperimentPlan& plan, const sim::World& trainWorld,
                                            const ExperimentSetup& setup, std::uint64_t seed) {
  WaypointPairs pairs;
  auto all = trainingPairs(trainWorld, 1000, 15.0, 80.0, seed);
  auto plainCost = sim::demonstratorCost(trainWorld, sim::DemoBehaviour::EdgeOfRoad, setup.demonstrator);
  if (!plainCost) return plainCost.error();
  WaypointPairs crossing, other;
  for (const auto& pr : all) {
    if (std::find(crossing.begin(), crossing.end(), pr) != crossing.end() ||
        std::find(other.begin(), other.end(), pr) != other.end())
      continue;
    auto p = sim::planOnCost(*plainCost, trainWorld.waypoint(pr.first)->position, trainWorld.waypoint(pr.second)->position,
                        setup.demonstrator, &trainWorld);
    if (!p) continue;
    bool meets = false;
    for (const auto& q : *p) meets = meets || trainWorld.inZone({q.x, q.y});
    (meets ? crossing : other).push_back(pr);
  }
  for (int k = 0; static_cast<int>(pairs.size()) < plan.demos && k < plan.demos; ++k) {
    if (k < static_cast<int>(crossing.size()) * 2 && !crossing.empty())
      pairs.push_back(crossing[static_cast<std::size_t>(k) % crossing.size()]);
    else if (!other.empty())
      pairs.push_back(other[static_cast<std::size_t>(k) % other.size()]);
  }
  return pairs;
}

//! Covert's demonstrations: a demonstrator shows the behaviour where it matters, the pairs whose
//! covert route differs most from the shortest drivable route (the directed MHD between the two plans).
core::Expected<WaypointPairs> covertDemoPairs(const ExperimentPlan& plan, const sim::World& trainWorld,
                                              const ExperimentSetup& setup, std::uint64_t seed) {
  WaypointPairs pairs;
  auto all = trainingPairs(trainWorld, 1000, 15.0, 80.0, seed);
  auto covertCost = sim::demonstratorCost(trainWorld, sim::DemoBehaviour::Covert, setup.demonstrator);
  if (!covertCost) return covertCost.error();
  core::CostGrid shortest = *covertCost;
  for (auto& c : shortest.values()) c = std::isfinite(c) ? 1.0f : c;
  std::vector<std::pair<double, std::pair<std::string, std::string>>> scored;
  for (const auto& pr : all) {
    // One route once: a pair and its reverse are the same route (driven back), no new information.
    if (std::any_of(scored.begin(), scored.end(), [&](const auto& x) {
          return x.second == pr || (x.second.first == pr.second && x.second.second == pr.first);
        }))
      continue;
    const auto a = trainWorld.waypoint(pr.first)->position, b = trainWorld.waypoint(pr.second)->position;
    auto pc = sim::planOnCost(*covertCost, a, b, setup.demonstrator, &trainWorld);
    auto ps = sim::planOnCost(shortest, a, b, setup.demonstrator, &trainWorld);
    if (!pc || !ps) continue;
    std::vector<core::Point2> qc, qs;
    for (const auto& q : *pc) qc.push_back({q.x, q.y});
    for (const auto& q : *ps) qs.push_back({q.x, q.y});
    scored.push_back({core::modifiedHausdorff(qc, qs), pr});
  }
  std::stable_sort(scored.begin(), scored.end(), [](const auto& x, const auto& y) { return x.first > y.first; });
  for (int k = 0; !scored.empty() && k < plan.demos; ++k)
    pairs.push_back(scored[static_cast<std::size_t>(k) % scored.size()].second);
  return pairs;
}

//! 1. Demonstrations and training: the experiment's behaviour learned from its demonstrations in
//! the training area (and the lattice learner's, for keep_right or --lattice).
core::Expected<TrainedBehaviour> trainExperiment(const ExperimentPlan& plan, std::size_t e, const sim::World& world,
                                                 const perception::FeatureSet& featureSet, const ExperimentSetup& setup,
                                                 const SuiteOptions& o) {
  const sim::World& trainWorld = world;
  WaypointPairs pairs;
  if (plan.behaviour == sim::DemoBehaviour::ZoneAvoidance) {
    auto p = zoneDemoPairs(plan, trainWorld, setup, o.seed + 17 * e);
    if (!p) return p.error();
    pairs = std::move(*p);
  } else if (plan.behaviour == sim::DemoBehaviour::Covert) {
    auto p = covertDemoPairs(plan, trainWorld, setup, o.seed + 17 * e);
    if (!p) return p.error();
    pairs = std::move(*p);
  } else {
    pairs = trainingPairs(trainWorld, plan.demos, 15.0, plan.worldName == "A" ? 45.0 : 80.0, o.seed + 17 * e);
  }
  say(o, plan.name + ": " + std::to_string(pairs.size()) + " demonstrations in environment " + plan.worldName);
  ExperimentSetup planSetup = setup;
  planSetup.surveyLaneSpacing_m = o.surveyLaneSpacing_m ? *o.surveyLaneSpacing_m : plan.survey_m;
  if (planSetup.surveyLaneSpacing_m > 0)
    say(o, plan.name + ": the robot surveys each demonstration's area first (lanes " +
        fmt(planSetup.surveyLaneSpacing_m) + " m apart)");
  if (plan.behaviour == sim::DemoBehaviour::KeepRight || o.lattice) {
    learn::LatticeModelOptions lm;
    if (plan.behaviour == sim::DemoBehaviour::KeepRight) lm.headingFeatures = {{"wrong_side", "road"}};
    if (o.latticeMinStepCost) lm.minStepCost = *o.latticeMinStepCost;
    planSetup.latticeModel = lm;
  }
  auto trained = trainBehaviour(trainWorld, plan.behaviour, featureSet, pairs, planSetup, o.seed + 101 * e);
  if (!trained) return core::makeError(plan.name + ": " + trained.error().message);
  const TrainedBehaviour& t = *trained;
  say(o, plan.name + ": trained in " + fmt(t.seconds) + " s (" + learn::toString(t.training.status) + ", " +
      std::to_string(t.training.evaluations) + " evaluations, LL " + fmt(t.training.initialLogLikelihood) + " -> " +
      fmt(t.training.logLikelihood) + ")");
  if (t.latticeTraining) {
    const auto& lt = *t.latticeTraining;
    std::string hw;
    for (std::size_t k = 0; k < t.lattice->headingFeatures.size(); ++k)
      hw += ", " + t.lattice->headingFeatures[k].name() + " " + fmt(t.lattice->headingTerms[k]);
    say(o, plan.name + ": lattice learner trained in " + fmt(t.latticeSeconds) + " s (" + learn::toString(lt.status) +
        ", " + std::to_string(lt.evaluations) + " evaluations, LL " + fmt(lt.initialLogLikelihood) + " -> " +
        fmt(lt.logLikelihood) + hw + ")");
  }
  return trained;
}

//! 2. Sites: the experiment's test sites (pairs of waypoints outside the training area), chosen
//! per behaviour where it shows. Error: none usable.
core::Expected<WaypointPairs> testSites(const ExperimentPlan& plan, std::size_t e, const sim::World& world,
                                        const ExperimentSetup& setup, const SuiteOptions& o) {
  WaypointPairs sites;
  if (plan.worldName == "A") {
    sites.push_back({"A", "B"});
  } else if (plan.behaviour == sim::DemoBehaviour::ZoneAvoidance) {
    auto plainCost = sim::demonstratorCost(world, sim::DemoBehaviour::EdgeOfRoad, setup.demonstrator);
    if (!plainCost) return plainCost.error();
    for (const auto& s : candidateSites(world, 40.0, o.quick ? 110.0 : 200.0, o.seed + 31 * e)) {
      if (static_cast<int>(sites.size()) >= plan.sites) break;
      auto p = sim::planOnCost(*plainCost, world.waypoint(s.first)->position, world.waypoint(s.second)->position,
                          setup.demonstrator, &world);
      if (!p) continue;
      bool meets = false;
      for (const auto& q : *p) meets = meets || world.inZone({q.x, q.y});
      if (meets) sites.push_back(s);
    }
  } else if (plan.behaviour == sim::DemoBehaviour::Covert) {
    // Covert is tested where it shows: of the first candidates (seeded order), the site whose
    // covert route differs most from the shortest drivable route.
    auto covertCost = sim::demonstratorCost(world, sim::DemoBehaviour::Covert, setup.demonstrator);
    if (!covertCost) return covertCost.error();
    core::CostGrid shortest = *covertCost;
    for (auto& c : shortest.values()) c = std::isfinite(c) ? 1.0f : c;
    std::vector<std::pair<double, std::pair<std::string, std::string>>> scored;
    for (const auto& s : candidateSites(world, o.quick ? 45.0 : 60.0, o.quick ? 110.0 : 250.0, o.seed + 31 * e)) {
      if (scored.size() >= 12) break;
      const auto a = world.waypoint(s.first)->position, b = world.waypoint(s.second)->position;
      auto pc = sim::planOnCost(*covertCost, a, b, setup.demonstrator, &world);
      auto ps = sim::planOnCost(shortest, a, b, setup.demonstrator, &world);
      if (!pc || !ps) continue;
      std::vector<core::Point2> qc, qs;
      for (const auto& q : *pc) qc.push_back({q.x, q.y});
      for (const auto& q : *ps) qs.push_back({q.x, q.y});
      scored.push_back({core::modifiedHausdorff(qc, qs), s});
    }
    std::stable_sort(scored.begin(), scored.end(), [](const auto& x, const auto& y) { return x.first > y.first; });
    for (std::size_t k = 0; k < scored.size() && static_cast<int>(sites.size()) < plan.sites; ++k)
      sites.push_back(scored[k].second);
  } else {
    for (const auto& s : candidateSites(world, o.quick ? 45.0 : 60.0, o.quick ? 110.0 : 250.0, o.seed + 31 * e))
      if (static_cast<int>(sites.size()) < plan.sites) sites.push_back(s);
  }
  if (sites.empty()) return core::makeError(plan.name + ": the world has no usable test site");
  return sites;
}

//! The test sites' setup: the suite's, with the lattice learner's behaviour as one more profile
//! (the IOC profile with it) when it was trained.
ExperimentSetup siteSetupFor(const ExperimentSetup& setup, const TrainedBehaviour& trained) {
  ExperimentSetup siteSetup = setup;
  if (trained.lattice) {
    navstack::Profile latticeProfile = setup.ioc;
    latticeProfile.name = setup.ioc.name + "_lattice";
    // Cells the camera never labelled cost at least what the lattice behaviour learned for
    // them: in training they had all-zero features, the bias alone. The IOC profile's fixed
    // unknown cost (200 per metre) is set for the grid model's scale; the lattice model's
    // learned costs are sharper (edge of road, seed 1: about 620 per metre on the road against
    // the grid model's 38), and under the fixed cost its plans ran through unobserved cells
    // as the cheapest ground (edge_of_road_b, issue 23's note).
    latticeProfile.unknownCost = std::max(latticeProfile.unknownCost, unlabelledCost_per_m(*trained.lattice, setup.gridResolution_m));
    siteSetup.extraBehaviours.resize(siteSetup.extraProfiles.size());
    siteSetup.extraProfiles.push_back(latticeProfile);
    siteSetup.extraBehaviours.push_back(std::make_shared<const learn::Behaviour>(*trained.lattice));
  }
  return siteSetup;
}

//! keep_right: adds a site's samples on the right side of the road to each driver's count in `out`.
void tallyRightSide(const SiteResult& site, const sim::DirectionalCost& sides, ExperimentOutcome& out) {
  for (const auto& run : site.runs) {
    const std::string who = run.step.driver == Driver::GroundTruth ? "gt" : run.profile;
    auto it = std::find_if(out.rightSide.begin(), out.rightSide.end(), [&](const auto& r) { return r.driver == who; });
    if (it == out.rightSide.end()) {
      out.rightSide.push_back({who, 0, 0});
      it = std::prev(out.rightSide.end());
    }
    for (const auto& q : run.trajectory.poses)
      if (const auto r = sides.rightSide({q.x, q.y}, q.theta)) ++it->samples, it->right += *r ? 1 : 0;
  }
}

//! The trials at each test site (ground truth, baseline, IOC and the extra profiles), into `out`;
//! a progress step per site.
core::Status runExperimentSites(const ExperimentPlan& plan, std::size_t e, const sim::World& world,
                                const WaypointPairs& sites, const ExperimentSetup& setup, const SuiteOptions& o,
                                ExperimentOutcome& out, SuiteProgress& progress) {
  const ExperimentSetup siteSetup = siteSetupFor(setup, out.trained);
  std::optional<sim::DirectionalCost> sides;
  if (plan.behaviour == sim::DemoBehaviour::KeepRight) {
    auto d = sim::demonstratorDirections(world, plan.behaviour, setup.demonstrator);
    if (!d) return d.error();
    sides = std::move(*d);
  }
  for (std::size_t s = 0; s < sites.size(); ++s) {
    say(o, plan.name + ": site (" + sites[s].first + ", " + sites[s].second + "), " + std::to_string(plan.trials) + " trials");
    auto site = runSite(world, sites[s].first, sites[s].second, plan.behaviour, out.trained.behaviour, siteSetup, plan.trials,
                        o.seed + 1000 * (e + 1) + s);
    if (!site) return core::makeError(plan.name + ": " + site.error().message);
    std::string extraText;
    for (std::size_t k = 0; k < site->extras.size(); ++k)
      extraText += ", " + site->extraNames[k] + " " + fmt(site->extras[k].mean) + " m";
    say(o, plan.name + ": site (" + sites[s].first + ", " + sites[s].second + "): baseline mean MHD " +
        fmt(site->baseline.mean) + " m, IOC " + fmt(site->ioc.mean) + " m" + extraText);
    if (sides) {
      tallyRightSide(*site, *sides, out);
      std::string text;
      for (const auto& r : out.rightSide) text += (text.empty() ? "" : ", ") + r.driver + " " + fmt(100.0 * r.fraction()) + " %";
      say(o, plan.name + ": samples on the right side of the road, sites so far: " + text);
    }
    out.sites.push_back(std::move(*site));
    if (s < plan.paper.size()) out.paper.push_back(plan.paper[s]);
    progress.stepDone();
  }
  return core::Ok{};
}

//! One experiment: its training (edge_of_road_b reuses edge_of_road_a's behaviour, kept in
//! `edgeA`), then, when it was asked for, its test sites and their trials. An experiment trained
//! only for another's sake returns after its training.
core::Expected<ExperimentOutcome> runExperiment(const ExperimentPlan& plan, std::size_t e, const SuiteWorlds& worlds,
                                                const ExperimentSetup& setup, const SuiteOptions& o,
                                                std::optional<TrainedBehaviour>& edgeA, SuiteProgress& progress) {
  const auto te = Clock::now();
  const sim::World& world = worlds.named(plan.worldName);
  ExperimentOutcome out;
  out.name = plan.name;
  out.title = plan.title;
  out.behaviour = plan.behaviour;
  out.worldName = plan.worldName;
  const auto given = o.featureSets.find(toString(plan.behaviour));
  const std::string featureFile =
      given != o.featureSets.end() ? given->second : (fs::path(o.root) / "features" / plan.featureFile).string();
  auto featureSet = perception::FeatureSet::load(featureFile);
  if (!featureSet) return featureSet.error();
  if (plan.reuseEdgeOfRoad && edgeA) {
    out.trained = *edgeA;
  } else {
    auto trained = trainExperiment(plan, e, world, *featureSet, setup, o);
    if (!trained) return trained.error();
    out.trained = std::move(*trained);
    if (plan.name == "edge_of_road_a") edgeA = out.trained;
  }
  progress.stepDone();  // the training (or the reused one)
  if (!isWanted(o, plan.name)) return out;
  auto sites = testSites(plan, e, world, setup, o);
  if (!sites) return sites.error();
  progress.total = progress.total - static_cast<std::size_t>(std::max(plan.sites, 1)) + sites->size();
  if (auto s = runExperimentSites(plan, e, world, *sites, setup, o, out, progress); !s) return s.error();
  finishOutcome(out);
  out.seconds = secondsSince(te);
  return out;
}

//! The on-line experiment (paper §6): the scripted operator's scenario in a village world; sets
//! the report's on-line results and its Markdown section.
core::Status runOnlineExperiment(const SuiteOptions& o, const ExperimentSetup& setup, SuiteReport& report) {
  const auto to = Clock::now();
  say(o, "online: the paper's §6 scenario");
  sim::WorldGenParams pc{sim::WorldKind::Village, o.seed + 2, 130.0, 0.2, 6};
  auto w = sim::generateWorld(pc);
  if (!w) return w.error();
  ScenarioOptions so;
  so.seed = o.seed;
  std::ostringstream om;
  om << "## On-line retraining, environment B (paper §6, Figures 14-15)\n\n";
  auto events = scriptScenario(*w, setup, so);
  auto featureSet = perception::FeatureSet::load((fs::path(o.root) / "features" / "standard.yaml").string());
  if (!featureSet) return featureSet.error();
  if (!events) {
    om << "Not run: the world (village seed " << pc.seed << ") admits no scenario: " << events.error().message << "\n\n";
  } else {
    OnlineConfig config;
    config.featureSet = *featureSet;
    config.profile = setup.ioc;
    config.seed = o.seed;
    const fs::path folder = o.out.empty() ? fs::temp_directory_path() / ("latnav_online_" + std::to_string(o.seed))
                                          : fs::path(o.out) / "online";
    config.store = (folder / "demos").string();
    std::error_code ec;
    fs::remove_all(config.store, ec);  // a fresh store: the scenario starts from random weights
    auto result = runOnlineSession(*w, *events, setup, config);
    if (!result) return core::makeError("online: " + result.error().message);
    if (!o.out.empty())
      if (auto st = writeOnlineReport(*w, *result, folder.string()); !st) return st.error();
    std::vector<double> tests;
    bool zonesClear = true;
    bool afterIntel = false;
    int zoneTests = 0;
    for (const auto& step : result->steps) {
      if (step.kind == "intel") afterIntel = true;
      if (step.kind != "test") continue;
      if (!afterIntel) tests.push_back(step.mhd_m);
      if (afterIntel) {
        ++zoneTests;
        zonesClear = zonesClear && step.ok && step.zoneSamples == 0;
      }
    }
    report.onlineRan = true;
    report.onlineImproved = tests.size() >= 2 && tests[1] < tests[0];
    report.onlineAvoidsZones = zoneTests > 0 && zonesClear;
    om << "Village world (seed " << pc.seed << ", " << pc.size_m << " m at " << pc.resolution_m
       << " m); the scripted operator's event stream (experiments/Online.hpp); retraining warm-started after each "
          "demonstration, waiting for it before each test (at most "
       << config.maxIterations << " iterations or " << config.budgetSeconds << " s per run).\n\n";
    std::string table = onlineMarkdown(*result);
    if (table.rfind("# ", 0) == 0) table = table.substr(table.find('\n') + 1);  // its own title: this section's
    om << table << "\n";
    om << "After the fourth demonstration the MHD to the demonstrator is "
       << (report.onlineImproved ? "lower" : "**not lower**") << " than after the third; after the zone demonstrations "
       << (report.onlineAvoidsZones ? "the test plans avoid every zone" : "**a test enters a zone or fails**")
       << ". Figures: `online/step_*.png`. Time " << fmt(secondsSince(to)) << " s.\n\n";
  }
  report.onlineMarkdown = om.str();
  return core::Ok{};
}

//! The report (report.md): how the suite ran, then each experiment's section and the on-line one.
std::string suiteMarkdown(const SuiteOptions& o, const ExperimentSetup& setup, const SuiteWorlds& worlds,
                          const SuiteReport& report) {
  const sim::WorldGenParams& pa = worlds.pa;
  const sim::WorldGenParams& pb = worlds.pb;
  std::ostringstream md;
  md << "# latnav: the paper's experiments in simulation\n\n";
  md << "Wigness, Rogers, Navarro-Serment, \"Robot navigation from human demonstration: learning control behaviors "
        "with environment feature maps\", reproduced by latnav " << kVersion << " in its simulator"
     << (o.quick ? " (**--quick**: smaller worlds at 0.2 m, fewer sites, 2 trials per site, " +
                       std::to_string(setup.trainMaxIterations) + " training iterations)"
                 : std::string())
     << ".\n\n";
  md << "- seed " << o.seed << "; environment A: intersection world " << pa.size_m << " m at " << pa.resolution_m
     << " m (seed " << pa.seed << "); environment B: village world " << pb.size_m << " m at " << pb.resolution_m
     << " m (seed " << pb.seed << ")\n";
  md << "- robot maps, learning and planning at " << setup.gridResolution_m
     << " m; the demonstrator (sim/demonstrator.yaml) plans at the world's resolution with its own costs, not latnav's "
        "features; planning runs ARA* to its final epsilon (60 s safety limit) and training to its iteration cap, so the numbers do not depend on the machine's load; the baseline and IOC runs are driven closed loop by navstack::Navigator (the stack a robot runs: LiDAR into the log-odds layer, camera keyframes through the ground projection into the live feature maps, zones as intel, map updates every " << setup.navigator.mapUpdatePeriod_s << " s, replanning when the path's cells change and every " << setup.navigator.replanPeriod_s << " s, PathTracker commands on the simulated vehicle with steering noise); every trajectory is logged at "
     << setup.demonstrator.drive.logRate_hz << " Hz\n";
  {
    const double all = o.surveyLaneSpacing_m ? *o.surveyLaneSpacing_m : -1.0;
    md << "- training: the learner sees what the robot's sensors saw along each demonstration";
    if (all > 0)
      md << ", after a survey of each demonstration's area (its maps, " << setup.demoMargin_m << " m around the route) on lanes "
         << all << " m apart, in every experiment (--survey)";
    else if (all < 0)
      md << "; for covert the robot first surveys each demonstration's area (its maps, " << setup.demoMargin_m
         << " m around the route) on lanes " << kCovertSurvey_m
         << " m apart, so the learner sees how far the buildings are and not only the swath its camera saw along the "
            "demonstrated route (docs/transfer.md: with the survey zod's IOC runs entered zones, so the others do not "
            "survey)";
    md << "; test sites are mapped only by driving them\n";
  }
  md << "- MHD: mean over the executed trajectory's points of the distance to the nearest ground-truth point, both "
        "resampled at 0.1 m; per trial against that trial's ground truth (driven first, so the maps are populated)\n";
  md << "- the paper ran fewer trials at some sites (its trial counts are in the table); latnav runs the same count "
        "everywhere and says so. Sites here are drawn from the simulated world; the paper's site names label the rows "
        "they stand in for.\n";
  md << "- total time " << fmt(report.seconds) << " s\n\n";
  for (const auto& x : report.experiments) md << experimentMarkdown(x);
  md << report.onlineMarkdown;
  return md.str();
}

//! The report folder: each experiment's files, report.md and results.json.
core::Status writeSuiteFiles(const SuiteOptions& o, const SuiteReport& report, const SuiteWorlds& worlds) {
  const fs::path out(o.out);
  json j{{"latnav_version", kVersion}, {"format", "latnav_experiment_report"}, {"format_version", 1},
         {"seed", o.seed}, {"quick", o.quick}, {"seconds", report.seconds}};
  for (const auto& x : report.experiments) {
    auto je = writeExperimentFiles(out, x, worlds.named(x.worldName));
    if (!je) return je.error();
    j["experiments"].push_back(*je);
  }
  if (auto s = core::writeFileAtomic((out / "report.md").string(), report.markdown); !s) return s.error();
  if (auto s = core::writeFileAtomic((out / "results.json").string(), j.dump(2) + "\n"); !s) return s.error();
  return core::Ok{};
}

}  // namespace

core::Expected<SuiteReport> runPaperSuite(const SuiteOptions& o) {
  const auto t0 = Clock::now();
  auto setup = suiteSetup(o);
  if (!setup) return setup.error();
  const std::vector<ExperimentPlan> plans = suitePlans(o);
  if (auto s = checkSuiteSelection(o, plans); !s) return s.error();
  auto worlds = suiteWorlds(o);
  if (!worlds) return worlds.error();

  SuiteReport report;
  std::optional<TrainedBehaviour> edgeA;
  SuiteProgress progress{o, suiteSteps(o, plans)};
  for (std::size_t e = 0; e < plans.size(); ++e) {
    const ExperimentPlan& plan = plans[e];
    if (!trains(o, plan)) continue;
    auto out = runExperiment(plan, e, *worlds, *setup, o, edgeA, progress);
    if (!out) return out.error();
    if (isWanted(o, plan.name)) report.experiments.push_back(std::move(*out));
  }
  if (isWanted(o, "online")) {
    if (auto s = runOnlineExperiment(o, *setup, report); !s) return s.error();
    progress.stepDone();
  }
  report.seconds = secondsSince(t0);
  report.markdown = suiteMarkdown(o, *setup, *worlds, report);
  if (!o.out.empty())
    if (auto s = writeSuiteFiles(o, report, *worlds); !s) return s.error();
  return report;
}

// ---- Several seeds (latnav experiment run paper --seeds 1,2,3) ----

SeedSpread seedSpread(const std::vector<double>& values) {
  SeedSpread out;
  double sum = 0.0;
  for (const double v : values)
    if (std::isfinite(v)) sum += v, ++out.n;
  if (out.n == 0) return out;
  out.mean = sum / out.n;
  if (out.n < 2) return out;
  double squares = 0.0;
  for (const double v : values)
    if (std::isfinite(v)) squares += (v - out.mean) * (v - out.mean);
  out.stddev = std::sqrt(squares / (out.n - 1));
  return out;
}

core::Expected<std::vector<std::uint64_t>> parseSeedList(const std::string& text, const std::string& option) {
  const std::string expected = "expected a comma-separated list of distinct seeds (non-negative integers), e.g. 1,2,3";
  std::vector<std::uint64_t> seeds;
  std::size_t begin = 0;
  for (int entry = 1;; ++entry) {
    const std::size_t comma = text.find(',', begin);
    const std::size_t end = comma == std::string::npos ? text.size() : comma;
    std::size_t a = begin, b = end;
    while (a < b && std::isspace(static_cast<unsigned char>(text[a]))) ++a;
    while (b > a && std::isspace(static_cast<unsigned char>(text[b - 1]))) --b;
    const std::string item = text.substr(a, b - a);
    if (item.empty())
      return core::makeError(option + ": entry " + std::to_string(entry) + " is empty; " + expected + ", got '" + text +
                             "'");
    std::uint64_t value = 0;
    const auto [ptr, ec] = std::from_chars(item.data(), item.data() + item.size(), value);
    if (ec == std::errc::result_out_of_range)
      return core::makeError(option + ": entry " + std::to_string(entry) + " '" + item +
                             "' is out of range; expected a seed of at most " +
                             std::to_string(std::numeric_limits<std::uint64_t>::max()) + ", got '" + text + "'");
    if (ec != std::errc() || ptr != item.data() + item.size())
      return core::makeError(option + ": entry " + std::to_string(entry) + " '" + item + "' is not a seed; " +
                             expected + ", got '" + text + "'");
    if (std::find(seeds.begin(), seeds.end(), value) != seeds.end())
      return core::makeError(option + ": entry " + std::to_string(entry) + ": seed " + std::to_string(value) +
                             " is given twice; " + expected + ", got '" + text + "'");
    seeds.push_back(value);
    if (comma == std::string::npos) break;
    begin = comma + 1;
  }
  return seeds;
}

namespace {

//! "1.234 ± 0.056", "1.234" with one value, "--" with none; " (n of m)" when values are missing.
std::string fmtSpread(const SeedSpread& s, int of = 0) {
  if (s.n == 0) return "--";
  std::string text = std::isfinite(s.stddev) ? fmt(s.mean) + " ± " + fmt(s.stddev) : fmt(s.mean);
  if (of > 0 && s.n < of) text += " (" + std::to_string(s.n) + " of " + std::to_string(of) + ")";
  return text;
}

json numberOrNull(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

json spreadJson(const SeedSpread& s) {
  return {{"mean", numberOrNull(s.mean)}, {"stddev", numberOrNull(s.stddev)}, {"n", s.n}};
}

std::string seedList(const std::vector<std::uint64_t>& seeds, const std::string& sep = ", ") {
  std::string out;
  for (std::size_t i = 0; i < seeds.size(); ++i) out += (i ? sep : "") + std::to_string(seeds[i]);
  return out;
}

SeedRow seedRow(std::uint64_t seed, const ExperimentOutcome& x) {
  SeedRow r;
  r.seed = seed;
  r.baselineMean = x.baselineMeanAll;
  r.iocMean = x.iocMeanAll;
  r.gap = r.baselineMean - r.iocMean;
  r.sites = static_cast<int>(x.sites.size());
  for (const auto& s : x.sites) {
    if (std::isfinite(s.ioc.mean) && std::isfinite(s.baseline.mean) && s.ioc.mean < s.baseline.mean) ++r.sitesIocLower;
    r.iocRunsColliding += s.ioc.runsColliding;
    r.baselineRunsColliding += s.baseline.runsColliding;
    r.iocRunsEnteringZones += s.ioc.runsEnteringZones;
    r.baselineRunsEnteringZones += s.baseline.runsEnteringZones;
  }
  return r;
}

//! At least one seed, none twice.
core::Status checkSeeds(const std::vector<std::uint64_t>& seeds) {
  if (seeds.empty()) return core::makeError("seeds: expected at least one seed, got none");
  for (std::size_t i = 0; i < seeds.size(); ++i)
    if (std::count(seeds.begin(), seeds.end(), seeds[i]) > 1)
      return core::makeError("seeds: expected distinct seeds, got seed " + std::to_string(seeds[i]) + " twice in " +
                             seedList(seeds, ","));
  return core::Ok{};
}

bool iocBelow(const SeedRow& r) {
  return std::isfinite(r.iocMean) && std::isfinite(r.baselineMean) && r.iocMean < r.baselineMean;
}

//! The report without what the pooling never reads (maps, costs, trajectories, demonstrations' feature maps).
SuiteReport lightCopy(SuiteReport report) {
  for (auto& x : report.experiments) {
    x.trained.firstDemoFeatures.reset();
    x.trained.firstDemoMaps.clear();
    for (auto& d : x.trained.demos) d.trajectory = {}, d.plan.clear();
    for (auto& s : x.sites) {
      s.maps.clear();
      s.iocCost = {};
      for (auto& r : s.runs) r.trajectory = {}, r.plan.clear();
    }
  }
  return report;
}

std::string pooledMarkdown(const MultiSeedReport& m, bool quick) {
  const int nSeeds = static_cast<int>(m.seeds.size());
  std::ostringstream md;
  md << "# latnav: the paper's experiments in simulation, pooled over " << nSeeds << " seeds\n\n";
  md << "- seeds " << seedList(m.seeds) << (quick ? " (**--quick**)" : "")
     << "; each seed is the suite `latnav experiment run paper --seed N` runs (its worlds, demonstrations, sites and "
        "noise), with its full report, figures and JSON in its own folder: ";
  for (std::size_t i = 0; i < m.seeds.size(); ++i) md << (i ? ", " : "") << "`seed" << m.seeds[i] << "/report.md`";
  md << "\n";
  md << "- per seed: baseline and IOC mean MHD over all the experiment's runs (m), the gap baseline − IOC, the sites "
        "where IOC's mean is lower, runs touching a solid cell and runs entering a zone of danger; pooled: mean ± "
        "sample standard deviation (n − 1) across seeds of the per-seed values, and the site counts summed over "
        "seeds\n";
  md << "- the sites differ by seed (drawn from each seed's world); the per-row pooling pools the same table row\n";
  md << "- total time " << fmt(m.seconds) << " s\n\n";

  // Targets, from the numbers.
  md << "## Targets\n\n";
  for (const auto& x : m.experiments) {
    md << "- " << x.name
       << ": IOC's mean below the baseline's on every seed: " << (x.iocBelowOnEverySeed ? "yes" : "**no**") << " ("
       << x.seedsIocBelow << " of " << x.rows.size() << (x.rows.size() == 1 ? " seed" : " seeds");
    std::vector<std::uint64_t> missed;
    for (const auto& r : x.rows)
      if (!iocBelow(r)) missed.push_back(r.seed);
    if (!missed.empty()) md << "; not on seed " << seedList(missed);
    md << ")\n";
  }
  for (const auto& x : m.experiments) {
    if (x.name == "covert")
      md << "- covert: pooled gap baseline − IOC " << fmtSpread(x.gap, static_cast<int>(x.rows.size())) << " m\n";
    if (x.name == "edge_of_road_b")
      md << "- edge_of_road_b: IOC lower at " << x.sitesIocLowerTotal << " of " << x.sitesTotal
         << " sites, pooled over seeds\n";
  }
  md << "- solid contacts (runs touching a solid cell, all experiments and seeds): IOC " << m.solidContactsIoc
     << ", baseline " << m.solidContactsBaseline << "\n";
  md << "- zone entries (runs entering a zone of danger, all experiments and seeds): IOC " << m.zoneEntriesIoc
     << ", baseline " << m.zoneEntriesBaseline << "\n";
  if (!m.online.empty()) {
    const auto improved =
        std::count_if(m.online.begin(), m.online.end(), [](const OnlineSeedRow& r) { return r.improved; });
    const auto avoids =
        std::count_if(m.online.begin(), m.online.end(), [](const OnlineSeedRow& r) { return r.avoidsZones; });
    md << "- on-line: MHD lower after the fourth demonstration on " << improved << " of " << m.online.size()
       << " seeds; zone tests clear of every zone on " << avoids << " of " << m.online.size() << " seeds\n";
  }
  md << "\n";

  for (const auto& x : m.experiments) {
    const int n = static_cast<int>(x.rows.size());
    md << "## " << x.title << "\n\n";
    md << "| seed | baseline mean | IOC mean | gap (baseline − IOC) | sites IOC lower | solid contacts IOC / baseline "
          "| "
          "runs in a zone IOC / baseline |\n";
    md << "|---|---|---|---|---|---|---|\n";
    for (const auto& r : x.rows)
      md << "| " << r.seed << " | " << fmt(r.baselineMean) << " | " << fmt(r.iocMean) << " | " << fmt(r.gap) << " | "
         << r.sitesIocLower << " / " << r.sites << " | " << r.iocRunsColliding << " / " << r.baselineRunsColliding
         << " | " << r.iocRunsEnteringZones << " / " << r.baselineRunsEnteringZones << " |\n";
    md << "| pooled (" << n << (n == 1 ? " seed) | " : " seeds) | ") << fmtSpread(x.baselineMean, n) << " | "
       << fmtSpread(x.iocMean, n) << " | " << fmtSpread(x.gap, n) << " | " << x.sitesIocLowerTotal << " / "
       << x.sitesTotal << " | " << fmtSpread(x.iocRunsColliding, n) << " / " << fmtSpread(x.baselineRunsColliding, n)
       << " | " << fmtSpread(x.iocRunsEnteringZones, n) << " / " << fmtSpread(x.baselineRunsEnteringZones, n)
       << " |\n\n";
    if (!x.extras.empty()) {
      md << "Further planners, mean MHD over all the experiment's runs across seeds (m):\n\n";
      md << "| profile | seeds | mean | at most IOC's |\n|---|---|---|---|\n";
      for (const auto& e : x.extras)
        md << "| " << e.profile << " | " << e.seeds << " | " << fmtSpread(e.mean, e.seeds) << " | " << e.seedsBelowIoc
           << " of " << e.seeds << " seeds |\n";
      md << "\n";
    }
    if (!x.siteRows.empty()) {
      md << "Per table row, across the seeds that have it (mean MHD per site, m):\n\n";
      md << "| row | paper site | sites here (seed: site) | seeds | baseline mean | IOC mean | IOC lower |\n";
      md << "|---|---|---|---|---|---|---|\n";
      for (const auto& s : x.siteRows) {
        md << "| " << s.index + 1 << " | " << (s.paperSite.empty() ? "-" : s.paperSite) << " | ";
        for (std::size_t k = 0; k < s.sitesHere.size() && k < s.seedsWithRow.size(); ++k)
          md << (k ? ", " : "") << s.seedsWithRow[k] << ": " << s.sitesHere[k];
        md << " | " << s.seeds << " | " << fmtSpread(s.baseline, s.seeds) << " | " << fmtSpread(s.ioc, s.seeds) << " | "
           << s.seedsIocLower << " of " << s.seeds << " |\n";
      }
      md << "\n";
    }
  }
  if (!m.online.empty()) {
    md << "## On-line retraining, environment B (paper §6), per seed\n\n";
    md << "| seed | ran | MHD lower after the 4th demonstration | zone tests clear of every zone "
          "|\n|---|---|---|---|\n";
    for (const auto& r : m.online)
      md << "| " << r.seed << " | " << (r.ran ? "yes" : "no (no scenario in the world)") << " | "
         << (r.ran ? (r.improved ? "yes" : "**no**") : "-") << " | "
         << (r.ran ? (r.avoidsZones ? "yes" : "**no**") : "-") << " |\n";
    md << "\n";
  }
  return md.str();
}

std::string pooledJson(const MultiSeedReport& m, bool quick) {
  json j{{"latnav_version", kVersion},
         {"format", "latnav_experiment_seeds_report"},
         {"format_version", 1},
         {"seeds", m.seeds},
         {"quick", quick},
         {"seconds", m.seconds}};
  j["seed_reports"] = json::array();
  for (const auto seed : m.seeds) j["seed_reports"].push_back("seed" + std::to_string(seed) + "/results.json");
  j["experiments"] = json::array();
  json targets{{"ioc_below_on_every_seed", json::object()},
               {"covert_gap", nullptr},
               {"edge_of_road_b_sites", nullptr},
               {"solid_contacts", {{"ioc", m.solidContactsIoc}, {"baseline", m.solidContactsBaseline}}},
               {"zone_entries", {{"ioc", m.zoneEntriesIoc}, {"baseline", m.zoneEntriesBaseline}}}};
  for (const auto& x : m.experiments) {
    json je{{"name", x.name}, {"title", x.title}};
    je["seeds"] = json::array();
    for (const auto& r : x.rows)
      je["seeds"].push_back({{"seed", r.seed},
                             {"baseline_mean", numberOrNull(r.baselineMean)},
                             {"ioc_mean", numberOrNull(r.iocMean)},
                             {"gap", numberOrNull(r.gap)},
                             {"sites_ioc_lower", r.sitesIocLower},
                             {"sites", r.sites},
                             {"ioc_runs_colliding", r.iocRunsColliding},
                             {"baseline_runs_colliding", r.baselineRunsColliding},
                             {"ioc_runs_entering_zones", r.iocRunsEnteringZones},
                             {"baseline_runs_entering_zones", r.baselineRunsEnteringZones}});
    je["pooled"] = {{"baseline_mean", spreadJson(x.baselineMean)},
                    {"ioc_mean", spreadJson(x.iocMean)},
                    {"gap", spreadJson(x.gap)},
                    {"sites_ioc_lower", spreadJson(x.sitesIocLower)},
                    {"ioc_runs_colliding", spreadJson(x.iocRunsColliding)},
                    {"baseline_runs_colliding", spreadJson(x.baselineRunsColliding)},
                    {"ioc_runs_entering_zones", spreadJson(x.iocRunsEnteringZones)},
                    {"baseline_runs_entering_zones", spreadJson(x.baselineRunsEnteringZones)},
                    {"sites_ioc_lower_total", x.sitesIocLowerTotal},
                    {"sites_total", x.sitesTotal},
                    {"ioc_below_on_every_seed", x.iocBelowOnEverySeed},
                    {"seeds_ioc_below", x.seedsIocBelow}};
    je["site_rows"] = json::array();
    for (const auto& s : x.siteRows)
      je["site_rows"].push_back({{"row", s.index + 1},
                                 {"paper_site", s.paperSite.empty() ? json(nullptr) : json(s.paperSite)},
                                 {"seeds_with_row", s.seedsWithRow},
                                 {"sites_here", s.sitesHere},
                                 {"seeds", s.seeds},
                                 {"seeds_ioc_lower", s.seedsIocLower},
                                 {"baseline_mean", spreadJson(s.baseline)},
                                 {"ioc_mean", spreadJson(s.ioc)}});
    je["extra_profiles"] = json::array();
    for (const auto& e : x.extras)
      je["extra_profiles"].push_back({{"profile", e.profile},
                                      {"seeds", e.seeds},
                                      {"mean", spreadJson(e.mean)},
                                      {"seeds_at_most_ioc", e.seedsBelowIoc}});
    j["experiments"].push_back(je);
    targets["ioc_below_on_every_seed"][x.name] = x.iocBelowOnEverySeed;
    if (x.name == "covert") targets["covert_gap"] = spreadJson(x.gap);
    if (x.name == "edge_of_road_b")
      targets["edge_of_road_b_sites"] = {{"ioc_lower", x.sitesIocLowerTotal}, {"total", x.sitesTotal}};
  }
  j["online"] = json::array();
  int improved = 0, avoids = 0;
  for (const auto& r : m.online) {
    j["online"].push_back(
        {{"seed", r.seed}, {"ran", r.ran}, {"improved", r.improved}, {"avoids_zones", r.avoidsZones}});
    improved += r.improved ? 1 : 0;
    avoids += r.avoidsZones ? 1 : 0;
  }
  if (!m.online.empty())
    targets["online"] = {{"seeds", m.online.size()}, {"improved", improved}, {"avoids_zones", avoids}};
  j["targets"] = targets;
  return j.dump(2) + "\n";
}

}  // namespace

core::Expected<MultiSeedReport> poolSeedReports(const std::vector<std::uint64_t>& seeds,
                                                const std::vector<SuiteReport>& reports, bool quick) {
  if (auto st = checkSeeds(seeds); !st) return st.error();
  if (seeds.size() != reports.size())
    return core::makeError("seeds: expected one suite report per seed (" + std::to_string(seeds.size()) +
                           " seeds), got " + std::to_string(reports.size()) + " reports");
  MultiSeedReport m;
  m.seeds = seeds;
  // The paper's experiments in the suite's order, then any others in the order they first appear.
  std::vector<std::string> names = {"edge_of_road_a", "edge_of_road_b", "covert", "zod"};
  for (const auto& r : reports)
    for (const auto& x : r.experiments)
      if (std::find(names.begin(), names.end(), x.name) == names.end()) names.push_back(x.name);
  for (const auto& name : names) {
    PooledExperiment px;
    px.name = name;
    std::vector<std::pair<std::uint64_t, const ExperimentOutcome*>> outcomes;
    for (std::size_t i = 0; i < reports.size(); ++i)
      for (const auto& x : reports[i].experiments)
        if (x.name == name) {
          if (px.title.empty()) px.title = x.title;
          px.rows.push_back(seedRow(seeds[i], x));
          outcomes.push_back({seeds[i], &x});
          break;
        }
    if (px.rows.empty()) continue;
    std::vector<double> baselines, iocs, gaps, lower, iocColliding, baselineColliding, iocZones, baselineZones;
    for (const auto& r : px.rows) {
      baselines.push_back(r.baselineMean), iocs.push_back(r.iocMean), gaps.push_back(r.gap);
      lower.push_back(r.sitesIocLower);
      iocColliding.push_back(r.iocRunsColliding), baselineColliding.push_back(r.baselineRunsColliding);
      iocZones.push_back(r.iocRunsEnteringZones), baselineZones.push_back(r.baselineRunsEnteringZones);
      px.sitesIocLowerTotal += r.sitesIocLower;
      px.sitesTotal += r.sites;
      px.seedsIocBelow += iocBelow(r) ? 1 : 0;
      m.solidContactsIoc += r.iocRunsColliding;
      m.solidContactsBaseline += r.baselineRunsColliding;
      m.zoneEntriesIoc += r.iocRunsEnteringZones;
      m.zoneEntriesBaseline += r.baselineRunsEnteringZones;
    }
    px.baselineMean = seedSpread(baselines), px.iocMean = seedSpread(iocs), px.gap = seedSpread(gaps);
    px.sitesIocLower = seedSpread(lower);
    px.iocRunsColliding = seedSpread(iocColliding), px.baselineRunsColliding = seedSpread(baselineColliding);
    px.iocRunsEnteringZones = seedSpread(iocZones), px.baselineRunsEnteringZones = seedSpread(baselineZones);
    px.iocBelowOnEverySeed = px.seedsIocBelow == static_cast<int>(px.rows.size());
    std::vector<std::vector<double>> extraValues;  // per px.extras entry, its mean MHD per seed
    for (const auto& outcome : outcomes) {
      const ExperimentOutcome* x = outcome.second;  // named: a lambda may not capture a structured binding (clang)
      for (std::size_t k = 0; k < x->extraNames.size() && k < x->extraMeanAll.size(); ++k) {
        const std::string& profile = x->extraNames[k];
        auto it = std::find_if(px.extras.begin(), px.extras.end(),
                               [&profile](const PooledExtra& e) { return e.profile == profile; });
        if (it == px.extras.end()) {
          it = px.extras.insert(px.extras.end(), PooledExtra{profile, {}, 0, 0});
          extraValues.emplace_back();
        }
        ++it->seeds;
        const double v = x->extraMeanAll[k];
        extraValues[static_cast<std::size_t>(it - px.extras.begin())].push_back(v);
        if (std::isfinite(v) && std::isfinite(x->iocMeanAll) && v <= x->iocMeanAll) ++it->seedsBelowIoc;
      }
    }
    for (std::size_t i = 0; i < px.extras.size(); ++i) px.extras[i].mean = seedSpread(extraValues[i]);
    std::size_t rowCount = 0;
    for (const auto& [seed, x] : outcomes) rowCount = std::max(rowCount, x->sites.size());
    for (std::size_t k = 0; k < rowCount; ++k) {
      PooledSiteRow row;
      row.index = k;
      std::vector<double> sb, si;
      for (const auto& [seed, x] : outcomes) {
        if (k >= x->sites.size()) continue;
        const auto& s = x->sites[k];
        if (row.paperSite.empty() && k < x->paper.size()) row.paperSite = x->paper[k].site;
        row.seedsWithRow.push_back(seed);
        row.sitesHere.push_back("(" + s.from + "," + s.to + ")");
        sb.push_back(s.baseline.mean), si.push_back(s.ioc.mean);
        ++row.seeds;
        if (std::isfinite(s.ioc.mean) && std::isfinite(s.baseline.mean) && s.ioc.mean < s.baseline.mean)
          ++row.seedsIocLower;
      }
      row.baseline = seedSpread(sb), row.ioc = seedSpread(si);
      px.siteRows.push_back(std::move(row));
    }
    m.experiments.push_back(std::move(px));
  }
  for (std::size_t i = 0; i < reports.size(); ++i) {
    m.seconds += reports[i].seconds;
    if (!reports[i].onlineRan && reports[i].onlineMarkdown.empty()) continue;  // not asked for
    m.online.push_back({seeds[i], reports[i].onlineRan, reports[i].onlineImproved, reports[i].onlineAvoidsZones});
  }
  m.markdown = pooledMarkdown(m, quick);
  m.resultsJson = pooledJson(m, quick);
  return m;
}

core::Expected<MultiSeedReport> runPaperSuiteSeeds(const SuiteOptions& base, const std::vector<std::uint64_t>& seeds) {
  if (auto st = checkSeeds(seeds); !st) return st.error();
  std::vector<SuiteReport> reports;
  for (std::size_t i = 0; i < seeds.size(); ++i) {
    const std::string tag = "seed " + std::to_string(seeds[i]);
    SuiteOptions o = base;
    o.seed = seeds[i];
    if (!base.out.empty()) o.out = (fs::path(base.out) / ("seed" + std::to_string(seeds[i]))).string();
    if (base.progressCount)  // one count over all the seeds (each seed's suite has the same steps)
      o.progressCount = [&base, i, n = seeds.size()](std::size_t done, std::size_t total) {
        base.progressCount(i * total + done, n * total);
      };
    if (base.progress) {
      o.progress = [&base, tag](const std::string& line) { base.progress(tag + ": " + line); };
      base.progress(tag + " (" + std::to_string(i + 1) + " of " + std::to_string(seeds.size()) + ")" +
                    (o.out.empty() ? "" : ": report folder " + o.out));
    }
    auto report = runPaperSuite(o);
    if (!report) return core::makeError(tag + ": " + report.error().message);
    reports.push_back(lightCopy(std::move(*report)));
  }
  auto pooled = poolSeedReports(seeds, reports, base.quick);
  if (!pooled) return pooled.error();
  if (!base.out.empty()) {
    const fs::path out(base.out);
    if (auto s = core::writeFileAtomic((out / "report.md").string(), pooled->markdown); !s) return s.error();
    if (auto s = core::writeFileAtomic((out / "results.json").string(), pooled->resultsJson); !s) return s.error();
  }
  return pooled;
}

core::Expected<SuiteReport> runCustomExperiment(const CustomExperimentOptions& o) {
  const auto t0 = Clock::now();
  auto say = [&](const std::string& m) {
    if (o.progress) o.progress(m);
  };
  auto setup = loadExperimentSetup(o.root);
  if (!setup) return setup.error();
  setup->trainTimeLimit_s = 300.0;
  setup->trainMaxIterations = o.trainIterations;
  for (auto* p : {&setup->baseline, &setup->ioc}) {  // as in the paper suite: load-independent plans
    p->planner.timeLimit_s = 60.0;
    p->grid.timeLimit_s = 60.0;
  }
  for (const auto& file : o.extraProfiles) {
    auto p = loadTrialProfile(file);
    if (!p) return core::makeError("--profiles: " + p.error().message);
    setup->extraProfiles.push_back(std::move(*p));
  }
  auto world = sim::readWorld(o.world);
  if (!world) return world.error();
  auto featureSet = perception::FeatureSet::load(o.featureSet);
  if (!featureSet) return featureSet.error();
  if (o.sites.empty()) return core::makeError("experiment " + o.name + ": no test sites (give --sites A:B,...)");
  if (o.trials < 1) return core::makeError("experiment " + o.name + ": trials must be >= 1, got " + std::to_string(o.trials));
  std::vector<std::pair<std::string, core::Trajectory>> recorded;
  for (const auto& f : o.demoFiles) {
    auto t = core::readTrajectoryCsv(f);
    if (!t) return t.error();
    recorded.push_back({fs::path(f).stem().string(), std::move(*t)});
  }
  ExperimentOutcome out;
  out.name = o.name;
  out.title = "Experiment " + o.name + " (" + toString(o.behaviour) + ") on " + o.world;
  out.behaviour = o.behaviour;
  out.worldName = o.world;
  say(o.name + ": " + std::to_string(o.demoPairs.size() + recorded.size()) + " demonstrations");
  auto trained = trainBehaviour(*world, o.behaviour, *featureSet, o.demoPairs, *setup, o.seed, recorded);
  if (!trained) return core::makeError(o.name + ": " + trained.error().message);
  out.trained = std::move(*trained);
  const std::size_t steps = 1 + o.sites.size();
  if (o.progressCount) o.progressCount(1, steps);
  for (std::size_t s = 0; s < o.sites.size(); ++s) {
    say(o.name + ": site (" + o.sites[s].first + ", " + o.sites[s].second + ")");
    auto site = runSite(*world, o.sites[s].first, o.sites[s].second, o.behaviour, out.trained.behaviour, *setup, o.trials,
                        o.seed + 1000 + s);
    if (!site) return core::makeError(o.name + ": " + site.error().message);
    out.sites.push_back(std::move(*site));
    if (o.progressCount) o.progressCount(2 + s, steps);
  }
  finishOutcome(out);
  out.seconds = secondsSince(t0);
  SuiteReport report;
  report.seconds = out.seconds;
  std::ostringstream md;
  md << "# latnav experiment " << o.name << "\n\n- world " << o.world << ", feature set " << o.featureSet << ", seed "
     << o.seed << ", " << o.trials << " trials per site, " << o.trainIterations << " training iterations at most\n\n";
  md << experimentMarkdown(out);
  report.markdown = md.str();
  if (!o.out.empty()) {
    std::error_code ec;
    fs::create_directories(o.out, ec);
    if (ec) return core::makeError(o.out + ": cannot create the report folder: " + ec.message());
    auto je = writeExperimentFiles(o.out, out, *world);
    if (!je) return je.error();
    json j{{"latnav_version", kVersion}, {"format", "latnav_experiment_report"}, {"format_version", 1},
           {"seed", o.seed}, {"seconds", report.seconds}};
    j["experiments"].push_back(*je);
    if (auto st = core::writeFileAtomic((fs::path(o.out) / "report.md").string(), report.markdown); !st) return st.error();
    if (auto st = core::writeFileAtomic((fs::path(o.out) / "results.json").string(), j.dump(2) + "\n"); !st) return st.error();
  }
  report.experiments.push_back(std::move(out));
  (void)t0;
  return report;
}

}  // namespace latnav::experiments
