#include "latnav/sim/Experiment.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>

#include "latnav/core/Log.hpp"
#include "latnav/core/Metrics.hpp"
#include "latnav/costlayers/Intel.hpp"
#include "latnav/learn/Demonstration.hpp"
#include "latnav/learn/RewardLayer.hpp"
#include "latnav/learn/SiteFeatures.hpp"

namespace latnav::sim {

namespace fs = std::filesystem;

namespace {

using Clock = std::chrono::steady_clock;
double secondsSince(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

//! Seeds for the parts of an experiment, derived from one seed (splitmix64), so adding a part
//! does not shift the others' random streams.
std::uint64_t subSeed(std::uint64_t seed, std::uint64_t stream) {
  std::uint64_t z = seed + 0x9E3779B97F4A7C15ull * (stream + 1);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

std::vector<core::Point2> points(const std::vector<core::Pose2>& poses) {
  std::vector<core::Point2> out;
  out.reserve(poses.size());
  for (const auto& p : poses) out.push_back({p.x, p.y});
  return out;
}

//! MHD of a trajectory to the ground truth, both resampled at 0.1 m of arc length.
double mhdToGroundTruth(const core::Trajectory& test, const core::Trajectory& gt) {
  return core::modifiedHausdorff(core::resamplePolyline(points(test.poses), 0.1),
                                 core::resamplePolyline(points(gt.poses), 0.1));
}

SiteResult::Summary summarise(const std::vector<RunRecord>& runs, Driver who, int extra = -1) {
  SiteResult::Summary s;
  std::vector<double> v;
  for (const auto& r : runs) {
    if (r.step.driver != who || (who == Driver::Extra && r.extra != extra)) continue;
    ++s.runs;
    s.zoneSamples += r.zoneSamples;
    if (r.zoneSamples > 0) ++s.runsEnteringZones;
    if (r.collisionSamples > 0) ++s.runsColliding;
    if (!r.ok || !std::isfinite(r.mhd_m)) {
      ++s.failures;
      continue;
    }
    v.push_back(r.mhd_m);
  }
  if (v.empty()) return s;
  std::sort(v.begin(), v.end());
  double sum = 0.0;
  for (double x : v) sum += x;
  s.mean = sum / static_cast<double>(v.size());
  s.median = v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
  s.best = v.front();
  return s;
}

//! The robot's sensors along the drivable samples of a trajectory (a sensor cannot sit inside a
//! wall the tracker clipped; those samples are counted as collisions elsewhere). An empty log when
//! no sample is drivable.
core::Expected<SensorLog> senseDrivable(const World& world, const core::Trajectory& t, const SensorRig& rig,
                                        std::mt19937_64& rng) {
  std::vector<core::Pose2> poses;
  std::vector<double> times;
  for (std::size_t i = 0; i < t.poses.size(); ++i) {
    const auto terrain = world.terrainAt({t.poses[i].x, t.poses[i].y});
    if (!terrain || !isDrivable(*terrain)) continue;
    poses.push_back(t.poses[i]);
    times.push_back(i < t.times.size() ? t.times[i] : static_cast<double>(i));
  }
  if (poses.empty()) return SensorLog{};
  return senseAlong(world, poses, times, rig, rng);
}

//! Heading from a to b (0 when they coincide).
double headingTo(core::Point2 a, core::Point2 b) {
  return (a.x == b.x && a.y == b.y) ? 0.0 : std::atan2(b.y - a.y, b.x - a.x);
}

}  // namespace

const char* toString(Driver d) {
  switch (d) {
    case Driver::GroundTruth: return "gt";
    case Driver::Ioc: return "ioc";
    case Driver::Baseline: return "baseline";
    case Driver::Extra: return "extra";
  }
  return "invalid";
}

std::vector<TrialStep> trialProtocol(int trials) {
  std::vector<TrialStep> steps;
  for (int t = 1; t <= trials; ++t) {
    const int cycle = (t - 1) % 4;
    const bool fwd = cycle % 2 == 0;  // trials 1 and 3 start from the first waypoint
    const bool iocFirst = cycle < 2;
    steps.push_back({t, Driver::GroundTruth, fwd});
    steps.push_back({t, iocFirst ? Driver::Ioc : Driver::Baseline, !fwd});
    steps.push_back({t, iocFirst ? Driver::Baseline : Driver::Ioc, fwd});
  }
  return steps;
}

core::Expected<SiteMapper> SiteMapper::create(const core::GridGeometry& geometry, const SensorRig& rig) {
  SiteMapper m;
  m.geometry_ = geometry;
  costlayers::LogOddsLayer::Params lp;
  lp.maxRange_m = rig.lidar.rangeMax_m;
  m.lidar_ = std::make_shared<costlayers::LogOddsLayer>("obstacle", lp);
  if (auto s = m.lidar_->configure(geometry); !s) return s.error();
  costlayers::GroundProjection::Params gp;
  gp.maxRange_m = rig.camera.maxRange_m;
  auto proj = costlayers::GroundProjection::create(geometry, rig.camera.intrinsics, simTerrainClasses(), gp);
  if (!proj) return proj.error();
  m.projection_ = std::make_shared<costlayers::GroundProjection>(std::move(*proj));
  return m;
}

core::Status SiteMapper::integrate(const SensorLog& log) {
  for (const auto& scan : log.scans.scans) lidar_->integrateScan(scan);
  scans_ += log.scans.scans.size();
  for (const auto& [image, pose] : log.keyframes)
    if (auto id = projection_->addKeyframe(image, pose); !id) return id.error();
  return core::Ok{};
}

costlayers::BinaryMaps SiteMapper::binaryMaps(const std::vector<ZoneOfDanger>& zones) const {
  costlayers::BinaryMaps maps;
  maps["obstacle"] = lidar_->occupancy();
  const auto& classes = projection_->classes();
  for (const char* name : {"road", "grass", "building", "tree"}) {
    const int i = classes.classIndex(name);
    if (i >= 0) maps[name] = projection_->classMask(i);
  }
  core::Grid<std::uint8_t> avoidance(geometry_, 0);
  for (const auto& z : zones) costlayers::rasterise(costlayers::IntelCircle{z.centre, z.radius_m, "avoidance", ""}, avoidance);
  maps["avoidance"] = std::move(avoidance);
  return maps;
}

core::Expected<ExperimentSetup> loadExperimentSetup(const std::string& root) {
  ExperimentSetup s;
  const fs::path r(root);
  auto demo = readDemonstratorParams((r / "sim" / "demonstrator.yaml").string());
  if (!demo) return demo.error();
  s.demonstrator = *demo;
  auto baseline = navstack::loadProfile((r / "profiles" / "baseline.yaml").string());
  if (!baseline) return baseline.error();
  auto ioc = navstack::loadProfile((r / "profiles" / "ioc.yaml").string());
  if (!ioc) return ioc.error();
  s.baseline = *baseline;
  s.ioc = *ioc;
  for (auto* p : {&s.baseline, &s.ioc}) {
    p->planner.goalHeadingTolerance_rad = core::kPi;
    p->planner.goalTolerance_m = std::max(p->planner.goalTolerance_m, 0.5);
  }
  return s;
}

core::Expected<navstack::Profile> loadTrialProfile(const std::string& file) {
  auto p = navstack::loadProfile(file);
  if (!p) return p.error();
  p->planner.goalHeadingTolerance_rad = core::kPi;
  p->planner.goalTolerance_m = std::max(p->planner.goalTolerance_m, 0.5);
  return p;
}

core::GridGeometry areaAround(const World& world, const std::vector<core::Point2>& pts, double margin_m,
                              double resolution_m) {
  const auto& g = world.geometry();
  double minX = g.origin.x + g.widthMeters(), minY = g.origin.y + g.heightMeters(), maxX = g.origin.x, maxY = g.origin.y;
  for (const auto& p : pts) {
    minX = std::min(minX, p.x), minY = std::min(minY, p.y);
    maxX = std::max(maxX, p.x), maxY = std::max(maxY, p.y);
  }
  minX = std::max(g.origin.x, minX - margin_m), minY = std::max(g.origin.y, minY - margin_m);
  maxX = std::min(g.origin.x + g.widthMeters(), maxX + margin_m);
  maxY = std::min(g.origin.y + g.heightMeters(), maxY + margin_m);
  const double ox = std::floor(minX / resolution_m) * resolution_m, oy = std::floor(minY / resolution_m) * resolution_m;
  return core::GridGeometry{std::max(1, static_cast<int>(std::ceil((maxX - ox) / resolution_m))),
                            std::max(1, static_cast<int>(std::ceil((maxY - oy) / resolution_m))), resolution_m, {ox, oy}};
}

core::Expected<TrainedBehaviour> trainBehaviour(const World& world, DemoBehaviour behaviour,
                                                const costlayers::FeatureSet& featureSet,
                                                const std::vector<std::pair<std::string, std::string>>& pairs,
                                                const ExperimentSetup& setup, std::uint64_t seed,
                                                const std::vector<std::pair<std::string, core::Trajectory>>& recorded) {
  const auto t0 = Clock::now();
  if (pairs.empty() && recorded.empty())
    return core::makeError("trainBehaviour: no demonstrations to take (empty waypoint pairs, no recorded trajectories)");
  auto cost = demonstratorCost(world, behaviour, setup.demonstrator);
  if (!cost) return cost.error();
  TrainedBehaviour out;
  std::vector<learn::Demonstration> demos;
  for (std::size_t k = 0; k < pairs.size() + recorded.size(); ++k) {
    std::string name;
    std::vector<core::Pose2> demoPlan;
    std::optional<DriveResult> driven;
    if (k < pairs.size()) {
      const auto& [a, b] = pairs[k];
      const Waypoint* wa = world.waypoint(a);
      const Waypoint* wb = world.waypoint(b);
      if (!wa || !wb) return core::makeError("trainBehaviour: unknown waypoint '" + (wa ? b : a) + "'");
      name = a + "-" + b;
      auto plan = planOnCost(*cost, wa->position, wb->position, setup.demonstrator, &world);
      if (!plan) return core::makeError("demonstration " + name + ": " + plan.error().message);
      auto d = drive(world, *plan, setup.demonstrator.drive, subSeed(seed, 2 * k));
      if (!d) return core::makeError("demonstration " + name + ": " + d.error().message);
      if (!d->reachedGoal) return core::makeError("demonstration " + name + ": " + d->status);
      demoPlan = std::move(*plan);
      driven = std::move(*d);
    } else {
      const auto& [n, t] = recorded[k - pairs.size()];
      name = n;
      if (t.poses.size() < 2) return core::makeError("demonstration " + name + ": fewer than two poses (empty demonstration)");
      for (std::size_t i = 0; i < t.poses.size(); ++i)
        if (!world.terrainAt({t.poses[i].x, t.poses[i].y}))
          return core::makeError("demonstration " + name + ": pose " + std::to_string(i) + " (" +
                                 std::to_string(t.poses[i].x) + ", " + std::to_string(t.poses[i].y) + ") is off the world");
      driven = DriveResult{};
      driven->trajectory = t;
      if (driven->trajectory.times.size() != t.poses.size()) {
        driven->trajectory.times.clear();  // no t column: 1 s per pose for the sensors' clocks
        for (std::size_t i = 0; i < t.poses.size(); ++i) driven->trajectory.times.push_back(static_cast<double>(i));
      }
    }
    // The robot's sensors along the demonstration give it its own maps.
    const auto geometry = areaAround(world, points(driven->trajectory.poses), setup.demoMargin_m, setup.gridResolution_m);
    auto mapper = SiteMapper::create(geometry, setup.rig);
    if (!mapper) return mapper.error();
    std::mt19937_64 rng(subSeed(seed, 2 * k + 1));
    auto sensed = senseDrivable(world, driven->trajectory, setup.rig, rng);
    if (!sensed) return core::makeError("demonstration " + name + ": sensors: " + sensed.error().message);
    if (auto s = mapper->integrate(*sensed); !s) return s.error();
    auto maps = mapper->binaryMaps(world.zones);
    auto site = learn::siteFeaturesFromMaps(featureSet, maps, {.lethalMap = "obstacle"});
    if (!site) return core::makeError("demonstration " + name + ": features: " + site.error().message);
    auto demo = learn::makeDemonstration(name, driven->trajectory, site->stack, site->lethal);
    if (!demo) return core::makeError(demo.error().message);
    for (const auto& w : demo->warnings) core::logWarn("demonstration " + name + ": " + w);
    if (k == 0) {
      out.firstDemoFeatures = site->stack;
      out.firstDemoMaps = maps;
    }
    demos.push_back(std::move(*demo));
    out.demos.push_back({name, driven->trajectory, demoPlan});
  }
  learn::TrainOptions options;
  options.l2 = setup.l2;
  options.threads = setup.trainThreads;
  options.maxIterations = setup.trainMaxIterations;
  const auto theta0 = learn::randomWeights(featureSet.featureCount(), subSeed(seed, 1000));
  auto trained = learn::trainMaxEnt(demos, theta0, options, core::StopCondition::afterSeconds(setup.trainTimeLimit_s));
  if (!trained) return trained.error();
  out.training = *trained;
  out.behaviour.name = featureSet.name;
  out.behaviour.featureSet = featureSet;
  out.behaviour.weights = trained->theta;
  learn::TrainingRecord rec;
  for (const auto& d : out.demos) rec.demonstrations.push_back(d.name);
  rec.iterations = trained->history.empty() ? 0 : trained->history.back().iteration;
  rec.evaluations = trained->evaluations;
  rec.status = learn::toString(trained->status);
  rec.logLikelihood = trained->logLikelihood;
  rec.initialLogLikelihood = trained->initialLogLikelihood;
  rec.seconds = secondsSince(t0);
  rec.init = "random";
  rec.seed = subSeed(seed, 1000);
  out.behaviour.training = rec;
  out.seconds = secondsSince(t0);
  return out;
}

namespace {

//! Every ioc_reward layer of a stack gets the features; the stack is refreshed when there was one.
core::Status updateRewardFeatures(navstack::Stack& stack, const std::shared_ptr<const costlayers::FeatureStack>& features) {
  bool any = false;
  for (std::size_t i = 0; i < stack.costMap().layerCount(); ++i)
    if (auto* layer = dynamic_cast<learn::IocRewardLayer*>(&stack.costMap().layer(i))) {
      if (auto s = layer->setFeatures(features); !s) return s;
      any = true;
    }
  return any ? stack.refresh() : core::Status(core::Ok{});
}

bool hasRewardLayer(const navstack::Profile& p) {
  return std::any_of(p.layers.begin(), p.layers.end(), [](const auto& l) { return l.type == "ioc_reward"; });
}

bool hasLogOddsLayer(const navstack::Profile& p) {
  return std::any_of(p.layers.begin(), p.layers.end(), [](const auto& l) { return l.type == "log_odds"; });
}

//! The reward layers' features from the robot's maps so far (they grow with every drive).
core::Status refreshRewardFeatures(navstack::Stack& stack, const learn::Behaviour& learned, const SiteMapper& mapper,
                                   const World& world) {
  auto f = learn::siteFeaturesFromMaps(learned.featureSet, mapper.binaryMaps(world.zones), {.lethalMap = ""});
  if (!f) return f.error();
  return updateRewardFeatures(stack, f->stack);
}

//! Plans a -> b on the stack (headings along a -> b), executes the plan with the path tracker and
//! scores the executed trajectory against the ground truth, filling `run` (RunRecord or
//! ProfileComparison::Run). nullopt when there is no plan (the run is recorded as failed).
template <typename Run>
core::Expected<std::optional<DriveResult>> planAndDrive(const navstack::Stack& stack, core::Point2 a, core::Point2 b,
                                                        const World& world, const DriveParams& params,
                                                        std::uint64_t seed, const core::Trajectory& gt, Run& run) {
  const core::Pose2 start{a.x, a.y, headingTo(a, b)}, goal{b.x, b.y, headingTo(a, b)};
  const auto t0 = Clock::now();
  const auto planned = stack.plan(start, goal);
  run.planSeconds = secondsSince(t0);
  if constexpr (requires { run.plannerStatus; }) run.plannerStatus = planned.status;
  run.status = lattice::toString(planned.status) + std::string(": ") + planned.message;
  if (planned.plan.empty()) return std::optional<DriveResult>{};
  run.cost = planned.plan.cost;
  run.plan = planned.plan.densePoses.empty() ? planned.plan.poses : planned.plan.densePoses;
  auto driven = drive(world, run.plan, params, seed);
  if (!driven) return driven.error();
  run.trajectory = driven->trajectory;
  run.zoneSamples = driven->zoneSamples;
  run.collisionSamples = driven->collisionSamples;
  run.length_m = driven->length_m;
  run.ok = driven->reachedGoal;
  run.status += "; drive: " + driven->status;
  run.mhd_m = mhdToGroundTruth(driven->trajectory, gt);
  return std::optional<DriveResult>(std::move(*driven));
}

}  // namespace

core::Expected<SiteResult> runSite(const World& world, const std::string& from, const std::string& to,
                                   DemoBehaviour behaviour, const learn::Behaviour& learned,
                                   const ExperimentSetup& setup, int trials, std::uint64_t seed) {
  const Waypoint* wi = world.waypoint(from);
  const Waypoint* wg = world.waypoint(to);
  if (!wi || !wg) return core::makeError("site (" + from + ", " + to + "): unknown waypoint '" + (wi ? to : from) + "'");
  if (trials < 1) return core::makeError("site (" + from + ", " + to + "): trials must be >= 1");
  SiteResult result;
  result.from = from;
  result.to = to;
  result.distance_m = std::hypot(wg->position.x - wi->position.x, wg->position.y - wi->position.y);
  auto cost = demonstratorCost(world, behaviour, setup.demonstrator);
  if (!cost) return cost.error();
  // The site's map covers its waypoints and the ground truth's route (the robot drives it first
  // and maps what it sees), plus the margin.
  std::vector<core::Point2> extent{wi->position, wg->position};
  {
    auto route = planOnCost(*cost, wi->position, wg->position, setup.demonstrator, &world);
    if (!route) return core::makeError("site (" + from + ", " + to + "): ground truth: " + route.error().message);
    for (const auto& p : *route) extent.push_back({p.x, p.y});
  }
  result.geometry = areaAround(world, extent, setup.siteMargin_m, setup.gridResolution_m);
  auto mapper = SiteMapper::create(result.geometry, setup.rig);
  if (!mapper) return mapper.error();

  // The two stacks on the site's grid; their log-odds layers get every scan as it comes.
  navstack::StackOptions bo;
  bo.geometry = result.geometry;
  auto baseline = navstack::buildStack(setup.baseline, bo);
  if (!baseline) return baseline.error();
  const auto behaviourPtr = std::make_shared<const learn::Behaviour>(learned);
  auto features = learn::siteFeaturesFromMaps(learned.featureSet, mapper->binaryMaps(world.zones), {.lethalMap = ""});
  if (!features) return features.error();
  navstack::StackOptions io = bo;
  io.behaviour = behaviourPtr;
  io.features = features->stack;
  auto ioc = navstack::buildStack(setup.ioc, io);
  if (!ioc) return ioc.error();
  if (!hasRewardLayer(setup.ioc)) return core::makeError(setup.ioc.file + ": the IOC profile has no ioc_reward layer");
  std::vector<navstack::Stack> extras;
  for (const auto& profile : setup.extraProfiles) {
    navstack::StackOptions eo = bo;
    if (hasRewardLayer(profile)) eo = io;
    auto stack = navstack::buildStack(profile, eo);
    if (!stack) return core::makeError("site (" + from + ", " + to + "): " + stack.error().message);
    extras.push_back(std::move(*stack));
    result.extraNames.push_back(profile.name);
  }

  core::Trajectory gt;
  std::uint64_t stream = 0;
  // The further profiles' runs of a trial: after its three, in the ground truth's direction, on
  // the maps built so far; they neither sense nor draw from the paper runs' noise streams.
  auto runExtras = [&](int trial, bool forward) -> core::Status {
    const Waypoint* a = forward ? wi : wg;
    const Waypoint* b = forward ? wg : wi;
    for (std::size_t k = 0; k < extras.size(); ++k) {
      const navstack::Profile& profile = setup.extraProfiles[k];
      RunRecord run;
      run.step = {trial, Driver::Extra, forward};
      run.profile = profile.name;
      run.extra = static_cast<int>(k);
      if (hasRewardLayer(profile))
        if (auto st = refreshRewardFeatures(extras[k], learned, *mapper, world); !st) return st;
      auto driven = planAndDrive(extras[k], a->position, b->position, world, setup.demonstrator.drive,
                                 subSeed(seed, 1000000 + 1000 * static_cast<std::uint64_t>(trial) + k), gt, run);
      if (!driven) return core::makeError("site (" + from + ", " + to + "): " + profile.name + ": " + driven.error().message);
      result.runs.push_back(std::move(run));
    }
    return core::Ok{};
  };
  bool gtForward = true;
  for (const TrialStep& step : trialProtocol(trials)) {
    if (step.driver == Driver::GroundTruth && step.trial > 1)
      if (auto s = runExtras(step.trial - 1, gtForward); !s) return s.error();
    RunRecord run;
    run.step = step;
    run.profile = step.driver == Driver::GroundTruth ? "gt" : step.driver == Driver::Ioc ? setup.ioc.name : setup.baseline.name;
    if (step.driver == Driver::GroundTruth) gtForward = step.forward;
    const Waypoint* a = step.forward ? wi : wg;
    const Waypoint* b = step.forward ? wg : wi;
    std::optional<DriveResult> driven;
    if (step.driver == Driver::GroundTruth) {
      auto plan = planOnCost(*cost, a->position, b->position, setup.demonstrator, &world);
      if (!plan) return core::makeError("site (" + from + ", " + to + "): ground truth: " + plan.error().message);
      auto d = drive(world, *plan, setup.demonstrator.drive, subSeed(seed, stream++));
      if (!d) return core::makeError("site (" + from + ", " + to + "): gt: " + d.error().message);
      if (!d->reachedGoal)
        return core::makeError("site (" + from + ", " + to + "): the ground-truth drive failed: " + d->status);
      run.trajectory = d->trajectory;
      run.zoneSamples = d->zoneSamples;
      run.collisionSamples = d->collisionSamples;
      run.length_m = d->length_m;
      run.ok = true;
      run.status = d->status;
      gt = d->trajectory;
      driven = std::move(*d);
    } else {
      navstack::Stack& stack = step.driver == Driver::Ioc ? *ioc : *baseline;
      if (step.driver == Driver::Ioc)
        if (auto st = refreshRewardFeatures(stack, learned, *mapper, world); !st) return st.error();
      // A run's noise stream is taken only when it drives.
      const std::uint64_t driveSeed = subSeed(seed, stream);
      auto d = planAndDrive(stack, a->position, b->position, world, setup.demonstrator.drive, driveSeed, gt, run);
      if (!d) return core::makeError("site (" + from + ", " + to + "): " + toString(step.driver) + ": " + d.error().message);
      if (!*d) {
        result.runs.push_back(std::move(run));
        continue;
      }
      ++stream;
      driven = std::move(**d);
    }
    // The robot senses along every drive; the maps grow for the runs after it.
    std::mt19937_64 rng(subSeed(seed, 10000 + stream++));
    auto sensed = senseDrivable(world, driven->trajectory, setup.rig, rng);
    if (!sensed) return core::makeError("site (" + from + ", " + to + "): sensors: " + sensed.error().message);
    if (auto s = mapper->integrate(*sensed); !s) return s.error();
    for (navstack::Stack* st : {&*baseline, &*ioc})
      if (auto fed = st->integrateScans(sensed->scans); !fed) return fed.error();
    for (std::size_t k = 0; k < extras.size(); ++k)
      if (hasLogOddsLayer(setup.extraProfiles[k]))
        if (auto fed = extras[k].integrateScans(sensed->scans); !fed) return fed.error();
    result.runs.push_back(std::move(run));
  }
  if (auto s = runExtras(trials, gtForward); !s) return s.error();
  result.maps = mapper->binaryMaps(world.zones);
  auto f = learn::siteFeaturesFromMaps(learned.featureSet, result.maps, {.lethalMap = ""});
  if (f) {
    auto c = learn::cellCosts(learned.weights, *f->stack);
    if (c) result.iocCost = std::move(*c);
  }
  result.ioc = summarise(result.runs, Driver::Ioc);
  result.baseline = summarise(result.runs, Driver::Baseline);
  for (std::size_t k = 0; k < extras.size(); ++k)
    result.extras.push_back(summarise(result.runs, Driver::Extra, static_cast<int>(k)));
  return result;
}

core::Expected<ProfileComparison> compareProfiles(const World& world, core::Point2 from, core::Point2 to,
                                                  const std::vector<navstack::Profile>& profiles,
                                                  const learn::Behaviour& learned, DemoBehaviour groundTruthBehaviour,
                                                  const std::optional<core::Trajectory>& groundTruth,
                                                  const ExperimentSetup& setup, int trials, std::uint64_t seed) {
  if (profiles.empty()) return core::makeError("compareProfiles: no profiles to compare");
  if (trials < 1) return core::makeError("compareProfiles: trials must be >= 1, got " + std::to_string(trials));
  if (groundTruth && groundTruth->poses.empty()) return core::makeError("compareProfiles: the ground truth has no poses");
  if (groundTruth) trials = 1;
  ProfileComparison result;
  std::vector<core::Point2> extent{from, to};
  if (groundTruth)
    for (const auto& p : groundTruth->poses) extent.push_back({p.x, p.y});
  result.geometry = areaAround(world, extent, setup.siteMargin_m, setup.gridResolution_m);
  auto mapper = SiteMapper::create(result.geometry, setup.rig);
  if (!mapper) return mapper.error();
  std::optional<core::CostGrid> cost;
  if (!groundTruth) {
    auto c = demonstratorCost(world, groundTruthBehaviour, setup.demonstrator);
    if (!c) return c.error();
    cost = std::move(*c);
  }
  const auto behaviourPtr = std::make_shared<const learn::Behaviour>(learned);
  auto features = learn::siteFeaturesFromMaps(learned.featureSet, mapper->binaryMaps(world.zones), {.lethalMap = ""});
  if (!features) return features.error();
  std::vector<navstack::Stack> stacks;
  for (const auto& profile : profiles) {
    navstack::StackOptions so;
    so.geometry = result.geometry;
    if (hasRewardLayer(profile)) {
      so.behaviour = behaviourPtr;
      so.features = features->stack;
    }
    auto stack = navstack::buildStack(profile, so);
    if (!stack) return stack.error();
    stacks.push_back(std::move(*stack));
  }

  std::uint64_t stream = 0;
  // Senses along a drive; every stack's log-odds layers get the scans.
  auto sense = [&](const core::Trajectory& t) -> core::Status {
    std::mt19937_64 rng(subSeed(seed, 10000 + stream++));
    auto sensed = senseDrivable(world, t, setup.rig, rng);
    if (!sensed) return core::makeError("sensors: " + sensed.error().message);
    if (auto s = mapper->integrate(*sensed); !s) return s;
    for (std::size_t k = 0; k < stacks.size(); ++k)
      if (hasLogOddsLayer(profiles[k]))
        if (auto fed = stacks[k].integrateScans(sensed->scans); !fed) return fed.error();
    return core::Ok{};
  };

  for (int trial = 1; trial <= trials; ++trial) {
    const bool forward = trial % 2 == 1;
    const core::Point2 a = forward ? from : to, b = forward ? to : from;
    core::Trajectory gt;
    if (groundTruth) {
      gt = *groundTruth;
    } else {
      auto plan = planOnCost(*cost, a, b, setup.demonstrator, &world);
      if (!plan) return core::makeError("ground truth: " + plan.error().message);
      auto driven = drive(world, *plan, setup.demonstrator.drive, subSeed(seed, stream++));
      if (!driven) return core::makeError("ground truth: " + driven.error().message);
      if (!driven->reachedGoal) return core::makeError("the ground-truth drive failed: " + driven->status);
      gt = driven->trajectory;
    }
    if (auto s = sense(gt); !s) return s.error();
    result.groundTruths.push_back(gt);
    for (std::size_t k = 0; k < stacks.size(); ++k) {
      ProfileComparison::Run run;
      run.trial = trial;
      run.profile = k;
      run.forward = forward;
      if (hasRewardLayer(profiles[k]))
        if (auto st = refreshRewardFeatures(stacks[k], learned, *mapper, world); !st) return st.error();
      const std::uint64_t driveSeed = subSeed(seed, stream);
      auto driven = planAndDrive(stacks[k], a, b, world, setup.demonstrator.drive, driveSeed, gt, run);
      if (!driven) return core::makeError(profiles[k].name + ": " + driven.error().message);
      if (!*driven) {
        result.runs.push_back(std::move(run));
        continue;
      }
      ++stream;
      if (auto s = sense((*driven)->trajectory); !s) return s.error();
      result.runs.push_back(std::move(run));
    }
  }
  result.maps = mapper->binaryMaps(world.zones);
  if (auto f = learn::siteFeaturesFromMaps(learned.featureSet, result.maps, {.lethalMap = ""}))
    if (auto c = learn::cellCosts(learned.weights, *f->stack)) result.rewardCost = std::move(*c);
  return result;
}

}  // namespace latnav::sim
