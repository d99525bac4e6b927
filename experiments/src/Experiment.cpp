#include "latnav/experiments/Experiment.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>

#include "latnav/core/Log.hpp"
#include "latnav/core/Metrics.hpp"
#include "latnav/costlayers/LogOddsLayer.hpp"
#include "latnav/experiments/SiteRobot.hpp"
#include "latnav/learn/Demonstration.hpp"
#include "latnav/learn/RewardLayer.hpp"
#include "latnav/learn/SiteFeatures.hpp"
#include "latnav/perception/Intel.hpp"
#include "latnav/perception/LiveFeatures.hpp"

namespace latnav::experiments {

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
  return core::resampledModifiedHausdorff(test.poses, gt.poses);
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

core::Expected<ExperimentSetup> loadExperimentSetup(const std::string& root) {
  ExperimentSetup s;
  const fs::path r(root);
  auto demo = sim::readDemonstratorParams((r / "sim" / "demonstrator.yaml").string());
  if (!demo) return demo.error();
  s.demonstrator = *demo;
  auto baseline = navstack::loadProfile((r / "profiles" / "baseline.yaml").string());
  if (!baseline) return baseline.error();
  auto ioc = navstack::loadProfile((r / "profiles" / "ioc.yaml").string());
  if (!ioc) return ioc.error();
  s.baseline = *baseline;
  s.ioc = *ioc;
  s.navigator.tracker = s.demonstrator.drive.tracker;
  s.navigator.mapUpdatePeriod_s = 1.0;
  s.navigator.replanPeriod_s = 15.0;
  s.navigator.minReplanInterval_s = 1.0;
  s.navigator.replanFinalEpsilon = 1.5;
  s.navigator.unobservedUnknown = true;
  // The experiments' LiDAR scans at 5 Hz, the rate the executed trajectories are logged at (and
  // the rate earlier versions sensed at); ray casting at the world's 0.1 m is a third of the suite.
  s.rig.lidarRate_hz = 5.0;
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

core::GridGeometry areaAround(const sim::World& world, const std::vector<core::Point2>& pts, double margin_m,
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

namespace {

//! The features the robot computes from its sensors along a trajectory (a demonstration): its
//! LiDAR into a log-odds layer, its camera through the ground projection, the zones as intel,
//! assembled by perception::LiveFeatures as on the navigator. Lethal cells: the solid ones (LiDAR
//! occupancy, solid camera classes), lethal for the navigator's reward layer too.
core::Expected<learn::SiteFeatures> sensedFeatures(const sim::World& world, const core::Trajectory& trajectory,
                                                   const core::GridGeometry& geometry,
                                                   const perception::FeatureSet& featureSet, const sim::SensorRig& rig,
                                                   std::mt19937_64& rng) {
  costlayers::LogOddsLayer::Params lp;
  lp.maxRange_m = rig.lidar.rangeMax_m;
  costlayers::LogOddsLayer lidar("obstacle", lp);
  if (auto s = lidar.configure(geometry); !s) return s.error();
  auto proj = sim::groundProjectionFor(geometry, rig);
  if (!proj) return proj.error();
  auto live = perception::LiveFeatures::create(featureSet, std::move(*proj));
  if (!live) return core::makeError("features: " + live.error().message);
  if (auto s = live->setIntel(zoneIntel(world.zones)); !s) return s.error();
  auto sensors = sim::SensorStream::create(rig);
  if (!sensors) return sensors.error();
  for (std::size_t i = 0; i < trajectory.poses.size(); ++i) {
    const double t = i < trajectory.times.size() ? trajectory.times[i] : static_cast<double>(i);
    auto r = sensors->sense(world, trajectory.poses[i], t, rng);
    if (!r) return core::makeError("sensors: pose " + std::to_string(i) + ": " + r.error().message);
    if (r->scan) lidar.integrateScan(*r->scan);
    if (r->keyframe)
      if (auto s = live->addKeyframe(r->keyframe->first, r->keyframe->second); !s) return s.error();
  }
  if (auto s = live->updateObstacles(lidar, costlayers::CellWindow::all(geometry)); !s) return s.error();
  if (auto w = live->update(); !w) return core::makeError("features: " + w.error().message);
  learn::SiteFeatures site;
  site.stack = std::make_shared<const perception::FeatureStack>(*live->stack());
  site.lethal = *live->solid();
  site.maps = live->maps();
  return site;
}

//! A survey of `area` on a lawnmower (lanes along x, `spacing_m` apart, alternating direction,
//! a pose per camera keyframe travel at 1 m/s), then `drive` with its times shifted to follow.
//! Poses on solid cells sense nothing (SensorStream), so lanes may cross buildings.
core::Trajectory surveyThenDrive(const core::GridGeometry& area, double spacing_m, const sim::SensorRig& rig,
                                 const core::Trajectory& drive) {
  core::Trajectory out;
  const double step = rig.keyframeTravel_m > 0 ? rig.keyframeTravel_m : 0.5;
  const double x0 = area.origin.x + 0.5 * step, x1 = area.origin.x + area.width * area.resolution_m - 0.5 * step;
  const double y1 = area.origin.y + area.height * area.resolution_m;
  double t = 0.0;
  bool forward = true;
  for (double y = area.origin.y + 0.5 * spacing_m; y < y1; y += spacing_m, forward = !forward) {
    const int n = static_cast<int>(std::floor((x1 - x0) / step)) + 1;
    for (int i = 0; i < n; ++i, t += step) {
      const double x = forward ? x0 + i * step : x1 - i * step;
      out.poses.push_back({x, y, forward ? 0.0 : core::kPi});
      out.times.push_back(t);
    }
  }
  const double shift = drive.times.empty() ? 0.0 : t + 1.0 - drive.times.front();
  for (std::size_t i = 0; i < drive.poses.size(); ++i) {
    out.poses.push_back(drive.poses[i]);
    out.times.push_back(i < drive.times.size() ? drive.times[i] + shift : t + 1.0 + static_cast<double>(i));
  }
  return out;
}

//! The demonstrator's demonstration from waypoint `a` to `b`: its plan on the behaviour's cost,
//! then driven (seeded by the demonstration's index k).
core::Expected<DemoRecord> demonstratorDrive(const sim::World& world, const std::pair<std::string, std::string>& pair,
                                             const core::CostGrid& cost, const sim::DirectionalCost* dir,
                                             const ExperimentSetup& setup, std::uint64_t seed, std::size_t k) {
  const auto& [a, b] = pair;
  const sim::Waypoint* wa = world.waypoint(a);
  const sim::Waypoint* wb = world.waypoint(b);
  if (!wa || !wb) return core::makeError("trainBehaviour: unknown waypoint '" + (wa ? b : a) + "'");
  DemoRecord out;
  out.name = a + "-" + b;
  auto plan = sim::planOnCost(cost, wa->position, wb->position, setup.demonstrator, &world, dir);
  if (!plan) return core::makeError("demonstration " + out.name + ": " + plan.error().message);
  auto d = sim::drive(world, *plan, setup.demonstrator.drive, subSeed(seed, 2 * k));
  if (!d) return core::makeError("demonstration " + out.name + ": " + d.error().message);
  if (!d->reachedGoal) return core::makeError("demonstration " + out.name + ": " + d->status);
  out.plan = std::move(*plan);
  out.trajectory = std::move(d->trajectory);
  return out;
}

//! A recorded demonstration (no plan): at least two poses, all on the world; without a time per
//! pose, 1 s per pose for the sensors' clocks.
core::Expected<DemoRecord> recordedDemonstration(const sim::World& world,
                                                 const std::pair<std::string, core::Trajectory>& recorded) {
  const auto& [n, t] = recorded;
  DemoRecord out;
  out.name = n;
  const std::string& name = out.name;
  if (t.poses.size() < 2) return core::makeError("demonstration " + name + ": fewer than two poses (empty demonstration)");
  for (std::size_t i = 0; i < t.poses.size(); ++i)
    if (!world.terrainAt({t.poses[i].x, t.poses[i].y}))
      return core::makeError("demonstration " + name + ": pose " + std::to_string(i) + " (" +
                             std::to_string(t.poses[i].x) + ", " + std::to_string(t.poses[i].y) + ") is off the world");
  out.trajectory = t;
  if (out.trajectory.times.size() != t.poses.size()) {
    out.trajectory.times.clear();  // no t column: 1 s per pose for the sensors' clocks
    for (std::size_t i = 0; i < t.poses.size(); ++i) out.trajectory.times.push_back(static_cast<double>(i));
  }
  return out;
}

//! The demonstrations as the learner takes them, each with the lethal cells of its own maps.
struct LearnerDemos {
  std::vector<learn::Demonstration> demos;
  std::vector<core::Grid<std::uint8_t>> sensedLethal;  //!< per demonstration: its maps' lethal cells
};

//! The robot's sensors along demonstration k give it its own maps, after the survey of its area
//! when there is one; the demonstration on those maps joins `learner`, its record out.demos.
core::Status addSensedDemonstration(const sim::World& world, const perception::FeatureSet& featureSet,
                                    const ExperimentSetup& setup, std::uint64_t seed, std::size_t k, DemoRecord record,
                                    LearnerDemos& learner, TrainedBehaviour& out) {
  const std::string& name = record.name;
  const auto geometry = areaAround(world, points(record.trajectory.poses), setup.demoMargin_m, setup.gridResolution_m);
  std::mt19937_64 rng(subSeed(seed, 2 * k + 1));
  core::Trajectory sensed = record.trajectory;
  if (setup.surveyLaneSpacing_m > 0) sensed = surveyThenDrive(geometry, setup.surveyLaneSpacing_m, setup.rig, sensed);
  auto site = sensedFeatures(world, sensed, geometry, featureSet, setup.rig, rng);
  if (!site) return core::makeError("demonstration " + name + ": " + site.error().message);
  const auto& maps = site->maps;
  auto demo = learn::makeDemonstration(name, record.trajectory, site->stack, site->lethal);
  if (!demo) return core::makeError(demo.error().message);
  for (const auto& w : demo->warnings) core::logWarn("demonstration " + name + ": " + w);
  if (k == 0) {
    out.firstDemoFeatures = site->stack;
    out.firstDemoMaps = maps;
  }
  learner.demos.push_back(std::move(*demo));
  learner.sensedLethal.push_back(site->lethal);
  out.demos.push_back(std::move(record));
  return core::Ok{};
}

//! Every demonstration, in order: the demonstrator's between the waypoint pairs, then the recorded
//! ones, each on the maps the robot senses along it.
core::Status collectDemonstrations(const sim::World& world, sim::DemoBehaviour behaviour,
                                   const perception::FeatureSet& featureSet,
                                   const std::vector<std::pair<std::string, std::string>>& pairs,
                                   const ExperimentSetup& setup, std::uint64_t seed,
                                   const std::vector<std::pair<std::string, core::Trajectory>>& recorded,
                                   LearnerDemos& learner, TrainedBehaviour& out) {
  auto cost = sim::demonstratorCost(world, behaviour, setup.demonstrator);
  if (!cost) return cost.error();
  auto directions = sim::demonstratorDirections(world, behaviour, setup.demonstrator, *cost);
  if (!directions) return directions.error();
  const sim::DirectionalCost* dir = *directions ? &**directions : nullptr;
  for (std::size_t k = 0; k < pairs.size() + recorded.size(); ++k) {
    auto record = k < pairs.size() ? demonstratorDrive(world, pairs[k], *cost, dir, setup, seed, k)
                                   : recordedDemonstration(world, recorded[k - pairs.size()]);
    if (!record) return record.error();
    if (auto s = addSensedDemonstration(world, featureSet, setup, seed, k, std::move(*record), learner, out); !s)
      return s;
  }
  return core::Ok{};
}

//! The learned model's view of the demonstrator's intent: its planned paths against the drives
//! (out.executedLogLikelihood and plannedLogLikelihood, left NaN when no demonstration has a plan
//! or an evaluation fails).
void planLikelihoods(const LearnerDemos& learner, const learn::TrainResult& trained, TrainedBehaviour& out) {
  const auto& demos = learner.demos;
  double executed = 0.0, planned = 0.0;
  int withPlan = 0;
  bool failed = false;
  learn::IocWorkspace ws;
  for (std::size_t k = 0; k < demos.size() && !failed; ++k) {
    const auto& plan = out.demos[k].plan;
    if (plan.size() < 2) continue;
    core::Trajectory t;
    t.poses = plan;
    learn::DemonstrationOptions lenient;
    lenient.maxLethalFraction = 1.0;  // a plan may graze a cell the robot's maps call solid
    auto planDemo =
        learn::makeDemonstration(demos[k].name + " (plan)", t, demos[k].stack, learner.sensedLethal[k], lenient);
    if (!planDemo) {
      failed = true;
      break;
    }
    const auto e = learn::evaluateDemonstration(trained.theta, demos[k], ws, {});
    const auto p = learn::evaluateDemonstration(trained.theta, *planDemo, ws, {});
    failed = e.status != learn::SolveStatus::Converged || p.status != learn::SolveStatus::Converged;
    executed += e.logLikelihood;
    planned += p.logLikelihood;
    ++withPlan;
  }
  if (withPlan > 0 && !failed) {
    out.executedLogLikelihood = executed;
    out.plannedLogLikelihood = planned;
  }
}

//! The training record of a behaviour trained on out.demos from random weights (seeded from `seed`).
learn::TrainingRecord trainingRecord(const TrainedBehaviour& out, const learn::TrainResult& r, Clock::time_point since,
                                     std::uint64_t seed) {
  learn::TrainingRecord rec;
  for (const auto& d : out.demos) rec.demonstrations.push_back(d.name);
  rec.iterations = r.history.empty() ? 0 : r.history.back().iteration;
  rec.evaluations = r.evaluations;
  rec.status = learn::toString(r.status);
  rec.logLikelihood = r.logLikelihood;
  rec.initialLogLikelihood = r.initialLogLikelihood;
  rec.seconds = secondsSince(since);
  rec.init = "random";
  rec.seed = subSeed(seed, 1000);
  return rec;
}

//! Per heading feature, summed over the demonstrations: the cell lengths their chains cross and
//! those the trained lattice model expects.
void sumHeadingFeatureUse(const std::vector<learn::LatticeDemonstration>& lattice, const learn::TrainResult& lt,
                          const learn::LatticeModelOptions& model, TrainedBehaviour& out) {
  const std::size_t nh = model.headingFeatures.size();
  out.headingDemonstrated.assign(nh, 0.0);
  out.headingExpected.assign(nh, 0.0);
  learn::LatticeWorkspace ws;
  for (const auto& d : lattice) {
    const auto use = learn::headingFeatureUse(lt.theta, d, ws, model);
    for (std::size_t f = 0; f < nh; ++f) {
      out.headingDemonstrated[f] += use.demonstrated[f];
      out.headingExpected[f] += use.expected[f];
    }
  }
}

//! The lattice learner on the same demonstrations (issue 23): their trajectories projected onto the
//! IOC profile's primitives, trained with the same budget, warm-started from the grid learner's
//! weights.
core::Status trainLatticeLearner(const LearnerDemos& learner, const perception::FeatureSet& featureSet,
                                 const ExperimentSetup& setup, const learn::TrainOptions& options,
                                 const learn::TrainResult& trained, std::uint64_t seed, TrainedBehaviour& out) {
  const auto& demos = learner.demos;
  const learn::LatticeModelOptions& model = *setup.latticeModel;
  const auto tl = Clock::now();
  const double res = demos.front().stack->geometry().resolution_m;
  auto prims = navstack::profilePrimitives(setup.ioc, res);
  if (!prims) return core::makeError("lattice training: " + prims.error().message);
  std::vector<learn::LatticeDemonstration> lattice;
  for (std::size_t k = 0; k < demos.size(); ++k) {
    auto d = learn::projectDemonstration(demos[k], out.demos[k].trajectory, *prims, setup.ioc.footprint, {}, model);
    if (!d) return core::makeError("lattice training: " + d.error().message);
    lattice.push_back(std::move(*d));
  }
  // Warm start from the grid learner's weights (the same demonstrations): the lattice model
  // adds to the grid model what it can express (turning, reversing, heading); a cell weight
  // the lattice demonstrations do not constrain stays where the grid model put it.
  auto params0 = trained.theta;
  params0.resize(latticeParameterCount(*demos.front().stack, model), 0.0);
  auto lt = learn::trainLatticeMaxEnt(lattice, params0, model, options,
                                      core::StopCondition::afterSeconds(setup.trainTimeLimit_s));
  if (!lt) return core::makeError("lattice training: " + lt.error().message);
  if (!model.headingFeatures.empty()) sumHeadingFeatureUse(lattice, *lt, model, out);
  learn::Behaviour b = learn::latticeBehaviour(featureSet.name + "_lattice", featureSet, lt->theta, model);
  b.training = trainingRecord(out, *lt, tl, seed);
  if (auto v = b.validate(); !v) return core::makeError("lattice training: " + v.error().message);
  out.lattice = std::move(b);
  out.latticeTraining = *lt;
  out.latticeSeconds = secondsSince(tl);
  return core::Ok{};
}

}  // namespace

core::Expected<TrainedBehaviour> trainBehaviour(const sim::World& world, sim::DemoBehaviour behaviour,
                                                const perception::FeatureSet& featureSet,
                                                const std::vector<std::pair<std::string, std::string>>& pairs,
                                                const ExperimentSetup& setup, std::uint64_t seed,
                                                const std::vector<std::pair<std::string, core::Trajectory>>& recorded) {
  const auto t0 = Clock::now();
  if (pairs.empty() && recorded.empty())
    return core::makeError("trainBehaviour: no demonstrations to take (empty waypoint pairs, no recorded trajectories)");
  TrainedBehaviour out;
  LearnerDemos learner;
  if (auto s = collectDemonstrations(world, behaviour, featureSet, pairs, setup, seed, recorded, learner, out); !s)
    return s.error();
  learn::TrainOptions options;
  options.l2 = setup.l2;
  options.threads = setup.trainThreads;
  options.maxIterations = setup.trainMaxIterations;
  const auto theta0 = learn::randomWeights(featureSet.featureCount(), subSeed(seed, 1000));
  auto trained =
      learn::trainMaxEnt(learner.demos, theta0, options, core::StopCondition::afterSeconds(setup.trainTimeLimit_s));
  if (!trained) return trained.error();
  out.training = *trained;
  planLikelihoods(learner, *trained, out);
  out.behaviour.name = featureSet.name;
  out.behaviour.featureSet = featureSet;
  out.behaviour.weights = trained->theta;
  out.behaviour.training = trainingRecord(out, *trained, t0, seed);
  out.seconds = secondsSince(t0);
  if (setup.latticeModel)
    if (auto s = trainLatticeLearner(learner, featureSet, setup, options, *trained, seed, out); !s) return s.error();
  return out;
}

namespace {

bool hasRewardLayer(const navstack::Profile& p) {
  return std::any_of(p.layers.begin(), p.layers.end(), [](const auto& l) { return l.type == "ioc_reward"; });
}

//! The experiments' robot on an area: the setup's rig and navigator, the world's zones as intel.
SiteRobot::Options robotOptions(const sim::World& world, const core::GridGeometry& geometry, const ExperimentSetup& setup,
                                std::uint64_t seed) {
  SiteRobot::Options ro;
  ro.geometry = geometry;
  ro.rig = setup.rig;
  ro.navigator = setup.navigator;
  ro.sensorSeed = subSeed(seed, 10000);
  ro.zones = world.zones;
  return ro;
}

//! Profile k of the robot drives a -> b (headings along a -> b), closed loop; the executed
//! trajectory is scored against the ground truth, filling `run` (RunRecord or
//! ProfileComparison::Run). False when there was no plan (the run is recorded as failed).
template <typename Run>
core::Expected<bool> navigateAndScore(SiteRobot& robot, std::size_t k, core::Point2 a, core::Point2 b,
                                      const sim::DriveParams& params, std::uint64_t seed, const core::Trajectory& gt, Run& run,
                                      SiteRobot::Sensing sensing) {
  const core::Pose2 start{a.x, a.y, headingTo(a, b)}, goal{b.x, b.y, headingTo(a, b)};
  auto r = robot.navigate(k, start, goal, params, seed, sensing);
  if (!r) return r.error();
  run.planSeconds = r->planSeconds;
  if constexpr (requires { run.plannerStatus; }) run.plannerStatus = r->plannerStatus;
  run.status = r->status;
  run.replans = r->replans;
  if (!r->drive) return false;
  run.cost = r->cost;
  run.plan = r->plan;
  const sim::DriveResult& driven = *r->drive;
  run.trajectory = driven.trajectory;
  run.zoneSamples = driven.zoneSamples;
  run.collisionSamples = driven.collisionSamples;
  run.length_m = driven.length_m;
  run.ok = driven.reachedGoal;
  run.mhd_m = mhdToGroundTruth(driven.trajectory, gt);
  return true;
}

//! The site's binary maps and the learned cost on them as the IOC planner sees it, from the
//! robot's live features: per cell length, solid cells at the top of the scale, cells the camera
//! never labelled at the profile's unknown cost (with `unobservedUnknown`).
void siteFigures(const SiteRobot& robot, const learn::Behaviour& learned, const ExperimentSetup& setup,
                 perception::BinaryMaps& maps, core::Grid<float>& cost, double* nearCost = nullptr,
                 double* farCost = nullptr) {
  const auto* f = robot.features();
  if (!f) return;
  maps = f->maps();
  auto c = learn::cellCosts(learned.weights, *f->stack());
  if (!c) return;
  const auto& seen = *f->observed();
  const auto& solid = *f->solid();
  if (nearCost && farCost) {
    // The demonstrator's cover: the camera's building map where the feature set has one (trees
    // and obstacles in the solid map are no cover), else the solid cells. Squared distance
    // (cells) to the nearest cover cell, up to the far radius; "near" leaves out the first 0.5 m,
    // inside the IOC profile's lethal clearance.
    const auto& g = c->geometry();
    const auto building = maps.find("building");
    const core::Grid<std::uint8_t>& cover =
        building != maps.end() && building->second.geometry().cellCount() == g.cellCount() ? building->second : solid;
    const int far = static_cast<int>(std::ceil(5.5 / g.resolution_m)), nearR = static_cast<int>(std::floor(2.5 / g.resolution_m));
    const int clearR = static_cast<int>(std::ceil(0.5 / g.resolution_m));
    std::vector<int> d2(g.cellCount(), far * far + 1);
    for (int y = 0; y < g.height; ++y)
      for (int x = 0; x < g.width; ++x) {
        if (!cover(x, y)) continue;
        for (int dy = -far; dy <= far; ++dy)
          for (int dx = -far; dx <= far; ++dx) {
            const int xx = x + dx, yy = y + dy;
            if (xx < 0 || yy < 0 || xx >= g.width || yy >= g.height) continue;
            int& v = d2[g.index(xx, yy)];
            v = std::min(v, dx * dx + dy * dy);
          }
      }
    double sn = 0.0, sf = 0.0;
    std::size_t nn = 0, nf = 0;
    for (std::size_t i = 0; i < c->size(); ++i) {
      if (solid[i] || !seen[i] || !std::isfinite((*c)[i])) continue;
      if (d2[i] > clearR * clearR && d2[i] <= nearR * nearR) sn += (*c)[i], ++nn;
      if (d2[i] > far * far) sf += (*c)[i], ++nf;
    }
    *nearCost = nn ? sn / static_cast<double>(nn) : std::nan("");
    *farCost = nf ? sf / static_cast<double>(nf) : std::nan("");
  }
  const float unknown = setup.ioc.unknownCost * static_cast<float>(c->geometry().resolution_m);
  float top = 0.0f;
  for (float v : c->values())
    if (std::isfinite(v)) top = std::max(top, v);
  if (setup.navigator.unobservedUnknown) top = std::max(top, unknown);
  for (std::size_t i = 0; i < c->size(); ++i) {
    if (solid[i]) (*c)[i] = top;
    else if (setup.navigator.unobservedUnknown && !seen[i]) (*c)[i] = unknown;
  }
  cost = std::move(*c);
}

}  // namespace

core::Expected<SiteResult> runSite(const sim::World& world, const std::string& from, const std::string& to,
                                   sim::DemoBehaviour behaviour, const learn::Behaviour& learned,
                                   const ExperimentSetup& setup, int trials, std::uint64_t seed) {
  const sim::Waypoint* wi = world.waypoint(from);
  const sim::Waypoint* wg = world.waypoint(to);
  if (!wi || !wg) return core::makeError("site (" + from + ", " + to + "): unknown waypoint '" + (wi ? to : from) + "'");
  if (trials < 1) return core::makeError("site (" + from + ", " + to + "): trials must be >= 1");
  if (!hasRewardLayer(setup.ioc)) return core::makeError(setup.ioc.file + ": the IOC profile has no ioc_reward layer");
  SiteResult result;
  result.from = from;
  result.to = to;
  result.distance_m = std::hypot(wg->position.x - wi->position.x, wg->position.y - wi->position.y);
  auto cost = sim::demonstratorCost(world, behaviour, setup.demonstrator);
  if (!cost) return cost.error();
  auto directions = sim::demonstratorDirections(world, behaviour, setup.demonstrator, *cost);
  if (!directions) return directions.error();
  const sim::DirectionalCost* dir = *directions ? &**directions : nullptr;
  // The site's map covers its waypoints and the ground truth's route (the robot drives it first
  // and maps what it sees), plus the margin.
  std::vector<core::Point2> extent{wi->position, wg->position};
  {
    auto route = sim::planOnCost(*cost, wi->position, wg->position, setup.demonstrator, &world, dir);
    if (!route) return core::makeError("site (" + from + ", " + to + "): ground truth: " + route.error().message);
    for (const auto& p : *route) extent.push_back({p.x, p.y});
  }
  result.geometry = areaAround(world, extent, setup.siteMargin_m, setup.gridResolution_m);

  // One robot: a navigator per profile (0 baseline, 1 IOC, then the extras), one set of sensors.
  std::vector<navstack::Profile> profiles{setup.baseline, setup.ioc};
  for (const auto& p : setup.extraProfiles) {
    profiles.push_back(p);
    result.extraNames.push_back(p.name);
  }
  std::vector<std::shared_ptr<const learn::Behaviour>> perProfile(2);
  perProfile.insert(perProfile.end(), setup.extraBehaviours.begin(), setup.extraBehaviours.end());
  auto robot = SiteRobot::create(world, robotOptions(world, result.geometry, setup, seed), profiles, &learned, perProfile);
  if (!robot) return core::makeError("site (" + from + ", " + to + "): " + robot.error().message);

  core::Trajectory gt;
  std::uint64_t stream = 0;
  // The further profiles' runs of a trial: after its three, in the ground truth's direction, on
  // the maps built so far; they do not sense and draw from noise streams of their own, so the
  // paper's runs are the same with or without them.
  auto runExtras = [&](int trial, bool forward) -> core::Status {
    const sim::Waypoint* a = forward ? wi : wg;
    const sim::Waypoint* b = forward ? wg : wi;
    for (std::size_t k = 0; k < setup.extraProfiles.size(); ++k) {
      RunRecord run;
      run.step = {trial, Driver::Extra, forward};
      run.profile = setup.extraProfiles[k].name;
      run.extra = static_cast<int>(k);
      auto driven = navigateAndScore(*robot, 2 + k, a->position, b->position, setup.demonstrator.drive,
                                     subSeed(seed, 1000000 + 1000 * static_cast<std::uint64_t>(trial) + k), gt, run,
                                     SiteRobot::Sensing::None);
      if (!driven) return core::makeError("site (" + from + ", " + to + "): " + run.profile + ": " + driven.error().message);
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
    const sim::Waypoint* a = step.forward ? wi : wg;
    const sim::Waypoint* b = step.forward ? wg : wi;
    if (step.driver == Driver::GroundTruth) {
      auto plan = sim::planOnCost(*cost, a->position, b->position, setup.demonstrator, &world, dir);
      if (!plan) return core::makeError("site (" + from + ", " + to + "): ground truth: " + plan.error().message);
      auto d = robot->driveAlong(*plan, setup.demonstrator.drive, subSeed(seed, stream++));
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
    } else {
      const std::size_t k = step.driver == Driver::Baseline ? 0 : 1;
      // A run's noise stream is taken only when it drives.
      auto d = navigateAndScore(*robot, k, a->position, b->position, setup.demonstrator.drive, subSeed(seed, stream), gt,
                                run, SiteRobot::Sensing::All);
      if (!d) return core::makeError("site (" + from + ", " + to + "): " + toString(step.driver) + ": " + d.error().message);
      if (*d) ++stream;
    }
    result.runs.push_back(std::move(run));
  }
  if (auto s = runExtras(trials, gtForward); !s) return s.error();
  siteFigures(*robot, learned, setup, result.maps, result.iocCost, &result.nearSolidCost, &result.farFromSolidCost);
  result.ioc = summarise(result.runs, Driver::Ioc);
  result.baseline = summarise(result.runs, Driver::Baseline);
  for (std::size_t k = 0; k < setup.extraProfiles.size(); ++k)
    result.extras.push_back(summarise(result.runs, Driver::Extra, static_cast<int>(k)));
  return result;
}

core::Expected<ProfileComparison> compareProfiles(const sim::World& world, core::Point2 from, core::Point2 to,
                                                  const std::vector<navstack::Profile>& profiles,
                                                  const learn::Behaviour& learned, sim::DemoBehaviour groundTruthBehaviour,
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
  std::optional<core::CostGrid> cost;
  std::optional<sim::DirectionalCost> directions;
  if (!groundTruth) {
    auto c = sim::demonstratorCost(world, groundTruthBehaviour, setup.demonstrator);
    if (!c) return c.error();
    cost = std::move(*c);
    auto d = sim::demonstratorDirections(world, groundTruthBehaviour, setup.demonstrator, *cost);
    if (!d) return d.error();
    directions = std::move(*d);
  }
  auto robot = SiteRobot::create(world, robotOptions(world, result.geometry, setup, seed), profiles, &learned);
  if (!robot) return robot.error();

  std::uint64_t stream = 0;
  for (int trial = 1; trial <= trials; ++trial) {
    const bool forward = trial % 2 == 1;
    const core::Point2 a = forward ? from : to, b = forward ? to : from;
    core::Trajectory gt;
    if (groundTruth) {
      // The robot drives the given ground truth first, sensing, so the maps are populated.
      gt = *groundTruth;
      auto d = robot->driveAlong(gt.poses, setup.demonstrator.drive, subSeed(seed, stream++));
      if (!d) return core::makeError("ground truth: " + d.error().message);
    } else {
      auto plan = sim::planOnCost(*cost, a, b, setup.demonstrator, &world, directions ? &*directions : nullptr);
      if (!plan) return core::prefixed("ground truth: ", plan.error());
      auto driven = robot->driveAlong(*plan, setup.demonstrator.drive, subSeed(seed, stream++));
      if (!driven) return core::makeError("ground truth: " + driven.error().message);
      if (!driven->reachedGoal) return core::makeError("the ground-truth drive failed: " + driven->status);
      gt = driven->trajectory;
    }
    result.groundTruths.push_back(gt);
    for (std::size_t k = 0; k < profiles.size(); ++k) {
      ProfileComparison::Run run;
      run.trial = trial;
      run.profile = k;
      run.forward = forward;
      auto driven = navigateAndScore(*robot, k, a, b, setup.demonstrator.drive, subSeed(seed, stream), gt, run,
                                     SiteRobot::Sensing::All);
      if (!driven) return core::makeError(profiles[k].name + ": " + driven.error().message);
      if (*driven) ++stream;
      result.runs.push_back(std::move(run));
    }
  }
  perception::BinaryMaps maps;
  siteFigures(*robot, learned, setup, maps, result.rewardCost);
  result.maps = std::move(maps);
  return result;
}

}  // namespace latnav::experiments
