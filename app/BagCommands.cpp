// latnav demos extract (odometry of a ROS 1 bag cut into demonstration CSVs by a joystick trigger
// or a time window), latnav bag scans (laser scans with interpolated poses into latnav's scan
// CSV, which `map build --scans` reads) and latnav bag topics.
#include "BagCommands.hpp"

#include "CliSupport.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <charconv>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "latnav/core/AtomicFile.hpp"
#include "latnav/core/Trajectory.hpp"
#include "latnav/core/Version.hpp"
#ifdef LATNAV_WITH_ROSBAG
#include "latnav/io/RosBag.hpp"
#endif

namespace latnav::app {

using json = nlohmann::json;

struct BagCommands {
  CLI::App* demos = nullptr;
  CLI::App* demosExtract = nullptr;
  CLI::App* bag = nullptr;
  CLI::App* bagScans = nullptr;
  CLI::App* bagTopics = nullptr;
  std::string bagPath, odomTopic = "/odom", triggerTopic, triggerButtons, out, prefix = "demo";
  std::optional<double> from, to;
  std::size_t minPoses = 2;
  std::string scanTopic = "/scan", sensorOffset = "0,0,0", gpsOrigin;
};

std::shared_ptr<BagCommands> addBagCommands(CLI::App& app) {
  auto c = std::make_shared<BagCommands>();
  c->demos = app.add_subcommand("demos", "demonstrations from recorded drives");
  c->demos->require_subcommand(1);
  auto* e = c->demosExtract = c->demos->add_subcommand(
      "extract", "cut a ROS 1 bag's odometry into demonstration CSVs (t,x,y,theta), one per recorded segment");
  e->add_option("--bag", c->bagPath, "ROS 1 bag (.bag); ROS 2 bags are not read")->required();
  e->add_option("--topic", c->odomTopic,
                "nav_msgs/Odometry or sensor_msgs/NavSatFix topic (GPS: UTM metres from --gps-origin, heading from "
                "the direction of travel)")
      ->capture_default_str();
  e->add_option("--gps-origin", c->gpsOrigin, "NavSatFix: lat,lon [deg] of the frame's origin (default: the first fix)");
  e->add_option("--trigger-topic", c->triggerTopic,
                "sensor_msgs/Joy topic: a demonstration is recorded while the trigger buttons are held");
  e->add_option("--trigger-buttons", c->triggerButtons,
                "Joy button indices that must all be held, e.g. 4,5 (default: any button)");
  e->add_option("--from", c->from, "[s after the bag's first message] start of the window");
  e->add_option("--to", c->to, "[s after the bag's first message] end of the window");
  e->add_option("--min-poses", c->minPoses, "segments with fewer odometry poses are dropped")->check(app::kWholeNumber)->capture_default_str();
  e->add_option("--prefix", c->prefix, "file names: PREFIX_000.csv, ...")->capture_default_str();
  e->add_option("--out", c->out, "folder to write the demonstrations into (created)")->required();

  c->bag = app.add_subcommand("bag", "ROS 1 bags");
  c->bag->require_subcommand(1);
  auto* s = c->bagScans = c->bag->add_subcommand(
      "scans", "sensor_msgs/LaserScan messages with poses interpolated from odometry, as a latnav scan CSV "
               "(input of map build --scans)");
  s->add_option("--bag", c->bagPath, "ROS 1 bag (.bag)")->required();
  s->add_option("--scan-topic", c->scanTopic, "sensor_msgs/LaserScan topic")->capture_default_str();
  s->add_option("--odom-topic", c->odomTopic, "nav_msgs/Odometry topic")->capture_default_str();
  s->add_option("--sensor-offset", c->sensorOffset, "laser pose in the robot frame: x,y,theta [m, m, rad]")
      ->capture_default_str();
  s->add_option("--out", c->out, "scan CSV to write")->required();
  auto* t = c->bagTopics = c->bag->add_subcommand("topics", "list a bag's topics, types and message counts");
  t->add_option("--bag", c->bagPath, "ROS 1 bag (.bag)")->required();
  return c;
}

#ifdef LATNAV_WITH_ROSBAG
namespace {

std::string formatNumber(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

//! The CSV core::readTrajectoryCsv reads: t,x,y,theta, every number exact.
std::string trajectoryCsv(const core::Trajectory& t) {
  std::string s = "t,x,y,theta\n";
  for (std::size_t i = 0; i < t.poses.size(); ++i)
    s += formatNumber(t.times[i]) + "," + formatNumber(t.poses[i].x) + "," + formatNumber(t.poses[i].y) + "," +
         formatNumber(t.poses[i].theta) + "\n";
  return s;
}

int runDemosExtract(const BagCommands& c, bool jsonOut) {
  io::DemoExtractOptions o;
  o.odomTopic = c.odomTopic;
  if (!c.gpsOrigin.empty()) {
    auto origin = core::parseLatLon(c.gpsOrigin, "--gps-origin");
    if (!origin) return fail(origin.error().message);
    o.gps.origin = core::GpsOptions::Origin::LatLon;
    o.gps.originLatLon = *origin;
  }
  o.triggerTopic = c.triggerTopic;
  o.from_s = c.from;
  o.to_s = c.to;
  o.minPoses = c.minPoses;
  if (!c.triggerButtons.empty()) {
    if (c.triggerTopic.empty()) return fail("--trigger-buttons needs --trigger-topic");
    const auto buttons = numberList(c.triggerButtons);
    if (!buttons) return fail("--trigger-buttons: expected button indices such as 4,5, got '" + c.triggerButtons + "'");
    for (const double b : *buttons) {
      if (b < 0 || b != static_cast<double>(static_cast<int>(b)))
        return fail("--trigger-buttons: expected non-negative integers, got '" + c.triggerButtons + "'");
      o.triggerButtons.push_back(static_cast<int>(b));
    }
  }
  auto demos = io::extractBagDemonstrations(c.bagPath, o);
  if (!demos) return fail(demos.error().message);
  if (demos->segments.empty())
    return fail("bag '" + c.bagPath + "': no demonstration" +
                (c.triggerTopic.empty() ? std::string(" in the time window")
                                        : " (the trigger on '" + c.triggerTopic + "' was never held during odometry)") +
                (demos->dropped ? " (" + std::to_string(demos->dropped) + " segments too short)" : ""));
  std::error_code ec;
  std::filesystem::create_directories(c.out, ec);
  if (ec) return fail("--out '" + c.out + "': cannot create the folder: " + ec.message());
  json files = json::array();
  for (std::size_t i = 0; i < demos->segments.size(); ++i) {
    const io::BagSegment& s = demos->segments[i];
    char name[32];
    std::snprintf(name, sizeof name, "_%03zu.csv", i);
    const std::string path = (std::filesystem::path(c.out) / (c.prefix + name)).string();
    if (auto w = core::writeFileAtomic(path, trajectoryCsv(s.trajectory)); !w) return fail(w.error().message);
    files.push_back({{"file", path}, {"start_s", s.start_s}, {"end_s", s.end_s},
                     {"start_in_bag_s", s.start_s - demos->bagStart_s}, {"poses", s.trajectory.poses.size()}});
    if (!jsonOut)
      std::cout << path << ": " << s.trajectory.poses.size() << " poses, " << formatNumber(s.start_s - demos->bagStart_s)
                << " s to " << formatNumber(s.end_s - demos->bagStart_s) << " s after the bag's start\n";
  }
  if (jsonOut) {
    printJson(json{{"bag", c.bagPath}, {"demonstrations", files},
                      {"dropped", demos->dropped}});
  } else if (demos->dropped > 0) {
    std::cout << demos->dropped << " segments with fewer than " << c.minPoses << " poses dropped\n";
  }
  return kExitOk;
}

int runBagScans(const BagCommands& c, bool jsonOut) {
  io::BagScanOptions o;
  o.scanTopic = c.scanTopic;
  o.odomTopic = c.odomTopic;
  const auto offset = numberList(c.sensorOffset);
  if (!offset || offset->size() != 3 ||
      !std::all_of(offset->begin(), offset->end(), [](double v) { return std::isfinite(v) && std::abs(v) <= 1000.0; }))
    return fail("--sensor-offset: expected x,y,theta (three finite numbers, within 1000), got '" + c.sensorOffset + "'");
  o.sensorOffset = {(*offset)[0], (*offset)[1], (*offset)[2]};
  auto log = io::readBagScans(c.bagPath, o);
  if (!log) return fail(log.error().message);
  if (log->scans.empty())
    return fail("bag '" + c.bagPath + "': topic '" + c.scanTopic + "': no scan lies within the odometry's time span (" +
                std::to_string(log->skippedLines) + " outside)");
  if (auto w = io::writeScanCsv(*log, c.out); !w) return fail(w.error().message);
  if (jsonOut)
    printJson(json{{"bag", c.bagPath}, {"out", c.out}, {"scans", log->scans.size()},
                      {"skipped", log->skippedLines}});
  else
    std::cout << c.out << ": " << log->scans.size() << " scans (" << log->skippedLines
              << " outside the odometry's time span skipped)\n";
  return kExitOk;
}

int runBagTopics(const BagCommands& c, bool jsonOut) {
  auto topics = io::listBagTopics(c.bagPath);
  if (!topics) return fail(topics.error().message);
  json j = json::array();
  for (const io::BagTopic& t : *topics) {
    if (jsonOut)
      j.push_back({{"topic", t.topic}, {"type", t.type}, {"messages", t.messageCount}});
    else
      std::cout << t.topic << "  " << t.type << "  " << t.messageCount << " messages\n";
  }
  if (jsonOut) printJson(json{{"bag", c.bagPath}, {"topics", j}});
  return kExitOk;
}

}  // namespace

int runBagCommands(const BagCommands& c, bool jsonOut) {
  if (*c.demosExtract) return runDemosExtract(c, jsonOut);
  if (*c.bagScans) return runBagScans(c, jsonOut);
  if (*c.bagTopics) return runBagTopics(c, jsonOut);
  return -1;
}

#else

int runBagCommands(const BagCommands& c, bool) {
  if (*c.demosExtract || *c.bagScans || *c.bagTopics)
    return fail("this latnav was built without ROS bag support (LATNAV_WITH_ROSBAG off: apt-get install "
                "librosbag-storage-dev libnav-msgs-dev libsensor-msgs-dev libgeometry-msgs-dev, then reconfigure)");
  return -1;
}

#endif

}  // namespace latnav::app
