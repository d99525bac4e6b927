// latnav map build and features build: log-odds maps from laser logs, point clouds and bags, and
// a behaviour's feature stack from its sources (maps, laser logs, label images, masks, intel).
#include "MapCommands.hpp"

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <opencv2/core/utils/logger.hpp>

#include <algorithm>
#include <string_view>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "latnav/baselines/OmplPlanner.hpp"
#include "latnav/core/Progress.hpp"
#include "latnav/core/Log.hpp"
#include "latnav/core/Trajectory.hpp"
#include "latnav/core/Version.hpp"
#include "latnav/perception/CameraConfig.hpp"
#include "latnav/perception/FeatureSources.hpp"
#include "latnav/perception/FeatureAssembly.hpp"
#include "latnav/perception/FeatureStack.hpp"
#include "latnav/perception/Intel.hpp"
#include "latnav/io/LayerStack.hpp"
#include "latnav/perception/LiveFeatures.hpp"
#include "latnav/perception/MapBuild.hpp"
#include "latnav/io/PcdFile.hpp"
#include "latnav/io/RosMap.hpp"
#include "latnav/lattice/LatticePlanner.hpp"
#include "latnav/lattice/PlanIO.hpp"
#include "latnav/lattice/SbplEnvironment.hpp"
#include "Bench.hpp"
#include "Demo.hpp"
#include "PlanImage.hpp"
#include "latnav/navstack/PlannerRegistry.hpp"
#include "latnav/navstack/Profile.hpp"
#include "latnav/primitives/CollisionChecker.hpp"
#include "latnav/primitives/Feasibility.hpp"
#include "latnav/primitives/Nav2LatticeFormat.hpp"
#include "latnav/primitives/PrimitiveGenerator.hpp"
#include "latnav/primitives/Vehicle.hpp"
#include "VehicleImage.hpp"
#include "latnav/core/Gps.hpp"
#include "latnav/learn/Behaviour.hpp"
#include "latnav/learn/SiteFeatures.hpp"
#ifdef LATNAV_WITH_ROSBAG
#include "latnav/io/RosBag.hpp"
#endif
#include "BagCommands.hpp"
#include "CliSupport.hpp"
#include "CostmapCommands.hpp"
#include "LearnCommands.hpp"
#include "SimCommands.hpp"
#include "SweepCommands.hpp"


namespace latnav::app {
namespace {

using json = nlohmann::json;

// A laser log given as a file (--scans) or as a ROS 1 bag's LaserScan and Odometry topics (--bag).
struct ScanSource {
  std::vector<std::string> scans;  //!< laser logs, fused in the order given
  std::string bag, scanTopic = "/scan", odomTopic = "/odom", sensorOffset = "0,0,0";
  std::string cloudTopic;      //!< map build --bag: a PointCloud2 topic as well ("" none)
  double sensorHeight = 0.0;   //!< the cloud sensor's height [m]
  bool given() const { return !scans.empty() || !bag.empty(); }
  //! What messages and metadata call it.
  std::string label() const {
    std::string files;
    for (const std::string& f : scans) files += (files.empty() ? "" : " + ") + f;
    return !scans.empty() ? files : bag + " (" + scanTopic + ", " + odomTopic + ")";
  }
};

void addBagOptions(CLI::App* cmd, ScanSource& s) {
  cmd->add_option("--bag", s.bag,
                  "ROS 1 bag instead of --scans: its LaserScan topic, each scan at the odometry pose interpolated to "
                  "its time (as latnav bag scans)");
  cmd->add_option("--scan-topic", s.scanTopic, "with --bag: sensor_msgs/LaserScan topic")->capture_default_str();
  cmd->add_option("--odom-topic", s.odomTopic, "with --bag: nav_msgs/Odometry or sensor_msgs/NavSatFix topic")
      ->capture_default_str();
  cmd->add_option("--sensor-offset", s.sensorOffset, "with --bag: laser pose in the robot frame: x,y,theta [m, m, rad]")
      ->capture_default_str();
}

core::Expected<io::ScanLogData> readScanSource(const ScanSource& s, const io::CarmenReadOptions& options) {
  if (!s.scans.empty() && !s.bag.empty())
    return core::makeError("--scans and --bag: expected one laser source, got both");
  if (s.bag.empty()) return io::readScanLogs(s.scans, options);
#ifdef LATNAV_WITH_ROSBAG
  auto offset = parsePose("--sensor-offset", s.sensorOffset);
  if (!offset) return offset.error();
  io::BagScanOptions bo;
  bo.scanTopic = s.scanTopic;
  bo.odomTopic = s.odomTopic;
  bo.sensorOffset = *offset;
  auto log = io::readBagScans(s.bag, bo);
  if (!log) return log.error();
  if (options.maxRange_m > 0)
    for (auto& scan : log->scans) scan.rangeMax_m = options.maxRange_m;
  return log;
#else
  return core::makeError("--bag: this latnav was built without ROS bag support (LATNAV_WITH_ROSBAG off)");
#endif
}

struct MapBuildOptions {
  ScanSource source;
  std::string out, png;
  std::vector<std::string> clouds;  // PCD files
  double resolution = 0.05, maxRange = 0.0, clearingRange = 10.0, padding = 1.0;
};

//! The laser log and grid options map build and features build share: the message for the first
//! that is out of range, or nothing.
std::optional<std::string> badLogGridOption(double resolution, double maxRange, double clearingRange, double padding) {
  if (!(resolution > 0) || !std::isfinite(resolution))
    return "--resolution: expected a cell size in metres > 0, got " + std::to_string(resolution);
  if (!(maxRange >= 0) || !std::isfinite(maxRange))
    return "--max-range: expected a range in metres > 0 (0: the log's), got " + std::to_string(maxRange);
  if (!(clearingRange >= 0) || !std::isfinite(clearingRange))
    return "--clearing-range: expected a range in metres >= 0, got " + std::to_string(clearingRange);
  if (!(padding >= 0) || !std::isfinite(padding))
    return "--padding: expected a margin in metres >= 0, got " + std::to_string(padding);
  return std::nullopt;
}

// latnav map build: a laser log and/or point clouds into a log-odds map, written as ROS YAML +
// PGM (and a PNG).
int runMapBuild(const MapBuildOptions& o, bool jsonOut) {
  if (!o.source.given() && o.clouds.empty())
    return fail("map build: expected a laser log (--scans LOG or --bag B.bag) and/or point clouds (--clouds A.pcd ...)");
  if (auto bad = badLogGridOption(o.resolution, o.maxRange, o.clearingRange, o.padding)) return fail(*bad);
  io::CarmenReadOptions readOptions;
  readOptions.maxRange_m = o.maxRange;
  io::ScanLogData noScans;
  const bool scanTopic = o.source.bag.empty() || !o.source.scanTopic.empty();
  auto log = !o.source.given() || !scanTopic ? core::Expected<io::ScanLogData>(noScans)
                                             : readScanSource(o.source, readOptions);
  if (!log) return fail(log.error().message);
  std::vector<io::PcdCloud> clouds;
  std::size_t cloudPoints = 0, skippedPoints = 0;
  if (!o.source.cloudTopic.empty()) {
    if (o.source.bag.empty()) return fail("--cloud-topic needs --bag B.bag");
#ifdef LATNAV_WITH_ROSBAG
    auto offset = parsePose("--sensor-offset", o.source.sensorOffset);
    if (!offset) return fail(offset.error().message);
    io::BagCloudOptions bo;
    bo.cloudTopic = o.source.cloudTopic;
    bo.odomTopic = o.source.odomTopic;
    bo.sensorOffset = *offset;
    bo.sensorHeight_m = o.source.sensorHeight;
    auto bagClouds = io::readBagClouds(o.source.bag, bo);
    if (!bagClouds) return fail(bagClouds.error().message);
    for (auto& c : *bagClouds) {
      cloudPoints += c.cloud.points.size();
      skippedPoints += c.skippedPoints;
      clouds.push_back(std::move(c));
    }
#else
    return fail("--cloud-topic: this latnav was built without ROS bag support (LATNAV_WITH_ROSBAG off)");
#endif
  }
  for (const std::string& file : o.clouds) {
    auto cloud = io::readPcd(file);
    if (!cloud) return fail("--clouds: " + cloud.error().message);
    cloudPoints += cloud->cloud.points.size();
    skippedPoints += cloud->skippedPoints;
    clouds.push_back(std::move(*cloud));
  }
  const std::string source =
      o.source.given() && scanTopic
          ? log->source
          : (clouds.size() == 1 ? clouds[0].source
                                : std::to_string(clouds.size()) + " point clouds" +
                                      (o.source.cloudTopic.empty() ? "" : " (" + o.source.bag + ", " + o.source.cloudTopic + ")"));
  perception::MapBuildParams params;
  params.resolution_m = o.resolution;
  params.padding_m = o.padding;
  params.layer.clearingRange_m = o.clearingRange;
  if (o.maxRange > 0) params.layer.maxRange_m = o.maxRange;
  const auto t0 = std::chrono::steady_clock::now();
  auto layer = perception::buildMap(*log, clouds, params);
  if (!layer) return fail(layer.error().message);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (auto s = perception::writeMapYaml(**layer, o.out, params); !s) return fail(s.error().message);
  if (!o.png.empty())
    if (auto s = perception::writeMapPng(**layer, o.png, params); !s) return fail(s.error().message);
  const perception::MapStats st = perception::computeMapStats(**layer, params.freeLogOdds);
  const auto& g = (*layer)->geometry();
  const std::string pgm = std::filesystem::path(o.out).replace_extension(".pgm").string();
  if (jsonOut) {
    printJson(json{{"source", source},
                      {"scans", log->scans.size()},
                      {"clouds", clouds.size()},
                      {"cloud_points", cloudPoints},
                      {"cloud_points_skipped", skippedPoints},
                      {"beams", (*layer)->counters().beams},
                      {"cell_visits", (*layer)->counters().cellVisits},
                      {"width", g.width},
                      {"height", g.height},
                      {"resolution_m", g.resolution_m},
                      {"origin", {g.origin.x, g.origin.y}},
                      {"occupied", st.occupied},
                      {"free", st.free},
                      {"unknown", st.unknown},
                      {"hit_cells", st.hitCells},
                      {"contradicted_hit_cells", st.contradictedHitCells},
                      {"largest_free_component", st.largestFreeComponent},
                      {"seconds", seconds},
                      {"yaml", o.out},
                      {"pgm", pgm},
                      {"png", o.png}});
    return kExitOk;
  }
  std::cout << source << ": " << log->scans.size() << " scans";
  if (!clouds.empty())
    std::cout << ", " << clouds.size() << " point clouds (" << cloudPoints << " points, " << skippedPoints
              << " NaN points skipped)";
  std::cout << ", " << (*layer)->counters().beams << " beams -> "
            << g.width << " x " << g.height << " cells at " << g.resolution_m << " m, origin (" << g.origin.x << ", "
            << g.origin.y << ")\n  occupied " << st.occupied << ", free " << st.free << ", unknown " << st.unknown
            << "; largest free region " << 100.0 * st.largestFreeComponentFraction() << " % of the free cells; "
            << 100.0 * st.contradictedFraction() << " % of the hit cells seen through\n  integrated in " << seconds
            << " s; wrote " << o.out << " + " << pgm << (o.png.empty() ? "" : ", " + o.png) << "\n";
  return kExitOk;
}

//! features build warns when at least this share of the labelled ground pixels lies beyond the
//! camera's range (TerrainMaps::beyondRangeShare): the range, not the images, bounds the view.
constexpr double kRangeCutWarnShare = 0.1;

//! The layer `features build` writes beside the features: the winning terrain class per cell.

struct FeaturesBuildOptions {
  std::string set, stack, intel, out, png;
  std::vector<std::string> maps;   // "map.yaml[:name]"
  std::vector<std::string> masks;  // "mask.png[:name]"
  std::string grid;                // "width,height,resolution,origin_x,origin_y"
  // Obstacle from a laser log.
  ScanSource source;
  double resolution = 0.25, maxRange = 0.0, clearingRange = 10.0, padding = 1.0;
  double obstacleLogOdds = costlayers::LogOddsLayer::Params{}.occupiedLogOdds;
  // Terrain from label images: files (--camera, --keyframes) or a bag's topics (--bag --image-topic).
  std::string camera, classes, colours;
  std::vector<std::string> keyframes;  // keyframe lists, projected in order (one camera)
  std::string imageTopic, cameraInfoTopic = "/camera_info", cameraMount = "0,0,0,0,0,0";
  double cameraMaxRange = 0.0;  // [m] with --image-topic; 0: GroundProjection's default
  bool scanTopicGiven = false;  // --scan-topic on the command line (with --image-topic: read scans too)
  // Camera classes fused into `obstacle` (the navigator's rule, perception::LiveFeatures).
  std::vector<std::string> solidClasses = perception::LiveFeaturesOptions{}.solidClasses;
  bool noSolidFusion = false;
  bool missingEmpty = false;
  int threads = 0;
  int pngScale = 0;  // 0: the smallest whole scale that makes the longer side at least 600 px
};

// "path[:name]" (a colon followed by no '/' names the map); name defaults to the file's stem.
core::Expected<std::pair<std::string, std::string>> splitNamedPath(const std::string& option, const std::string& spec,
                                                                   const char* form) {
  std::string path = spec, name;
  if (const auto colon = spec.rfind(':'); colon != std::string::npos && spec.find('/', colon) == std::string::npos) {
    path = spec.substr(0, colon);
    name = spec.substr(colon + 1);
  }
  if (path.empty()) return core::makeError(option + ": expected " + form + ", got '" + spec + "'");
  if (name.empty()) name = std::filesystem::path(path).stem().string();
  return std::make_pair(path, name);
}

// "width,height,resolution,origin_x,origin_y" -> a grid geometry.
core::Expected<core::GridGeometry> parseGrid(const std::string& text) {
  std::vector<double> v;
  std::stringstream ss(text);
  std::string item;
  const std::string expected = "--grid: expected width,height,resolution,origin_x,origin_y (cells, cells, m/cell, m, m)";
  while (std::getline(ss, item, ',')) {
    try {
      std::size_t used = 0;
      v.push_back(std::stod(item, &used));
      if (used != item.size()) throw std::invalid_argument(item);
    } catch (const std::exception&) {
      return core::makeError(expected + ", got '" + text + "'");
    }
  }
  if (v.size() != 5) return core::makeError(expected + ", got '" + text + "'");
  for (double x : v)
    if (!std::isfinite(x)) return core::makeError(expected + " (finite numbers), got '" + text + "'");
  if (v[0] < 1 || v[1] < 1 || v[0] != std::floor(v[0]) || v[1] != std::floor(v[1]) || v[0] > 100000 || v[1] > 100000)
    return core::makeError(expected + ": width and height whole numbers of cells in [1, 100000], got '" + text + "'");
  if (!(v[2] > 0)) return core::makeError(expected + ": resolution > 0, got '" + text + "'");
  return core::GridGeometry{static_cast<int>(v[0]), static_cast<int>(v[1]), v[2], {v[3], v[4]}};
}

// "x,y,z,roll,pitch,yaw" [m, rad] -> the camera body's pose in the robot frame (camera.yaml's mounting).
core::Expected<perception::CameraPose> parseCameraMount(const std::string& text) {
  const std::string expected =
      "--camera-mount: expected x,y,z,roll,pitch,yaw (the camera body in the robot frame, m and rad, as camera.yaml's "
      "mounting)";
  const auto numbers = app::numberList(text);
  if (!numbers || numbers->size() != 6) return core::makeError(expected + ", got '" + text + "'");
  const std::vector<double>& v = *numbers;
  for (std::size_t i = 0; i < v.size(); ++i)
    if (!std::isfinite(v[i]) || (i < 3 && std::abs(v[i]) > 1000.0))
      return core::makeError(expected + " (finite; x, y, z within 1000 m), got '" + text + "'");
  const char* angleNames[] = {"roll", "pitch", "yaw"};
  for (std::size_t i = 3; i < 6; ++i)
    if (std::abs(v[i]) > 2.0 * core::kPi + 1e-9)
      return core::makeError("--camera-mount: " + std::string(angleNames[i - 3]) +
                             ": expected an angle in radians within +-2 pi (6.283), got " + core::formatG(v[i]) +
                             " in '" + text + "': it looks like degrees (" + core::formatG(v[i]) + " deg = " +
                             core::formatG(v[i] * core::kPi / 180.0) + " rad)");
  return perception::CameraPose{v[0], v[1], v[2], v[3], v[4], v[5]};
}

// ---- latnav features build: binary maps from their sources (ROS maps, a layer stack's layers, a
// laser log, label images through a camera and keyframes, mask images, intel) into a feature stack
// of a behaviour's feature set, written as a layer stack (and a colour picture). ----

//! What features build learned from its sources besides the maps themselves: for the summary, the
//! JSON result and the stack's metadata.
struct FeaturesBuildTally {
  std::size_t scanCount = 0;
  std::size_t labelledCells = 0, unknownPixels = 0, imagesOutside = 0;
  bool terrainLabelled = false;  // the stack gets the terrain_label layer
  std::size_t keyframesOffGrid = 0;
  // What the terrain maps' sources are called in messages and metadata.
  std::string keyframeFiles, terrainFrom;
  std::vector<std::string> unusedClasses;  // terrain classes in no map of the set (warned about)
  double beyondRangeShare = 0.0;           // of the labelled ground pixels, beyond the camera's range
  std::vector<std::string> maskNames, intelFeatures;
};

//! The laser log features build reads: --scans, or the bag's scan topic (with --image-topic only
//! when --scan-topic is given; --scan-topic '' reads no scans).
ScanSource featuresLaser(const FeaturesBuildOptions& o) {
  ScanSource laser = o.source;
  if (!laser.bag.empty() && (laser.scanTopic.empty() || (!o.imageTopic.empty() && !o.scanTopicGiven))) laser.bag.clear();
  return laser;
}

//! The message for the first option of features build that is missing, out of range or in
//! conflict with another, or nothing.
std::optional<std::string> badFeaturesBuildOption(const FeaturesBuildOptions& o, const ScanSource& laser) {
  const bool bagImages = !o.imageTopic.empty();
  if (o.maps.empty() && o.stack.empty() && !laser.given() && o.keyframes.empty() && !bagImages && o.masks.empty() &&
      o.intel.empty())
    return "features build: give the sources of the binary maps: --maps map.yaml[:name], --stack folder, "
           "--scans LOG (or --bag B), --camera C --keyframes K --classes T (or --bag B --image-topic I "
           "--classes T), --masks mask.png[:name] and/or --intel zones.yaml";
  if (o.threads < 0)
    return "--threads: expected a number of threads >= 0 (0: all cores), got " + std::to_string(o.threads);
  if (bagImages && o.source.bag.empty())
    return "--image-topic needs --bag B.bag (the bag holding the label images, their CameraInfo and the "
           "trajectory topic --odom-topic)";
  if (bagImages && (!o.keyframes.empty() || !o.camera.empty()))
    return "--image-topic reads the label images and the camera from the bag: --camera and --keyframes are for "
           "label images as files; give one or the other";
  if (bagImages && o.classes.empty())
    return "--image-topic needs --classes terrain_classes.yaml (segmenter labels -> terrain classes)";
  if (!bagImages && (o.cameraInfoTopic != "/camera_info" || o.cameraMount != "0,0,0,0,0,0" || o.cameraMaxRange != 0.0))
    return "--camera-info-topic, --camera-mount and --camera-max-range go with --bag B --image-topic I";
  if (!(o.cameraMaxRange >= 0) || !std::isfinite(o.cameraMaxRange))
    return "--camera-max-range: expected a range in metres > 0 (0: the default, " +
           core::formatG(perception::GroundProjectionParams{}.maxRange_m) + " m), got " +
           std::to_string(o.cameraMaxRange);
  if (!o.keyframes.empty() && (o.camera.empty() || o.classes.empty()))
    return "--keyframes needs --camera camera.yaml and --classes terrain_classes.yaml";
  if (o.keyframes.empty() && !bagImages && (!o.camera.empty() || !o.classes.empty() || !o.colours.empty()))
    return "--camera, --classes and --colours go with --keyframes K (the label images to project) or with "
           "--bag B --image-topic I";
  if (auto bad = badLogGridOption(o.resolution, o.maxRange, o.clearingRange, o.padding)) return bad;
  if (o.pngScale < 0 || o.pngScale > 64)
    return "--png-scale: expected pixels per cell in [1, 64], or 0 (automatic), got " + std::to_string(o.pngScale);
  if (!std::isfinite(o.obstacleLogOdds))
    return "--obstacle-log-odds: expected a finite log-odds threshold, got " + std::to_string(o.obstacleLogOdds);
  return std::nullopt;
}

//! The grid (--grid) and the maps given as maps: a layer stack's layers (--stack) and ROS maps (--maps).
core::Status addGivenMaps(const FeaturesBuildOptions& o, perception::FeatureAssembly& assembly) {
  if (!o.grid.empty()) {
    auto g = parseGrid(o.grid);
    if (!g) return g.error();
    assembly.setGeometry(*g, "--grid " + o.grid);
  }
  if (!o.stack.empty()) {
    auto in = io::readLayerStack(o.stack);
    if (!in) return in.error();
    for (const auto& l : in->layers())  // every layer: value >= 0.5 is present
      if (auto s = assembly.add(l.name, perception::binaryFromLayer(*in->find(l.name)), o.stack + " layer '" + l.name + "'");
          !s)
        return s.error();
  }
  for (const std::string& spec : o.maps) {
    auto named = splitNamedPath("--maps", spec, "map.yaml[:name]");
    if (!named) return named.error();
    const auto& [path, name] = *named;
    auto ros = io::readRosMap(path);
    if (!ros) return ros.error();
    core::Grid<std::uint8_t> grid = ros->occupiedMask();  // occupied = 1; free and unknown (NaN) = 0
    if (auto s = assembly.add(name, std::move(grid), path); !s) return core::prefixed("--maps: ", s.error());
  }
  return core::Ok{};
}

//! `obstacle` from the laser log: the log-odds layer's thresholded occupancy (the log's poses and
//! beam ends fix the grid when nothing has).
core::Status addObstacleFromScans(const FeaturesBuildOptions& o, const ScanSource& laser,
                                  perception::FeatureAssembly& assembly, std::size_t& scanCount) {
  io::CarmenReadOptions readOptions;
  readOptions.maxRange_m = o.maxRange;
  auto log = readScanSource(laser, readOptions);
  if (!log) return log.error();
  if (log->scans.empty())
    return core::makeError("--scans " + laser.label() + ": no laser scans in the log (expected at least one scan)");
  scanCount = log->scans.size();
  perception::ObstacleFromScansParams sp;
  sp.layer.clearingRange_m = o.clearingRange;
  if (o.maxRange > 0) sp.layer.maxRange_m = o.maxRange;
  sp.layer.occupiedLogOdds = static_cast<float>(o.obstacleLogOdds);
  if (!assembly.geometry()) {
    perception::MapBuildParams bp;
    bp.resolution_m = o.resolution;
    bp.padding_m = o.padding;
    bp.layer = sp.layer;
    auto bounds = perception::mapBounds(*log, bp);
    if (!bounds) return bounds.error();
    assembly.setGeometry(*bounds, laser.label() + " (the poses and beam ends)");
  }
  auto obstacle = perception::obstacleFromScans(*log, *assembly.geometry(), sp);
  if (!obstacle) return obstacle.error();
  if (auto s = assembly.add("obstacle", std::move(*obstacle), laser.label()); !s)
    return core::prefixed("--scans: ", s.error());
  return core::Ok{};
}

//! "" when the assembly has its grid; else the message for `what`, which needs one.
std::string needGeometry(const perception::FeatureAssembly& assembly, const std::string& what) {
  return assembly.geometry() ? "" : what + " needs a grid: give --grid width,height,resolution,origin_x,origin_y, or a map "
                                "(--maps, --stack) or a laser log (--scans) to take it from";
}

//! Label images projected to the ground, with what the messages say about the camera's range.
struct ProjectedTerrain {
  perception::TerrainMaps terrain;
  std::optional<double> cameraRange;  // [m] the camera's own; none: GroundProjection's default
  std::size_t keyframeCount = 0;
  std::size_t unknownPixels = 0;
  std::string rangeHint;  // what raises the range
};

//! The terrain from a bag's label images (--bag --image-topic); counts the images outside the
//! trajectory's time span in `imagesOutside`.
core::Expected<ProjectedTerrain> terrainFromBag(const FeaturesBuildOptions& o, const core::GridGeometry& geometry,
                                                const perception::TerrainClassTable& classes,
                                                const perception::ColourTable* colours, std::size_t& imagesOutside) {
#ifdef LATNAV_WITH_ROSBAG
  auto mount = parseCameraMount(o.cameraMount);
  if (!mount) return mount.error();
  io::BagLabelImageOptions bo;
  bo.imageTopic = o.imageTopic;
  bo.cameraInfoTopic = o.cameraInfoTopic;
  bo.odomTopic = o.source.odomTopic;
  bo.cameraMount = *mount;
  bo.colours = colours;
  auto images = io::readBagLabelImages(o.source.bag, bo);
  if (!images) return images.error();
  imagesOutside = images->outsideTrajectory;
  if (images->keyframes.empty())
    return core::makeError("--image-topic: none of the " + std::to_string(images->images) + " images on " + o.imageTopic +
                           " in " + o.source.bag + " lies within the trajectory's time span (" + o.source.odomTopic +
                           ", " + core::formatG(images->trajectoryStart_s) + " to " +
                           core::formatG(images->trajectoryEnd_s) + " s)");
  if (imagesOutside > 0)
    core::logWarn("--image-topic: " + std::to_string(imagesOutside) + " of " + std::to_string(images->images) +
                  " images skipped: their stamps lie outside the trajectory's time span (" + o.source.odomTopic +
                  ", " + core::formatG(images->trajectoryStart_s) + " to " + core::formatG(images->trajectoryEnd_s) +
                  " s)");
  if (mount->z <= 0.0)
    core::logWarn("--camera-mount: the camera is at height " + core::formatG(mount->z) +
                  " m, not above the ground: it labels no cell; give its mounting in the robot frame, "
                  "x,y,z,roll,pitch,yaw");
  if (o.cameraMaxRange > 0) images->camera.maxRange_m = o.cameraMaxRange;
  auto terrain = perception::terrainFromLabelImages(geometry, images->camera, images->keyframes, classes);
  if (!terrain) return terrain.error();
  return ProjectedTerrain{std::move(*terrain), images->camera.maxRange_m, images->keyframes.size(),
                          images->unknownPixels, "--camera-max-range"};
#else
  (void)o, (void)geometry, (void)classes, (void)colours, (void)imagesOutside;
  return core::makeError("--image-topic: this latnav was built without ROS bag support (LATNAV_WITH_ROSBAG off)");
#endif
}

//! The terrain from label images as files: --camera and the keyframe lists (--keyframes, their
//! keyframes in the order given, each entry keeping its file:line).
core::Expected<ProjectedTerrain> terrainFromKeyframeFiles(const FeaturesBuildOptions& o, const core::GridGeometry& geometry,
                                                          const perception::TerrainClassTable& classes,
                                                          const perception::ColourTable* colours) {
  auto camera = perception::loadCameraConfig(o.camera);
  if (!camera) return camera.error();
  core::Expected<perception::KeyframeList> keyframes = core::makeError("no keyframe list");
  for (const std::string& file : o.keyframes) {
    auto list = perception::loadKeyframeList(file, *camera);
    if (!list) return list.error();
    for (const std::string& w : list->warnings) core::logWarn(w);
    if (!keyframes) {
      keyframes = std::move(*list);
      continue;
    }
    for (auto& k : list->keyframes) keyframes->keyframes.push_back(std::move(k));
  }
  auto terrain = perception::terrainFromKeyframes(geometry, *camera, *keyframes, classes, colours);
  if (!terrain) return terrain.error();
  const std::size_t unknownPixels = terrain->unknownPixels;
  return ProjectedTerrain{std::move(*terrain), camera->maxRange_m, keyframes->keyframes.size(), unknownPixels,
                          "max_range_m in " + o.camera};
}

//! What the projection saw (info), and warnings where the camera's range or the grid cut its view.
void reportTerrainView(const std::string& what, const ProjectedTerrain& p, const core::GridGeometry& gg) {
  const perception::TerrainMaps& terrain = p.terrain;
  const double range = p.cameraRange ? *p.cameraRange : perception::GroundProjectionParams{}.maxRange_m;
  core::logInfo(what + ": " + std::to_string(p.keyframeCount) + " keyframes, camera range " + core::formatG(range) +
                " m" + (p.cameraRange ? "" : " (the default: give " + p.rangeHint + ")") + ", " +
                std::to_string(terrain.labelledCells) + " of " + std::to_string(gg.cellCount()) + " cells labelled");
  if (const double cut = terrain.beyondRangeShare(); cut >= kRangeCutWarnShare)
    core::logWarn(what + ": " + core::formatG(std::round(100.0 * cut)) +
                  " % of the labelled ground pixels see the ground beyond the camera's range of " +
                  core::formatG(range) + " m" + (p.cameraRange ? "" : " (the default)") +
                  " and vote for no cell: the range cuts the view; to use them, raise it with " + p.rangeHint);
  const std::string extent = "[" + core::formatG(gg.origin.x) + ", " +
                             core::formatG(gg.origin.x + gg.width * gg.resolution_m) + "] x [" +
                             core::formatG(gg.origin.y) + ", " +
                             core::formatG(gg.origin.y + gg.height * gg.resolution_m) + "] m";
  if (terrain.keyframes > 0 && terrain.keyframesOffGrid == terrain.keyframes)
    core::logWarn(what + ": the grid misses the camera's view: no pixel of any of the " +
                  std::to_string(terrain.keyframes) + " keyframes lands on a cell of the grid (" + extent +
                  ", camera range " + core::formatG(range) + " m); check the keyframes' poses and the camera's "
                  "pitch (> 0 looks down) against the grid's origin and extent (--grid)");
  else if (terrain.keyframesOffGrid > 0)
    core::logWarn(what + ": " + std::to_string(terrain.keyframesOffGrid) + " of " + std::to_string(terrain.keyframes) +
                  " keyframes put no pixel on the grid (" + extent + "), first " + terrain.firstOffGrid +
                  "; their views lie outside it or above the horizon");
  else if (terrain.labelledCells == 0)
    core::logWarn(what + ": no cell of the grid got a label: the pixels in view vote for no class (every label "
                  "in view is ignored or unlabelled)");
}

//! The terrain class maps: label images (--keyframes, or a bag's --image-topic) projected to the
//! ground, joined to the assembly; warns about classes no map of the set uses.
core::Status addTerrain(const FeaturesBuildOptions& o, const perception::FeatureSet& set,
                        perception::FeatureAssembly& assembly, FeaturesBuildTally& tally) {
  const bool bagImages = !o.imageTopic.empty();
  const std::string what = bagImages ? "--image-topic" : "--keyframes";
  if (auto e = needGeometry(assembly, what); !e.empty()) return core::makeError(e);
  std::optional<perception::ColourTable> colours;
  if (!o.colours.empty()) {
    auto t = perception::readColourTable(o.colours);
    if (!t) return t.error();
    colours = std::move(*t);
  }
  auto classes = perception::readTerrainClassTable(o.classes, colours ? &*colours : nullptr);
  if (!classes) return classes.error();
  const core::GridGeometry& geometry = *assembly.geometry();
  auto projected = bagImages ? terrainFromBag(o, geometry, *classes, colours ? &*colours : nullptr, tally.imagesOutside)
                             : terrainFromKeyframeFiles(o, geometry, *classes, colours ? &*colours : nullptr);
  if (!projected) return projected.error();
  tally.unknownPixels = projected->unknownPixels;
  {
    std::string warning;
    if (auto s = perception::checkUnlistedLabels(projected->terrain, *classes, warning); !s) return s.error();
    if (!warning.empty()) core::logWarn(warning);
  }
  tally.labelledCells = projected->terrain.labelledCells;
  tally.terrainLabelled = true;
  tally.keyframesOffGrid = projected->terrain.keyframesOffGrid;
  tally.beyondRangeShare = projected->terrain.beyondRangeShare();
  reportTerrainView(what, *projected, geometry);
  perception::TerrainJoin join;
  join.solidClasses = o.noSolidFusion ? std::vector<std::string>{} : o.solidClasses;
  join.from = tally.terrainFrom;
  join.what = what;
  auto unused = assembly.addTerrain(std::move(projected->terrain), classes->classNames(), set, join);
  if (!unused) return unused.error();
  tally.unusedClasses = std::move(*unused);
  const std::vector<std::string>& unusedClasses = tally.unusedClasses;
  const auto sources = set.sources();
  if (!unusedClasses.empty()) {
    std::string names, used;
    for (const auto& n : unusedClasses) names += (names.empty() ? "" : ", ") + n;
    for (const auto& n : sources) used += (used.empty() ? "" : ", ") + n;
    core::logWarn(what + ": terrain " + (unusedClasses.size() == 1 ? "class " : "classes ") + names + " of " +
                  o.classes + " " + (unusedClasses.size() == 1 ? "is" : "are") + " in no map of the feature set " +
                  o.set + " (its maps: " + used + "), so no feature sees " +
                  (unusedClasses.size() == 1 ? "it" : "them") + " (the " + perception::kTerrainLabelLayer +
                  " layer keeps them); add them to the set's maps to use them");
  }
  return core::Ok{};
}

//! The mask images (--masks) and the intel's zones and shapes (--intel), on the assembly's grid.
core::Status addMasksAndIntel(const FeaturesBuildOptions& o, perception::FeatureAssembly& assembly,
                              FeaturesBuildTally& tally) {
  for (const std::string& spec : o.masks) {
    auto named = splitNamedPath("--masks", spec, "mask.png[:name]");
    if (!named) return named.error();
    const auto& [path, name] = *named;
    if (auto e = needGeometry(assembly, "--masks " + spec); !e.empty()) return core::makeError(e);
    auto mask = perception::readMaskImage(path, *assembly.geometry());
    if (!mask) return core::prefixed("--masks: ", mask.error());
    if (auto s = assembly.add(name, std::move(*mask), path); !s) return core::prefixed("--masks: ", s.error());
    tally.maskNames.push_back(name);
  }
  if (!o.intel.empty()) {
    if (auto e = needGeometry(assembly, "--intel"); !e.empty()) return core::makeError(e);
    auto intel = perception::loadIntel(o.intel);
    if (!intel) return intel.error();
    auto features = assembly.addIntel(*intel, o.intel);
    if (!features) return features.error();
    tally.intelFeatures = std::move(*features);
  }
  return core::Ok{};
}

//! Every binary map from the sources given, in order: given maps, the laser log, the label
//! images, masks, intel.
core::Status gatherBinaryMaps(const FeaturesBuildOptions& o, const ScanSource& laser, const perception::FeatureSet& set,
                              perception::FeatureAssembly& assembly, FeaturesBuildTally& tally) {
  if (auto s = addGivenMaps(o, assembly); !s) return s;
  if (laser.given())
    if (auto s = addObstacleFromScans(o, laser, assembly, tally.scanCount); !s) return s;
  for (const std::string& k : o.keyframes) tally.keyframeFiles += (tally.keyframeFiles.empty() ? "" : " + ") + k;
  tally.terrainFrom = !o.imageTopic.empty() ? o.source.bag + " (" + o.imageTopic + ")" : tally.keyframeFiles;
  if (!o.keyframes.empty() || !o.imageTopic.empty())
    if (auto s = addTerrain(o, set, assembly, tally); !s) return s;
  if (auto s = addMasksAndIntel(o, assembly, tally); !s) return s;
  if (assembly.maps().empty()) {
    if (!o.stack.empty()) return core::makeError("features build: " + o.stack + " has no layers to use as binary maps");
    return core::makeError("features build: no binary maps: the sources given (" +
                           std::string(o.intel.empty() ? "" : "--intel " + o.intel + " holds no zones or shapes; ") +
                           "expected at least one map from --stack, --scans, --camera, --masks or --intel)");
  }
  return core::Ok{};
}

//! The stack (with its sources in the metadata) to --out, and the set's maps, the intel's and the
//! masks as a colour picture to --png.
core::Status writeFeaturesOutputs(const FeaturesBuildOptions& o, const ScanSource& laser,
                                  const perception::FeatureSet& set, const perception::FeatureAssembly& assembly,
                                  perception::FeatureAssembly::Built& built, const FeaturesBuildTally& tally) {
  io::LayerStack* layers = &built.layers;
  layers->metadata["feature_set_file"] = o.set;
  if (!o.stack.empty()) layers->metadata["source_stack"] = o.stack;
  if (!o.intel.empty()) layers->metadata["intel"] = o.intel;
  if (laser.given()) layers->metadata["scans"] = laser.label();
  if (!o.keyframes.empty()) {
    layers->metadata["camera"] = o.camera;
    layers->metadata["keyframes"] = tally.keyframeFiles;
    layers->metadata["terrain_classes"] = o.classes;
  }
  if (!o.imageTopic.empty()) {
    layers->metadata["label_images"] = tally.terrainFrom;
    layers->metadata["camera"] = o.source.bag + " (" + o.cameraInfoTopic + ", mount " + o.cameraMount + ")";
    layers->metadata["trajectory"] = o.source.bag + " (" + o.source.odomTopic + ")";
    layers->metadata["terrain_classes"] = o.classes;
  }
  if (auto s = io::writeLayerStack(*layers, o.out); !s) return s;
  if (!o.png.empty()) {
    perception::BinaryMaps drawn;  // the set's maps, the intel's and the masks
    const std::vector<std::string> sources = set.sources();
    const auto listed = [](const std::vector<std::string>& v, const std::string& n) {
      return std::find(v.begin(), v.end(), n) != v.end();
    };
    for (const auto& [name, grid] : assembly.maps())
      if (listed(sources, name) || listed(tally.intelFeatures, name) || listed(tally.maskNames, name))
        drawn.emplace(name, grid);
    // Automatic scale: at least 600 px on the longer side (small sites are magnified), whole pixels per cell.
    const perception::FeatureStack& stack = built.stack;
    const int longer = std::max(stack.geometry().width, stack.geometry().height);
    const int scale = o.pngScale > 0 ? o.pngScale : std::max(1, (600 + longer - 1) / std::max(1, longer));
    if (auto s = perception::writeFeatureMapPng(drawn, o.png, scale); !s) return s;
  }
  return core::Ok{};
}

//! The result: with --json one document, else the summary (features, maps, terrain, time).
void reportFeaturesBuild(const FeaturesBuildOptions& o, const perception::FeatureSet& set,
                         const perception::FeatureAssembly& assembly, const perception::FeatureStack& stack,
                         const FeaturesBuildTally& tally, double seconds, bool jsonOut) {
  const auto& g = stack.geometry();
  json mapsJson = json::object();
  for (const auto& [name, from] : assembly.sources()) mapsJson[name] = {{"source", from}, {"cells", assembly.cellsSet(name)}};
  if (jsonOut) {
    printJson(json{{"feature_set", set.name},
                      {"features", stack.names()},
                      {"maps", mapsJson},
                      {"width", g.width},
                      {"height", g.height},
                      {"resolution_m", g.resolution_m},
                      {"origin", {g.origin.x, g.origin.y}},
                      {"geometry_from", assembly.geometryFrom()},
                      {"scans", tally.scanCount},
                      {"labelled_cells", tally.labelledCells},
                      {"unknown_pixels", tally.unknownPixels},
                      {"images_outside_trajectory", tally.imagesOutside},
                      {"keyframes_off_grid", tally.keyframesOffGrid},
                      {"beyond_range_share", tally.beyondRangeShare},
                      {"unused_terrain_classes", tally.unusedClasses},
                      {"label_layer", tally.terrainLabelled ? json(perception::kTerrainLabelLayer) : json(nullptr)},
                      {"seconds", seconds},
                      {"out", o.out},
                      {"png", o.png}});
    return;
  }
  std::cout << "feature set '" << set.name << "': " << stack.count() << " features on " << g.width << " x "
            << g.height << " cells at " << g.resolution_m << " m/cell (";
  for (std::size_t i = 0; i < stack.count(); ++i) std::cout << (i ? ", " : "") << stack.info()[i].name;
  std::cout << ")\n  maps:";
  for (const auto& [name, info] : mapsJson.items())
    std::cout << "\n    " << name << ": " << info["cells"].get<std::size_t>() << " cells from "
              << info["source"].get<std::string>();
  if (!o.keyframes.empty() || !o.imageTopic.empty())
    std::cout << "\n  terrain: " << tally.labelledCells << " cells labelled"
              << (tally.unknownPixels ? ", " + std::to_string(tally.unknownPixels) + " pixels of unknown colours" : "")
              << (tally.imagesOutside
                      ? ", " + std::to_string(tally.imagesOutside) + " images outside the trajectory's time span skipped"
                      : "")
              << "; layer " << perception::kTerrainLabelLayer << ": the terrain class per cell";
  std::cout << "\n  built in " << seconds << " s; wrote " << o.out << (o.png.empty() ? "" : " and " + o.png) << "\n";
}

int runFeaturesBuild(const FeaturesBuildOptions& o, bool jsonOut) {
  const ScanSource laser = featuresLaser(o);
  if (auto bad = badFeaturesBuildOption(o, laser)) return fail(*bad);
  // "built in" counts everything from here: reading the sources, the scans' integration, the
  // label images' projection and the stack's blur.
  const auto t0 = std::chrono::steady_clock::now();
  auto set = perception::FeatureSet::load(o.set);
  if (!set) return fail(set.error().message);
  // The maps, each with where it came from, on one grid (perception::FeatureAssembly).
  perception::FeatureAssembly assembly;
  FeaturesBuildTally tally;
  if (auto s = gatherBinaryMaps(o, laser, *set, assembly, tally); !s) return fail(s.error().message);
  perception::BuildOptions bo;
  bo.missingMapsEmpty = o.missingEmpty;
  bo.threads = o.threads;
  auto built = assembly.build(*set, bo);
  if (!built)
    return fail(built.error().message + (o.missingEmpty ? "" : " (--missing-empty: treat missing maps as all zeros)"));
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (auto s = writeFeaturesOutputs(o, laser, *set, assembly, *built, tally); !s) return fail(s.error().message);
  reportFeaturesBuild(o, *set, assembly, built->stack, tally, seconds, jsonOut);
  return kExitOk;
}

}  // namespace

struct MapCommands {
  MapBuildOptions mo;
  FeaturesBuildOptions fo;
  CLI::App *mapBuild = nullptr, *featuresBuild = nullptr;
};

std::shared_ptr<MapCommands> addMapCommands(CLI::App& app) {
  auto c = std::make_shared<MapCommands>();
  auto& mo = c->mo;
  auto& fo = c->fo;
  // map
  auto* mapCmd = app.add_subcommand("map", "build maps from sensor logs");
  mapCmd->require_subcommand(1);
  auto* mapBuild = mapCmd->add_subcommand(
      "build",
      "integrate a laser log (CARMEN .log[.gz] or latnav scan CSV) and/or PCD point clouds into a log-odds map; write "
      "ROS YAML + PGM");
  mapBuild->add_option("--scans", mo.source.scans,
                       "laser logs: CARMEN FLASER/ROBOTLASER1 (.gz read directly) or scan CSV; several are fused in "
                       "the order given (--scans A B, or --scans A --scans B)");
  addBagOptions(mapBuild, mo.source);
  mapBuild->add_option("--cloud-topic", mo.source.cloudTopic,
                       "with --bag: a sensor_msgs/PointCloud2 topic too, each cloud at the interpolated pose (the "
                       "sensor's mount: --sensor-offset, --sensor-height); --scan-topic '' for clouds alone");
  mapBuild->add_option("--sensor-height", mo.source.sensorHeight, "with --cloud-topic: the sensor's height above the ground [m]")
      ->capture_default_str();
  mapBuild->add_option("--clouds", mo.clouds,
                       "point clouds: PCD files (0.7, DATA ascii or binary; VIEWPOINT = sensor pose), integrated after "
                       "the scans in the order given; with or instead of --scans");
  mapBuild->add_option("--resolution", mo.resolution, "[m/cell]")->capture_default_str();
  mapBuild->add_option("--out", mo.out, "ROS map YAML to write (the PGM goes beside it)")->required();
  mapBuild->add_option("--png", mo.png, "also write a picture of the log-odds");
  mapBuild->add_option("--max-range", mo.maxRange, "[m] readings at or beyond are no return; 0: the log's")
      ->capture_default_str();
  mapBuild->add_option("--clearing-range", mo.clearingRange, "[m] how far a no-return beam clears")->capture_default_str();
  mapBuild->add_option("--padding", mo.padding, "[m] margin around the poses and beam ends")->capture_default_str();

  // features
  auto* featuresCmd = app.add_subcommand("features", "environment feature maps (binary maps, blurred copies, bias)");
  featuresCmd->require_subcommand(1);
  auto* featuresBuild = featuresCmd->add_subcommand(
      "build",
      "build a behaviour's feature stack from its sources (maps, laser log, label images, masks, intel); write it as "
      "a layer stack");
  featuresBuild->add_option("--set", fo.set, "feature set YAML (e.g. features/standard.yaml)")->required();
  featuresBuild->add_option("--maps", fo.maps,
                            "ROS map YAMLs, occupied = 1, each map.yaml[:name] (name: the file stem)");
  featuresBuild->add_option("--stack", fo.stack, "layer stack folder: every layer is a binary map (value >= 0.5)");
  featuresBuild->add_option("--grid", fo.grid,
                            "the grid: width,height,resolution,origin_x,origin_y (cells, m/cell, m); default: the "
                            "first map's, else the laser log's bounds");
  featuresBuild->add_option("--scans", fo.source.scans,
                            "laser logs (CARMEN .log[.gz] or scan CSV; several fused in the order given): the "
                            "'obstacle' map, the log-odds occupancy");
  addBagOptions(featuresBuild, fo.source);
  featuresBuild->add_option("--resolution", fo.resolution, "[m/cell] of a grid taken from the laser log's bounds")
      ->capture_default_str();
  featuresBuild->add_option("--padding", fo.padding, "[m] margin of a grid taken from the laser log's bounds")
      ->capture_default_str();
  featuresBuild->add_option("--max-range", fo.maxRange, "[m] laser readings at or beyond are no return; 0: the log's")
      ->capture_default_str();
  featuresBuild->add_option("--clearing-range", fo.clearingRange, "[m] how far a no-return beam clears")
      ->capture_default_str();
  featuresBuild->add_option("--solid-classes", fo.solidClasses,
                            "terrain classes of --keyframes that join the obstacle map (the navigator's rule)")
      ->capture_default_str();
  featuresBuild->add_flag("--no-solid-fusion", fo.noSolidFusion, "keep the obstacle map the LiDAR's alone");
  featuresBuild->add_option("--obstacle-log-odds", fo.obstacleLogOdds,
                            "observed cells with log-odds >= this are obstacles")
      ->capture_default_str();
  featuresBuild->add_option("--camera", fo.camera, "camera YAML: intrinsics, max range, mounting (with --keyframes)");
  featuresBuild->add_option("--keyframes", fo.keyframes,
                            "keyframe list YAMLs (several: projected in the order given, one camera): label images "
                            "and camera or robot poses; one map per terrain class");
  featuresBuild->add_option("--classes", fo.classes, "terrain class table YAML: segmenter labels -> terrain classes");
  featuresBuild->add_option("--colours", fo.colours,
                            "colour table (id name R G B lines, e.g. RUGD's): label images are colour-coded");
  featuresBuild->add_option("--image-topic", fo.imageTopic,
                            "with --bag: sensor_msgs/Image topic of label images (mono8/16, or colour with --colours), "
                            "each at the --odom-topic pose interpolated to its stamp; instead of --camera/--keyframes");
  featuresBuild->add_option("--camera-info-topic", fo.cameraInfoTopic,
                            "with --image-topic: sensor_msgs/CameraInfo topic (K, size, plumb_bob D)")
      ->capture_default_str();
  featuresBuild->add_option("--camera-mount", fo.cameraMount,
                            "with --image-topic: camera body in the robot frame, x,y,z,roll,pitch,yaw [m, rad] "
                            "(camera.yaml's mounting: x forward, z up, pitch > 0 looks down)")
      ->capture_default_str();
  featuresBuild->add_option("--camera-max-range", fo.cameraMaxRange,
                            "with --image-topic: [m] cells farther away get no votes (camera.yaml's max_range_m); 0: 15")
      ->capture_default_str();
  featuresBuild->add_option("--masks", fo.masks,
                            "binary mask images, one pixel per cell, row 0 = top: mask.png[:name] (name: the stem)");
  featuresBuild->add_option("--intel", fo.intel, "zones of danger / polygons YAML, rasterised onto the maps");
  featuresBuild->add_option("--out", fo.out, "layer stack folder to write")->required();
  featuresBuild->add_option("--png", fo.png, "also write a colour picture of the binary maps");
  featuresBuild->add_option("--png-scale", fo.pngScale,
                            "pixels per cell in the picture (0: the smallest that makes its longer side >= 600 px)")
      ->capture_default_str();
  featuresBuild->add_flag("--missing-empty", fo.missingEmpty, "a map the set needs but nobody gives is all zeros");
  featuresBuild->add_option("--threads", fo.threads, "build threads; 0: all cores")->capture_default_str();
  c->mapBuild = mapBuild;
  c->featuresBuild = featuresBuild;
  return c;
}

int runMapCommands(const MapCommands& c, bool jsonOut) {
  if (*c.mapBuild) return runMapBuild(c.mo, jsonOut);
  if (*c.featuresBuild) {
    FeaturesBuildOptions fo = c.fo;
    fo.scanTopicGiven = c.featuresBuild->count("--scan-topic") > 0;
    return runFeaturesBuild(fo, jsonOut);
  }
  return -1;
}

}  // namespace latnav::app
