#pragma once
//! Vehicle: what the planner needs to know about a robot: its footprint (a convex polygon in the
//! base frame), drive type, kinematic limits, wheel geometry and sensor mounts. Built from a URDF
//! (UrdfModel.hpp) plus a limits YAML that says what a URDF cannot (drive type, limits, sensors).
//!
//!   Expected<Vehicle> v = loadVehicle("husky.urdf");          // reads husky.limits.yaml beside it
//!   if (!v) { std::cerr << v.error().message << "\n"; return 2; }
//!   GeneratorParams p = generatorParamsFor(*v, GeneratorParams{});  // see PrimitiveGenerator.hpp
//!
//! Limits YAML (every key strict: unknown keys, wrong types and out-of-range values are errors that
//! name the file, line and key, the expected and the actual value):
//!   drive: skid_steer              # differential | skid_steer | ackermann (required)
//!   base_frame: base_link          # optional: the URDF link the footprint is expressed in (default: root)
//!   min_turning_radius_m: 0.0      # optional, [0, 1000]; ackermann default: wheelbase / tan(max_steering_angle_rad)
//!   max_steering_angle_rad: 0.7    # optional (ackermann), (0, pi/2); default: the steering joints' limits
//!   max_speed_mps: 1.0             # optional, > 0
//!   reverse_allowed: true          # optional (default true)
//!   turn_in_place_allowed: true    # optional (default: true unless ackermann; ackermann cannot)
//!   wheelbase_m: 0.5               # optional overrides of what the wheel joints give, (0, 1000]
//!   track_m: 0.55                  #   (0, 1000]
//!   sensors:                       # optional; without it, links named *lidar*, *laser*, *scan*,
//!     - name: front_lidar          #   *velodyne* (lidar) and *camera* (camera) are the sensors
//!       type: lidar                # lidar | camera
//!       frame: base_link           # optional: a URDF link (default: the base frame)
//!       pose: {x: 0.3, y: 0, z: 0.4, roll: 0, pitch: 0, yaw: 0}   # optional offset in that frame:
//!                                  #   x, y, z in [-1000, 1000] m, angles finite [rad]
//!
//! Size bound (kMaxVehicleExtent_m, 1000 m): the footprint, every wheel and every sensor mount must
//! lie within 1000 m of the base frame along each of x, y and z, with finite coordinates and angles
//! (a corrupted number or millimetres read as metres is refused rather than drawn or planned with).
//! A mount out of bounds names the URDF joint that puts it there, or the limits file's sensor pose.
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "latnav/core/Expected.hpp"
#include "latnav/core/Polygon.hpp"
#include "latnav/primitives/Feasibility.hpp"
#include "latnav/primitives/PrimitiveGenerator.hpp"

namespace latnav::primitives {

//! How far from the base frame [m] the footprint, the wheels and the sensor mounts may reach.
inline constexpr double kMaxVehicleExtent_m = 1000.0;

enum class DriveType { Differential, SkidSteer, Ackermann };
//! "differential", "skid_steer", "ackermann".
const char* toString(DriveType drive);
//! Inverse of toString; the error lists the valid names.
core::Expected<DriveType> parseDriveType(std::string_view name);

//! A rigid pose in 3D [m, rad]: rotation R = Rz(yaw) Ry(pitch) Rx(roll) (URDF's rpy), then translation.
struct Pose3 {
  double x = 0, y = 0, z = 0;
  double roll = 0, pitch = 0, yaw = 0;
};

enum class SensorType { Lidar, Camera };
const char* toString(SensorType type);  //!< "lidar", "camera"

struct SensorMount {
  std::string name;
  SensorType type = SensorType::Lidar;
  std::string frame;  //!< the URDF link it hangs from
  Pose3 pose;         //!< the sensor frame in the vehicle's base frame
};

//! A sensor as the limits YAML declares it, before it is resolved against the URDF.
struct SensorSpec {
  std::string name;
  SensorType type = SensorType::Lidar;
  std::string frame;  //!< empty: the base frame
  Pose3 offset;       //!< in `frame`
  int line = 0;       //!< where it was declared, for messages
};

//! The limits YAML, as read (see the header comment).
struct VehicleConfig {
  DriveType drive = DriveType::Differential;
  std::string baseFrame;
  std::optional<double> minTurningRadius_m;
  std::optional<double> maxSteeringAngle_rad;
  double maxSpeed_mps = 1.0;
  bool reverseAllowed = true;
  std::optional<bool> turnInPlaceAllowed;
  std::optional<double> wheelbase_m;
  std::optional<double> track_m;
  std::optional<std::vector<SensorSpec>> sensors;  //!< absent: sensors found by link name
  std::string source;                              //!< the file, for messages
};

//! Parses limits YAML text; errors start with `source` and the line.
core::Expected<VehicleConfig> parseVehicleConfig(const std::string& text, const std::string& source);
core::Expected<VehicleConfig> readVehicleConfig(const std::string& path);
//! ROBOT.limits.yaml beside ROBOT.urdf (the extension .urdf replaced; other names get it appended).
std::string defaultLimitsPath(const std::string& urdfPath);

struct Wheel {
  std::string joint;         //!< the wheel's rotation joint
  core::Point2 position;     //!< wheel centre in the base frame (z dropped) [m]
  double radius_m = 0.0;     //!< from the wheel link's cylinder or sphere; 0 when unknown
  bool steered = false;      //!< below a steering (vertical-axis revolute) joint
};

struct DriveLimits {
  double minTurningRadius_m = 0.0;    //!< [m]; 0: any curvature (turns in place for differential)
  double maxSteeringAngle_rad = 0.0;  //!< ackermann [rad]; 0 otherwise
  double maxSpeed_mps = 1.0;          //!< [m/s]
  bool reverseAllowed = true;
  bool turnInPlaceAllowed = true;
};

struct Vehicle {
  std::string name;                //!< the URDF robot name
  std::string baseFrame;           //!< the link the footprint and mounts are expressed in
  core::Polygon footprint;         //!< convex, counter-clockwise, base frame [m]
  DriveType drive = DriveType::Differential;
  DriveLimits limits;
  double wheelbase_m = 0.0;        //!< front to rear axle [m]; 0 for a single axle
  double track_m = 0.0;            //!< left to right wheel centres [m]
  double wheelRadius_m = 0.0;      //!< largest wheel radius [m]; 0 when unknown
  std::vector<Wheel> wheels;
  std::vector<SensorMount> sensors;
  std::vector<std::string> warnings;  //!< e.g. a collision mesh that could not be read
  std::string urdfPath, limitsPath;   //!< limitsPath empty when no limits file was used

  //! Footprint extent along x and y of the base frame [m].
  double length_m() const;
  double width_m() const;
  //! The limits the feasibility checks use: turning radius, reverse, turn in place.
  VehicleLimits feasibilityLimits() const;
};

//! Generator parameters for this vehicle, other fields taken from `base`: differential and skid
//! steer drive with turn in place -> Differential, without -> DifferentialNoTurnInPlace; ackermann
//! -> ReedsShepp when it may reverse, else CarForward. The turning radius is the vehicle's minimum
//! turning radius when it has one (> 0), else base.turningRadius_m.
GeneratorParams generatorParamsFor(const Vehicle& vehicle, const GeneratorParams& base);

//! generatePrimitives() for the vehicle; a differential vehicle that may not reverse loses the
//! reverse primitives the Differential model has. The set's source names the vehicle.
core::Expected<MotionPrimitiveSet> generateVehiclePrimitives(const Vehicle& vehicle, const GeneratorParams& base);

//! Reads the URDF (urdfdom) and the limits YAML: `limitsPath` empty means defaultLimitsPath(urdf)
//! if that file exists; without one, the drive is inferred from the wheels (steering joints:
//! ackermann; two wheels: differential; more: skid_steer) and a warning says so.
core::Expected<Vehicle> loadVehicle(const std::string& urdfPath, const std::string& limitsPath = "");
//! The same with limits already parsed (e.g. written inline in a profile: parseVehicleConfig).
core::Expected<Vehicle> loadVehicle(const std::string& urdfPath, const VehicleConfig& limits);

}  // namespace latnav::primitives
