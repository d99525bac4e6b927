#include "LearnCommands.hpp"

#include "CliSupport.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <map>
#include <sstream>

#include "latnav/core/Progress.hpp"
#include "latnav/core/AtomicFile.hpp"
#include "latnav/core/Format.hpp"
#include "latnav/core/Gps.hpp"
#include "latnav/core/Log.hpp"
#include "latnav/core/Metrics.hpp"
#include "latnav/core/Trajectory.hpp"
#include "latnav/core/Version.hpp"
#include "latnav/learn/Behaviour.hpp"
#include "latnav/learn/LatticeMaxEnt.hpp"
#include "latnav/learn/MaxEntIoc.hpp"
#include "latnav/learn/RewardMaps.hpp"
#include "latnav/learn/SiteFeatures.hpp"
#include "latnav/navstack/Profile.hpp"

namespace latnav::app {

using json = nlohmann::json;

struct LearnCommands {
  CLI::App* train = nullptr;
  CLI::App* behaviour = nullptr;
  CLI::App* behaviourMap = nullptr;
  // train
  std::vector<std::string> demos, heldOut;
  std::string site, features, lethal = "obstacle", init = "random", out, name, png;
  std::uint64_t seed = 1;
  double timeLimit = 30.0;
  int maxIterations = 200;
  int threads = 2;
  double l2 = 0.1;  // the experiments' ridge: without one, weights of features that barely vary run off to 1e5
  std::string model = "grid", profile;
  double fitBand = 0.0, maxFit = 0.0, minTurnInPlace = 4.0, minStep = 3.0;
  std::vector<std::string> headingFeatures;
  // evaluate mhd
  CLI::App* evaluate = nullptr;
  CLI::App* evaluateMhd = nullptr;
  std::string reference;
  std::vector<std::string> trajectories;
  double spacing = 0.1;
  // train and evaluate mhd: lat,lon trajectories in metres from this point (its UTM zone)
  std::string gpsOrigin;
  // behaviour map
  std::string mapBehaviour, mapSite, mapStart, mapGoal, mapPng, mapCostPng, mapOut;
};

std::shared_ptr<LearnCommands> addLearnCommands(CLI::App& app) {
  auto c = std::make_shared<LearnCommands>();
  c->train = app.add_subcommand("train", "learn a behaviour from demonstrations (MaxEnt IOC); writes behaviour YAML");
  auto* t = c->train;
  t->add_option("--demos", c->demos, "demonstration trajectories (CSV t,x,y,theta in metres), each TRAJ.csv[@SITE]")
      ->required();
  t->add_option("--site", c->site, "layer-stack folder with the binary maps of demonstrations given without @SITE");
  t->add_option("--features", c->features, "the behaviour's feature set YAML (e.g. features/standard.yaml)")->required();
  t->add_option("--lethal", c->lethal, "binary map of lethal cells, or 'none'")->capture_default_str();
  t->add_option("--init", c->init, "initial weights: random (uniform in [-5, 5]), zeros, or a behaviour YAML (warm start)")
      ->capture_default_str();
  t->add_option("--seed", c->seed, "seed of the random initial weights")->check(app::kWholeNumber)->capture_default_str();
  t->add_option("--time-limit", c->timeLimit, "seconds; the best weights so far are written when it runs out")
      ->capture_default_str();
  t->add_option("--max-iterations", c->maxIterations, "optimiser iterations")->check(app::kWholeNumber)->capture_default_str();
  t->add_option("--threads", c->threads, "demonstrations evaluated in parallel")->capture_default_str();
  t->add_option("--l2", c->l2,
                "ridge penalty l2/2 |theta|^2 on the weights (0: none; 0.1, the experiment suite's, keeps the "
                "weights of rare features bounded)")
      ->capture_default_str();
  t->add_option("--held-out", c->heldOut, "demonstrations not trained on: their log-likelihood is reported");
  t->add_option("--model", c->model,
                "grid: the paper's MaxEnt IOC on the 8-connected grid; lattice: on the planner's x-y-heading lattice "
                "with the profile's primitives, learning per-primitive terms too (docs/learning.md)")
      ->check(CLI::IsMember({"grid", "lattice"}))
      ->capture_default_str();
  t->add_option("--profile", c->profile, "--model lattice: the profile whose primitives and footprint make the lattice");
  t->add_option("--fit-band", c->fitBand,
                "--model lattice: a demonstration's primitive chain stays within this of it [m] (0: 3 cells)")
      ->capture_default_str();
  t->add_option("--max-fit-error", c->maxFit,
                "--model lattice: reject a demonstration whose chain fits it worse (modified Hausdorff distance) [m] "
                "(0: 1.5 cells)")
      ->capture_default_str();
  t->add_option("--min-turn-in-place-cost", c->minTurnInPlace,
                "--model lattice: floor on turning in place [nats/rad] (with c_min = 3 per cell it keeps the model "
                "well posed)")
      ->capture_default_str();
  t->add_option("--min-step-cost", c->minStep,
                "--model lattice: the cost floor c_min per cell length [nats] (the grid learner's is 3; lower floors "
                "flatten what is learned less; refused where the model would be ill posed)")
      ->capture_default_str();
  t->add_option("--heading-feature", c->headingFeatures,
                "--model lattice: a heading-dependent feature KIND:SOURCE (repeatable), e.g. wrong_side:road: 1 on "
                "the half of SOURCE whose nearest edge is on the left of travel (docs/learning.md)");
  t->add_option("--name", c->name, "the behaviour's name (default: the feature set's)");
  t->add_option("--png", c->png, "heat map of the first demonstration's expected visitation under the learned weights");
  t->add_option("--out", c->out, "behaviour YAML to write (atomically)")->required();
  t->add_option("--gps-origin", c->gpsOrigin,
                "lat,lon [deg]: demonstrations given as lat,lon CSV become metres from this point's UTM "
                "coordinates (default: absolute UTM, each file in its first point's zone)");

  c->behaviour = app.add_subcommand("behaviour", "what a learned behaviour does on a site");
  c->behaviour->require_subcommand(1);
  auto* m = c->behaviourMap = c->behaviour->add_subcommand(
      "map", "the learned cost map, the most likely path and the visitation heat map from a start to a goal");
  m->add_option("--behaviour", c->mapBehaviour, "behaviour YAML (latnav train --out)")->required();
  m->add_option("--site", c->mapSite, "layer-stack folder with the site's binary maps")->required();
  m->add_option("--start", c->mapStart, "start x,y [m]");
  m->add_option("--goal", c->mapGoal, "goal x,y [m]");
  m->add_option("--png", c->mapPng, "visitation heat map over the feature overlay (needs --start, --goal)");
  m->add_option("--cost-png", c->mapCostPng, "learned cost per cell, log scale");
  m->add_option("--out", c->mapOut, "the most likely path as CSV (needs --start, --goal)");
  c->evaluate = app.add_subcommand("evaluate", "compare trajectories with a ground truth (the paper's metrics)");
  c->evaluate->require_subcommand(1);
  auto* e = c->evaluateMhd = c->evaluate->add_subcommand(
      "mhd", "modified Hausdorff distance of each trajectory to the reference: mean distance to its nearest point");
  e->add_option("--reference", c->reference, "ground-truth trajectory CSV (x,y in metres)")->required();
  e->add_option("--trajectories", c->trajectories, "trajectories under test, each [NAME=]FILE.csv (plans, runs)")
      ->required();
  e->add_option("--spacing", c->spacing, "resample every trajectory to points this far apart [m]; 0: as given")
      ->capture_default_str();
  e->add_option("--gps-origin", c->gpsOrigin,
                "lat,lon [deg]: trajectories given as lat,lon CSV become metres from this point's UTM "
                "coordinates (default: absolute UTM, each file in its first point's zone)");
  return c;
}

namespace {

//! How lat,lon trajectory files become metres (--gps-origin).
core::Expected<core::GpsOptions> gpsOptions(const LearnCommands& c) {
  core::GpsOptions o;
  if (c.gpsOrigin.empty()) return o;
  auto origin = core::parseLatLon(c.gpsOrigin, "--gps-origin");
  if (!origin) return origin.error();
  o.origin = core::GpsOptions::Origin::LatLon;
  o.originLatLon = *origin;
  return o;
}

struct LoadedDemos {
  std::vector<learn::Demonstration> demos;
  std::vector<std::string> names;
  std::vector<core::Trajectory> trajectories;  //!< as read (the lattice learner projects them)
};

core::Expected<LoadedDemos> loadDemos(const std::vector<std::string>& specs, const LearnCommands& c,
                                      const perception::FeatureSet& set,
                                      std::map<std::string, learn::SiteFeatures>& sites) {
  LoadedDemos out;
  for (const auto& spec : specs) {
    std::string file = spec, site = c.site;
    if (const auto at = spec.rfind('@'); at != std::string::npos) {
      file = spec.substr(0, at);
      site = spec.substr(at + 1);
    }
    if (site.empty())
      return core::makeError("--demos " + spec + ": no site for this demonstration (give TRAJ.csv@SITE or --site)");
    auto it = sites.find(site);
    if (it == sites.end()) {
      learn::SiteOptions so;
      so.lethalMap = c.lethal == "none" ? "" : c.lethal;
      so.lethalRequired = c.lethal != "obstacle" && c.lethal != "none";
      auto loaded = learn::loadSiteFeatures(set, site, so);
      if (!loaded) return loaded.error();
      it = sites.emplace(site, std::move(*loaded)).first;
    }
    auto gps = gpsOptions(c);
    if (!gps) return gps.error();
    auto traj = core::readTrajectoryCsvAuto(file, *gps);
    if (!traj) return traj.error();
    auto demo = learn::makeDemonstration(file, *traj, it->second.stack, it->second.lethal);
    if (!demo) return demo.error();
    for (const auto& w : demo->warnings) std::cerr << "latnav: warning: " << w << "\n";
    out.names.push_back(file);
    out.demos.push_back(std::move(*demo));
    out.trajectories.push_back(std::move(*traj));
  }
  return out;
}

core::Expected<core::Point2> parsePoint(const std::string& option, const std::string& text) {
  std::stringstream ss(text);
  std::string a, b;
  if (std::getline(ss, a, ',') && std::getline(ss, b, ',')) {
    try {
      std::size_t ua = 0, ub = 0;
      const double x = std::stod(a, &ua), y = std::stod(b, &ub);
      if (ua == a.size() && ub == b.size() && std::isfinite(x) && std::isfinite(y)) return core::Point2{x, y};
    } catch (const std::exception&) {
    }
  }
  return core::makeError(option + ": expected x,y in metres (finite numbers), got '" + text + "'");
}

//! What a behaviour file records of its training.
learn::TrainingRecord trainingRecord(const LearnCommands& c, const std::vector<std::string>& names,
                                     const learn::TrainResult& result, double seconds) {
  learn::TrainingRecord rec;
  rec.demonstrations = names;
  // No history when the budget ran out in the first evaluation: 0 iterations, not -1.
  rec.iterations = result.history.empty() ? 0 : static_cast<int>(result.history.size()) - 1;
  rec.evaluations = result.evaluations;
  rec.status = learn::toString(result.status);
  rec.logLikelihood = result.logLikelihood;
  rec.initialLogLikelihood = result.initialLogLikelihood;
  rec.seconds = seconds;
  rec.init = c.init;
  rec.seed = c.seed;
  return rec;
}

//! The status, likelihood and held-out lines both learners print.
void printTrainingSummary(const learn::TrainResult& result, const learn::TrainingRecord& rec, double seconds,
                          double demos, const std::optional<double>& heldOutLL, std::size_t heldOut) {
  std::printf("status: %s (%s) after %d iterations, %d evaluations, %.2f s\n", learn::toString(result.status),
              result.message.c_str(), rec.iterations, result.evaluations, seconds);
  std::printf("log-likelihood: %.4f (%.4f per demonstration), initial %.4f\n", result.logLikelihood,
              result.logLikelihood / demos, result.initialLogLikelihood);
  if (heldOutLL)
    std::printf("held-out log-likelihood: %.4f over %zu demonstrations (%.4f each)\n", *heldOutLL, heldOut,
                *heldOutLL / static_cast<double>(heldOut));
}

//! Per iteration a line on stderr, and on a terminal a bar of the iterations done of
//! options.maxIterations (`progress` must outlive the training).
void reportIterations(learn::TrainOptions& options, core::Progress& progress, double nDemos,
                      std::chrono::steady_clock::time_point t0) {
  const auto maxIterations = static_cast<std::size_t>(std::max(options.maxIterations, 0));
  options.onIteration = [&progress, nDemos, t0, maxIterations](int it, double ll, double g, double step) {
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    char line[256];
    std::snprintf(line, sizeof line,
                  "iteration %3d  log-likelihood %.4f (%.4f per demonstration)  |gradient| %.3g  step %.3g  %.2f s", it,
                  ll, ll / nDemos, g, step, s);
    progress.message(line);
    if (progress.terminal()) progress.count(static_cast<std::size_t>(std::max(it, 0)), maxIterations);
  };
}

//! train --model lattice (learn/LatticeMaxEnt.hpp): the demonstrations projected onto the
//! profile's primitives, then [theta; eta] trained; the behaviour records the primitive terms.
int runTrainLattice(const LearnCommands& c, bool jsonOut, const perception::FeatureSet& set, const LoadedDemos& demos,
                    const LoadedDemos& heldOut, const std::map<std::string, learn::SiteFeatures>& sites,
                    std::vector<double> params0, const std::vector<double>& warmTerms,
                    const std::vector<double>& warmHeading) {
  if (c.profile.empty())
    return fail("train --model lattice: expected --profile (its motion primitives and footprint make the lattice)");
  if (!(c.fitBand >= 0.0) || !std::isfinite(c.fitBand))
    return fail("--fit-band: expected metres >= 0 (0: 3 cells), got " + core::formatG(c.fitBand));
  if (!(c.maxFit >= 0.0) || !std::isfinite(c.maxFit))
    return fail("--max-fit-error: expected metres >= 0 (0: 1.5 cells), got " + core::formatG(c.maxFit));
  if (!(c.minTurnInPlace > 0.0) || !std::isfinite(c.minTurnInPlace))
    return fail("--min-turn-in-place-cost: expected nats per rad > 0, got " + core::formatG(c.minTurnInPlace));
  if (!(c.minStep > 0.0) || !(c.minStep <= 1e6))
    return fail("--min-step-cost: expected nats per cell length in (0, 1e6], got " + core::formatG(c.minStep));
  auto profile = navstack::loadProfile(c.profile);
  if (!profile) return fail(profile.error().message);
  const double res = demos.demos.front().stack->geometry().resolution_m;
  auto prims = navstack::profilePrimitives(*profile, res);
  if (!prims) return fail(prims.error().message);
  learn::LatticeProjectionOptions po;
  po.band_m = c.fitBand;
  po.maxFitError_m = c.maxFit;
  learn::LatticeModelOptions mo;
  mo.minTurnInPlaceCost = c.minTurnInPlace;
  mo.minStepCost = c.minStep;
  for (const auto& h : c.headingFeatures) {
    auto spec = learn::HeadingFeatureSpec::parse(h);
    if (!spec) return fail("--heading-feature: " + spec.error().message);
    mo.headingFeatures.push_back(*spec);
  }
  const auto project = [&](const LoadedDemos& in, std::vector<learn::LatticeDemonstration>& out) -> core::Status {
    for (std::size_t i = 0; i < in.demos.size(); ++i) {
      auto d = learn::projectDemonstration(in.demos[i], in.trajectories[i], *prims, profile->footprint, po, mo);
      if (!d) return d.error();
      std::fprintf(stderr, "demonstration %s: %zu primitives, fit %.3f m (modified Hausdorff), largest %.3f m\n",
                   in.names[i].c_str(), d->steps.size(), d->fitMhd_m, d->fitMax_m);
      out.push_back(std::move(*d));
    }
    return core::Ok{};
  };
  std::vector<learn::LatticeDemonstration> lattice, latticeHeldOut;
  if (auto s = project(demos, lattice); !s) return fail(s.error().message);
  if (auto s = project(heldOut, latticeHeldOut); !s) return fail(s.error().message);
  const std::size_t nf = set.featureCount();
  for (std::size_t j = 0; j < learn::kPrimitiveTerms; ++j)
    params0.push_back(warmTerms.size() == learn::kPrimitiveTerms ? std::log(warmTerms[j]) : 0.0);
  for (std::size_t k = 0; k < mo.headingFeatures.size(); ++k)
    params0.push_back(k < warmHeading.size() ? std::log(warmHeading[k]) : 0.0);

  learn::TrainOptions options;
  options.maxIterations = c.maxIterations;
  options.l2 = c.l2;
  const double nDemos = static_cast<double>(lattice.size());
  const auto t0 = std::chrono::steady_clock::now();
  core::Progress progress(std::cerr, "training", core::Progress::stderrIsTerminal());
  reportIterations(options, progress, nDemos, t0);
  std::fprintf(stderr, "training %s on the lattice of %s (%zu primitives, %d headings) on %zu demonstrations, %zu "
               "features + %zu primitive terms, from %s weights, budget %.1f s\n",
               set.name.c_str(), c.profile.c_str(), (*prims)->size(), (*prims)->headingCount(), lattice.size(), nf,
               learn::kPrimitiveTerms, c.init.c_str(), c.timeLimit);
  auto stop = c.timeLimit > 0 ? core::StopCondition::afterSeconds(c.timeLimit) : core::StopCondition::never();
  auto result = learn::trainLatticeMaxEnt(lattice, params0, mo, options, stop);
  progress.finish();  // the bar's line cleared before the results
  if (!result) return fail(result.error().message);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  learn::Behaviour b = learn::latticeBehaviour(c.name.empty() ? set.name : c.name, set, result->theta, mo);
  learn::TrainingRecord rec = trainingRecord(c, demos.names, *result, seconds);
  std::optional<double> heldOutLL;
  if (!latticeHeldOut.empty()) {
    learn::LatticeWorkspace ws;
    double sum = 0.0;
    for (const auto& d : latticeHeldOut)
      sum += learn::evaluateLatticeDemonstration(result->theta, d, ws, mo).logLikelihood;
    heldOutLL = sum;
    rec.heldOutLogLikelihood = sum;
  }
  b.training = rec;
  if (auto s = b.save(c.out); !s) return fail(s.error().message);
  if (!c.png.empty()) {
    learn::LatticeWorkspace ws;
    const auto& d = lattice.front();
    learn::evaluateLatticeDemonstration(result->theta, d, ws, mo);
    const auto& g = d.grid.stack->geometry();
    std::vector<core::CellIndex> chain;
    for (const auto& p : d.poses())
      if (auto cell = g.worldToCell({p.x, p.y}); cell && (chain.empty() || !(chain.back() == *cell))) chain.push_back(*cell);
    std::vector<learn::DrawnPath> paths{{d.grid.cells, {255, 80, 0}}, {chain, {255, 0, 255}}};
    perception::BinaryMaps overlay = sites.begin()->second.maps;
    for (const auto& [k, site] : sites)
      if (site.stack == d.grid.stack) overlay = site.maps;
    if (auto s = learn::writeVisitationPng(overlay, learn::latticeVisitationGrid(ws, g), c.png, 2, paths); !s)
      return fail(s.error().message);
  }
  const int code = result->status == learn::TrainStatus::Deadline ? kExitTimeout : kExitOk;
  const auto names = set.featureNames();
  if (jsonOut) {
    json weights = json::array();
    for (std::size_t f = 0; f < nf; ++f) weights.push_back({{"feature", names[f]}, {"weight", result->theta[f]}});
    json terms = json::array();
    for (std::size_t j = 0; j < learn::kPrimitiveTerms; ++j)
      terms.push_back({{"term", learn::primitiveTermName(j)}, {"value", b.primitiveTerms[j]},
                       {"unit", learn::primitiveTermUnit(j)}});
    json fits = json::array();
    for (std::size_t i = 0; i < lattice.size(); ++i)
      fits.push_back({{"demonstration", demos.names[i]}, {"primitives", lattice[i].steps.size()},
                      {"fit_mhd_m", lattice[i].fitMhd_m}, {"fit_max_m", lattice[i].fitMax_m}});
    json j{{"latnav_version", kVersion}, {"model", "lattice"}, {"status", learn::toString(result->status)},
           {"message", result->message}, {"demonstrations", lattice.size()},
           {"log_likelihood", result->logLikelihood}, {"initial_log_likelihood", result->initialLogLikelihood},
           {"iterations", rec.iterations}, {"evaluations", result->evaluations}, {"seconds", seconds},
           {"weights", weights}, {"primitive_terms", terms}, {"fits", fits}, {"out", c.out}};
    if (!b.headingFeatures.empty()) {
      json hw = json::array();
      for (std::size_t k = 0; k < b.headingFeatures.size(); ++k)
        hw.push_back({{"feature", b.headingFeatures[k].name()}, {"value", b.headingTerms[k]}, {"unit", "nats per cell length"}});
      j["heading_features"] = hw;
    }
    if (heldOutLL) j["held_out_log_likelihood"] = *heldOutLL;
    printJson(j);
    return code;
  }
  printTrainingSummary(*result, rec, seconds, nDemos, heldOutLL, latticeHeldOut.size());
  std::printf("%-24s %12s\n", "feature", "weight");
  for (std::size_t f = 0; f < nf; ++f) std::printf("%-24s %12.4f\n", names[f].c_str(), result->theta[f]);
  for (std::size_t k = 0; k < b.headingFeatures.size(); ++k)
    std::printf("%-24s %12.4f  nats per cell length (heading feature)\n", b.headingFeatures[k].name().c_str(), b.headingTerms[k]);
  std::printf("%-24s %12s  %s\n", "primitive term", "value", "unit");
  for (std::size_t j = 0; j < learn::kPrimitiveTerms; ++j)
    std::printf("%-24s %12.4f  %s\n", learn::primitiveTermName(j), b.primitiveTerms[j], learn::primitiveTermUnit(j));
  std::printf("(cost of a primitive = sum over its cells of length x (%.3g + exp(weights . features)) + the terms x its "
              "length, turning, turning in place, reversing; + %.3g nats per rad turned in place)\nwrote %s%s\n",
              mo.minStepCost, mo.minTurnInPlaceCost, c.out.c_str(), c.png.empty() ? "" : (" and " + c.png).c_str());
  return code;
}

int runTrain(const LearnCommands& c, bool jsonOut) {
  if (c.timeLimit < 0 || !std::isfinite(c.timeLimit))
    return fail("--time-limit: expected seconds >= 0, got " + std::to_string(c.timeLimit));
  if (c.threads < 1 || c.threads > 64) return fail("--threads: expected 1 to 64, got " + std::to_string(c.threads));
  if (c.maxIterations < 1) return fail("--max-iterations: expected >= 1, got " + std::to_string(c.maxIterations));
  auto set = perception::FeatureSet::load(c.features);
  if (!set) return fail(set.error().message);
  std::map<std::string, learn::SiteFeatures> sites;
  auto demos = loadDemos(c.demos, c, *set, sites);
  if (!demos) return fail(demos.error().message);
  auto heldOut = loadDemos(c.heldOut, c, *set, sites);
  if (!heldOut) return fail(heldOut.error().message);

  const std::size_t nf = set->featureCount();
  std::vector<double> theta0, warmTerms, warmHeading;
  if (c.init == "random") {
    theta0 = learn::randomWeights(nf, c.seed);
  } else if (c.init == "zeros") {
    theta0.assign(nf, 0.0);
  } else {
    auto warm = learn::Behaviour::load(c.init);
    if (!warm) return fail("--init: " + warm.error().message);
    if (warm->featureNames() != set->featureNames())
      return fail("--init: " + c.init + " has features of set '" + warm->featureSet.name + "' (" +
                  std::to_string(warm->weights.size()) + ") but --features " + c.features + " has other features");
    theta0 = warm->weights;
    warmTerms = warm->primitiveTerms;
    if (warm->headingFeatures.size() == c.headingFeatures.size()) warmHeading = warm->headingTerms;
  }
  if (c.model == "lattice") return runTrainLattice(c, jsonOut, *set, *demos, *heldOut, sites, theta0, warmTerms, warmHeading);
  if (!c.headingFeatures.empty()) return fail("--heading-feature: heading features need --model lattice (the grid model has no heading)");

  learn::TrainOptions options;
  options.maxIterations = c.maxIterations;
  options.threads = c.threads;
  options.l2 = c.l2;
  const double nDemos = static_cast<double>(demos->demos.size());
  const auto t0 = std::chrono::steady_clock::now();
  core::Progress progress(std::cerr, "training", core::Progress::stderrIsTerminal());
  reportIterations(options, progress, nDemos, t0);
  std::fprintf(stderr, "training %s on %zu demonstrations, %zu features, from %s weights, budget %.1f s\n",
               set->name.c_str(), demos->demos.size(), nf, c.init.c_str(), c.timeLimit);
  auto stop = c.timeLimit > 0 ? core::StopCondition::afterSeconds(c.timeLimit) : core::StopCondition::never();
  auto result = learn::trainMaxEnt(demos->demos, theta0, options, stop);
  progress.finish();  // the bar's line cleared before the results
  if (!result) return fail(result.error().message);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  learn::Behaviour b;
  b.name = c.name.empty() ? set->name : c.name;
  b.featureSet = *set;
  b.weights = result->theta;
  learn::TrainingRecord rec = trainingRecord(c, demos->names, *result, seconds);
  std::optional<double> heldOutLL;
  if (!heldOut->demos.empty()) {
    std::vector<learn::IocWorkspace> ws;
    const auto obj = learn::evaluateAll(result->theta, heldOut->demos, ws, {}, nullptr, c.threads);
    heldOutLL = obj.logLikelihood;
    rec.heldOutLogLikelihood = heldOutLL;
  }
  b.training = rec;
  if (auto s = b.save(c.out); !s) return fail(s.error().message);

  // Weight report: each feature's share of the learned log-cost exponent along the demonstrations.
  const auto names = set->featureNames();
  std::vector<double> contribution(nf, 0.0);
  for (const auto& d : demos->demos)
    for (const auto& cell : d.cells) {
      const float* phi = d.stack->features(cell.x, cell.y);
      for (std::size_t f = 0; f < nf; ++f) contribution[f] += std::abs(result->theta[f] * phi[f]);
    }
  double total = 0.0;
  for (double v : contribution) total += v;
  // Features that are 0 on every cell of every training site get no gradient from the
  // likelihood: their weights are not learned (they keep the initial value, shrunk by --l2).
  std::vector<std::string> unlearned;
  for (std::size_t f = 0; f < nf; ++f) {
    bool seen = false;
    for (const auto& [key, site] : sites)
      for (std::size_t cell = 0; cell < site.stack->cellCount() && !seen; ++cell)
        seen = site.stack->features(cell)[f] != 0.0f;
    if (!seen) {
      unlearned.push_back(names[f]);
      core::logWarn("train: feature '" + names[f] + "' is 0 on every cell of the training sites: its weight (" +
                    core::formatG(result->theta[f]) + ") is not learned from the demonstrations");
    }
  }

  if (!c.png.empty()) {
    learn::IocWorkspace ws;
    std::vector<double> grad(nf, 0.0);
    const auto& d = demos->demos.front();
    learn::evaluateDemonstration(result->theta, d, ws, {}, &grad);
    const auto costs = learn::cellCosts(result->theta, *d.stack).value();
    auto best = learn::mostLikelyPath(costs, d.passable, d.start(), d.goal());
    std::vector<learn::DrawnPath> paths{{d.cells, {255, 80, 0}}, {best, {255, 0, 255}}};
    const auto& site = sites.begin()->second;
    perception::BinaryMaps overlay;
    for (const auto& [k, s] : sites)
      if (s.stack == d.stack) overlay = s.maps;
    if (overlay.empty()) overlay = site.maps;
    if (auto s = learn::writeVisitationPng(overlay, learn::visitationGrid(ws, d.stack->geometry()), c.png, 2, paths); !s)
      return fail(s.error().message);
  }

  const int code = result->status == learn::TrainStatus::Deadline ? kExitTimeout : kExitOk;
  if (jsonOut) {
    json weights = json::array();
    for (std::size_t f = 0; f < nf; ++f)
      weights.push_back({{"feature", names[f]}, {"weight", result->theta[f]},
                         {"share", total > 0 ? contribution[f] / total : 0.0}});
    json history = json::array();
    for (const auto& h : result->history)
      history.push_back({{"iteration", h.iteration}, {"log_likelihood", h.logLikelihood},
                         {"gradient_norm", h.gradientNorm}, {"seconds", h.seconds}});
    json j{{"latnav_version", kVersion},
           {"status", learn::toString(result->status)},
           {"message", result->message},
           {"demonstrations", demos->demos.size()},
           {"log_likelihood", result->logLikelihood},
           {"initial_log_likelihood", result->initialLogLikelihood},
           {"iterations", rec.iterations},
           {"evaluations", result->evaluations},
           {"seconds", seconds},
           {"weights", weights},
           {"history", history},
           {"unlearned_features", unlearned},
           {"out", c.out}};
    if (heldOutLL) j["held_out_log_likelihood"] = *heldOutLL;
    printJson(j);
    return code;
  }
  printTrainingSummary(*result, rec, seconds, nDemos, heldOutLL, heldOut->demos.size());
  std::printf("%-24s %12s %8s\n", "feature", "weight", "share");
  for (std::size_t f = 0; f < nf; ++f)
    std::printf("%-24s %12.4f %7.1f%%\n", names[f].c_str(), result->theta[f],
                total > 0 ? 100.0 * contribution[f] / total : 0.0);
  std::printf("(share: the feature's part of |weight x feature| summed along the demonstrations, i.e. of the learned\n"
              " log-cost exponent; cost per cell length = 3 + exp(sum of weight x feature))\nwrote %s%s\n",
              c.out.c_str(), c.png.empty() ? "" : (" and " + c.png).c_str());
  return code;
}

int runBehaviourMap(const LearnCommands& c, bool jsonOut) {
  if ((!c.mapStart.empty() || !c.mapGoal.empty()) && c.mapPng.empty() && c.mapOut.empty())
    return fail("behaviour map: --start and --goal give the most likely path: expected --png and/or --out to write it");
  if (c.mapCostPng.empty() && c.mapPng.empty() && c.mapOut.empty())
    return fail("behaviour map: nothing to write: expected --cost-png, or --start and --goal with --png and/or --out");
  auto b = learn::Behaviour::load(c.mapBehaviour);
  if (!b) return fail(b.error().message);
  auto site = learn::loadSiteFeatures(b->featureSet, c.mapSite, {});
  if (!site) return fail(site.error().message);
  const auto& g = site->stack->geometry();
  auto costs = learn::cellCosts(b->weights, *site->stack);
  if (!costs) return fail(c.mapBehaviour + ": " + costs.error().message);
  if (!c.mapCostPng.empty())
    if (auto s = learn::writeCostPng(*costs, c.mapCostPng, 2); !s) return fail(s.error().message);
  const bool wantPath = !c.mapPng.empty() || !c.mapOut.empty();
  if (!wantPath) return kExitOk;
  if (c.mapStart.empty() || c.mapGoal.empty()) return fail("behaviour map: --png and --out need --start and --goal");
  auto s = parsePoint("--start", c.mapStart);
  if (!s) return fail(s.error().message);
  auto t = parsePoint("--goal", c.mapGoal);
  if (!t) return fail(t.error().message);
  const auto sc = g.worldToCell(*s), tc = g.worldToCell(*t);
  if (!sc) return fail("--start " + c.mapStart + " is off the site's map");
  if (!tc) return fail("--goal " + c.mapGoal + " is off the site's map");
  core::Grid<std::uint8_t> passable(g, 1);
  for (std::size_t i = 0; i < g.cellCount(); ++i) passable[i] = site->lethal[i] ? 0 : 1;
  if (!passable(sc->x, sc->y)) {
    fail("--start " + c.mapStart + " is on a lethal cell (start in collision)");
    return kExitStartInCollision;
  }
  if (!passable(tc->x, tc->y)) {
    fail("--goal " + c.mapGoal + " is on a lethal cell (goal in collision)");
    return kExitGoalInCollision;
  }
  double cost = 0.0;
  const auto path = learn::mostLikelyPath(*costs, passable, *sc, *tc, &cost);
  if (path.empty()) {
    std::cerr << "latnav: no path from " << c.mapStart << " to " << c.mapGoal << " on " << c.mapSite << "\n";
    return kExitNoPath;
  }
  if (!c.mapOut.empty()) {
    std::ostringstream csv;
    csv << "# latnav most likely path, format_version " << kFormatVersion << "\nx,y,theta\n" << std::setprecision(10);
    for (const auto& p : learn::cellsToTrajectory(path, g).poses) csv << p.x << "," << p.y << "," << p.theta << "\n";
    if (auto w = core::writeFileAtomic(c.mapOut, csv.str()); !w) return fail(w.error().message);
  }
  if (!c.mapPng.empty()) {
    learn::IocWorkspace ws;
    std::vector<double> cellCost(costs->values().begin(), costs->values().end());
    if (learn::solveSoftValues(cellCost, passable, *tc, ws) < 0) return fail("behaviour map: the value iteration did not converge");
    // Visitation from the start: a demonstration made of the most likely path gives the forward pass.
    auto demo = learn::makeDemonstrationFromCells("most likely path", path, site->stack, site->lethal);
    if (!demo) return fail(demo.error().message);
    std::vector<double> grad(b->weights.size(), 0.0);
    learn::evaluateDemonstration(b->weights, *demo, ws, {}, &grad);
    if (auto w = learn::writeVisitationPng(site->maps, learn::visitationGrid(ws, g), c.mapPng, 2, {{path, {255, 0, 255}}}); !w)
      return fail(w.error().message);
  }
  if (jsonOut) {
    printJson(json{{"cells", path.size()}, {"cost", cost}});
  } else {
    std::printf("most likely path: %zu cells, cost %.3f nats\n", path.size(), cost);
  }
  return kExitOk;
}

int runEvaluateMhd(const LearnCommands& c, bool jsonOut) {
  if (c.spacing < 0 || !std::isfinite(c.spacing))
    return fail("--spacing: expected metres >= 0, got " + std::to_string(c.spacing));
  auto gps = gpsOptions(c);
  if (!gps) return fail(gps.error().message);
  auto points = [&](const std::string& file) -> core::Expected<std::vector<core::Point2>> {
    auto t = core::readTrajectoryCsvAuto(file, *gps);
    if (!t) return t.error();
    if (t->poses.empty()) return core::makeError(file + ": no poses");
    std::vector<core::Point2> p;
    for (const auto& q : t->poses) p.push_back({q.x, q.y});
    if (c.spacing > 0) {
      // A pose far out (a coordinate of 1e308, say) would make resampling run without end.
      constexpr double kMaxPoints = 1e7;
      double length = 0.0;
      for (std::size_t i = 1; i < p.size(); ++i) length += std::hypot(p[i].x - p[i - 1].x, p[i].y - p[i - 1].y);
      if (!std::isfinite(length) || length / c.spacing > kMaxPoints)
        return core::makeError(file + ": the trajectory is " + std::to_string(length) + " m long: resampling every " +
                               std::to_string(c.spacing) + " m would give more than 1e7 points; check its coordinates");
      return core::resamplePolyline(p, c.spacing);
    }
    return p;
  };
  auto ref = points(c.reference);
  if (!ref) return fail(ref.error().message);
  json rows = json::array();
  std::ostringstream table;
  table << "| trajectory | MHD to reference [m] | symmetric MHD [m] | length [m] |\n|---|---|---|---|\n";
  for (const auto& spec : c.trajectories) {
    std::string name = spec, file = spec;
    if (const auto eq = spec.find('='); eq != std::string::npos) {
      name = spec.substr(0, eq);
      file = spec.substr(eq + 1);
    }
    auto pts = points(file);
    if (!pts) return fail(pts.error().message);
    double length = 0.0;
    for (std::size_t i = 1; i < pts->size(); ++i)
      length += std::hypot((*pts)[i].x - (*pts)[i - 1].x, (*pts)[i].y - (*pts)[i - 1].y);
    const double h = core::modifiedHausdorff(*pts, *ref), hs = core::symmetricModifiedHausdorff(*pts, *ref);
    rows.push_back({{"name", name}, {"file", file}, {"mhd_m", h}, {"symmetric_mhd_m", hs}, {"length_m", length}});
    table << "| " << name << " | " << std::fixed << std::setprecision(3) << h << " | " << hs << " | "
          << std::setprecision(2) << length << " |\n";
  }
  if (jsonOut) {
    printJson(json{{"reference", c.reference}, {"results", rows}});
  } else {
    std::cout << table.str();
  }
  return kExitOk;
}

}  // namespace

int runLearnCommands(const LearnCommands& c, bool jsonOut) {
  if (*c.train) return runTrain(c, jsonOut);
  if (*c.evaluateMhd) return runEvaluateMhd(c, jsonOut);
  if (*c.behaviourMap) return runBehaviourMap(c, jsonOut);
  return -1;
}

}  // namespace latnav::app
