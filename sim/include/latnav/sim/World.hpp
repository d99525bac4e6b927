#pragma once
//! World: the simulator's ground truth (../shared/DESIGN.md, "Simulation"): a semantic raster at
//! a fine resolution (one Terrain class per cell), named waypoints, zones of danger given as
//! a-priori intel, and the area demonstrations are taken in (disjoint from the test sites).
//!
//!   World w = generateWorld({.kind = WorldKind::Village, .seed = 7}).value();
//!   Terrain t = w.terrainAt({12.0, 40.5});          // Terrain::Outside off the map
//!   const Waypoint* a = w.waypoint("A");
//!   writeWorld(w, "worlds/village7").value();  World back = readWorld("worlds/village7").value();
//!
//! On disk a world is a folder: world.yaml (format: latnav_world, format_version 1, kind, seed,
//! classes, waypoints, zones, training_area, generator parameters) beside a LayerStack
//! (LayerStack.hpp) in layers/ with one "label" layer `terrain` (the Terrain value per cell).
//! A user's own site loads from a ROS map plus a terrain image (importWorld).
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "latnav/core/Expected.hpp"
#include "latnav/core/Grid.hpp"
#include "latnav/core/Pose2.hpp"
#include "latnav/perception/Annotations.hpp"

namespace latnav::sim {

//! Ground-truth classes. Paved, gravel and dirt are all road (they feed the `road` feature);
//! buildings, trees and other obstacles cannot be driven through.
enum class Terrain : std::uint8_t {
  Grass = 0,
  Paved = 1,
  Gravel = 2,
  Dirt = 3,
  Building = 4,
  Tree = 5,
  Obstacle = 6,
};
inline constexpr int kTerrainCount = 7;

//! "grass", "paved", "gravel", "dirt", "building", "tree", "obstacle".
const char* toString(Terrain t);
core::Expected<Terrain> parseTerrain(std::string_view name);

inline bool isRoad(Terrain t) { return t == Terrain::Paved || t == Terrain::Gravel || t == Terrain::Dirt; }
//! Cells a vehicle may occupy.
inline bool isDrivable(Terrain t) { return static_cast<std::uint8_t>(t) <= static_cast<std::uint8_t>(Terrain::Dirt); }
//! Cells that stop or attenuate a laser beam (trees: partially transparent, see Sensors.hpp).
inline bool isSolid(Terrain t) { return !isDrivable(t); }

//! Which procedural environment (the paper's two kinds), or a world that came from files.
enum class WorldKind {
  Intersection,  //!< environment A: a paved road intersection in a grassy, wooded area
  Village,       //!< environment B: small buildings, gravel and dirt roads, verges, open areas
  Imported,      //!< a user's site (importWorld) or a hand-built world
};
const char* toString(WorldKind k);  //!< "intersection", "village", "imported"
core::Expected<WorldKind> parseWorldKind(std::string_view name);

struct Waypoint {
  std::string name;
  core::Point2 position;  //!< [m], on a drivable cell
};

//! A zone of danger: a circle the robot must not enter (intel, paper §5.3).
struct ZoneOfDanger {
  core::Point2 centre;  //!< [m]
  double radius_m = 2.5;
};

//! An axis-aligned rectangle [m].
struct Box {
  double minX = 0.0, minY = 0.0, maxX = 0.0, maxY = 0.0;
  bool contains(core::Point2 p) const { return p.x >= minX && p.x <= maxX && p.y >= minY && p.y <= maxY; }
};

struct World {
  WorldKind kind = WorldKind::Imported;
  std::uint64_t seed = 0;
  core::Grid<std::uint8_t> terrain;  //!< Terrain per cell
  std::vector<Waypoint> waypoints;   //!< unique names
  std::vector<ZoneOfDanger> zones;
  //! Where demonstrations are taken; test sites lie outside it. Absent: anywhere.
  std::optional<Box> trainingArea;
  std::string description;

  const core::GridGeometry& geometry() const { return terrain.geometry(); }
  //! The class of the cell containing p; nullopt off the map.
  std::optional<Terrain> terrainAt(core::Point2 p) const;
  Terrain cell(int x, int y) const { return static_cast<Terrain>(terrain(x, y)); }
  //! nullptr when there is no such waypoint.
  const Waypoint* waypoint(std::string_view name) const;
  //! True when p lies inside any zone of danger.
  bool inZone(core::Point2 p) const;
  //! Distance from p to the nearest zone's boundary (negative inside); +inf without zones.
  double zoneClearance(core::Point2 p) const;
};

//! Errors: names empty or repeated, waypoints off the map or not on a drivable cell, zone radius
//! not finite and > 0, terrain values out of range (the first offending cell is named).
core::Status validateWorld(const World& world);

//! Writes world.yaml and layers/ into `folder` crash-safely (LayerStack's folder swap, then the
//! YAML written atomically last).
core::Status writeWorld(const World& world, const std::string& folder);
//! Reads a world folder (or its world.yaml); strict: unknown keys, bad values and a terrain layer
//! that does not match name the file, key and line.
core::Expected<World> readWorld(const std::string& folderOrYaml);

//! A user's site: a ROS map (occupied cells become Obstacle, free cells Grass, unknown Obstacle)
//! plus an optional terrain image of the map's size (single-channel class ids, Terrain values,
//! row 0 the top of the map) whose drivable classes override the free cells, plus an optional
//! waypoints/zones YAML (`waypoints: {A: [x, y]}`, `zones: [{x, y, radius}]`).
core::Expected<World> importWorld(const std::string& rosMapYaml, const std::string& terrainImage,
                                  const std::string& intelYaml);

//! Aerial-style picture (BGR): classes in map colours, zones of danger as purple hatched circles,
//! waypoints labelled, the training area outlined in pink. `scale` pixels per cell (< 1 shrinks),
//! row 0 the top of the map.
struct WorldImage {
  int width = 0, height = 0;
  std::vector<std::uint8_t> bgr;  //!< row-major, 3 bytes per pixel
  double pixelsPerMeter = 1.0;
  core::Point2 origin;  //!< world position of the image's lower-left corner
  //! Pixel column and row of a world point.
  std::pair<double, double> toPixel(core::Point2 p) const;
  //! The picture for costlayers' annotations (scale bar, legend, colour bar, title).
  perception::PictureView view() { return {width, height, bgr.data()}; }
};
WorldImage renderWorld(const World& world, double pixelsPerMeter);
//! Draws a polyline (trajectory) in a colour; points off the image are clipped.
void drawPolyline(WorldImage& image, const std::vector<core::Pose2>& poses, std::uint8_t b, std::uint8_t g,
                  std::uint8_t r, int thickness = 2);
//! Draws a ground truth: white over a black outline two pixels wider, visible on any map.
void drawGroundTruth(WorldImage& image, const std::vector<core::Pose2>& poses, int thickness = 2);
//! The part of a picture covering a grid's extent (clipped to the picture; at least one pixel).
WorldImage cropImage(const WorldImage& image, const core::GridGeometry& geometry);
//! The image enlarged by the smallest whole factor that makes its shorter side at least
//! `minShortSide` pixels (each pixel a block; pixelsPerMeter grows by the factor), so lines drawn
//! afterwards stay sharp. Unchanged when it is large enough already or empty.
WorldImage enlargedTo(const WorldImage& image, int minShortSide);
//! One line of a picture's legend: a label, a colour (BGR) and how it is shown.
using LegendEntry = perception::LegendEntry;
//! The ground truth's legend entry (white over black).
LegendEntry groundTruthLegend();
//! Legend entries for what renderWorld drew: zones of danger when the world has any, the training
//! area when it has one.
std::vector<LegendEntry> worldLegend(const World& world);
//! Draws a legend in the image's top-left corner (below `inset_y_px`): per entry a swatch in its
//! colour and the label, on a dark box (the text scaled to the image's size).
void drawLegend(WorldImage& image, const std::vector<LegendEntry>& entries, int inset_y_px = 0);
//! A map picture's frame: the title (when not empty) top-left, the legend below it, a scale bar
//! bottom-left.
void annotateMap(WorldImage& image, const std::string& title, const std::vector<LegendEntry>& legend);
core::Status writeWorldImage(const WorldImage& image, const std::string& pngPath);

}  // namespace latnav::sim
