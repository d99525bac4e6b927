// URDF through urdfdom: footprint, wheels, steering joints and link poses at zero joint angles.
#include "latnav/primitives/UrdfModel.hpp"

#include "Pose3Eigen.hpp"
#include <console_bridge/console.h>
#include <urdf_parser/urdf_parser.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <sstream>

namespace latnav::primitives {

namespace {

namespace fs = std::filesystem;
using detail::toPose3;

// Sides of the polygon that stands in for a circle: circumscribed, so it contains the circle.
constexpr int kCircleSides = 32;
// An axis is "lateral" / "vertical" when this much of it lies along y / z of the base frame.
constexpr double kAxisAlignment = 0.9;

int lineOf(const std::string& text, std::size_t pos) {
  return 1 + static_cast<int>(std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(pos), '\n'));
}

// Collects urdfdom's console_bridge messages while one parse runs (console_bridge's handler is
// global, hence the lock).
class CapturingHandler : public console_bridge::OutputHandler {
 public:
  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_WARN) messages.push_back(text);
  }
  std::vector<std::string> messages;
};
std::mutex gParseMutex;

Eigen::Isometry3d toIsometry(const urdf::Pose& p) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translate(Eigen::Vector3d(p.position.x, p.position.y, p.position.z));
  t.rotate(Eigen::Quaterniond(p.rotation.w, p.rotation.x, p.rotation.y, p.rotation.z).normalized());
  return t;
}


// A circle of radius r about c in the plane spanned by unit vectors u, v, as a circumscribed
// polygon whose sides touch the circle at +-u and +-v.
void addCircle(const Eigen::Vector3d& c, const Eigen::Vector3d& u, const Eigen::Vector3d& v, double r,
               std::vector<core::Point2>& out) {
  const double rv = r / std::cos(core::kPi / kCircleSides);
  for (int k = 0; k < kCircleSides; ++k) {
    const double a = core::kPi / kCircleSides + core::kTwoPi * k / kCircleSides;
    const Eigen::Vector3d p = c + rv * (std::cos(a) * u + std::sin(a) * v);
    out.push_back({p.x(), p.y()});
  }
}

// Two unit vectors completing `axis` to an orthonormal frame, the first one along the base-frame
// axis least aligned with `axis` (so an axis-aligned cylinder keeps exact extents).
void perpendiculars(const Eigen::Vector3d& axis, Eigen::Vector3d& u, Eigen::Vector3d& v) {
  int least = 0;
  for (int i = 1; i < 3; ++i)
    if (std::fabs(axis[i]) < std::fabs(axis[least])) least = i;
  Eigen::Vector3d e = Eigen::Vector3d::Zero();
  e[least] = 1.0;
  u = (e - e.dot(axis) * axis).normalized();
  v = axis.cross(u);
}

// STL vertices, binary or ASCII; false when the file cannot be read as STL.
bool readStlVertices(const std::string& path, std::vector<Eigen::Vector3d>& out, std::string& why) {
  std::ifstream f(path, std::ios::binary);
  if (!f) {
    why = "cannot open";
    return false;
  }
  std::string data((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  if (data.size() >= 84) {
    std::uint32_t n = 0;
    std::memcpy(&n, data.data() + 80, 4);
    if (84 + static_cast<std::size_t>(n) * 50 == data.size()) {
      for (std::uint32_t i = 0; i < n; ++i) {
        const char* tri = data.data() + 84 + static_cast<std::size_t>(i) * 50 + 12;
        for (int k = 0; k < 3; ++k) {
          float xyz[3];
          std::memcpy(xyz, tri + 12 * k, 12);
          out.emplace_back(xyz[0], xyz[1], xyz[2]);
        }
      }
      return !out.empty() || (why = "no triangles", false);
    }
  }
  if (data.rfind("solid", 0) == 0) {
    std::istringstream in(data);
    std::string word;
    while (in >> word) {
      if (word != "vertex") continue;
      double x, y, z;
      if (!(in >> x >> y >> z)) {
        why = "malformed ASCII STL vertex";
        return false;
      }
      out.emplace_back(x, y, z);
    }
    if (!out.empty()) return true;
  }
  why = "not an STL file (binary or ASCII)";
  return false;
}

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

bool hasCylinderCollision(const urdf::Link& link) {
  for (const auto& c : link.collision_array)
    if (c && c->geometry && c->geometry->type == urdf::Geometry::CYLINDER) return true;
  return false;
}

double wheelRadius(const urdf::Link& link) {
  double r = 0.0;
  for (const auto& c : link.collision_array) {
    if (!c || !c->geometry) continue;
    if (c->geometry->type == urdf::Geometry::CYLINDER)
      r = std::max(r, static_cast<const urdf::Cylinder&>(*c->geometry).radius);
    else if (c->geometry->type == urdf::Geometry::SPHERE)
      r = std::max(r, static_cast<const urdf::Sphere&>(*c->geometry).radius);
  }
  return r;
}

std::string fmt(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

}  // namespace

const Pose3* UrdfModel::linkPose(const std::string& name) const {
  for (const auto& [n, p] : links)
    if (n == name) return &p;
  return nullptr;
}

std::string UrdfModel::linkNames() const {
  std::string s;
  for (const auto& l : links) s += (s.empty() ? "" : ", ") + l.first;
  return s;
}

core::Polygon convexHull(std::vector<core::Point2> pts) {
  std::sort(pts.begin(), pts.end(), [](const core::Point2& a, const core::Point2& b) {
    return a.x < b.x || (a.x == b.x && a.y < b.y);
  });
  pts.erase(std::unique(pts.begin(), pts.end(), [](const core::Point2& a, const core::Point2& b) {
              return a.x == b.x && a.y == b.y;
            }),
            pts.end());
  if (pts.size() < 3) return core::Polygon(std::move(pts));
  auto cross = [](const core::Point2& o, const core::Point2& a, const core::Point2& b) {
    return (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x);
  };
  std::vector<core::Point2> hull(2 * pts.size());
  std::size_t k = 0;
  for (const auto& p : pts) {  // lower hull
    while (k >= 2 && cross(hull[k - 2], hull[k - 1], p) <= 1e-12) --k;
    hull[k++] = p;
  }
  for (std::size_t i = pts.size() - 1, t = k + 1; i-- > 0;) {  // upper hull
    while (k >= t && cross(hull[k - 2], hull[k - 1], pts[i]) <= 1e-12) --k;
    hull[k++] = pts[i];
  }
  hull.resize(k - 1);
  return core::Polygon(std::move(hull));
}

core::Status checkNotXacro(const std::string& xml, const std::string& source) {
  std::size_t pos = 0;
  while (pos < xml.size()) {
    if (xml.compare(pos, 4, "<!--") == 0) {
      const std::size_t end = xml.find("-->", pos + 4);
      if (end == std::string::npos) return core::makeError(source + ":" + std::to_string(lineOf(xml, pos)) + ": unterminated XML comment");
      pos = end + 3;
      continue;
    }
    if (xml.compare(pos, 7, "<xacro:") == 0 || xml.compare(pos, 8, "</xacro:") == 0) {
      const std::size_t start = pos + (xml[pos + 1] == '/' ? 2 : 1);
      std::size_t end = start;
      while (end < xml.size() && !std::isspace(static_cast<unsigned char>(xml[end])) && xml[end] != '>' && xml[end] != '/')
        ++end;
      return core::makeError(source + ":" + std::to_string(lineOf(xml, pos)) + ": unexpanded xacro: element <" +
                             xml.substr(start, end - start) +
                             ">; expand the file first, e.g. `xacro robot.urdf.xacro > robot.urdf`");
    }
    if ((xml[pos] == '$') && pos + 1 < xml.size() && (xml[pos + 1] == '{' || xml[pos + 1] == '(')) {
      const char close = xml[pos + 1] == '{' ? '}' : ')';
      const std::size_t end = xml.find(close, pos);
      const std::string expr = xml.substr(pos, end == std::string::npos ? 20 : std::min<std::size_t>(end - pos + 1, 60));
      return core::makeError(source + ":" + std::to_string(lineOf(xml, pos)) + ": unexpanded xacro: expression '" + expr +
                             "'; expand the file first, e.g. `xacro robot.urdf.xacro > robot.urdf`");
    }
    ++pos;
  }
  return core::Ok{};
}

core::Expected<UrdfModel> parseUrdf(const std::string& xml, const std::string& source, const std::string& baseFrame,
                                    const std::string& meshFolder) {
  if (auto s = checkNotXacro(xml, source); !s) return s.error();
  urdf::ModelInterfaceSharedPtr model;
  std::vector<std::string> messages;
  {
    std::lock_guard<std::mutex> lock(gParseMutex);
    CapturingHandler handler;
    console_bridge::useOutputHandler(&handler);
    try {
      model = urdf::parseURDF(xml);
    } catch (const std::exception& e) {
      handler.messages.push_back(e.what());
      model.reset();
    }
    console_bridge::restorePreviousOutputHandler();
    messages = std::move(handler.messages);
  }
  std::string said;
  for (const auto& m : messages) said += (said.empty() ? "" : "; ") + m;
  if (!model) {
    if (said.find("root link") != std::string::npos || said.find("No link elements") != std::string::npos)
      return core::makeError(source + ": no base link: " + said);
    return core::makeError(source + ": not a valid URDF: " + (said.empty() ? "urdfdom rejected it" : said));
  }
  if (!model->getRoot()) return core::makeError(source + ": no base link: the URDF has no root link");

  UrdfModel out;
  out.source = source;
  out.robotName = model->getName();
  out.rootLink = model->getRoot()->name;

  // Link poses in the root frame, depth first through the joint chain (zero joint angles: each
  // joint contributes its origin only).
  std::map<std::string, Eigen::Isometry3d> inRoot;
  std::vector<urdf::LinkConstSharedPtr> stack{model->getRoot()};
  inRoot[out.rootLink] = Eigen::Isometry3d::Identity();
  while (!stack.empty()) {
    const urdf::LinkConstSharedPtr link = stack.back();
    stack.pop_back();
    for (const auto& joint : link->child_joints) {
      const auto child = model->getLink(joint->child_link_name);
      if (!child) continue;
      inRoot[child->name] = inRoot[link->name] * toIsometry(joint->parent_to_joint_origin_transform);
      stack.push_back(child);
    }
  }
  out.baseFrame = baseFrame.empty() ? out.rootLink : baseFrame;
  const auto baseIt = inRoot.find(out.baseFrame);
  if (baseIt == inRoot.end()) {
    std::string names;
    for (const auto& [n, t] : inRoot) names += (names.empty() ? "" : ", ") + n;
    return core::makeError(source + ": base frame '" + out.baseFrame + "' is not a link of the robot (links: " + names + ")");
  }
  const Eigen::Isometry3d baseInv = baseIt->second.inverse();
  std::map<std::string, Eigen::Isometry3d> inBase;
  for (const auto& [n, t] : inRoot) {
    inBase[n] = baseInv * t;
    out.links.emplace_back(n, toPose3(inBase[n]));
  }

  // Footprint: every collision shape's vertical projection.
  std::vector<core::Point2> pts;
  for (const auto& [name, linkPose] : inBase) {
    const auto link = model->getLink(name);
    for (const auto& col : link->collision_array) {
      if (!col || !col->geometry) continue;
      const Eigen::Isometry3d t = linkPose * toIsometry(col->origin);
      switch (col->geometry->type) {
        case urdf::Geometry::BOX: {
          const auto& d = static_cast<const urdf::Box&>(*col->geometry).dim;
          for (int i = 0; i < 8; ++i) {
            const Eigen::Vector3d p = t * Eigen::Vector3d((i & 1 ? 0.5 : -0.5) * d.x, (i & 2 ? 0.5 : -0.5) * d.y,
                                                          (i & 4 ? 0.5 : -0.5) * d.z);
            pts.push_back({p.x(), p.y()});
          }
          break;
        }
        case urdf::Geometry::SPHERE: {
          const double r = static_cast<const urdf::Sphere&>(*col->geometry).radius;
          addCircle(t.translation(), Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(), r, pts);
          break;
        }
        case urdf::Geometry::CYLINDER: {
          const auto& c = static_cast<const urdf::Cylinder&>(*col->geometry);
          const Eigen::Vector3d axis = t.rotation() * Eigen::Vector3d::UnitZ();
          Eigen::Vector3d u, v;
          perpendiculars(axis, u, v);
          for (double s : {-0.5, 0.5}) addCircle(t.translation() + s * c.length * axis, u, v, c.radius, pts);
          break;
        }
        case urdf::Geometry::MESH: {
          const auto& m = static_cast<const urdf::Mesh&>(*col->geometry);
          std::string file = m.filename;
          std::string why;
          std::vector<Eigen::Vector3d> verts;
          if (file.rfind("package://", 0) == 0) {
            why = "package:// paths need ROS to resolve";
          } else {
            if (file.rfind("file://", 0) == 0) file = file.substr(7);
            fs::path p(file);
            if (p.is_relative() && !meshFolder.empty()) p = fs::path(meshFolder) / p;
            const std::string ext = lower(p.extension().string());
            if (ext != ".stl") why = "only STL meshes are read";
            else readStlVertices(p.string(), verts, why);
          }
          if (verts.empty()) {
            out.warnings.push_back("link '" + name + "': collision mesh '" + m.filename + "' not read (" + why +
                                   "); the footprint leaves it out");
            break;
          }
          for (const auto& v : verts) {
            const Eigen::Vector3d p = t * Eigen::Vector3d(v.x() * m.scale.x, v.y() * m.scale.y, v.z() * m.scale.z);
            pts.push_back({p.x(), p.y()});
          }
          break;
        }
      }
    }
  }
  out.footprint = convexHull(std::move(pts));
  if (out.footprint.size() < 3) out.footprint = core::Polygon{};

  // Wheels and steering joints.
  std::map<std::string, std::string> parentJointOf;  // link -> the joint above it
  for (const auto& [name, t] : inBase) {
    const auto link = model->getLink(name);
    if (link->parent_joint) parentJointOf[name] = link->parent_joint->name;
  }
  for (const auto& [name, linkPose] : inBase) {
    const auto link = model->getLink(name);
    const auto joint = link->parent_joint;
    if (!joint || (joint->type != urdf::Joint::CONTINUOUS && joint->type != urdf::Joint::REVOLUTE)) continue;
    const Eigen::Vector3d axis =
        (linkPose.rotation() * Eigen::Vector3d(joint->axis.x, joint->axis.y, joint->axis.z)).normalized();
    const bool named = lower(joint->name).find("wheel") != std::string::npos || lower(name).find("wheel") != std::string::npos;
    if (std::fabs(axis.y()) < kAxisAlignment || !(named || hasCylinderCollision(*link))) continue;
    Wheel w;
    w.joint = joint->name;
    w.position = {linkPose.translation().x(), linkPose.translation().y()};
    w.radius_m = wheelRadius(*link);
    // A vertical-axis revolute joint above the wheel steers it.
    for (auto up = model->getLink(joint->parent_link_name); up && up->parent_joint;
         up = model->getLink(up->parent_joint->parent_link_name)) {
      const auto sj = up->parent_joint;
      if (sj->type != urdf::Joint::REVOLUTE) continue;
      const Eigen::Vector3d sAxis =
          (inBase[up->name].rotation() * Eigen::Vector3d(sj->axis.x, sj->axis.y, sj->axis.z)).normalized();
      if (std::fabs(sAxis.z()) < kAxisAlignment) continue;
      w.steered = true;
      const bool known = std::any_of(out.steering.begin(), out.steering.end(),
                                     [&](const SteeringJoint& s) { return s.name == sj->name; });
      if (!known) {
        SteeringJoint s{sj->name, 0.0, 0.0};
        if (sj->limits) {
          s.lower_rad = sj->limits->lower;
          s.upper_rad = sj->limits->upper;
        }
        if (!(s.upper_rad > s.lower_rad))
          out.warnings.push_back("steering joint '" + sj->name + "' has no usable limits (lower " + fmt(s.lower_rad) +
                                 ", upper " + fmt(s.upper_rad) + ")");
        out.steering.push_back(s);
      }
      break;
    }
    out.wheels.push_back(w);
  }
  std::sort(out.wheels.begin(), out.wheels.end(), [](const Wheel& a, const Wheel& b) { return a.joint < b.joint; });
  return out;
}

core::Expected<UrdfModel> readUrdfFile(const std::string& path, const std::string& baseFrame) {
  std::ifstream f(path, std::ios::binary);
  if (!f) return core::makeError(path + ": cannot open");
  std::stringstream ss;
  ss << f.rdbuf();
  const std::string xml = ss.str();
  if (xml.find_first_not_of(" \t\r\n") == std::string::npos) return core::makeError(path + ": not a valid URDF: the file is empty");
  return parseUrdf(xml, path, baseFrame, fs::path(path).parent_path().string());
}

}  // namespace latnav::primitives
