#pragma once
//! Camera configuration files for terrain from label images (GroundProjection): a camera file
//! (pinhole intrinsics, optional distortion, optional maximum range, optional mounting on the
//! robot) and a keyframe list (per keyframe a label image and the camera's pose in the world, given
//! directly or as the robot's pose composed with the mounting). Both are strict YAML: unknown,
//! repeated and missing keys and bad values are errors naming the file, line, key path, what was
//! expected and what was found.
//!
//!   auto camera = loadCameraConfig("site/camera.yaml").value();
//!   auto list = loadKeyframeList("site/keyframes.yaml", camera).value();
//!   for (const auto& k : list.keyframes) projection.addKeyframe(readImage(k.image), k.pose);
//!
//! Camera file (angles in radians, lengths in metres, frames as in GroundProjection.hpp):
//!
//!   width: 160                 # required [px] >= 1
//!   height: 120                # required [px] >= 1
//!   fx: 80.0                   # required [px], finite and > 0
//!   fy: 80.0                   # required [px], finite and > 0
//!   cx: 79.5                   # required [px], finite
//!   cy: 59.5                   # required [px], finite
//!   k1: 0.0                    # optional radial / tangential distortion (OpenCV's plumb bob),
//!   k2: 0.0                    #   each finite, default 0
//!   p1: 0.0
//!   p2: 0.0
//!   k3: 0.0
//!   max_range_m: 12.0          # optional, finite and > 0: cells farther away get no votes
//!   mounting:                  # optional: the camera body's pose in the robot's base frame
//!     {x: 0.2, y: 0.0, z: 1.1, roll: 0.0, pitch: 0.35, yaw: 0.0}   # x, y, z required; angles default 0
//!
//! Keyframe list:
//!
//!   description: ...           # optional free text
//!   keyframes:                 # required, at least one
//!     - image: images/kf0.png  # required: the label image, relative to this file's folder
//!       camera: {x: 2, y: 10, z: 1.1, roll: 0, pitch: 0.35, yaw: 0}   # the camera body's world pose, or
//!     - image: images/kf1.png
//!       robot: {x: 6, y: 10, yaw: 0.0}   # the robot's world pose (z, roll, pitch optional, default 0),
//!       timestamp: 12.5                  # composed with the camera file's mounting; optional time [s]
//!
//! Angles beyond a full turn (|a| > 2 pi) look like degrees: roll and pitch anywhere and the
//! mounting's yaw are errors; a keyframe's yaw is a warning (KeyframeList::warnings), since an
//! unwrapped heading may exceed a turn.
//!
//! Each keyframe gives exactly one of camera and robot; robot needs a mounting. The image must
//! exist when the list is loaded (its contents are read later, by whoever projects it).
#include <optional>
#include <string>
#include <vector>

#include "latnav/core/Expected.hpp"
#include "latnav/perception/GroundProjection.hpp"

namespace latnav::perception {

//! A camera file: intrinsics, and what the projection and the keyframe list need to know.
struct CameraConfig {
  std::string file;  //!< where it was loaded from ("" when built in code)
  CameraIntrinsics intrinsics;
  std::optional<double> maxRange_m;    //!< [m] when the file gives one
  std::optional<CameraPose> mounting;  //!< the camera body's pose in the robot's base frame
};

//! A camera body pose composed from a robot's world pose and a mounting in the robot's frame:
//! R_world_camera = R_world_robot R_robot_camera, t = t_robot + R_world_robot t_mounting; angles
//! of the result in GroundProjection's roll-pitch-yaw convention (yaw in (-pi, pi]).
CameraPose composePose(const CameraPose& robotInWorld, const CameraPose& cameraInRobot);

//! One keyframe of a list.
struct KeyframeEntry {
  std::string image;                //!< the label image's path (resolved against the list's folder)
  CameraPose pose;                  //!< the camera body's world pose (mounting applied)
  std::optional<double> timestamp_s;  //!< [s]
  int line = 0;                     //!< line of the entry in the list file (1-based), for messages
  //! "file:line: keyframes[i]" for messages about this keyframe.
  std::string where;
};

struct KeyframeList {
  std::string file;
  std::string description;
  std::vector<KeyframeEntry> keyframes;
  //! What is odd but not wrong, one line each, naming file, line and key (a yaw beyond a full
  //! turn: an unwrapped heading, or degrees).
  std::vector<std::string> warnings;
};

core::Expected<CameraConfig> loadCameraConfig(const std::string& path);
//! From YAML text; `file` names it in messages.
core::Expected<CameraConfig> parseCameraConfig(const std::string& yamlText, const std::string& file);

//! Reads a keyframe list; images resolve against the list file's folder (absolute paths stay)
//! and must exist. `camera` supplies the mounting for robot poses.
core::Expected<KeyframeList> loadKeyframeList(const std::string& path, const CameraConfig& camera);
//! From YAML text; `file` names it in messages and `baseDir` resolves the images.
core::Expected<KeyframeList> parseKeyframeList(const std::string& yamlText, const std::string& file,
                                               const std::string& baseDir, const CameraConfig& camera);

//! A camera file's text (the format above) that parseCameraConfig reads back to the same values
//! (numbers with 17 significant digits); `comment` (may be empty) goes first as '#' lines.
std::string formatCameraConfig(const CameraConfig& camera, const std::string& comment = "");
//! A keyframe list's text: each entry's image as given (write it relative to the list's folder),
//! its pose as `camera:` (the world pose, no mounting needed) and its timestamp when it has one.
//! parseKeyframeList reads it back to the same poses and times.
std::string formatKeyframeList(const KeyframeList& list, const std::string& comment = "");

}  // namespace latnav::perception
