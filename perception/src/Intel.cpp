#include "latnav/perception/Intel.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <set>

#include "latnav/core/AtomicFile.hpp"
#include "latnav/core/YamlParams.hpp"

namespace latnav::perception {

namespace {

bool isFeatureName(const std::string& s) {
  if (s.empty() || s == "bias") return false;
  for (const char c : s)
    if (!((c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' || c == '-'))
      return false;
  return true;
}

// Map coordinates: UTM-scale positions fit; beyond is a corrupted number (1e308 made a zone vanish).
constexpr double kMaxCoordinate_m = 1e7;
bool isPoint(const std::vector<double>& v) {
  return v.size() == 2 && std::isfinite(v[0]) && std::isfinite(v[1]) && std::abs(v[0]) <= kMaxCoordinate_m &&
         std::abs(v[1]) <= kMaxCoordinate_m;
}

using core::noRepeatedKeys;

constexpr const char* kFeatureExpected = "a feature map name of letters, digits, '_' or '-', not 'bias'";

//! The list under `key`, or an empty node when absent; an error when it is not a list.
core::Expected<YAML::Node> listAt(const YAML::Node& root, const core::ParamReader& top, const std::string& key,
                                  const char* expected) {
  const YAML::Node n = root[key];
  if (!n || n.IsNull()) return YAML::Node(YAML::NodeType::Sequence);
  if (!n.IsSequence())
    return core::makeError(top.where(n, key) + ": expected a list of " + expected + ", got '" +
                           core::ParamReader::text(n) + "'");
  return n;
}

core::Expected<Intel> parseRoot(const YAML::Node& root, const std::string& file) {
  Intel intel;
  if (!root || root.IsNull()) return intel;  // an empty file: no intel
  if (!root.IsMap())
    return core::makeError(file + ": expected intel (a mapping with circles and polygons), got '" +
                           core::ParamReader::text(root) + "'");
  if (auto s = noRepeatedKeys(root, file, ""); !s) return s.error();
  core::ParamReader top(root, file, "");
  top.get("description", intel.description, "free text").allow("circles").allow("polygons");
  if (auto s = top.finish(); !s) return s.error();

  auto circles = listAt(root, top, "circles", "{center: [x, y], radius, feature, name}");
  if (!circles) return circles.error();
  for (std::size_t i = 0; i < circles->size(); ++i) {
    const YAML::Node c = (*circles)[i];
    const std::string path = "circles[" + std::to_string(i) + "]";
    if (!c.IsMap())
      return core::makeError(top.where(c, path) + ": expected {center: [x, y], radius, feature, name}, got '" +
                             core::ParamReader::text(c) + "'");
    if (auto s = noRepeatedKeys(c, file, path); !s) return s.error();
    core::ParamReader r(c, file, path);
    IntelCircle out;
    std::vector<double> centre;
    r.require("center", centre, "a point [x, y] in metres within +-1e7", isPoint)
        .require("radius", out.radius_m, "a radius in metres in (0, 1e5]",
                 [](double v) { return std::isfinite(v) && v > 0 && v <= 1e5; })
        .get("feature", out.feature, kFeatureExpected, isFeatureName)
        .get("name", out.name, "a label");
    if (auto s = r.finish(); !s) return s.error();
    out.center = {centre[0], centre[1]};
    intel.circles.push_back(std::move(out));
  }

  auto polygons = listAt(root, top, "polygons", "{vertices: [[x, y], ...], feature, name}");
  if (!polygons) return polygons.error();
  for (std::size_t i = 0; i < polygons->size(); ++i) {
    const YAML::Node p = (*polygons)[i];
    const std::string path = "polygons[" + std::to_string(i) + "]";
    if (!p.IsMap())
      return core::makeError(top.where(p, path) + ": expected {vertices: [[x, y], ...], feature, name}, got '" +
                             core::ParamReader::text(p) + "'");
    if (auto s = noRepeatedKeys(p, file, path); !s) return s.error();
    core::ParamReader r(p, file, path);
    IntelPolygon out;
    std::vector<std::vector<double>> vertices;
    r.require("vertices", vertices, "a list of at least 3 points [x, y] in metres",
              [](const std::vector<std::vector<double>>& v) {
                return v.size() >= 3 && std::all_of(v.begin(), v.end(), isPoint);
              })
        .get("feature", out.feature, kFeatureExpected, isFeatureName)
        .get("name", out.name, "a label");
    if (auto s = r.finish(); !s) return s.error();
    std::vector<core::Point2> pts;
    for (const auto& v : vertices) pts.push_back({v[0], v[1]});
    out.polygon = core::Polygon(std::move(pts));
    if (!(std::fabs(out.polygon.area()) > 0))
      return core::makeError(r.where(p["vertices"], "vertices") + ": the polygon has no area (all vertices on a line)");
    intel.polygons.push_back(std::move(out));
  }
  return intel;
}

}  // namespace

std::vector<std::string> Intel::features() const {
  std::set<std::string> s;
  for (const auto& c : circles) s.insert(c.feature);
  for (const auto& p : polygons) s.insert(p.feature);
  return {s.begin(), s.end()};
}

core::Expected<Intel> parseIntel(const std::string& yamlText, const std::string& file) {
  auto parsed = core::parseYaml(yamlText, file);
  if (!parsed) return parsed.error();
  const YAML::Node root = *parsed;
  try {
    return parseRoot(root, file);
  } catch (const YAML::Exception& e) {  // ParamReader catches conversions; this is the backstop
    return core::makeError(file + ":" + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
}

core::Expected<Intel> loadIntel(const std::string& path) {
  auto text = core::readFile(path);
  if (!text) return text.error();
  return parseIntel(*text, path);
}

std::size_t rasterise(const IntelCircle& circle, core::Grid<std::uint8_t>& map) {
  const core::GridGeometry& g = map.geometry();
  const double res = g.resolution_m, r = circle.radius_m, r2 = r * r;
  if (!(r >= 0) || !std::isfinite(r) || !std::isfinite(circle.center.x) || !std::isfinite(circle.center.y)) return 0;
  // Cells whose centre can be within r: centre x = origin + (i + 0.5) res.
  const auto lo = [&](double v, double o) { return static_cast<long long>(std::floor((v - r - o) / res - 0.5)); };
  const auto hi = [&](double v, double o) { return static_cast<long long>(std::ceil((v + r - o) / res - 0.5)); };
  const int x0 = static_cast<int>(std::clamp<long long>(lo(circle.center.x, g.origin.x), 0, g.width));
  const int x1 = static_cast<int>(std::clamp<long long>(hi(circle.center.x, g.origin.x), -1, g.width - 1));
  const int y0 = static_cast<int>(std::clamp<long long>(lo(circle.center.y, g.origin.y), 0, g.height));
  const int y1 = static_cast<int>(std::clamp<long long>(hi(circle.center.y, g.origin.y), -1, g.height - 1));
  std::size_t n = 0;
  for (int y = y0; y <= y1; ++y) {
    const double dy = g.origin.y + (y + 0.5) * res - circle.center.y;
    for (int x = x0; x <= x1; ++x) {
      const double dx = g.origin.x + (x + 0.5) * res - circle.center.x;
      if (dx * dx + dy * dy <= r2) {
        map(x, y) = 1;
        ++n;
      }
    }
  }
  return n;
}

std::size_t rasterise(const IntelPolygon& polygon, core::Grid<std::uint8_t>& map) {
  const core::GridGeometry& g = map.geometry();
  const std::vector<core::Point2>& v = polygon.polygon.vertices();
  if (v.size() < 3) return 0;
  double minX, maxX, minY, maxY;
  polygon.polygon.bounds(minX, maxX, minY, maxY);
  if (!std::isfinite(minX) || !std::isfinite(maxX) || !std::isfinite(minY) || !std::isfinite(maxY)) return 0;
  const double res = g.resolution_m;
  const int y0 = static_cast<int>(std::clamp<double>(std::floor((minY - g.origin.y) / res - 0.5), 0, g.height));
  const int y1 = static_cast<int>(std::clamp<double>(std::ceil((maxY - g.origin.y) / res - 0.5), -1, g.height - 1));
  std::vector<double> crossings;
  crossings.reserve(v.size());
  std::size_t n = 0;
  const std::size_t m = v.size();
  // Scanline over cell-centre rows with the crossing test of core::Polygon::contains: an edge
  // crosses the row when exactly one end is above it; a centre is in when an odd number of
  // crossings lie strictly to its right, i.e. between crossing 2k (inclusive) and 2k+1.
  for (int y = y0; y <= y1; ++y) {
    const double py = g.origin.y + (y + 0.5) * res;
    crossings.clear();
    for (std::size_t i = 0, j = m - 1; i < m; j = i++) {
      const core::Point2& a = v[i];
      const core::Point2& b = v[j];
      if ((a.y > py) != (b.y > py)) crossings.push_back((b.x - a.x) * (py - a.y) / (b.y - a.y) + a.x);
    }
    std::sort(crossings.begin(), crossings.end());
    for (std::size_t k = 0; k + 1 < crossings.size(); k += 2) {
      // Cells with crossings[k] <= centre x < crossings[k + 1].
      const double fx0 = std::ceil((crossings[k] - g.origin.x) / res - 0.5);
      const double fx1 = std::ceil((crossings[k + 1] - g.origin.x) / res - 0.5) - 1;
      int x0 = static_cast<int>(std::clamp<double>(fx0, 0, g.width));
      int x1 = static_cast<int>(std::clamp<double>(fx1, -1, g.width - 1));
      // The division can round either way at a crossing: settle the two end cells exactly.
      while (x0 > 0 && g.origin.x + (x0 - 0.5) * res >= crossings[k]) --x0;
      while (x0 <= x1 && g.origin.x + (x0 + 0.5) * res < crossings[k]) ++x0;
      while (x1 + 1 < g.width && g.origin.x + (x1 + 1.5) * res < crossings[k + 1]) ++x1;
      while (x1 >= x0 && !(g.origin.x + (x1 + 0.5) * res < crossings[k + 1])) --x1;
      for (int x = x0; x <= x1; ++x) map(x, y) = 1;
      if (x1 >= x0) n += static_cast<std::size_t>(x1 - x0 + 1);
    }
  }
  return n;
}

BinaryMaps rasteriseIntel(const Intel& intel, const core::GridGeometry& geometry) {
  BinaryMaps out;
  for (const std::string& f : intel.features()) out.emplace(f, core::Grid<std::uint8_t>(geometry, 0));
  for (const auto& c : intel.circles) rasterise(c, out.at(c.feature));
  for (const auto& p : intel.polygons) rasterise(p, out.at(p.feature));
  return out;
}

core::Status addIntel(const Intel& intel, const core::GridGeometry& geometry, BinaryMaps& maps) {
  for (const std::string& f : intel.features()) {
    const auto it = maps.find(f);
    if (it != maps.end() && !(it->second.geometry() == geometry))
      return core::makeError("intel: map '" + f + "' is " + std::to_string(it->second.width()) + " x " +
                             std::to_string(it->second.height()) +
                             " cells, not on the geometry the intel is drawn on (" + std::to_string(geometry.width) +
                             " x " + std::to_string(geometry.height) + ")");
  }
  for (const std::string& f : intel.features()) maps.try_emplace(f, core::Grid<std::uint8_t>(geometry, 0));
  for (const auto& c : intel.circles) rasterise(c, maps.at(c.feature));
  for (const auto& p : intel.polygons) rasterise(p, maps.at(p.feature));
  return core::Ok{};
}

}  // namespace latnav::perception
