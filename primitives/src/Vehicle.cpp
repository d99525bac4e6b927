// Vehicle model: limits YAML, the URDF's geometry, and primitive generation for a vehicle.
#include "latnav/primitives/Vehicle.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <Eigen/Geometry>

#include "latnav/core/YamlParams.hpp"
#include "latnav/primitives/UrdfModel.hpp"
#include "Pose3Eigen.hpp"
#include "latnav/core/Format.hpp"

namespace latnav::primitives {

namespace {

namespace fs = std::filesystem;
using detail::toIsometry;
using detail::toPose3;



const char* kDriveExpected = "one of differential, skid_steer, ackermann";

bool withinExtent(double v) { return std::isfinite(v) && std::fabs(v) <= kMaxVehicleExtent_m; }

core::Status readPose(const YAML::Node& n, const std::string& file, const std::string& path, Pose3& out) {
  core::ParamReader r(n, file, path);
  const char* m = "a number in metres in [-1000, 1000]";
  const char* a = "a finite angle in radians";
  r.get("x", out.x, m, withinExtent).get("y", out.y, m, withinExtent).get("z", out.z, m, withinExtent);
  auto finite = [](double v) { return std::isfinite(v); };
  r.get("roll", out.roll, a, finite).get("pitch", out.pitch, a, finite).get("yaw", out.yaw, a, finite);
  return r.finish();
}

// A mount (sensor, wheel) in the base frame: finite, and within kMaxVehicleExtent_m on each axis.
bool withinBounds(const Pose3& p) {
  return withinExtent(p.x) && withinExtent(p.y) && withinExtent(p.z) && std::isfinite(p.roll) && std::isfinite(p.pitch) &&
         std::isfinite(p.yaw);
}

std::string positionText(const Pose3& p) {
  std::ostringstream s;
  s << "x " << p.x << " y " << p.y << " z " << p.z << " m";
  if (!std::isfinite(p.roll) || !std::isfinite(p.pitch) || !std::isfinite(p.yaw))
    s << ", roll " << p.roll << " pitch " << p.pitch << " yaw " << p.yaw;
  return s.str();
}

// `link` (a sensor's or a wheel's, `what` says which) out of bounds in the base frame: an error
// naming the joint that takes the chain out of bounds (its child is out, its parent link in).
core::Status checkMountLink(const UrdfModel& m, const std::string& urdfPath, const std::string& link, const std::string& what) {
  const Pose3* p = m.linkPose(link);
  if (!p || withinBounds(*p)) return core::Ok{};
  const UrdfJoint* j = m.parentJoint(link);
  while (j) {
    const Pose3* up = m.linkPose(j->parentLink);
    const UrdfJoint* next = m.parentJoint(j->parentLink);
    if (!up || withinBounds(*up) || !next) break;
    j = next;
  }
  std::ostringstream s;
  const std::string expected = what + " (link '" + link + "') within " + core::formatG(kMaxVehicleExtent_m) +
                               " m of the base frame '" + m.baseFrame + "' on each axis (URDF lengths are in metres)";
  if (j) {
    s << urdfPath << (j->line > 0 ? ":" + std::to_string(j->line) : "") << ": joint '" << j->name << "' origin: expected "
      << expected << ", got ";
    if (!j->xyz.empty()) s << "xyz '" << j->xyz << "'" << (j->rpy.empty() ? "" : " ");
    if (!j->rpy.empty()) s << "rpy '" << j->rpy << "'";
    if (j->xyz.empty() && j->rpy.empty()) s << "no origin";
    s << ", which puts it at " << positionText(*p);
  } else {
    s << urdfPath << ": link '" << link << "': expected " << expected << ", got " << positionText(*p);
  }
  return core::makeError(s.str());
}

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

//! The vehicle of the URDF with these limits (none: inferred from the wheels); `usedLimits`
//! names where the limits came from.
core::Expected<Vehicle> buildVehicle(const std::string& urdfPath, const std::optional<VehicleConfig>& config,
                                     const std::string& usedLimits);

}  // namespace

const char* toString(DriveType drive) {
  switch (drive) {
    case DriveType::Differential: return "differential";
    case DriveType::SkidSteer: return "skid_steer";
    case DriveType::Ackermann: return "ackermann";
  }
  return "?";
}

core::Expected<DriveType> parseDriveType(std::string_view name) {
  for (DriveType d : {DriveType::Differential, DriveType::SkidSteer, DriveType::Ackermann})
    if (name == toString(d)) return d;
  return core::makeError("expected " + std::string(kDriveExpected) + ", got '" + std::string(name) + "'");
}

const char* toString(SensorType type) { return type == SensorType::Lidar ? "lidar" : "camera"; }

core::Expected<VehicleConfig> parseVehicleConfig(const std::string& text, const std::string& source) {
  auto root = core::parseYaml(text, source);
  if (!root) return root.error();
  if (!root->IsMap())
    return core::makeError(source + ": expected a mapping with at least 'drive', got '" + core::ParamReader::text(*root) + "'");
  VehicleConfig c;
  c.source = source;
  core::ParamReader r(*root, source, "");
  std::string drive;
  r.require("drive", drive, kDriveExpected, [](const std::string& s) { return bool(parseDriveType(s)); });
  if (r.ok()) c.drive = *parseDriveType(drive);
  r.get("base_frame", c.baseFrame, "a URDF link name", [](const std::string& s) { return !s.empty(); });
  double v = 0;
  bool b = false;
  auto positive = [](double x) { return x > 0 && std::isfinite(x); };
  auto length = [](double x) { return x > 0 && x <= kMaxVehicleExtent_m; };
  if (r.child("min_turning_radius_m")) {
    r.get("min_turning_radius_m", v, "a radius in metres in [0, 1000]",
          [](double x) { return x >= 0 && x <= kMaxVehicleExtent_m; });
    c.minTurningRadius_m = v;
  } else {
    r.allow("min_turning_radius_m");
  }
  if (r.child("max_steering_angle_rad")) {
    r.get("max_steering_angle_rad", v, "an angle in radians in (0, pi/2)",
          [](double x) { return x > 0 && x < core::kPi / 2; });
    c.maxSteeringAngle_rad = v;
  } else {
    r.allow("max_steering_angle_rad");
  }
  r.get("max_speed_mps", c.maxSpeed_mps, "a speed in m/s > 0", positive);
  r.get("reverse_allowed", c.reverseAllowed, "true or false");
  if (r.child("turn_in_place_allowed")) {
    r.get("turn_in_place_allowed", b, "true or false");
    c.turnInPlaceAllowed = b;
  } else {
    r.allow("turn_in_place_allowed");
  }
  if (r.child("wheelbase_m")) {
    r.get("wheelbase_m", v, "a length in metres in (0, 1000]", length);
    c.wheelbase_m = v;
  } else {
    r.allow("wheelbase_m");
  }
  if (r.child("track_m")) {
    r.get("track_m", v, "a length in metres in (0, 1000]", length);
    c.track_m = v;
  } else {
    r.allow("track_m");
  }
  r.allow("sensors");
  if (auto s = r.finish(); !s) return s.error();
  if (c.drive == DriveType::Ackermann && c.turnInPlaceAllowed.value_or(false)) {
    const YAML::Node n = (*root)["turn_in_place_allowed"];
    return core::makeError(source + ":" + std::to_string(n.Mark().line + 1) +
                           ": turn_in_place_allowed: expected false for drive ackermann (a car cannot turn in place), got 'true'");
  }
  if (const YAML::Node sensors = (*root)["sensors"]) {
    const std::string where = source + ":" + std::to_string(sensors.Mark().line + 1) + ": sensors";
    if (!sensors.IsSequence() && !sensors.IsNull())
      return core::makeError(where + ": expected a list of {name, type, frame, pose}, got '" + core::ParamReader::text(sensors) + "'");
    std::vector<SensorSpec> specs;
    for (std::size_t i = 0; sensors.IsSequence() && i < sensors.size(); ++i) {
      const YAML::Node n = sensors[i];
      const std::string path = "sensors[" + std::to_string(i) + "]";
      SensorSpec s;
      s.line = n.Mark().line + 1;
      if (!n.IsMap())
        return core::makeError(source + ":" + std::to_string(s.line) + ": " + path +
                               ": expected {name, type, frame, pose}, got '" + core::ParamReader::text(n) + "'");
      core::ParamReader sr(n, source, path);
      std::string type;
      sr.require("name", s.name, "a sensor name", [](const std::string& x) { return !x.empty(); });
      sr.require("type", type, "lidar or camera", [](const std::string& x) { return x == "lidar" || x == "camera"; });
      sr.get("frame", s.frame, "a URDF link name", [](const std::string& x) { return !x.empty(); });
      sr.allow("pose");
      if (auto st = sr.finish(); !st) return st.error();
      s.type = type == "lidar" ? SensorType::Lidar : SensorType::Camera;
      if (const YAML::Node p = n["pose"])
        if (auto st = readPose(p, source, path + ".pose", s.offset); !st) return st.error();
      for (const auto& other : specs)
        if (other.name == s.name)
          return core::makeError(source + ":" + std::to_string(s.line) + ": " + path + ".name: sensor '" + s.name +
                                 "' is declared twice (first on line " + std::to_string(other.line) + ")");
      specs.push_back(s);
    }
    c.sensors = std::move(specs);
  }
  return c;
}

core::Expected<VehicleConfig> readVehicleConfig(const std::string& path) {
  std::ifstream f(path);
  if (!f) return core::makeError(path + ": cannot open");
  std::stringstream ss;
  ss << f.rdbuf();
  return parseVehicleConfig(ss.str(), path);
}

std::string defaultLimitsPath(const std::string& urdfPath) {
  fs::path p(urdfPath);
  if (lower(p.extension().string()) == ".urdf") p.replace_extension();
  return p.string() + ".limits.yaml";
}

double Vehicle::length_m() const {
  if (footprint.empty()) return 0.0;
  double x0, x1, y0, y1;
  footprint.bounds(x0, x1, y0, y1);
  return x1 - x0;
}

double Vehicle::width_m() const {
  if (footprint.empty()) return 0.0;
  double x0, x1, y0, y1;
  footprint.bounds(x0, x1, y0, y1);
  return y1 - y0;
}

VehicleLimits Vehicle::feasibilityLimits() const {
  VehicleLimits l;
  l.minTurningRadius_m = limits.minTurningRadius_m;
  l.reverseAllowed = limits.reverseAllowed;
  l.turnInPlaceAllowed = limits.turnInPlaceAllowed;
  l.sidewaysAllowed = false;
  return l;
}

GeneratorParams generatorParamsFor(const Vehicle& vehicle, const GeneratorParams& base) {
  GeneratorParams p = base;
  if (vehicle.drive == DriveType::Ackermann)
    p.model = vehicle.limits.reverseAllowed ? DriveModel::ReedsShepp : DriveModel::CarForward;
  else
    p.model = vehicle.limits.turnInPlaceAllowed ? DriveModel::Differential : DriveModel::DifferentialNoTurnInPlace;
  if (vehicle.limits.minTurningRadius_m > 0) p.turningRadius_m = vehicle.limits.minTurningRadius_m;
  return p;
}

core::Expected<MotionPrimitiveSet> generateVehiclePrimitives(const Vehicle& vehicle, const GeneratorParams& base) {
  const GeneratorParams p = generatorParamsFor(vehicle, base);
  auto set = generatePrimitives(p);
  if (!set) return set.error();
  const bool dropReverse = vehicle.drive != DriveType::Ackermann && !vehicle.limits.reverseAllowed;
  std::vector<MotionPrimitive> kept;
  for (const auto& prim : set->all())
    if (!(dropReverse && prim.kind == PrimitiveKind::Reverse)) kept.push_back(prim);
  MotionPrimitiveSet out(set->resolution(), set->headings(), std::move(kept));
  out.minTurningRadius_m = set->minTurningRadius_m;
  out.motionModel = set->motionModel;
  out.source = "generated " + std::string(toString(p.model)) + " for vehicle '" + vehicle.name + "'";
  return out;
}

core::Expected<Vehicle> loadVehicle(const std::string& urdfPath, const std::string& limitsPath) {
  std::optional<VehicleConfig> config;
  std::string usedLimits = limitsPath;
  if (usedLimits.empty()) {
    const std::string def = defaultLimitsPath(urdfPath);
    if (fs::exists(def)) usedLimits = def;
  }
  if (!usedLimits.empty()) {
    auto c = readVehicleConfig(usedLimits);
    if (!c) return c.error();
    config = std::move(*c);
  }
  return buildVehicle(urdfPath, config, usedLimits);
}

core::Expected<Vehicle> loadVehicle(const std::string& urdfPath, const VehicleConfig& limits) {
  return buildVehicle(urdfPath, limits, limits.source);
}

namespace {

core::Expected<Vehicle> buildVehicle(const std::string& urdfPath, const std::optional<VehicleConfig>& config,
                                     const std::string& usedLimits) {
  auto model = readUrdfFile(urdfPath, config ? config->baseFrame : "");
  if (!model) return model.error();
  if (model->footprint.empty())
    return core::makeError(urdfPath + ": no collision geometry (box, cylinder, sphere or a readable STL mesh) in any link: "
                           "the footprint would be empty");

  {
    // A ground vehicle's footprint spans metres, not kilometres: a dimension of 1e9 (millimetres
    // taken for metres, or a corrupted file) is refused rather than drawn or planned with.
    double x0 = 0, x1 = 0, y0 = 0, y1 = 0;
    model->footprint.bounds(x0, x1, y0, y1);
    for (const double c : {x0, x1, y0, y1})
      if (!withinExtent(c)) {
        std::ostringstream s;
        s << urdfPath << ": the collision geometry spans x " << x0 << " .. " << x1 << ", y " << y0 << " .. " << y1
          << " m; expected a footprint within " << kMaxVehicleExtent_m << " m of the base frame (URDF lengths are in metres)";
        return core::makeError(s.str());
      }
  }
  // So are its wheels and sensors (a camera 1e308 m out once made `vehicle show --png` run without end).
  for (const Wheel& w : model->wheels)
    for (const UrdfJoint& j : model->joints)
      if (j.name == w.joint)
        if (auto s = checkMountLink(*model, urdfPath, j.childLink, "wheel '" + w.joint + "'"); !s) return s.error();
  Vehicle v;
  v.name = model->robotName;
  v.baseFrame = model->baseFrame;
  v.footprint = model->footprint;
  v.wheels = model->wheels;
  v.warnings = model->warnings;
  v.urdfPath = urdfPath;
  v.limitsPath = usedLimits;

  // Wheel geometry: wheelbase between the steered and the fixed axle (or the x spread of all
  // wheels), track the y spread.
  if (!v.wheels.empty()) {
    double xs = 0, xf = 0;
    int ns = 0, nf = 0;
    double x0 = v.wheels[0].position.x, x1 = x0, y0 = v.wheels[0].position.y, y1 = y0;
    for (const auto& w : v.wheels) {
      x0 = std::min(x0, w.position.x);
      x1 = std::max(x1, w.position.x);
      y0 = std::min(y0, w.position.y);
      y1 = std::max(y1, w.position.y);
      v.wheelRadius_m = std::max(v.wheelRadius_m, w.radius_m);
      if (w.steered) {
        xs += w.position.x;
        ++ns;
      } else {
        xf += w.position.x;
        ++nf;
      }
    }
    v.wheelbase_m = (ns > 0 && nf > 0) ? std::fabs(xs / ns - xf / nf) : x1 - x0;
    v.track_m = y1 - y0;
  }
  double steerLimit = 0.0;
  for (const auto& s : model->steering)
    if (s.upper_rad > s.lower_rad) {
      const double m = std::min(std::fabs(s.lower_rad), std::fabs(s.upper_rad));
      steerLimit = steerLimit == 0.0 ? m : std::min(steerLimit, m);
    }

  if (config) {
    v.drive = config->drive;
  } else {
    v.drive = !model->steering.empty() ? DriveType::Ackermann
              : v.wheels.size() == 2   ? DriveType::Differential
                                       : DriveType::SkidSteer;
    v.warnings.push_back("no limits file (looked for " + defaultLimitsPath(urdfPath) + "): drive '" + toString(v.drive) +
                         "' inferred from " + std::to_string(v.wheels.size()) + " wheels and " +
                         std::to_string(model->steering.size()) + " steering joints; default limits");
  }
  const std::string where = config ? config->source : urdfPath;
  if (config && config->wheelbase_m) v.wheelbase_m = *config->wheelbase_m;
  if (config && config->track_m) v.track_m = *config->track_m;

  DriveLimits& l = v.limits;
  if (config) {
    l.maxSpeed_mps = config->maxSpeed_mps;
    l.reverseAllowed = config->reverseAllowed;
  }
  if (v.drive == DriveType::Ackermann) {
    l.turnInPlaceAllowed = false;
    l.maxSteeringAngle_rad = config && config->maxSteeringAngle_rad ? *config->maxSteeringAngle_rad : steerLimit;
    if (config && config->minTurningRadius_m && *config->minTurningRadius_m > 0) {
      l.minTurningRadius_m = *config->minTurningRadius_m;
    } else {
      if (!(v.wheelbase_m > 0) || !(l.maxSteeringAngle_rad > 0))
        return core::makeError(where + ": drive ackermann needs min_turning_radius_m, or a wheelbase (" + core::formatG(v.wheelbase_m) +
                               " m) and a steering limit (" + core::formatG(l.maxSteeringAngle_rad) +
                               " rad) from the URDF's steering joints or max_steering_angle_rad");
      l.minTurningRadius_m = v.wheelbase_m / std::tan(l.maxSteeringAngle_rad);
    }
  } else {
    l.turnInPlaceAllowed = config ? config->turnInPlaceAllowed.value_or(true) : true;
    l.minTurningRadius_m = config ? config->minTurningRadius_m.value_or(0.0) : 0.0;
    if (config && config->maxSteeringAngle_rad)
      return core::makeError(where + ": max_steering_angle_rad: only for drive ackermann, the drive is " + toString(v.drive));
  }

  // Sensors: declared in the limits file, else found by link name.
  if (config && config->sensors) {
    for (const SensorSpec& s : *config->sensors) {
      const std::string frame = s.frame.empty() ? v.baseFrame : s.frame;
      const Pose3* fp = model->linkPose(frame);
      if (!fp)
        return core::makeError(config->source + ":" + std::to_string(s.line) + ": sensors." + s.name +
                               ".frame: expected a link of " + urdfPath + " (" + model->linkNames() + "), got '" + frame + "'");
      if (auto st = checkMountLink(*model, urdfPath, frame, "sensor '" + s.name + "'"); !st) return st.error();
      const Pose3 pose = toPose3(toIsometry(*fp) * toIsometry(s.offset));
      if (!withinBounds(pose))
        return core::makeError(config->source + ":" + std::to_string(s.line) + ": sensors." + s.name +
                               ".pose: expected a sensor mount within " + core::formatG(kMaxVehicleExtent_m) + " m of the base frame '" +
                               v.baseFrame + "' on each axis, got " + positionText(pose) + " (frame '" + frame + "' at " +
                               positionText(*fp) + ", plus the pose)");
      v.sensors.push_back({s.name, s.type, frame, pose});
    }
  } else {
    for (const auto& [name, pose] : model->links) {
      const std::string n = lower(name);
      const bool lidar = n.find("lidar") != std::string::npos || n.find("laser") != std::string::npos ||
                         n.find("scan") != std::string::npos || n.find("velodyne") != std::string::npos;
      const bool camera = n.find("camera") != std::string::npos;
      if (!lidar && !camera) continue;
      if (auto st = checkMountLink(*model, urdfPath, name, "sensor '" + name + "'"); !st) return st.error();
      v.sensors.push_back({name, lidar ? SensorType::Lidar : SensorType::Camera, name, pose});
    }
  }
  return v;
}

}  // namespace

}  // namespace latnav::primitives
