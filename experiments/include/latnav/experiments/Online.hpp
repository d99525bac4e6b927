#pragma once
//! Online: the paper's §6 on-line human-in-the-loop scenario in the simulator (issue 9).
//!
//! Operator input is an event stream, one JSON object per line (format latnav_events, version 1):
//!
//!   {"format": "latnav_events", "format_version": 1, "start": [x, y, theta]}   first line
//!   {"t": 12.3, "left": 1, "right": 0, "v": 0.8, "w": -0.2}   operator sample
//!   {"t": 40.0, "test": {"from": "T3", "to": "T5"}}          scenario: a test goal for autonomy
//!   {"t": 55.0, "intel": "zones"}                              scenario: the zones of danger appear
//!
//! t: seconds, non-decreasing; left / right: trigger states (0 or 1, or true / false); v, w: the
//! teleop command [m/s, rad/s], held until the next event (zero-order hold). With the left trigger
//! held the command drives the robot (teleoperation overrides autonomy), integrated as a unicycle
//! (integrateUnicycle); without it the robot stands. Left alone: nothing is recorded. Both held:
//! a demonstration is recorded, the robot's poses at every event from the press to the release
//! (the first event without both), and on release it is stored (DemonstrationStore) with the
//! feature maps the robot has sensed around it, and handed to the OnlineTrainer. Right alone: no
//! effect. Unknown keys, bad JSON, a missing or non-finite field and time going backwards are
//! errors naming the line.
//!
//! A test step plans from the test's first waypoint to its second with the IOC stack and the
//! weights deployed at that moment, drives the plan (drive) and scores the executed
//! trajectory by its MHD to the demonstrator's drive between the same waypoints (edge of road;
//! zone avoidance once the zones have appeared). The robot then stands at the test's goal. Before
//! the "intel" event the zones are unknown: the avoidance map is empty, and the demonstrator
//! ignores them.
//!
//!   auto world = readWorld("worlds/b").value();
//!   auto setup = loadExperimentSetup(root).value();
//!   auto events = scriptScenario(world, setup, {}).value();          // the scripted operator
//!   (void)writeEventStream(events, "scenario.jsonl");
//!   OnlineConfig config{.featureSet = set, .profile = setup.ioc, .store = "out/demos"};
//!   auto result = runOnlineSession(world, readEventStream("scenario.jsonl").value(), setup, config).value();
//!   (void)writeOnlineReport(world, result, "out/online");          // figures, online.md, online.json
#include <cstdint>
#include <string>
#include <vector>

#include "latnav/core/Expected.hpp"
#include "latnav/core/Pose2.hpp"
#include "latnav/core/Trajectory.hpp"
#include "latnav/experiments/Experiment.hpp"
#include "latnav/learn/MaxEntIoc.hpp"
#include "latnav/navstack/Profile.hpp"
#include "latnav/perception/FeatureStack.hpp"
#include "latnav/sim/World.hpp"

namespace latnav::experiments {

inline constexpr int kEventFormatVersion = 1;

struct OperatorEvent {
  enum class Kind { Sample, Test, Intel };
  Kind kind = Kind::Sample;
  double t = 0.0;
  bool left = false, right = false;
  double v = 0.0, w = 0.0;      //!< [m/s], [rad/s]
  std::string from, to;         //!< Test: waypoint names
  std::string intel;            //!< Intel: what appears ("zones")
};

struct EventStream {
  int formatVersion = kEventFormatVersion;
  core::Pose2 start;  //!< the robot's pose at the first event
  std::vector<OperatorEvent> events;
};

//! Parses the text of a stream; `source` names it in errors ("E.jsonl:3: ..."). Empty lines are
//! skipped.
core::Expected<EventStream> parseEventStream(const std::string& text, const std::string& source);
//! "-" reads standard input.
core::Expected<EventStream> readEventStream(const std::string& path);
//! One line per event, doubles with round-trip precision (parse(format(s)) == s).
std::string formatEventStream(const EventStream& stream);
core::Status writeEventStream(const EventStream& stream, const std::string& path);

//! The robot's pose after driving (v, w) for dt from `pose` (midpoint heading, as drive).
core::Pose2 integrateUnicycle(const core::Pose2& pose, double v, double w, double dt);

//! The operator side of a session without the world: applies events to the pose and the trigger
//! states and cuts demonstrations (see the file comment).
class OperatorState {
 public:
  enum class Change { None, DemoStarted, DemoEnded };
  explicit OperatorState(core::Pose2 start) : pose_(start) {}
  //! Integrates the held command up to e.t (when the left trigger is held), then takes e's
  //! triggers and command (samples only).
  Change apply(const OperatorEvent& e);
  const core::Pose2& pose() const { return pose_; }
  void setPose(const core::Pose2& p) { pose_ = p; }
  bool recording() const { return recording_; }
  double time() const { return t_; }
  //! The demonstration being recorded, or the last one ended.
  const core::Trajectory& demo() const { return demo_; }
  //! Every pose the robot passed through (at event times) since the last takeDriven().
  core::Trajectory takeDriven();
  int demosEnded() const { return ended_; }

 private:
  core::Pose2 pose_;
  double t_ = 0.0;
  bool started_ = false, recording_ = false, left_ = false;
  double v_ = 0.0, w_ = 0.0;
  core::Trajectory demo_, driven_;
  int ended_ = 0;
};

//! The scenario: demonstration pairs and test sites (waypoint names) in the world's training area.
struct Scenario {
  std::vector<std::pair<std::string, std::string>> edgeDemos;  //!< 3: before the first test
  std::pair<std::string, std::string> test;                    //!< tested after 3 and after 4 demonstrations
  std::pair<std::string, std::string> fourthDemo;
  std::vector<std::pair<std::string, std::string>> zoneDemos;  //!< 2: around the zones, after the intel
  std::vector<std::pair<std::string, std::string>> zoneTests;  //!< 2
};

struct ScenarioOptions {
  std::uint64_t seed = 1;
  double rate_hz = 10.0;  //!< operator samples per second
  double minDistance_m = 15.0, maxDistance_m = 80.0;
};

//! Picks the scenario from the training area's waypoints: demonstrations and tests whose
//! edge-of-road routes exist; zone demonstrations and tests whose edge-of-road routes meet a zone.
//! Errors: no training area, too few waypoints, no route meeting a zone.
core::Expected<Scenario> chooseScenario(const sim::World& world, const ExperimentSetup& setup, const ScenarioOptions& options);

//! The scripted operator: drives to each demonstration's start with the left trigger (the
//! demonstrator's edge-of-road route), demonstrates it with both triggers (the demonstrator's plan
//! tracked by the PathTracker; its (v, w) commands at rate_hz), releases, and puts the test and
//! intel events in the scenario's order: 3 demonstrations, test, 4th demonstration, test, intel,
//! 2 zone demonstrations, 2 zone tests.
core::Expected<EventStream> scriptEvents(const sim::World& world, const ExperimentSetup& setup, const Scenario& scenario,
                                         const ScenarioOptions& options);
core::Expected<EventStream> scriptScenario(const sim::World& world, const ExperimentSetup& setup,
                                           const ScenarioOptions& options);

struct OnlineConfig {
  perception::FeatureSet featureSet;  //!< the behaviour's features (features/standard.yaml)
  navstack::Profile profile;          //!< the IOC profile tests plan with
  //! DemonstrationStore folder. An existing store is resumed: its demonstrations are sensed
  //! again along their trajectories (the robot's maps) and trained on before the first event.
  std::string store;
  //! Wait for retraining to finish after each demonstration (so before every test): the
  //! deterministic mode (the paper's robot had its budget in between). Otherwise tests use
  //! whatever weights are deployed when they come.
  bool waitForTraining = true;
  int maxIterations = 30;        //!< per training run
  double budgetSeconds = 30.0;   //!< per training run
  std::uint64_t seed = 1;        //!< initial weights, drive noise, sensor noise
};

struct OnlineStep {
  int index = 0;                  //!< 1-based
  std::string kind;               //!< "demo", "test", "intel"
  std::string label;              //!< "T1-T4", "zones"
  double t = 0.0;                 //!< the operator's clock at the step
  int demonstrations = 0;         //!< so far (stored)
  std::vector<double> weights;    //!< deployed after the step (tests: the weights planned with)
  // Training (the last completed run when the step ended).
  int trainingRuns = 0, trainingCancelled = 0;
  int iterations = 0;
  double trainSeconds = 0.0;
  std::string trainStatus;
  // Tests.
  bool ok = false;
  double mhd_m = std::nan("");
  std::size_t zoneSamples = 0;
  std::string status;
  std::vector<core::Pose2> plan;
  core::Trajectory trajectory, demonstrator;
};

struct OnlineResult {
  std::vector<OnlineStep> steps;
  std::vector<std::pair<std::string, core::Trajectory>> demos;  //!< recorded, in order
  std::vector<std::size_t> demoStep;  //!< per demo: index into steps
  std::vector<learn::TrainResult> runs;
  std::string store;
  //! Demonstrations found in the store when the session opened it (after a crash, or a session
  //! run before): sensed again along their trajectories and trained on before the first event.
  int resumed = 0;
  bool waitedForTraining = true;
  int maxIterations = 0;
  double budgetSeconds = 0.0;
};

//! Runs the stream in the world. Errors name the event's index and what failed (a demonstration
//! the learner rejects, an unknown waypoint, a drive off the map).
core::Expected<OnlineResult> runOnlineSession(const sim::World& world, const EventStream& events,
                                              const ExperimentSetup& setup, const OnlineConfig& config);

//! step_NN_<kind>.png per step (aerial picture: demonstrations so far yellow, the test's
//! demonstrator drive white, its plan cyan, its executed trajectory blue; zones only once they
//! appeared), online.md (the MHD table) and online.json.
core::Status writeOnlineReport(const sim::World& world, const OnlineResult& result, const std::string& folder);
std::string onlineMarkdown(const OnlineResult& result);

}  // namespace latnav::experiments
