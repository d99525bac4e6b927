// World files (world.yaml + a LayerStack), import from a ROS map, and aerial-style pictures.
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "latnav/core/AtomicFile.hpp"
#include "latnav/core/Format.hpp"
#include "latnav/core/Version.hpp"
#include "latnav/core/YamlParams.hpp"
#include "latnav/io/ImageHeader.hpp"
#include "latnav/io/LayerStack.hpp"
#include "latnav/io/RosMap.hpp"
#include "latnav/sim/World.hpp"

namespace latnav::sim {

namespace fs = std::filesystem;

namespace {

constexpr int kWorldFormatVersion = 1;
constexpr const char* kTerrainLayer = "terrain";

//! Map colours (BGR) per Terrain.
constexpr std::uint8_t kColours[kTerrainCount][3] = {
    {88, 168, 96},    // grass
    {110, 110, 110},  // paved
    {150, 170, 185},  // gravel
    {90, 130, 160},   // dirt
    {60, 60, 160},    // building
    {40, 90, 30},     // tree
    {30, 30, 30},     // obstacle
};

}  // namespace

core::Status writeWorld(const World& world, const std::string& folder) {
  if (auto ok = validateWorld(world); !ok) return ok.error();
  std::error_code ec;
  fs::create_directories(folder, ec);
  if (ec) return core::makeError(folder + ": cannot create the world folder: " + ec.message());
  const auto& g = world.geometry();
  core::Grid<float> values(g, 0.0f);
  for (std::size_t i = 0; i < values.size(); ++i) values[i] = static_cast<float>(world.terrain[i]);
  io::LayerStack stack(g);
  if (auto ok = stack.add({kTerrainLayer, "label", "1"}, std::move(values)); !ok) return ok.error();
  std::string classes;
  for (int i = 0; i < kTerrainCount; ++i) classes += std::string(i ? "," : "") + toString(static_cast<Terrain>(i));
  stack.metadata["terrain_classes"] = classes;
  stack.metadata["world_kind"] = toString(world.kind);
  if (auto ok = io::writeLayerStack(stack, (fs::path(folder) / "layers").string()); !ok) return ok.error();

  std::ostringstream y;
  y << "# latnav world: ground truth for the simulator (sim/include/latnav/sim/World.hpp)\n";
  y << "format: latnav_world\nformat_version: " << kWorldFormatVersion << "\nlatnav_version: " << latnav::kVersion
    << "\n";
  y << "kind: " << toString(world.kind) << "\nseed: " << world.seed << "\n";
  y << "description: \"" << world.description << "\"\n";
  y << "layers: layers\n";
  y << "classes: [";
  for (int i = 0; i < kTerrainCount; ++i) y << (i ? ", " : "") << toString(static_cast<Terrain>(i));
  y << "]\n";
  y << "waypoints:\n";
  for (const auto& w : world.waypoints) y << "  - {name: " << w.name << ", x: " << core::formatExact(w.position.x) << ", y: " << core::formatExact(w.position.y) << "}\n";
  if (world.waypoints.empty()) y << "  []\n";
  y << "zones:\n";
  for (const auto& z : world.zones)
    y << "  - {x: " << core::formatExact(z.centre.x) << ", y: " << core::formatExact(z.centre.y) << ", radius: " << core::formatExact(z.radius_m) << "}\n";
  if (world.zones.empty()) y << "  []\n";
  if (world.trainingArea) {
    const auto& b = *world.trainingArea;
    y << "training_area: {min_x: " << core::formatExact(b.minX) << ", min_y: " << core::formatExact(b.minY) << ", max_x: " << core::formatExact(b.maxX)
      << ", max_y: " << core::formatExact(b.maxY) << "}\n";
  }
  return core::writeFileAtomic((fs::path(folder) / "world.yaml").string(), y.str());
}

core::Expected<World> readWorld(const std::string& folderOrYaml) {
  fs::path yamlPath = folderOrYaml;
  if (fs::is_directory(yamlPath)) yamlPath /= "world.yaml";
  const std::string file = yamlPath.string();
  auto root = core::loadYamlFile(file);
  if (!root) return root.error();
  core::ParamReader r(*root, file, "");
  std::string format, kind, layers, description;
  int version = 0;
  std::uint64_t seed = 0;
  r.require("format", format, "latnav_world", [](const std::string& s) { return s == "latnav_world"; });
  r.require("format_version", version, "1", [](int v) { return v == kWorldFormatVersion; });
  r.allow("latnav_version");
  r.require("kind", kind, "intersection, village or imported",
            [](const std::string& s) { return parseWorldKind(s).hasValue(); });
  r.get("seed", seed, "an unsigned integer");
  r.get("description", description, "text");
  r.require("layers", layers, "the layer stack folder, relative to world.yaml");
  r.allow("classes").allow("waypoints").allow("zones").allow("training_area");
  if (auto ok = r.finish(); !ok) return ok.error();

  World w;
  w.kind = parseWorldKind(kind).value();
  w.seed = seed;
  w.description = description;
  // The class list must be latnav's, in its order (files from another version would mislabel).
  const YAML::Node classes = r.child("classes");
  if (!classes || !classes.IsSequence() || static_cast<int>(classes.size()) != kTerrainCount)
    return core::makeError(r.where(classes, "classes") + ": expected the " + std::to_string(kTerrainCount) +
                           " terrain classes grass, paved, gravel, dirt, building, tree, obstacle");
  for (int i = 0; i < kTerrainCount; ++i)
    if (classes[static_cast<std::size_t>(i)].Scalar() != toString(static_cast<Terrain>(i)))
      return core::makeError(r.where(classes[static_cast<std::size_t>(i)], "classes[" + std::to_string(i) + "]") +
                             ": expected '" + toString(static_cast<Terrain>(i)) + "', got '" +
                             classes[static_cast<std::size_t>(i)].Scalar() + "'");
  const YAML::Node wps = r.child("waypoints");
  if (wps && !wps.IsNull()) {
    if (!wps.IsSequence()) return core::makeError(r.where(wps, "waypoints") + ": expected a list of {name, x, y}");
    for (std::size_t i = 0; i < wps.size(); ++i) {
      core::ParamReader wr(wps[i], file, "waypoints[" + std::to_string(i) + "]");
      Waypoint wp;
      wr.require("name", wp.name, "a name").require("x", wp.position.x, "x [m]").require("y", wp.position.y, "y [m]");
      if (auto ok = wr.finish(); !ok) return ok.error();
      w.waypoints.push_back(wp);
    }
  }
  const YAML::Node zones = r.child("zones");
  if (zones && !zones.IsNull()) {
    if (!zones.IsSequence()) return core::makeError(r.where(zones, "zones") + ": expected a list of {x, y, radius}");
    for (std::size_t i = 0; i < zones.size(); ++i) {
      core::ParamReader zr(zones[i], file, "zones[" + std::to_string(i) + "]");
      ZoneOfDanger z;
      zr.require("x", z.centre.x, "x [m]").require("y", z.centre.y, "y [m]");
      zr.require("radius", z.radius_m, "a radius [m] > 0", [](double v) { return v > 0.0; });
      if (auto ok = zr.finish(); !ok) return ok.error();
      w.zones.push_back(z);
    }
  }
  if (const YAML::Node ta = r.child("training_area"); ta) {
    core::ParamReader tr(ta, file, "training_area");
    Box b;
    tr.require("min_x", b.minX, "[m]").require("min_y", b.minY, "[m]").require("max_x", b.maxX, "[m]").require("max_y", b.maxY, "[m]");
    if (auto ok = tr.finish(); !ok) return ok.error();
    if (!(b.maxX > b.minX && b.maxY > b.minY))
      return core::makeError(tr.where(ta) + ": expected min_x < max_x and min_y < max_y");
    w.trainingArea = b;
  }
  const fs::path stackPath = yamlPath.parent_path() / layers;
  auto stack = io::readLayerStack(stackPath.string());
  if (!stack) return stack.error();
  const core::Grid<float>* t = stack->find(kTerrainLayer);
  if (!t) return core::makeError(stackPath.string() + ": the layer stack has no '" + kTerrainLayer + "' layer");
  w.terrain = core::Grid<std::uint8_t>(stack->geometry(), 0);
  for (std::size_t i = 0; i < t->size(); ++i) {
    const float v = (*t)[i];
    if (!(v >= 0.0f && v < static_cast<float>(kTerrainCount)) || v != std::floor(v)) {
      const int x = static_cast<int>(i % static_cast<std::size_t>(t->width()));
      const int yy = static_cast<int>(i / static_cast<std::size_t>(t->width()));
      return core::makeError(stackPath.string() + ": terrain cell (" + std::to_string(x) + ", " + std::to_string(yy) +
                             ") is " + core::formatExact(v) + ", expected a class index in [0, " + std::to_string(kTerrainCount - 1) + "]");
    }
    w.terrain[i] = static_cast<std::uint8_t>(v);
  }
  if (auto ok = validateWorld(w); !ok) return core::makeError(file + ": " + ok.error().message);
  return w;
}

core::Expected<World> importWorld(const std::string& rosMapYaml, const std::string& terrainImage,
                                  const std::string& intelYaml) {
  auto map = io::readRosMap(rosMapYaml);
  if (!map) return map.error();
  const auto& g = map->occupancy.geometry();
  World w;
  w.kind = WorldKind::Imported;
  w.description = "imported from " + rosMapYaml;
  w.terrain = core::Grid<std::uint8_t>(g, static_cast<std::uint8_t>(Terrain::Grass));
  for (std::size_t i = 0; i < w.terrain.size(); ++i) {
    const float p = map->occupancy[i];
    if (std::isnan(p) || p >= map->occupiedThreshold) w.terrain[i] = static_cast<std::uint8_t>(Terrain::Obstacle);
  }
  if (!terrainImage.empty()) {
    if (auto s = io::checkImageFileSize(terrainImage); !s) return s.error();
    const cv::Mat img = cv::imread(terrainImage, cv::IMREAD_UNCHANGED);
    if (img.empty()) return core::makeError(terrainImage + ": cannot read the terrain image");
    if (img.channels() != 1 || img.depth() != CV_8U)
      return core::makeError(terrainImage + ": expected a single-channel 8-bit image of Terrain class ids, got " +
                             std::to_string(img.channels()) + " channel(s)");
    if (img.cols != g.width || img.rows != g.height)
      return core::makeError(terrainImage + ": expected " + std::to_string(g.width) + " x " + std::to_string(g.height) +
                             " pixels (the map's size), got " + std::to_string(img.cols) + " x " + std::to_string(img.rows));
    for (int row = 0; row < img.rows; ++row)
      for (int x = 0; x < img.cols; ++x) {
        const std::uint8_t v = img.at<std::uint8_t>(row, x);
        if (v >= kTerrainCount)
          return core::makeError(terrainImage + ": pixel (" + std::to_string(x) + ", " + std::to_string(row) + ") is " +
                                 std::to_string(v) + ", expected a class id in [0, " + std::to_string(kTerrainCount - 1) + "]");
        const int y = g.height - 1 - row;
        // The map's obstacles stay; the image classifies the rest.
        if (w.terrain(x, y) != static_cast<std::uint8_t>(Terrain::Obstacle) || !isDrivable(static_cast<Terrain>(v)))
          w.terrain(x, y) = v;
      }
  }
  if (!intelYaml.empty()) {
    auto root = core::loadYamlFile(intelYaml);
    if (!root) return root.error();
    core::ParamReader r(*root, intelYaml, "");
    r.allow("waypoints").allow("zones");
    if (auto ok = r.finish(); !ok) return ok.error();
    const YAML::Node wps = r.child("waypoints");
    if (wps) {
      if (!wps.IsMap()) return core::makeError(r.where(wps, "waypoints") + ": expected a mapping name: [x, y]");
      for (const auto& kv : wps) {
        const auto v = kv.second;
        if (!v.IsSequence() || v.size() != 2)
          return core::makeError(r.where(v, "waypoints." + kv.first.Scalar()) + ": expected [x, y]");
        Waypoint wp{kv.first.Scalar(), {}};
        try {
          wp.position = {v[0].as<double>(), v[1].as<double>()};
        } catch (const YAML::Exception&) {
          return core::makeError(r.where(v, "waypoints." + wp.name) + ": expected two numbers [x, y]");
        }
        w.waypoints.push_back(wp);
      }
    }
    const YAML::Node zones = r.child("zones");
    if (zones) {
      if (!zones.IsSequence()) return core::makeError(r.where(zones, "zones") + ": expected a list of {x, y, radius}");
      for (std::size_t i = 0; i < zones.size(); ++i) {
        core::ParamReader zr(zones[i], intelYaml, "zones[" + std::to_string(i) + "]");
        ZoneOfDanger z;
        zr.require("x", z.centre.x, "x [m]").require("y", z.centre.y, "y [m]");
        zr.require("radius", z.radius_m, "a radius [m] > 0", [](double v) { return v > 0.0; });
        if (auto ok = zr.finish(); !ok) return ok.error();
        w.zones.push_back(z);
      }
    }
  }
  if (auto ok = validateWorld(w); !ok) return ok.error();
  return w;
}

std::pair<double, double> WorldImage::toPixel(core::Point2 p) const {
  return {(p.x - origin.x) * pixelsPerMeter, height - (p.y - origin.y) * pixelsPerMeter};
}

WorldImage renderWorld(const World& world, double pixelsPerMeter) {
  const auto& g = world.geometry();
  WorldImage img;
  img.pixelsPerMeter = pixelsPerMeter;
  img.origin = g.origin;
  img.width = std::max(1, static_cast<int>(std::lround(g.widthMeters() * pixelsPerMeter)));
  img.height = std::max(1, static_cast<int>(std::lround(g.heightMeters() * pixelsPerMeter)));
  img.bgr.assign(static_cast<std::size_t>(img.width) * img.height * 3, 0);
  // Majority-free nearest sampling: each pixel shows the class at its centre.
  for (int row = 0; row < img.height; ++row)
    for (int col = 0; col < img.width; ++col) {
      const core::Point2 p{g.origin.x + (col + 0.5) / pixelsPerMeter, g.origin.y + (img.height - row - 0.5) / pixelsPerMeter};
      const auto t = world.terrainAt(p);
      const auto* c = kColours[t ? static_cast<int>(*t) : static_cast<int>(Terrain::Obstacle)];
      auto* px = &img.bgr[(static_cast<std::size_t>(row) * img.width + col) * 3];
      px[0] = c[0], px[1] = c[1], px[2] = c[2];
    }
  cv::Mat m(img.height, img.width, CV_8UC3, img.bgr.data());
  auto pix = [&](core::Point2 p) {
    const auto [u, v] = img.toPixel(p);
    return cv::Point(static_cast<int>(std::lround(u)), static_cast<int>(std::lround(v)));
  };
  // Zones of danger: a translucent purple hatch and outline, apart from the baseline's red path.
  const cv::Scalar zone(perception::palette::kZone.b, perception::palette::kZone.g, perception::palette::kZone.r);
  for (const auto& z : world.zones) {
    const int r = std::max(2, static_cast<int>(std::lround(z.radius_m * pixelsPerMeter)));
    const cv::Point c = pix(z.centre);
    const cv::Rect area = cv::Rect(c.x - r - 1, c.y - r - 1, 2 * r + 3, 2 * r + 3) & cv::Rect(0, 0, m.cols, m.rows);
    if (area.empty()) continue;
    cv::Mat roi = m(area);
    cv::Mat mask(area.size(), CV_8UC1, cv::Scalar(0));
    cv::circle(mask, c - area.tl(), r, cv::Scalar(255), cv::FILLED, cv::LINE_8);
    cv::Mat tinted = roi.clone();
    cv::addWeighted(tinted, 0.7, cv::Mat(roi.size(), roi.type(), zone), 0.3, 0.0, tinted);
    const int spacing = std::max(4, r / 4);
    for (int k = -area.height; k < area.width; k += spacing)
      cv::line(tinted, {k, area.height}, {k + area.height, 0}, zone, 1, cv::LINE_AA);
    tinted.copyTo(roi, mask);
    cv::circle(m, c, r, zone, 2, cv::LINE_AA);
  }
  if (world.trainingArea) {
    const auto& b = *world.trainingArea;
    const auto& y = perception::palette::kTrainingArea;
    cv::rectangle(m, pix({b.minX, b.maxY}), pix({b.maxX, b.minY}), cv::Scalar(y.b, y.g, y.r), 1, cv::LINE_AA);
  }
  const double fontScale = std::clamp(pixelsPerMeter * 0.12, 0.3, 0.8);
  for (const auto& w : world.waypoints) {
    const cv::Point p = pix(w.position);
    cv::circle(m, p, 3, cv::Scalar(255, 255, 255), cv::FILLED, cv::LINE_AA);
    cv::putText(m, w.name, p + cv::Point(4, -4), cv::FONT_HERSHEY_SIMPLEX, fontScale, cv::Scalar(0, 0, 0), 3, cv::LINE_AA);
    cv::putText(m, w.name, p + cv::Point(4, -4), cv::FONT_HERSHEY_SIMPLEX, fontScale, cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
  }
  return img;
}

void drawPolyline(WorldImage& image, const std::vector<core::Pose2>& poses, std::uint8_t b, std::uint8_t g,
                  std::uint8_t r, int thickness) {
  if (poses.size() < 2) return;
  cv::Mat m(image.height, image.width, CV_8UC3, image.bgr.data());
  std::vector<cv::Point> pts;
  pts.reserve(poses.size());
  for (const auto& p : poses) {
    const auto [u, v] = image.toPixel({p.x, p.y});
    pts.emplace_back(static_cast<int>(std::lround(u)), static_cast<int>(std::lround(v)));
  }
  cv::polylines(m, pts, false, cv::Scalar(b, g, r), thickness, cv::LINE_AA);
}

void drawGroundTruth(WorldImage& image, const std::vector<core::Pose2>& poses, int thickness) {
  const auto& o = perception::palette::kOutline;
  const auto& w = perception::palette::kGroundTruth;
  drawPolyline(image, poses, o.b, o.g, o.r, thickness + 2);
  drawPolyline(image, poses, w.b, w.g, w.r, thickness);
}

LegendEntry groundTruthLegend() {
  const auto& w = perception::palette::kGroundTruth;
  return {"ground truth", w.b, w.g, w.r, perception::Swatch::OutlinedLine};
}

std::vector<LegendEntry> worldLegend(const World& world) {
  std::vector<LegendEntry> out;
  if (!world.zones.empty()) {
    const auto& z = perception::palette::kZone;
    out.push_back({"zone of danger", z.b, z.g, z.r, perception::Swatch::Patch});
  }
  if (world.trainingArea) {
    const auto& y = perception::palette::kTrainingArea;
    out.push_back({"training area", y.b, y.g, y.r, perception::Swatch::Line});
  }
  return out;
}

void drawLegend(WorldImage& image, const std::vector<LegendEntry>& entries, int inset_y_px) {
  perception::drawLegend(image.view(), entries, {perception::Corner::TopLeft, 0, inset_y_px});
}

void annotateMap(WorldImage& image, const std::string& title, const std::vector<LegendEntry>& legend) {
  const perception::Annotation t = perception::drawTitle(image.view(), title);
  const perception::Annotation l =
      perception::drawLegend(image.view(), legend, {perception::Corner::TopLeft, 0, t.box.empty() ? 0 : t.box.height + 2});
  // A short picture whose legend reaches the bottom-left corner gets the scale bar bottom-right.
  const int legendBottom = std::max(t.box.y + t.box.height, l.box.y + l.box.height);
  const bool crowded = legendBottom > image.height - 50;
  perception::drawScaleBar(image.view(), image.pixelsPerMeter,
                           {crowded ? perception::Corner::BottomRight : perception::Corner::BottomLeft});
}

WorldImage cropImage(const WorldImage& img, const core::GridGeometry& g) {
  const auto [u0, v1] = img.toPixel(g.origin);
  const auto [u1, v0] = img.toPixel({g.origin.x + g.widthMeters(), g.origin.y + g.heightMeters()});
  const int x0 = std::clamp(static_cast<int>(std::floor(u0)), 0, img.width - 1);
  const int x1 = std::clamp(static_cast<int>(std::ceil(u1)), x0 + 1, img.width);
  const int y0 = std::clamp(static_cast<int>(std::floor(v0)), 0, img.height - 1);
  const int y1 = std::clamp(static_cast<int>(std::ceil(v1)), y0 + 1, img.height);
  WorldImage out;
  out.width = x1 - x0;
  out.height = y1 - y0;
  out.pixelsPerMeter = img.pixelsPerMeter;
  out.origin = {img.origin.x + x0 / img.pixelsPerMeter, img.origin.y + (img.height - y1) / img.pixelsPerMeter};
  out.bgr.resize(static_cast<std::size_t>(out.width) * out.height * 3);
  for (int y = 0; y < out.height; ++y)
    std::copy_n(&img.bgr[(static_cast<std::size_t>(y + y0) * img.width + x0) * 3], static_cast<std::size_t>(out.width) * 3,
                &out.bgr[static_cast<std::size_t>(y) * out.width * 3]);
  return out;
}

WorldImage enlargedTo(const WorldImage& img, int minShortSide) {
  const int shortSide = std::min(img.width, img.height);
  if (shortSide <= 0 || shortSide >= minShortSide) return img;
  const int k = (minShortSide + shortSide - 1) / shortSide;
  WorldImage out;
  out.width = img.width * k;
  out.height = img.height * k;
  out.pixelsPerMeter = img.pixelsPerMeter * k;
  out.origin = img.origin;
  out.bgr.resize(static_cast<std::size_t>(out.width) * out.height * 3);
  for (int y = 0; y < out.height; ++y)
    for (int x = 0; x < out.width; ++x)
      std::copy_n(&img.bgr[(static_cast<std::size_t>(y / k) * img.width + x / k) * 3], 3,
                  &out.bgr[(static_cast<std::size_t>(y) * out.width + x) * 3]);
  return out;
}

core::Status writeWorldImage(const WorldImage& image, const std::string& pngPath) {
  const cv::Mat m(image.height, image.width, CV_8UC3, const_cast<std::uint8_t*>(image.bgr.data()));
  std::vector<std::uint8_t> buf;
  try {
    if (!cv::imencode(".png", m, buf)) return core::makeError(pngPath + ": PNG encoding failed");
  } catch (const cv::Exception& e) {
    return core::makeError(pngPath + ": PNG encoding failed: " + e.what());
  }
  return core::writeFileAtomic(pngPath, std::string_view(reinterpret_cast<const char*>(buf.data()), buf.size()));
}

}  // namespace latnav::sim
