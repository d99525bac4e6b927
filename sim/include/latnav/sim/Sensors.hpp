#pragma once
//! Sensors: the simulator's LiDAR and camera (../shared/DESIGN.md, "Simulation"). A planar laser
//! is ray-cast through the World's terrain raster (noise, maximum range, dropouts, partially
//! transparent trees) and delivers io::LaserScan, what the log-odds layer consumes; a
//! pinhole camera renders the ground-truth terrain labels (boundary blur, a confusion matrix)
//! and delivers perception::LabelImage, what GroundProjection consumes. A SensorRig mounts both on
//! the robot and senseAlong logs them along a driven trajectory.
//!
//!   std::mt19937_64 rng(42);
//!   LaserScan scan = simulateScan(world, {5.0, 3.0, 0.0}, LidarParams{}, rng).value();
//!   LabelImage labels = renderLabels(world, {5.0, 3.0, 1.2, 0.0, 0.35, 0.0}, CameraSimParams{}, rng).value();
//!   SensorLog log = senseAlong(world, poses, times, SensorRig{}, rng).value();
//!   auto obstacle = perception::obstacleFromScans(log.scans, world.geometry()).value();
//!   auto proj = perception::GroundProjection::create(grid, rig.camera.intrinsics, simTerrainClasses()).value();
//!
//! Label vocabulary: the camera's label id of a pixel IS the Terrain value (Terrain.hpp's enum:
//! grass 0, paved 1, gravel 2, dirt 3, building 4, tree 5, obstacle 6); pixels that see no
//! ground (at or above the horizon, beyond the camera's range, off the map) are kVoidLabel,
//! LabelImage::kUnlabelled, which every TerrainClassTable maps to no class, so they vote nothing.
//! simTerrainClasses() maps the ids to latnav's terrain features.
//!
//! Determinism: every random draw comes from the caller's std::mt19937_64, in a fixed order (per
//! beam: dropout, tree cells in the order crossed, noise; per pixel: blur, confusion), so the
//! same seed gives bit-identical output.
#include <array>
#include <cstdint>
#include <optional>
#include <random>
#include <utility>
#include <vector>

#include "latnav/core/Expected.hpp"
#include "latnav/core/Pose2.hpp"
#include "latnav/io/ScanLog.hpp"
#include "latnav/perception/GroundProjection.hpp"
#include "latnav/perception/LabelImage.hpp"
#include "latnav/sim/World.hpp"

namespace latnav::primitives {
struct Vehicle;
}

namespace latnav::sim {

// ---------------------------------------------------------------------------------------------
// LiDAR

//! A planar laser scanner. Beams are spread evenly over the field of view: a full circle
//! (fov_rad = 2 pi) has increment 2 pi / beams starting at -pi (no beam twice); a narrower fan
//! spans [-fov / 2, +fov / 2] with increment fov / (beams - 1) (one beam: straight ahead).
//! The sensor sits at the height of the world's obstacles: the world is a 2D raster, so every
//! solid cell is tall enough to be hit.
struct LidarParams {
  int beams = 360;                  //!< in [1, 100000]
  double fov_rad = core::kTwoPi;    //!< [rad] in (0, 2 pi]
  double rangeMax_m = 30.0;         //!< [m] finite, > 0; farther hits are no return
  double rangeNoise_m = 0.02;       //!< [m] Gaussian sigma added to every return, finite, >= 0
  double dropoutProbability = 0.01; //!< per beam, in [0, 1]: the beam gives no return (inf)
  //! Per tree cell crossed, in [0, 1]: the probability that the beam passes through the cell
  //! (vegetation is partially transparent); 1 - this is the probability it stops there.
  double treeTransparency = 0.6;

  //! The first invalid field: its name, what was expected and what was found.
  core::Status validate() const;
  //! Beam i's angle relative to the sensor's heading is angleMin() + i * angleIncrement() [rad].
  double angleMin() const;
  double angleIncrement() const;
};

//! One scan from `sensorPose` (the laser's world pose) at `time_s`, by exact grid traversal
//! (Amanatides-Woo) at the world's resolution. A beam ends in the first cell it enters that is a
//! building or an obstacle, or in a tree cell with probability 1 - treeTransparency per tree
//! cell; the range is the exact distance at which the beam enters that cell plus N(0, sigma^2),
//! clamped at 0. No return (inf): a dropout, a beam that leaves the map, a hit at or beyond
//! rangeMax_m (also after the noise). Fills time, pose, angles and rangeMax_m of the scan.
//! Errors: invalid params, a pose that is not finite, off the map or inside a solid cell (a
//! building, tree or obstacle; the error names the cell and its class).
core::Expected<io::LaserScan> simulateScan(const World& world, const core::Pose2& sensorPose,
                                                   const LidarParams& params, std::mt19937_64& rng,
                                                   double time_s = 0.0);

// ---------------------------------------------------------------------------------------------
// Camera

//! The label id of a pixel that sees no ground (LabelImage::kUnlabelled: votes for no class).
inline constexpr std::uint16_t kVoidLabel = perception::LabelImage::kUnlabelled;

//! confusion[true][reported] = P(reported | true); rows sum to 1.
using ConfusionMatrix = std::array<std::array<double, kTerrainCount>, kTerrainCount>;
//! The perfect segmenter.
ConfusionMatrix identityConfusion();

//! 160 x 120 px, fx = fy = 90 px, principal point centred (79.5, 59.5), no distortion.
perception::CameraIntrinsics defaultSimIntrinsics();

struct CameraSimParams {
  perception::CameraIntrinsics intrinsics = defaultSimIntrinsics();
  double maxRange_m = 15.0;  //!< [m] ground points farther from the camera are void; finite, > 0
  ConfusionMatrix confusion = identityConfusion();  //!< entries in [0, 1], rows sum to 1 (1e-9)
  //! [m] finite, >= 0. Each pixel reports the true class at a point drawn uniformly from the disc
  //! of this radius around its ground point (a point off the map: its own), so pixels within
  //! this distance of a class boundary may take the neighbour's label; 0: no blur.
  double boundaryBlur_m = 0.0;
  double rate_hz = 2.0;  //!< frames the camera delivers per second (senseAlong), finite, > 0

  //! The first invalid field (confusion: the row and column by class name), expected and found.
  core::Status validate() const;
};

//! A label image from a camera body pose (GroundProjection.hpp's frames and conventions: pitch
//! > 0 looks down). Per pixel: the ray through the pixel centre meets the ground z = 0 (the
//! world is flat: buildings, trees and obstacles render by their ground footprint); the true
//! class there, blurred (boundaryBlur_m), then the reported class drawn from the confusion row.
//! Void (kVoidLabel): at or above the horizon, farther than maxRange_m on the ground, off the
//! map. Errors: invalid params, a pose that is not finite or not above the ground (z <= 0).
core::Expected<perception::LabelImage> renderLabels(const World& world, const perception::CameraPose& cameraPose,
                                                    const CameraSimParams& params, std::mt19937_64& rng);

//! latnav's terrain features over the Terrain ids: classes (in index order) "road" (paved,
//! gravel, dirt), "grass", "building", "tree", "obstacle"; kVoidLabel votes nothing.
perception::TerrainClassTable simTerrainClasses();

// ---------------------------------------------------------------------------------------------
// Sensor rig and logging

struct SensorRig {
  LidarParams lidar;
  core::Pose2 lidarMount{};  //!< the laser's pose in the robot's base frame (planar)
  CameraSimParams camera;
  //! The camera body's pose in the base frame: 1.2 m up, looking 0.35 rad (20 degrees) down.
  perception::CameraPose cameraMount{0.0, 0.0, 1.2, 0.0, 0.35, 0.0};
  double lidarRate_hz = 10.0;     //!< scans per second, finite, > 0
  double keyframeTravel_m = 0.5;  //!< travel between camera keyframes [m], finite, >= 0

  //! The first invalid field of the rig or its sensors (prefixed lidar. / camera.).
  core::Status validate() const;
};

//! `defaults` with the mounts of the vehicle's first lidar and first camera (SensorMount.pose in
//! the base frame; the lidar keeps x, y, yaw). A vehicle without a sensor of a type keeps that
//! default mount.
SensorRig rigFor(const primitives::Vehicle& vehicle, const SensorRig& defaults);

//! The ground projection of the rig's camera on `grid`: its intrinsics and maximum range, the
//! simulator's terrain classes (simTerrainClasses). Errors: GroundProjection::create's.
core::Expected<perception::GroundProjection> groundProjectionFor(const core::GridGeometry& grid, const SensorRig& rig);

struct SensorLog {
  io::ScanLogData scans;  //!< source "simulated"; sensor poses = robot pose o lidarMount
  //! Label image and the camera body's world pose (robot pose o cameraMount).
  std::vector<std::pair<perception::LabelImage, perception::CameraPose>> keyframes;
  std::vector<double> keyframeTimes_s;  //!< one per keyframe [s]
};

//! Drives the rig along a trajectory (robot base poses at non-decreasing times). Scans: at the
//! first pose, then at the first pose at or after each further tick t0 + k / lidarRate_hz (one
//! scan per pose at most). Camera: frames at the first pose and at the ticks of camera.rate_hz;
//! each frame's pose is offered to a perception::KeyframePolicy(keyframeTravel_m), and the frames
//! it accepts are rendered as keyframes (the first, then one per keyframeTravel_m of travel).
//! Errors: invalid rig, poses and times of different lengths, times not finite or decreasing,
//! and simulateScan's / renderLabels' errors (naming the pose's index).
core::Expected<SensorLog> senseAlong(const World& world, const std::vector<core::Pose2>& robotPoses,
                                     const std::vector<double>& times, const SensorRig& rig,
                                     std::mt19937_64& rng);

//! The rig as a live sensor feed: the robot's pose at each control step in, the readings that are
//! due out, on senseAlong's schedule (a scan at the first pose and then at the first pose at or
//! after each lidar tick; camera frames at the camera's ticks, kept as keyframes by a
//! perception::KeyframePolicy). senseAlong(poses, times) gives exactly what feeding the same poses
//! and times to sense() one by one gives. A pose on solid or off-map terrain (the vehicle clipped
//! an obstacle) senses nothing: a sensor cannot sit inside a wall.
//!
//!   SensorStream sensors = SensorStream::create(rig).value();
//!   for (each control step) {
//!     auto r = sensors.sense(world, pose, t, rng).value();
//!     if (r.scan) navigator.addScan(*r.scan);
//!     if (r.keyframe) navigator.addLabelImage(r.keyframe->first, r.keyframe->second);
//!   }
class SensorStream {
 public:
  struct Reading {
    std::optional<io::LaserScan> scan;
    std::optional<std::pair<perception::LabelImage, perception::CameraPose>> keyframe;
  };
  //! Error: an invalid rig.
  static core::Expected<SensorStream> create(const SensorRig& rig);
  //! Times must be finite and non-decreasing (the first call starts both clocks). Errors:
  //! non-finite pose or time, time going back, and the sensors' own errors.
  core::Expected<Reading> sense(const World& world, const core::Pose2& robotPose, double time_s, std::mt19937_64& rng);
  //! As sense(), but a pose that is off the map or on solid terrain is an error (senseAlong's rule).
  core::Expected<Reading> senseStrict(const World& world, const core::Pose2& robotPose, double time_s,
                                      std::mt19937_64& rng);
  std::size_t scanCount() const { return scans_; }
  std::size_t keyframeCount() const { return keyframes_; }

 private:
  SensorStream() = default;
  core::Expected<Reading> senseImpl(const World& world, const core::Pose2& robotPose, double time_s,
                                    std::mt19937_64& rng, bool skipSolid);
  SensorRig rig_;
  double lidarPeriod_s_ = 0.1, cameraPeriod_s_ = 0.5;
  std::optional<double> t0_, last_;
  long long nextLidar_ = 0, nextCamera_ = 0;
  perception::KeyframePolicy policy_;
  std::size_t scans_ = 0, keyframes_ = 0;
};

}  // namespace latnav::sim
