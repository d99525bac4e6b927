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
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <optional>
#include <sstream>

#include <tinyxml2.h>
#include "latnav/core/AtomicFile.hpp"
#include "latnav/core/Format.hpp"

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
  const auto file = core::readFile(path);  // a folder or an unreadable file: its reason
  if (!file) {
    why = file.error().message;
    return false;
  }
  const std::string& data = *file;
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

// --- The file's own text, for the checks urdfdom does not make -----------------------------------
//
// urdfdom leaves out every collision of a link when one number of one of them cannot be read (nan,
// inf, "abc", a missing size), logs it and still returns the model: the footprint shrinks without
// a word. So the numbers are checked here, on the XML as written, where the message can quote them.

struct XmlNode {
  std::string name;
  std::vector<std::pair<std::string, std::string>> attrs;
  std::vector<XmlNode> children;
  int line = 0;

  const std::string* attr(const std::string& key) const {
    for (const auto& [k, v] : attrs)
      if (k == key) return &v;
    return nullptr;
  }
  const XmlNode* child(const std::string& key) const {
    for (const auto& c : children)
      if (c.name == key) return &c;
    return nullptr;
  }
};

// The element tree by tinyxml2 (the XML reader urdfdom itself uses), with line numbers: elements
// and attributes, entities decoded; comments, declarations and text are not kept. nullopt when
// the text is not well-formed (urdfdom's own message then says why). tinyxml2 bounds the nesting
// depth, so the copy below recurses at most that deep.
void copyElement(const tinyxml2::XMLElement& e, XmlNode& out) {
  out.name = e.Name();
  out.line = e.GetLineNum();
  for (const tinyxml2::XMLAttribute* a = e.FirstAttribute(); a != nullptr; a = a->Next())
    out.attrs.emplace_back(a->Name(), a->Value());
  for (const tinyxml2::XMLElement* c = e.FirstChildElement(); c != nullptr; c = c->NextSiblingElement()) {
    out.children.emplace_back();
    copyElement(*c, out.children.back());
  }
}

std::optional<XmlNode> readXmlTree(const std::string& xml) {
  tinyxml2::XMLDocument doc;
  if (doc.Parse(xml.data(), xml.size()) != tinyxml2::XML_SUCCESS) return std::nullopt;
  const tinyxml2::XMLElement* root = doc.RootElement();
  if (root == nullptr) return std::nullopt;
  XmlNode node;
  copyElement(*root, node);
  return node;
}

// One number as urdfdom reads it: decimal, an optional sign and exponent; no nan, inf or hex.
bool parseNumber(const std::string& tok, double& v) {
  if (tok.empty() || tok.find_first_not_of("0123456789+-.eE") != std::string::npos) return false;
  char* stop = nullptr;
  v = std::strtod(tok.c_str(), &stop);
  return stop == tok.c_str() + tok.size() && std::isfinite(v);
}

// Exactly `count` whitespace-separated finite numbers.
bool parseNumbers(const std::string& text, std::size_t count, std::vector<double>& out) {
  std::istringstream in(text);
  std::string tok;
  out.clear();
  double v = 0;
  while (in >> tok) {
    if (!parseNumber(tok, v)) return false;
    out.push_back(v);
  }
  return out.size() == count;
}

// Checks an attribute of `e`: `count` finite numbers (all > 0 when `positive`). `context`: e.g.
// "link 'x' collision 1: "; `what`: e.g. "box size"; `unit`: "" or e.g. "metres", for the message.
core::Status checkNumbers(const XmlNode& e, const std::string& key, std::size_t count, bool positive, bool required,
                          const std::string& source, const std::string& context, const std::string& what,
                          const char* unit) {
  const std::string expected = (count == 1 ? std::string("a finite number") : std::to_string(count) + " finite numbers") +
                               (positive ? " > 0" : "") + (unit[0] ? std::string(" (") + unit + ")" : "");
  const std::string at = source + ":" + std::to_string(e.line) + ": " + context + what + ": ";
  const std::string* text = e.attr(key);
  if (!text) {
    if (!required) return core::Ok{};
    return core::makeError(at + "missing attribute '" + key + "' (expected " + expected + ")");
  }
  std::vector<double> v(1);
  bool ok = count == 1 ? parseNumber(*text, v[0]) : parseNumbers(*text, count, v);
  if (ok && positive) ok = std::all_of(v.begin(), v.end(), [](double x) { return x > 0; });
  if (!ok) return core::makeError(at + "expected " + expected + ", got '" + *text + "'");
  return core::Ok{};
}

core::Status checkOrigin(const XmlNode& parent, const std::string& source, const std::string& context) {
  const XmlNode* o = parent.child("origin");
  if (!o) return core::Ok{};
  if (auto s = checkNumbers(*o, "xyz", 3, false, false, source, context, "origin xyz", "metres"); !s) return s;
  return checkNumbers(*o, "rpy", 3, false, false, source, context, "origin rpy", "radians");
}

core::Status checkCollision(const XmlNode& col, const std::string& source, const std::string& context) {
  if (auto s = checkOrigin(col, source, context); !s) return s;
  const std::string at = source + ":" + std::to_string(col.line) + ": " + context;
  const XmlNode* geom = col.child("geometry");
  if (!geom) return core::makeError(at + "no <geometry> (expected one of box, cylinder, sphere, mesh)");
  if (geom->children.empty())
    return core::makeError(source + ":" + std::to_string(geom->line) + ": " + context +
                           "empty <geometry> (expected one of box, cylinder, sphere, mesh)");
  const XmlNode& shape = geom->children.front();
  if (shape.name == "box") return checkNumbers(shape, "size", 3, true, true, source, context, "box size", "");
  if (shape.name == "cylinder") {
    if (auto s = checkNumbers(shape, "radius", 1, true, true, source, context, "cylinder radius", ""); !s) return s;
    return checkNumbers(shape, "length", 1, true, true, source, context, "cylinder length", "");
  }
  if (shape.name == "sphere") return checkNumbers(shape, "radius", 1, true, true, source, context, "sphere radius", "");
  if (shape.name == "mesh") {
    const std::string* file = shape.attr("filename");
    if (!file || file->empty())
      return core::makeError(source + ":" + std::to_string(shape.line) + ": " + context +
                             "mesh filename: expected a file name, got '" + (file ? *file : "") + "'");
    return checkNumbers(shape, "scale", 3, false, false, source, context, "mesh scale", "");
  }
  return core::makeError(source + ":" + std::to_string(shape.line) + ": " + context + "geometry: expected one of box, " +
                         "cylinder, sphere, mesh, got <" + shape.name + ">");
}

// Every number of every <link>'s <collision> and every <joint>'s <origin> and <axis>.
core::Status checkUrdfNumbers(const XmlNode& robot, const std::string& source) {
  for (const XmlNode& e : robot.children) {
    const std::string* name = e.attr("name");
    const std::string named = name ? "'" + *name + "'" : "(unnamed)";
    if (e.name == "link") {
      int k = 0;
      for (const XmlNode& c : e.children) {
        if (c.name != "collision") continue;
        if (auto s = checkCollision(c, source, "link " + named + " collision " + std::to_string(++k) + ": "); !s) return s;
      }
    } else if (e.name == "joint") {
      const std::string context = "joint " + named + " ";
      if (auto s = checkOrigin(e, source, context); !s) return s;
      if (const XmlNode* axis = e.child("axis"))
        if (auto s = checkNumbers(*axis, "xyz", 3, false, false, source, context, "axis xyz", ""); !s) return s;
    }
  }
  return core::Ok{};
}

}  // namespace

const Pose3* UrdfModel::linkPose(const std::string& name) const {
  for (const auto& [n, p] : links)
    if (n == name) return &p;
  return nullptr;
}

const UrdfJoint* UrdfModel::parentJoint(const std::string& link) const {
  for (const auto& j : joints)
    if (j.childLink == link) return &j;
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

namespace {

using Frames = std::map<std::string, Eigen::Isometry3d>;  // link name -> its pose in a frame

//! urdfdom's model of a URDF (null when it refused it) and what it said while parsing, "; "-joined.
struct UrdfdomParse {
  urdf::ModelInterfaceSharedPtr model;
  std::string said;
};

UrdfdomParse parseWithUrdfdom(const std::string& xml) {
  UrdfdomParse out;
  std::vector<std::string> messages;
  {
    std::lock_guard<std::mutex> lock(gParseMutex);
    CapturingHandler handler;
    console_bridge::useOutputHandler(&handler);
    try {
      out.model = urdf::parseURDF(xml);
    } catch (const std::exception& e) {
      handler.messages.push_back(e.what());
      out.model.reset();
    }
    console_bridge::restorePreviousOutputHandler();
    messages = std::move(handler.messages);
  }
  for (const auto& m : messages) out.said += (out.said.empty() ? "" : "; ") + m;
  return out;
}

//! The checks of a parse, in this order: latnav's own of the numbers as written (their message
//! quotes the attribute, urdfdom's does not, and it may have left the collision out rather than
//! failed), a collision urdfdom left out, urdfdom's refusal, a model without a root link.
core::Status checkParse(const UrdfdomParse& parse, const std::optional<XmlNode>& tree, const std::string& source) {
  if (tree && tree->name == "robot")
    if (auto s = checkUrdfNumbers(*tree, source); !s) return s;
  const std::string& said = parse.said;
  if (parse.model && said.find("Could not parse collision element") != std::string::npos)
    return core::makeError(source + ": a collision element urdfdom could not read would be left out of the footprint: " + said);
  if (!parse.model) {
    if (said.find("root link") != std::string::npos || said.find("No link elements") != std::string::npos)
      return core::makeError(source + ": no base link: " + said);
    return core::makeError(source + ": not a valid URDF: " + (said.empty() ? "urdfdom rejected it" : said));
  }
  if (!parse.model->getRoot()) return core::makeError(source + ": no base link: the URDF has no root link");
  return core::Ok{};
}

//! Link poses in the root frame, depth first through the joint chain (zero joint angles: each
//! joint contributes its origin only).
Frames linkPosesInRoot(const urdf::ModelInterfaceSharedPtr& model) {
  Frames inRoot;
  std::vector<urdf::LinkConstSharedPtr> stack{model->getRoot()};
  inRoot[model->getRoot()->name] = Eigen::Isometry3d::Identity();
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
  return inRoot;
}

//! The joints, in file order, with their <origin> as written.
void addJoints(const XmlNode& robot, const urdf::ModelInterfaceSharedPtr& model, UrdfModel& out) {
  for (const XmlNode& e : robot.children) {
    const std::string* name = e.attr("name");
    if (e.name != "joint" || !name) continue;
    const auto joint = model->getJoint(*name);
    if (!joint) continue;
    UrdfJoint j;
    j.name = *name;
    j.parentLink = joint->parent_link_name;
    j.childLink = joint->child_link_name;
    j.origin = toPose3(toIsometry(joint->parent_to_joint_origin_transform));
    j.line = e.line;
    if (const XmlNode* o = e.child("origin")) {
      j.line = o->line;
      if (const std::string* a = o->attr("xyz")) j.xyz = *a;
      if (const std::string* a = o->attr("rpy")) j.rpy = *a;
    }
    out.joints.push_back(std::move(j));
  }
}

//! Every link's pose in the base frame out.baseFrame (which must be a link), also into out.links.
core::Expected<Frames> linkPosesInBase(const Frames& inRoot, const std::string& source, UrdfModel& out) {
  const auto baseIt = inRoot.find(out.baseFrame);
  if (baseIt == inRoot.end()) {
    std::string names;
    for (const auto& [n, t] : inRoot) names += (names.empty() ? "" : ", ") + n;
    return core::makeError(source + ": base frame '" + out.baseFrame + "' is not a link of the robot (links: " + names + ")");
  }
  const Eigen::Isometry3d baseInv = baseIt->second.inverse();
  Frames inBase;
  for (const auto& [n, t] : inRoot) {
    inBase[n] = baseInv * t;
    out.links.emplace_back(n, toPose3(inBase[n]));
  }
  return inBase;
}

//! A collision mesh's vertices (STL only, relative paths in `meshFolder`) at pose `t`, projected
//! into `pts`; a mesh that cannot be read is left out with a warning.
void addMeshOutline(const urdf::Mesh& m, const Eigen::Isometry3d& t, const std::string& link,
                    const std::string& meshFolder, std::vector<core::Point2>& pts, std::vector<std::string>& warnings) {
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
    warnings.push_back("link '" + link + "': collision mesh '" + m.filename + "' not read (" + why +
                       "); the footprint leaves it out");
    return;
  }
  for (const auto& v : verts) {
    const Eigen::Vector3d p = t * Eigen::Vector3d(v.x() * m.scale.x, v.y() * m.scale.y, v.z() * m.scale.z);
    pts.push_back({p.x(), p.y()});
  }
}

//! One collision shape at pose `t` (in the base frame), projected vertically into `pts`.
void addCollisionOutline(const urdf::Geometry& geometry, const Eigen::Isometry3d& t, const std::string& link,
                         const std::string& meshFolder, std::vector<core::Point2>& pts,
                         std::vector<std::string>& warnings) {
  switch (geometry.type) {
    case urdf::Geometry::BOX: {
      const auto& d = static_cast<const urdf::Box&>(geometry).dim;
      for (int i = 0; i < 8; ++i) {
        const Eigen::Vector3d p = t * Eigen::Vector3d((i & 1 ? 0.5 : -0.5) * d.x, (i & 2 ? 0.5 : -0.5) * d.y,
                                                      (i & 4 ? 0.5 : -0.5) * d.z);
        pts.push_back({p.x(), p.y()});
      }
      break;
    }
    case urdf::Geometry::SPHERE: {
      const double r = static_cast<const urdf::Sphere&>(geometry).radius;
      addCircle(t.translation(), Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(), r, pts);
      break;
    }
    case urdf::Geometry::CYLINDER: {
      const auto& c = static_cast<const urdf::Cylinder&>(geometry);
      const Eigen::Vector3d axis = t.rotation() * Eigen::Vector3d::UnitZ();
      Eigen::Vector3d u, v;
      perpendiculars(axis, u, v);
      for (double s : {-0.5, 0.5}) addCircle(t.translation() + s * c.length * axis, u, v, c.radius, pts);
      break;
    }
    case urdf::Geometry::MESH:
      addMeshOutline(static_cast<const urdf::Mesh&>(geometry), t, link, meshFolder, pts, warnings);
      break;
  }
}

//! The footprint's points: every collision shape's vertical projection in the base frame, each
//! checked finite.
core::Status collisionOutlines(const urdf::ModelInterfaceSharedPtr& model, const Frames& inBase,
                               const std::string& meshFolder, const std::string& source, UrdfModel& out,
                               std::vector<core::Point2>& pts) {
  for (const auto& [name, linkPose] : inBase) {
    const auto link = model->getLink(name);
    int index = 0;
    for (const auto& col : link->collision_array) {
      ++index;
      if (!col || !col->geometry) continue;
      const std::size_t first = pts.size();
      const Eigen::Isometry3d t = linkPose * toIsometry(col->origin);
      addCollisionOutline(*col->geometry, t, name, meshFolder, pts, out.warnings);
      // Finite numbers can still overflow on the way to the base frame (1e308 rotated, a NaN in
      // an STL file): the convex hull must not see them.
      for (std::size_t i = first; i < pts.size(); ++i)
        if (!std::isfinite(pts[i].x) || !std::isfinite(pts[i].y))
          return core::makeError(source + ": link '" + name + "' collision " + std::to_string(index) +
                                 ": its outline in the base frame '" + out.baseFrame + "' is not finite (x " +
                                 core::formatG(pts[i].x) + ", y " + core::formatG(pts[i].y) +
                                 "); expected finite numbers in its <origin>, its geometry and the joints above it");
    }
  }
  return core::Ok{};
}

//! Whether a vertical-axis revolute joint above `parentLink` (a wheel's joint's parent) steers the
//! wheel: the first one up the chain, recorded in out.steering the first time it is seen (with a
//! warning when its limits are unusable).
bool steeredFromAbove(const urdf::ModelInterfaceSharedPtr& model, Frames& inBase, const std::string& parentLink,
                      UrdfModel& out) {
  for (auto up = model->getLink(parentLink); up && up->parent_joint;
       up = model->getLink(up->parent_joint->parent_link_name)) {
    const auto sj = up->parent_joint;
    if (sj->type != urdf::Joint::REVOLUTE) continue;
    const Eigen::Vector3d sAxis =
        (inBase[up->name].rotation() * Eigen::Vector3d(sj->axis.x, sj->axis.y, sj->axis.z)).normalized();
    if (std::fabs(sAxis.z()) < kAxisAlignment) continue;
    const bool known = std::any_of(out.steering.begin(), out.steering.end(),
                                   [&](const SteeringJoint& s) { return s.name == sj->name; });
    if (!known) {
      SteeringJoint s{sj->name, 0.0, 0.0};
      if (sj->limits) {
        s.lower_rad = sj->limits->lower;
        s.upper_rad = sj->limits->upper;
      }
      if (!(s.upper_rad > s.lower_rad))
        out.warnings.push_back("steering joint '" + sj->name + "' has no usable limits (lower " + core::formatG(s.lower_rad) +
                               ", upper " + core::formatG(s.upper_rad) + ")");
      out.steering.push_back(s);
    }
    return true;
  }
  return false;
}

//! Wheels (a continuous or revolute joint with a lateral axis, named a wheel or with a cylinder
//! collision) and the steering joints above them; wheels sorted by joint name.
void findWheels(const urdf::ModelInterfaceSharedPtr& model, Frames& inBase, UrdfModel& out) {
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
    if (steeredFromAbove(model, inBase, joint->parent_link_name, out)) w.steered = true;
    out.wheels.push_back(w);
  }
  std::sort(out.wheels.begin(), out.wheels.end(), [](const Wheel& a, const Wheel& b) { return a.joint < b.joint; });
}

}  // namespace

core::Expected<UrdfModel> parseUrdf(const std::string& xml, const std::string& source, const std::string& baseFrame,
                                    const std::string& meshFolder) {
  if (auto s = checkNotXacro(xml, source); !s) return s.error();
  const UrdfdomParse parse = parseWithUrdfdom(xml);
  const std::optional<XmlNode> tree = readXmlTree(xml);
  if (auto s = checkParse(parse, tree, source); !s) return s.error();
  const urdf::ModelInterfaceSharedPtr& model = parse.model;

  UrdfModel out;
  out.source = source;
  out.robotName = model->getName();
  out.rootLink = model->getRoot()->name;
  const Frames inRoot = linkPosesInRoot(model);
  if (tree && tree->name == "robot") addJoints(*tree, model, out);
  out.baseFrame = baseFrame.empty() ? out.rootLink : baseFrame;
  auto inBase = linkPosesInBase(inRoot, source, out);
  if (!inBase) return inBase.error();

  // Footprint: every collision shape's vertical projection.
  std::vector<core::Point2> pts;
  if (auto s = collisionOutlines(model, *inBase, meshFolder, source, out, pts); !s) return s.error();
  out.footprint = convexHull(std::move(pts));
  if (out.footprint.size() < 3) out.footprint = core::Polygon{};

  findWheels(model, *inBase, out);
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
