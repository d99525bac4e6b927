#include "latnav/perception/CameraConfig.hpp"

#include <Eigen/Geometry>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>

#include "latnav/core/Format.hpp"
#include "latnav/core/YamlParams.hpp"

namespace latnav::perception {

namespace fs = std::filesystem;

namespace {

constexpr auto kFinite = [](double v) { return std::isfinite(v); };
constexpr double kPi = std::numbers::pi;
constexpr double kFullTurn = 2.0 * kPi + 1e-9;

std::string formatAngle(double v) {
  std::ostringstream ss;
  ss.precision(4);
  ss << v;
  return ss.str();
}

Eigen::Matrix3d rotation(const CameraPose& p) {
  return (Eigen::AngleAxisd(p.yaw, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(p.pitch, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(p.roll, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

core::Expected<std::string> readText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return core::makeError(path + ": cannot open");
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

//! A pose mapping: `required` keys must be there, the other angles / z default to 0.
core::Status readPose(const YAML::Node& node, const std::string& file, const std::string& path,
                      std::initializer_list<const char*> required, CameraPose& out,
                      std::vector<std::string>* yawWarnings = nullptr) {
  if (!node.IsMap())
    return core::makeError(file + ":" + std::to_string(node.Mark().line + 1) + ": " + path +
                           ": expected a pose {x, y, z, roll, pitch, yaw} in metres and radians, got '" +
                           core::ParamReader::text(node) + "'");
  core::ParamReader r(node, file, path);
  const std::pair<const char*, double*> fields[] = {{"x", &out.x},       {"y", &out.y},         {"z", &out.z},
                                                    {"roll", &out.roll}, {"pitch", &out.pitch}, {"yaw", &out.yaw}};
  // Positions: UTM-scale coordinates fit, beyond is a corrupted number (1e308 was accepted and
  // the keyframe silently ignored).
  const auto coordinate = [](double v) { return std::isfinite(v) && std::abs(v) <= 1e7; };
  for (const auto& [key, value] : fields) {
    const bool isLength = key[1] == '\0';
    const char* expected = isLength ? "a coordinate in metres within +-1e7" : "a finite angle in radians";
    bool req = false;
    for (const char* k : required) req = req || std::string(k) == key;
    if (isLength) {
      if (req) r.require(key, *value, expected, coordinate);
      else r.get(key, *value, expected, coordinate);
    } else {
      if (req) r.require(key, *value, expected, kFinite);
      else r.get(key, *value, expected, kFinite);
    }
  }
  if (auto s = r.finish(); !s) return s;
  // Angles beyond a full turn are degrees written where radians belong (pitch: 30 for 30 deg);
  // roll and pitch are refused. A yaw may be an unwrapped heading (odometry's): with
  // `yawWarnings` it is a warning there, otherwise refused too.
  const std::pair<const char*, double> angles[] = {{"roll", out.roll}, {"pitch", out.pitch}, {"yaw", out.yaw}};
  for (const auto& [key, value] : angles) {
    if (std::abs(value) <= kFullTurn) continue;
    const std::string text = core::ParamReader::text(node[key]);
    const std::string asDegrees = text + " deg = " + formatAngle(value * kPi / 180.0) + " rad";
    if (yawWarnings && std::string(key) == "yaw") {
      yawWarnings->push_back(r.where(node[key], key) + ": " + text +
                             " rad is more than a full turn (|yaw| > 2 pi = 6.283): expected radians; fine for an "
                             "unwrapped heading, but if it is in degrees, " + asDegrees);
      continue;
    }
    return core::makeError(r.where(node[key], key) + ": expected an angle in radians within +-2 pi (6.283), got " +
                           text + ": it looks like degrees (" + asDegrees + ")");
  }
  return core::Ok{};
}

std::string lineOf(const YAML::Node& n) { return std::to_string(n.Mark().line + 1); }

core::Expected<CameraConfig> parseCameraRoot(const YAML::Node& root, const std::string& file) {
  if (!root || !root.IsMap())
    return core::makeError(file + ": expected a camera (a mapping with width, height, fx, fy, cx, cy), got '" +
                           core::ParamReader::text(root) + "'");
  CameraConfig c;
  c.file = file;
  CameraIntrinsics& k = c.intrinsics;
  core::ParamReader r(root, file, "");
  const auto positive = [](double v) { return std::isfinite(v) && v > 0; };
  // Pixels: a focal length or principal point beyond 1e6 px is no camera's.
  const auto focal = [](double v) { return std::isfinite(v) && v > 0 && v <= 1e6; };
  const auto principal = [](double v) { return std::isfinite(v) && std::abs(v) <= 1e6; };
  const auto atLeastOne = [](int v) { return v >= 1; };
  double maxRange = 0.0;
  r.require("width", k.width, "an image width in pixels >= 1", atLeastOne)
      .require("height", k.height, "an image height in pixels >= 1", atLeastOne)
      .require("fx", k.fx, "a focal length in pixels in (0, 1e6]", focal)
      .require("fy", k.fy, "a focal length in pixels in (0, 1e6]", focal)
      .require("cx", k.cx, "a principal point coordinate in pixels within +-1e6", principal)
      .require("cy", k.cy, "a principal point coordinate in pixels within +-1e6", principal)
      .get("k1", k.k1, "a finite distortion coefficient", kFinite)
      .get("k2", k.k2, "a finite distortion coefficient", kFinite)
      .get("p1", k.p1, "a finite distortion coefficient", kFinite)
      .get("p2", k.p2, "a finite distortion coefficient", kFinite)
      .get("k3", k.k3, "a finite distortion coefficient", kFinite)
      .get("max_range_m", maxRange, "a range in metres, finite and > 0", positive)
      .allow("mounting");
  if (auto s = r.finish(); !s) return s.error();
  if (root["max_range_m"]) c.maxRange_m = maxRange;
  if (const YAML::Node m = root["mounting"]) {
    CameraPose mounting;
    if (auto s = readPose(m, file, "mounting", {"x", "y", "z"}, mounting); !s) return s.error();
    c.mounting = mounting;
  }
  if (auto s = k.validate(); !s) return core::makeError(file + ": " + s.error().message);
  return c;
}

}  // namespace

CameraPose composePose(const CameraPose& robotInWorld, const CameraPose& cameraInRobot) {
  const Eigen::Matrix3d rw = rotation(robotInWorld);
  const Eigen::Matrix3d r = rw * rotation(cameraInRobot);
  const Eigen::Vector3d t = Eigen::Vector3d(robotInWorld.x, robotInWorld.y, robotInWorld.z) +
                            rw * Eigen::Vector3d(cameraInRobot.x, cameraInRobot.y, cameraInRobot.z);
  CameraPose out;
  out.x = t.x();
  out.y = t.y();
  out.z = t.z();
  // R = Rz(yaw) Ry(pitch) Rx(roll): R20 = -sin(pitch), R21 = cos(pitch) sin(roll), R10 / R00 = tan(yaw).
  out.pitch = std::atan2(-r(2, 0), std::hypot(r(0, 0), r(1, 0)));
  out.roll = std::atan2(r(2, 1), r(2, 2));
  out.yaw = std::atan2(r(1, 0), r(0, 0));
  return out;
}

core::Expected<CameraConfig> parseCameraConfig(const std::string& yamlText, const std::string& file) {
  auto root = core::parseYaml(yamlText, file);
  if (!root) return root.error();
  try {
    return parseCameraRoot(*root, file);
  } catch (const YAML::Exception& e) {  // ParamReader converts; this is the backstop
    return core::makeError(file + ":" + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
}

core::Expected<CameraConfig> loadCameraConfig(const std::string& path) {
  auto text = readText(path);
  if (!text) return text.error();
  return parseCameraConfig(*text, path);
}

core::Expected<KeyframeList> parseKeyframeList(const std::string& yamlText, const std::string& file,
                                               const std::string& baseDir, const CameraConfig& camera) {
  auto parsed = core::parseYaml(yamlText, file);
  if (!parsed) return parsed.error();
  const YAML::Node root = *parsed;
  try {
    if (!root || !root.IsMap())
      return core::makeError(file + ": expected a keyframe list (a mapping with 'keyframes'), got '" +
                             core::ParamReader::text(root) + "'");
    KeyframeList list;
    list.file = file;
    core::ParamReader top(root, file, "");
    top.get("description", list.description, "free text").allow("keyframes");
    if (auto s = top.finish(); !s) return s.error();
    const YAML::Node kfs = root["keyframes"];
    if (!kfs) return core::makeError(file + ": missing key 'keyframes' (expected a list of {image, camera | robot})");
    if (!kfs.IsSequence() || kfs.size() == 0)
      return core::makeError(file + ":" + lineOf(kfs) + ": keyframes: expected a non-empty list of {image, camera | robot}, got '" +
                             core::ParamReader::text(kfs) + "'");
    for (std::size_t i = 0; i < kfs.size(); ++i) {
      const YAML::Node n = kfs[i];
      const std::string path = "keyframes[" + std::to_string(i) + "]";
      KeyframeEntry e;
      e.line = n.Mark().line + 1;
      e.where = file + ":" + std::to_string(e.line) + ": " + path;
      if (!n.IsMap())
        return core::makeError(e.where + ": expected {image, camera | robot, timestamp}, got '" +
                               core::ParamReader::text(n) + "'");
      core::ParamReader r(n, file, path);
      double t = 0.0;
      r.require("image", e.image, "a label image file (relative to the list)",
                [](const std::string& s) { return !s.empty(); })
          .get("timestamp", t, "a finite time in seconds", kFinite)
          .allow("camera")
          .allow("robot");
      if (auto s = r.finish(); !s) return s.error();
      if (n["timestamp"]) e.timestamp_s = t;
      const YAML::Node cam = n["camera"], robot = n["robot"];
      if (cam && robot) return core::makeError(r.where(robot, "robot") + ": give camera or robot, not both");
      if (!cam && !robot)
        return core::makeError(e.where + ": missing key 'camera' or 'robot' (expected the camera's world pose "
                                         "{x, y, z, roll, pitch, yaw}, or the robot's {x, y, yaw})");
      if (cam) {
        if (auto s = readPose(cam, file, path + ".camera", {"x", "y", "z", "roll", "pitch", "yaw"}, e.pose,
                             &list.warnings);
            !s)
          return s.error();
      } else {
        CameraPose robotPose;
        if (auto s = readPose(robot, file, path + ".robot", {"x", "y", "yaw"}, robotPose, &list.warnings); !s)
          return s.error();
        if (!camera.mounting)
          return core::makeError(r.where(robot, "robot") + ": a robot pose needs the camera's mounting, and " +
                                 (camera.file.empty() ? std::string("the camera") : camera.file) +
                                 " has no 'mounting' (give the camera pose instead)");
        e.pose = composePose(robotPose, *camera.mounting);
      }
      const fs::path image(e.image);
      e.image = image.is_absolute() || baseDir.empty() ? e.image : (fs::path(baseDir) / image).string();
      std::error_code ec;
      if (!fs::is_regular_file(e.image, ec))
        return core::makeError(r.where(n["image"], "image") + ": expected an existing label image file, got '" +
                               e.image + "' (" + (fs::exists(e.image, ec) ? "not a file" : "no such file") + ")");
      list.keyframes.push_back(std::move(e));
    }
    if (list.warnings.size() > 1) {  // one line: the first, and how many more
      const std::size_t more = list.warnings.size() - 1;
      list.warnings.resize(1);
      list.warnings[0] += " (and " + std::to_string(more) + " more yaws beyond a full turn)";
    }
    return list;
  } catch (const YAML::Exception& e) {
    return core::makeError(file + ":" + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
}

core::Expected<KeyframeList> loadKeyframeList(const std::string& path, const CameraConfig& camera) {
  auto text = readText(path);
  if (!text) return text.error();
  const fs::path dir = fs::path(path).parent_path();
  return parseKeyframeList(*text, path, dir.empty() ? std::string(".") : dir.string(), camera);
}

namespace {

std::string commentLines(const std::string& comment) {
  std::string out;
  std::istringstream in(comment);
  for (std::string line; std::getline(in, line);) out += "# " + line + "\n";
  return out;
}

std::string poseText(const CameraPose& p) {
  return "{x: " + core::formatExact(p.x) + ", y: " + core::formatExact(p.y) + ", z: " + core::formatExact(p.z) +
         ", roll: " + core::formatExact(p.roll) + ", pitch: " + core::formatExact(p.pitch) + ", yaw: " + core::formatExact(p.yaw) + "}";
}

//! A YAML double-quoted scalar.
std::string quoted(const std::string& s) {
  std::string out = "\"";
  for (const char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

}  // namespace

std::string formatCameraConfig(const CameraConfig& camera, const std::string& comment) {
  const CameraIntrinsics& k = camera.intrinsics;
  std::string out = commentLines(comment);
  out += "width: " + std::to_string(k.width) + "\nheight: " + std::to_string(k.height) + "\n";
  const std::pair<const char*, double> numbers[] = {{"fx", k.fx}, {"fy", k.fy}, {"cx", k.cx}, {"cy", k.cy}};
  for (const auto& [key, v] : numbers) out += std::string(key) + ": " + core::formatExact(v) + "\n";
  if (k.hasDistortion()) {
    const std::pair<const char*, double> d[] = {{"k1", k.k1}, {"k2", k.k2}, {"p1", k.p1}, {"p2", k.p2}, {"k3", k.k3}};
    for (const auto& [key, v] : d) out += std::string(key) + ": " + core::formatExact(v) + "\n";
  }
  if (camera.maxRange_m) out += "max_range_m: " + core::formatExact(*camera.maxRange_m) + "\n";
  if (camera.mounting) out += "mounting: " + poseText(*camera.mounting) + "\n";
  return out;
}

std::string formatKeyframeList(const KeyframeList& list, const std::string& comment) {
  std::string out = commentLines(comment);
  if (!list.description.empty()) out += "description: " + quoted(list.description) + "\n";
  out += "keyframes:\n";
  for (const KeyframeEntry& e : list.keyframes) {
    out += "  - image: " + quoted(e.image) + "\n    camera: " + poseText(e.pose) + "\n";
    if (e.timestamp_s) out += "    timestamp: " + core::formatExact(*e.timestamp_s) + "\n";
  }
  return out;
}

}  // namespace latnav::perception
