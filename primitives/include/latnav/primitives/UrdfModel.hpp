#pragma once
//! UrdfModel: what latnav takes from a URDF (read with urdfdom, kept inside the .cpp): the
//! footprint, the wheels, the steering joints and every link's pose in the base frame, all at the
//! zero joint configuration.
//!
//!   Expected<UrdfModel> m = readUrdfFile("husky.urdf");              // base frame: the root link
//!   if (!m) { std::cerr << m.error().message << "\n"; return 2; }   // "husky.urdf: ..."
//!   const Pose3* lidar = m->linkPose("base_scan");
//!
//! Footprint: the convex hull of the vertical projection of every link's collision geometry
//! (boxes, cylinders, spheres, with their <origin> composed through the joint chain). Circles are
//! drawn as circumscribed 32-gons whose sides touch the circle at its extreme points along the
//! shape's own axes, so the polygon contains the exact projection and is exact for axis-aligned
//! wheels. Meshes: an STL file (binary or ASCII; `file://`, absolute or relative to the URDF's
//! folder) adds its vertices; a mesh that cannot be read (e.g. `package://` without ROS) is left
//! out with a warning naming the link and the file.
//! Wheels: continuous or revolute joints whose axis is lateral (|y| >= 0.9 in the base frame) and
//! whose joint or child link is named *wheel* or whose child has a cylinder collision. Steering
//! joints: revolute joints with a vertical axis (|z| >= 0.9) above a wheel.
//! Errors: unexpanded xacro (an <xacro:...> element, or a ${...} / $(...) expression outside
//! comments), a file urdfdom rejects (its messages are quoted), no root link, an unknown base frame.
//! Numbers are checked before they are used, since urdfdom leaves out every collision of a link
//! with one it cannot read (the footprint would shrink without a word); each error names the file,
//! the line, the link and collision (counted from 1) or the joint, the attribute, what was
//! expected and what was written, e.g.
//!   "rover.urdf:9: link 'base_link' collision 1: box size: expected 3 finite numbers > 0, got '0.99 0.54 nan'"
//!   <collision>: <origin xyz rpy>: 3 finite numbers each; <geometry>: exactly one of
//!     <box size>: 3 finite numbers > 0; <cylinder radius length>: finite numbers > 0;
//!     <sphere radius>: a finite number > 0; <mesh filename [scale]>: a file name, scale 3 finite numbers.
//!   <joint>: <origin xyz rpy>, <axis xyz>: 3 finite numbers each.
//! Numbers are decimal (sign, digits, point, exponent); nan, inf and hex are refused. A collision
//! shape that still lands at a non-finite place in the base frame (e.g. 1e308 rotated) is an error.
//! <visual>, <inertial>, <gazebo> and <transmission> are not read.
#include <string>
#include <utility>
#include <vector>

#include "latnav/core/Expected.hpp"
#include "latnav/core/Polygon.hpp"
#include "latnav/primitives/Vehicle.hpp"

namespace latnav::primitives {

struct SteeringJoint {
  std::string name;
  double lower_rad = 0.0;
  double upper_rad = 0.0;
};

//! A joint as the file writes it, for messages about where a link's pose comes from.
struct UrdfJoint {
  std::string name;
  std::string parentLink, childLink;
  Pose3 origin;          //!< the joint's <origin> in the parent link's frame
  std::string xyz, rpy;  //!< the <origin> attributes as written; empty when absent
  int line = 0;          //!< the line of its <origin> (of the <joint> without one); 0 when unknown
};

struct UrdfModel {
  std::string robotName;
  std::string rootLink;
  std::string baseFrame;
  core::Polygon footprint;  //!< convex, counter-clockwise; empty when no link has collision geometry
  std::vector<Wheel> wheels;
  std::vector<SteeringJoint> steering;
  std::vector<std::pair<std::string, Pose3>> links;  //!< every link's pose in the base frame, by name
  std::vector<UrdfJoint> joints;                     //!< every joint of the tree, in file order
  std::vector<std::string> warnings;
  std::string source;

  //! nullptr when there is no such link.
  const Pose3* linkPose(const std::string& name) const;
  //! The joint whose child is `link`; nullptr for the root link or an unknown name.
  const UrdfJoint* parentJoint(const std::string& link) const;
  //! Link names, comma separated, for messages.
  std::string linkNames() const;
};

//! The first line of an unexpanded xacro construct, or an error-free Status. Comments are skipped.
core::Status checkNotXacro(const std::string& xml, const std::string& source);

//! `baseFrame` empty: the root link. `meshFolder`: where relative mesh paths are looked up.
core::Expected<UrdfModel> parseUrdf(const std::string& xml, const std::string& source,
                                    const std::string& baseFrame = "", const std::string& meshFolder = "");
core::Expected<UrdfModel> readUrdfFile(const std::string& path, const std::string& baseFrame = "");

//! Convex hull of points, counter-clockwise, without collinear vertices.
core::Polygon convexHull(std::vector<core::Point2> points);

}  // namespace latnav::primitives
