#pragma once
//! Experiment: the paper's protocol (Wigness et al. §4.5-§6) in the simulator, for one behaviour:
//!  1. demonstrations: the demonstrator (Demonstrator.hpp, its own preferences) drives between
//!     waypoints of the world's training area; the robot's sensors (Sensors.hpp) along each drive
//!     give that demonstration its own feature maps (LiDAR obstacles, projected terrain, intel);
//!  2. training: MaxEnt IOC from random weights (learn/MaxEntIoc.hpp) within a time budget;
//!  3. test sites outside the training area: per site four (or seven) trials in the paper's order
//!     (trialProtocol), the ground truth first so the maps are populated; each run is planned by
//!     the baseline or the IOC profile (the same lattice stack, navstack/Profile.hpp) on the maps
//!     the robot has built so far at 0.25 m, executed by the path tracker on the kinematic model
//!     (Drive.hpp), and the executed trajectory, logged like GPS, is scored by its modified
//!     Hausdorff distance to that trial's ground truth (resampled at 0.1 m).
//!
//!   ExperimentSetup setup = loadExperimentSetup(repoRoot).value();
//!   auto trained = trainBehaviour(world, DemoBehaviour::EdgeOfRoad, featureSet, pairs, setup, 1).value();
//!   auto site = runSite(world, {"A", "B"}, trained.behaviour, setup, 4, 7).value();
#include <cstdint>
#include <functional>
#include <limits>
#include <memory>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "latnav/core/Expected.hpp"
#include "latnav/core/Grid.hpp"
#include "latnav/core/Trajectory.hpp"
#include "latnav/learn/Behaviour.hpp"
#include "latnav/learn/LatticeMaxEnt.hpp"
#include "latnav/learn/MaxEntIoc.hpp"
#include "latnav/navstack/Navigator.hpp"
#include "latnav/navstack/Profile.hpp"
#include "latnav/perception/FeatureStack.hpp"
#include "latnav/sim/Demonstrator.hpp"
#include "latnav/sim/Drive.hpp"
#include "latnav/sim/Sensors.hpp"
#include "latnav/sim/World.hpp"

namespace latnav::experiments {

//! Who drives a run of a trial: the demonstrator, the two planners of the paper, or one of the
//! further profiles (ExperimentSetup::extraProfiles; issue 10's baselines).
enum class Driver { GroundTruth, Ioc, Baseline, Extra };
const char* toString(Driver d);  //!< "gt", "ioc", "baseline", "extra"

struct TrialStep {
  int trial = 1;           //!< 1-based
  Driver driver = Driver::GroundTruth;
  bool forward = true;     //!< from the site's first waypoint to its second
};

//! The paper's run order for `trials` trials at a site (i, g): trial 1 = GT (i->g), IOC (g->i),
//! baseline (i->g); trial 2 starts from g: GT (g->i), IOC (i->g), baseline (g->i); trials 3 and
//! 4 are 1 and 2 with the planners swapped; further trials repeat the cycle. Each trial begins
//! where the previous run ended, so directions alternate as a robot driving back and forth.
std::vector<TrialStep> trialProtocol(int trials);

//! Everything the runs share, fixed before any result is looked at.
struct ExperimentSetup {
  sim::DemonstratorParams demonstrator;  //!< sim/demonstrator.yaml
  sim::SensorRig rig;
  navstack::Profile baseline;       //!< profiles/baseline.yaml
  navstack::Profile ioc;            //!< profiles/ioc.yaml
  //! Further profiles (e.g. profiles/grid.yaml, rrtstar.yaml): per trial, after its ground truth,
  //! IOC and baseline runs, each plans and drives the trial's ground-truth direction on the maps
  //! built so far and is scored like them. These runs do not sense, and their noise comes from
  //! streams of their own, so the paper's three runs are the same with or without them.
  std::vector<navstack::Profile> extraProfiles;
  //! Per extra profile (parallel, may be shorter): the behaviour its ioc_reward layer plans with;
  //! nullptr or missing: the learned one (e.g. the lattice learner's behaviour beside the grid's).
  std::vector<std::shared_ptr<const learn::Behaviour>> extraBehaviours;
  //! Set: trainBehaviour also trains the lattice learner (learn/LatticeMaxEnt.hpp) on the same
  //! demonstrations, with the IOC profile's primitives and footprint and these model options
  //! (e.g. heading features), into TrainedBehaviour::lattice.
  std::optional<learn::LatticeModelOptions> latticeModel;
  double gridResolution_m = 0.25;   //!< the robot's maps, learning and planning (Husky scale)
  double siteMargin_m = 20.0;       //!< the site's map extends this far beyond its waypoints and the ground truth's route
  double demoMargin_m = 12.0;       //!< a demonstration's own maps extend this far beyond it
  double trainTimeLimit_s = 30.0;   //!< the paper's on-line budget
  //! L-BFGS iterations at most. The suite caps iterations rather than time so that its results
  //! do not depend on the machine's speed (the time limit stays as a safety net).
  int trainMaxIterations = 200;
  double l2 = 0.1;                  //!< ridge penalty of the learner
  //! [m] > 0: before its demonstration is driven, the robot surveys the demonstration's area
  //! (its maps, demoMargin_m around the route) on a lawnmower of lanes this far apart, sensing
  //! as it goes, so the learner sees the area's features and not only the swath the camera saw
  //! along the demonstrated route (which tells where the demonstrator drove). 0: no survey.
  //! 8 m: the camera (15 m range, 83 degrees wide) labels every cell between two lanes. The
  //! paper suite surveys for covert only (docs/transfer.md says why).
  double surveyLaneSpacing_m = 0.0;
  int trainThreads = 2;
  //! How the experiments' robot runs its navigation stack (loadExperimentSetup): the tracker is
  //! the demonstrator's (sim/demonstrator.yaml drive.tracker); the map is recombined at most once
  //! a second; replans every 15 s besides those on path changes, at most one a second, stopping
  //! ARA* at epsilon 1.5 (the first plan of a run goes to the profile's 1.0); cells the camera
  //! never labelled cost the profile's unknown cost.
  navstack::NavigatorParams navigator;
};

//! The demonstrator parameters, profiles and defaults from a latnav source (or install) tree:
//! `root`/sim/demonstrator.yaml, `root`/profiles/baseline.yaml and ioc.yaml. Both profiles plan
//! to any goal heading (the trials give positions).
core::Expected<ExperimentSetup> loadExperimentSetup(const std::string& root);

//! A profile for the simulator's trials: loaded, then planning to any goal heading within 0.5 m
//! (the trials give positions), as loadExperimentSetup does for its two.
core::Expected<navstack::Profile> loadTrialProfile(const std::string& file);

//! A grid at `resolution_m` covering the box around the points grown by margin_m, clipped to the
//! world, its origin a multiple of the resolution.
core::GridGeometry areaAround(const sim::World& world, const std::vector<core::Point2>& points, double margin_m,
                              double resolution_m);

struct DemoRecord {
  std::string name;   //!< e.g. "T1-T2"
  core::Trajectory trajectory;
  std::vector<core::Pose2> plan;  //!< the demonstrator's own plan before driving
};

struct TrainedBehaviour {
  learn::Behaviour behaviour;
  //! With ExperimentSetup::latticeModel: the lattice learner's behaviour and training.
  std::optional<learn::Behaviour> lattice;
  std::optional<learn::TrainResult> latticeTraining;
  double latticeSeconds = 0.0;
  //! Per heading feature of the lattice model, summed over the demonstrations: the cell lengths
  //! their chains cross and those the trained model expects (learn::headingFeatureUse).
  std::vector<double> headingDemonstrated, headingExpected;
  std::vector<DemoRecord> demos;
  learn::TrainResult training;
  //! With the learned weights: the log-likelihood of the executed demonstrations (what was
  //! trained on) and of the demonstrator's own planned paths on the same maps, summed over the
  //! demonstrations that have a plan (NaN when none has or an evaluation failed). The planned paths
  //! are what the demonstrator meant to drive; a model that fits the execution noise rather than the
  //! preference gives them a much lower likelihood than the executions.
  double executedLogLikelihood = std::numeric_limits<double>::quiet_NaN();
  double plannedLogLikelihood = std::numeric_limits<double>::quiet_NaN();
  double seconds = 0.0;
  //! Feature maps of the first demonstration (for figures).
  std::shared_ptr<const perception::FeatureStack> firstDemoFeatures;
  perception::BinaryMaps firstDemoMaps;
};

//! Demonstrations between each pair of waypoints (from, to) and the recorded ones, each on its own sensed maps, then
//! MaxEnt training from weights uniform in [-5, 5] (seeded). Errors: no pairs, unknown waypoints,
//! a demonstration the learner rejects (named), training that fails outright.
//! `recorded`: demonstrations given as trajectories (a user's own, e.g. GPS logs converted to the
//! world's frame), named; the robot's sensors run along them as along the demonstrator's.
core::Expected<TrainedBehaviour> trainBehaviour(const sim::World& world, sim::DemoBehaviour behaviour,
                                                const perception::FeatureSet& featureSet,
                                                const std::vector<std::pair<std::string, std::string>>& pairs,
                                                const ExperimentSetup& setup, std::uint64_t seed,
                                                const std::vector<std::pair<std::string, core::Trajectory>>& recorded = {});

struct RunRecord {
  TrialStep step;
  std::string profile;             //!< "gt", or the name of the profile that planned the run
  int extra = -1;                  //!< Driver::Extra: the index into ExperimentSetup::extraProfiles
  core::Trajectory trajectory;     //!< executed (GT: the demonstrator's drive)
  std::vector<core::Pose2> plan;   //!< what was planned (dense poses)
  std::string status;              //!< planner / drive status in words
  bool ok = false;                 //!< planned and reached the goal
  double mhd_m = std::nan("");     //!< to the trial's ground truth (NaN for GT and failures)
  std::size_t zoneSamples = 0;     //!< executed samples inside a zone of danger
  std::size_t collisionSamples = 0;  //!< executed samples on a solid cell (the tracker clipped an obstacle)
  double planSeconds = 0.0;        //!< the first plan's planning time
  double cost = std::nan("");      //!< the first plan's cost under its planner's objective
  double length_m = std::nan("");  //!< executed length
  std::size_t replans = 0;         //!< replans while driving (map changes along the path, fixed rate)
};

struct SiteResult {
  std::string from, to;
  double distance_m = 0.0;  //!< straight-line distance between the waypoints
  std::vector<RunRecord> runs;
  core::GridGeometry geometry;
  //! The maps after the last run, and the learned cost on them (for figures).
  perception::BinaryMaps maps;
  core::Grid<float> iocCost;
  //! The learned cost per cell length, averaged over the observed, non-solid cells 0.5 to 2.5 m
  //! from a building (the camera's building map; without one, a solid cell) (near) and farther
  //! than 5.5 m from any (far): the learned contrast the covert demonstrator's 1 (within 2.5 m of
  //! a building) and 10 (beyond 5.5 m) are compared with. NaN when no cell is of the kind.
  double nearSolidCost = std::nan(""), farFromSolidCost = std::nan("");
  //! mean / median / best MHD over the trials, per planner (NaN when no run succeeded).
  struct Summary {
    double mean = std::nan(""), median = std::nan(""), best = std::nan("");
    int runs = 0, failures = 0;
    std::size_t zoneSamples = 0;
    int runsEnteringZones = 0;
    int runsColliding = 0;  //!< runs with a sample on a solid cell
  };
  Summary ioc, baseline;
  std::vector<std::string> extraNames;  //!< the extra profiles' names, in ExperimentSetup's order
  std::vector<Summary> extras;          //!< parallel to extraNames
};

//! Runs the trials at the site (from, to) with the learned behaviour. With setup.extraProfiles,
//! each trial's three runs (trialProtocol) are followed by one run per extra profile (Driver::Extra,
//! RunRecord::extra its index), in that trial's ground-truth direction; SiteResult::extras
//! summarises them. Errors: unknown waypoints, a ground-truth drive that fails (the world admits no
//! path: the site is unusable), an extra profile whose stack cannot be built (named).
core::Expected<SiteResult> runSite(const sim::World& world, const std::string& from, const std::string& to,
                                   sim::DemoBehaviour behaviour, const learn::Behaviour& learned,
                                   const ExperimentSetup& setup, int trials, std::uint64_t seed);

//! `latnav compare` in the simulator: any profiles (each with an ioc_reward layer gets `learned`
//! and the site's sensed feature maps) planned and executed between two points, scored like
//! runSite. Per trial (directions alternate, trial 1 from -> to): the ground truth (the
//! demonstrator's drive with `groundTruthBehaviour`, or `groundTruth` when given: then one trial
//! only, from -> to), sensed so the maps are populated, then each profile in order: planned on
//! the maps built so far, driven, scored by MHD to the trial's ground truth, sensed.
struct ProfileComparison {
  struct Run {
    int trial = 1;
    std::size_t profile = 0;  //!< index into the profiles given
    bool forward = true;
    lattice::PlannerStatus plannerStatus = lattice::PlannerStatus::InvalidInput;
    core::Trajectory trajectory;    //!< executed
    std::vector<core::Pose2> plan;  //!< dense poses
    std::string status;
    bool ok = false;                //!< planned and reached the goal
    double mhd_m = std::nan("");
    std::size_t zoneSamples = 0, collisionSamples = 0;
    double planSeconds = 0.0, length_m = 0.0;
    double cost = std::nan("");  //!< the plan's cost under its planner's objective (NaN without a plan)
    std::size_t replans = 0;
  };
  core::GridGeometry geometry;
  std::vector<core::Trajectory> groundTruths;  //!< one per trial
  std::vector<Run> runs;
  perception::BinaryMaps maps;  //!< after the last run
  core::Grid<float> rewardCost; //!< the learned cost per cell on those maps (empty when it cannot be built)
};

//! Errors: no profiles, trials < 1, a ground-truth drive that fails, sensing or stack errors.
core::Expected<ProfileComparison> compareProfiles(const sim::World& world, core::Point2 from, core::Point2 to,
                                                  const std::vector<navstack::Profile>& profiles,
                                                  const learn::Behaviour& learned, sim::DemoBehaviour groundTruthBehaviour,
                                                  const std::optional<core::Trajectory>& groundTruth,
                                                  const ExperimentSetup& setup, int trials, std::uint64_t seed);

}  // namespace latnav::experiments
