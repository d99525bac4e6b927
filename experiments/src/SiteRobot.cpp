#include "latnav/experiments/SiteRobot.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "latnav/learn/SiteFeatures.hpp"

namespace latnav::experiments {

namespace {
bool hasLayer(const navstack::Profile& p, const char* type) {
  return std::any_of(p.layers.begin(), p.layers.end(), [&](const auto& l) { return l.type == type; });
}
}  // namespace

perception::Intel zoneIntel(const std::vector<sim::ZoneOfDanger>& zones) {
  perception::Intel intel;
  intel.description = "zones of danger";
  for (std::size_t i = 0; i < zones.size(); ++i)
    intel.circles.push_back({zones[i].centre, zones[i].radius_m, "avoidance", "zone " + std::to_string(i + 1)});
  return intel;
}

core::Expected<SiteRobot> SiteRobot::create(const sim::World& world, const Options& options,
                                            const std::vector<navstack::Profile>& profiles,
                                            const learn::Behaviour* learned,
                                            const std::vector<std::shared_ptr<const learn::Behaviour>>& perProfile) {
  SiteRobot robot;
  robot.world_ = &world;
  robot.options_ = options;
  robot.rng_.seed(options.sensorSeed);
  auto sensors = sim::SensorStream::create(options.rig);
  if (!sensors) return sensors.error();
  robot.sensors_ = std::make_unique<sim::SensorStream>(std::move(*sensors));
  const auto shared = learned ? std::make_shared<const learn::Behaviour>(*learned) : nullptr;
  const perception::Intel intel = zoneIntel(options.zones);
  for (std::size_t k = 0; k < profiles.size(); ++k) {
    const auto& profile = profiles[k];
    const auto behaviour = k < perProfile.size() && perProfile[k] ? perProfile[k] : shared;
    navstack::StackOptions so;
    so.geometry = options.geometry;
    const bool reward = hasLayer(profile, "ioc_reward");
    if (reward) {
      if (!behaviour) return core::makeError(profile.file + ": profile '" + profile.name + "' needs learned weights");
      // The features start empty; the robot's sensors fill them.
      perception::BinaryMaps none;
      none.emplace("obstacle", core::Grid<std::uint8_t>(options.geometry, 0));
      auto empty = learn::siteFeaturesFromMaps(behaviour->featureSet, none, {.lethalMap = "", .missingMapsEmpty = true});
      if (!empty) return empty.error();
      so.behaviour = behaviour;
      so.features = empty->stack;
    }
    auto nav = navstack::Navigator::create(profile, so, options.navigator);
    if (!nav) return core::makeError(profile.name + ": " + nav.error().message);
    auto p = std::make_unique<navstack::Navigator>(std::move(*nav));
    if (reward) {
      auto proj = sim::groundProjectionFor(options.geometry, options.rig);
      if (!proj) return proj.error();
      if (auto s = p->enablePerception(std::move(*proj), behaviour->featureSet); !s)
        return core::makeError(profile.name + ": " + s.error().message);
      if (auto s = p->setIntel(intel); !s) return core::makeError(profile.name + ": " + s.error().message);
    }
    robot.navigators_.push_back(std::move(p));
    robot.takesScans_.push_back(hasLayer(profile, "log_odds"));
  }
  return robot;
}

const perception::LiveFeatures* SiteRobot::features() const {
  for (const auto& n : navigators_)
    if (n->features()) return n->features();
  return nullptr;
}

core::Status SiteRobot::sense(const core::Pose2& pose, double t) {
  // Only poses inside the area's grid feed the maps (the sensors see beyond it; beams are clipped).
  auto r = sensors_->sense(*world_, pose, t, rng_);
  if (!r) return core::makeError("sensors: " + r.error().message);
  for (std::size_t k = 0; k < navigators_.size(); ++k) {
    navstack::Navigator* nav = navigators_[k].get();
    if (r->scan && takesScans_[k])
      if (auto s = nav->addScan(*r->scan); !s) return s;
    if (r->keyframe && nav->features())
      if (auto s = nav->addLabelImage(r->keyframe->first, r->keyframe->second); !s) return s;
  }
  return core::Ok{};
}

core::Status SiteRobot::senseTrajectory(const core::Trajectory& trajectory) {
  if (trajectory.poses.empty()) return core::Ok{};
  const double first = trajectory.times.empty() ? 0.0 : trajectory.times.front();
  double last = clock_s_;
  for (std::size_t i = 0; i < trajectory.poses.size(); ++i) {
    const double t = i < trajectory.times.size() ? trajectory.times[i] - first : static_cast<double>(i);
    last = std::max(last, clock_s_ + t);  // a time that goes back is sensed at the latest time
    if (auto s = sense(trajectory.poses[i], last); !s) return core::makeError("pose " + std::to_string(i) + ": " + s.error().message);
  }
  clock_s_ = last + 1.0;
  return core::Ok{};
}

core::Expected<sim::DriveResult> SiteRobot::driveAlong(const std::vector<core::Pose2>& path, const sim::DriveParams& params,
                                                  std::uint64_t seed, Sensing sensing) {
  const double t0 = clock_s_;
  sim::DriveObserver observer;
  if (sensing == Sensing::All) observer = [&](const core::Pose2& pose, double t) { return sense(pose, t0 + t); };
  auto d = sim::drive(*world_, path, params, seed, observer);
  if (!d) return core::makeError("driveAlong: " + d.error().message);
  if (sensing == Sensing::All) clock_s_ = t0 + d->duration_s + 1.0;
  return d;
}

core::Expected<SiteRobot::Run> SiteRobot::navigate(std::size_t k, const core::Pose2& start, const core::Pose2& goal,
                                                   const sim::DriveParams& params, std::uint64_t seed, Sensing sensing) {
  if (k >= navigators_.size())
    return core::makeError("navigate: no profile " + std::to_string(k) + " (the robot has " +
                           std::to_string(navigators_.size()) + ")");
  navstack::Navigator& nav = *navigators_[k];
  Run run;
  const auto t0 = std::chrono::steady_clock::now();
  const navstack::NavStatus st = nav.setGoal(start, goal);
  run.planSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  run.plannerStatus = nav.lastResult().status;
  run.status = lattice::toString(nav.lastResult().status) + std::string(": ") + nav.lastResult().message;
  if (!nav.hasPath()) {
    (void)st;
    return run;
  }
  run.plan = nav.path();
  run.cost = nav.plan().cost;
  const std::size_t replansBefore = nav.replanCount();
  const double clock0 = clock_s_;
  sim::DriveObserver observer;
  if (sensing == Sensing::All) observer = [&](const core::Pose2& pose, double t) { return sense(pose, clock0 + t); };
  auto d = sim::driveClosedLoop(*world_, start, {goal.x, goal.y}, params, seed,
                           [&](const core::Pose2& p, double speed, double, double dt) {
                             const auto c = nav.tick(p, speed, dt);
                             return sim::DriveCommand{c.v_mps, c.omega_radps, c.done,
                                                 c.status == navstack::NavStatus::GoalReached};
                           },
                           observer);
  if (!d) return d.error();
  nav.cancel();
  // A drive that senses nothing leaves the sensors' clock alone (their schedule stays the same).
  if (sensing == Sensing::All) clock_s_ = clock0 + d->duration_s + 1.0;
  run.replans = nav.replanCount() - replansBefore;
  run.status += "; drive: " + d->status + " (" + std::to_string(run.replans) + " replans)";
  run.drive = std::move(*d);
  return run;
}

}  // namespace latnav::experiments
