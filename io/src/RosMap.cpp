#include "latnav/io/RosMap.hpp"

#include <yaml-cpp/yaml.h>

#include <zlib.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <opencv2/imgcodecs.hpp>
#include <optional>
#include <sstream>
#include <vector>

#include "latnav/core/AtomicFile.hpp"
#include "latnav/core/GridLimits.hpp"
#include "latnav/core/Version.hpp"
#include "latnav/io/ImageHeader.hpp"
#include "latnav/io/Nav2Codes.hpp"

namespace latnav::io {

namespace fs = std::filesystem;

namespace {

//! The YAML key with the image file's CRC-32, written by writeRosMap and checked when present.
constexpr const char* kCrcKey = "latnav_image_crc32";

std::uint32_t imageCrc32(const unsigned char* data, std::size_t size) {
  uLong crc = crc32(0L, Z_NULL, 0);
  while (size > 0) {
    const uInt n = static_cast<uInt>(std::min<std::size_t>(size, 1u << 30));
    crc = crc32(crc, data, n);
    data += n;
    size -= n;
  }
  return static_cast<std::uint32_t>(crc);
}

template <typename T>
core::Expected<T> get(const YAML::Node& root, const char* key, const std::string& file, const char* expected) {
  const YAML::Node n = root[key];
  if (!n) return core::makeError(file + ": missing key '" + key + "' (expected " + expected + ")");
  try {
    return n.as<T>();
  } catch (const YAML::Exception&) {
    std::ostringstream ss;
    ss << n;
    return core::makeError(file + ":" + std::to_string(n.Mark().line + 1) + ": key '" + key + "': expected " +
                           expected + ", got '" + ss.str() + "'");
  }
}

//! The map YAML, read first (core::readFile): yaml-cpp's LoadFile lets a directory's read error
//! escape as std::ios_base::failure (found by fuzz_profile: a static layer's file: naming a folder).
core::Status loadMapYaml(const std::string& yamlPath, YAML::Node& root) {
  const auto text = core::readFile(yamlPath);
  if (!text) return core::makeError(yamlPath + ": cannot open map YAML (" + text.error().message + ")");
  try {
    root = YAML::Load(*text);
  } catch (const YAML::Exception& e) {
    return core::makeError(yamlPath + ":" + std::to_string(e.mark.line + 1) + ": malformed YAML: " + e.msg);
  }
  if (!root.IsMap()) return core::makeError(yamlPath + ": expected a YAML mapping with image, resolution, origin");
  return core::Ok{};
}

//! Every key is a name map_server or latnav writes.
core::Status checkKeyNames(const YAML::Node& root, const std::string& yamlPath) {
  static const char* const kKnown[] = {"image", "resolution", "origin", "negate", "occupied_thresh", "free_thresh", "mode",
                                       kCrcKey, "latnav_costmap", "latnav_costmap_source", "latnav_cost_per_level",
                                       "latnav_cost_max", "latnav_inscribed_cost", "latnav_unknown_cost"};
  for (const auto& kv : root) {
    if (!kv.first.IsScalar())
      return core::makeError(yamlPath + ":" + std::to_string(kv.first.Mark().line + 1) +
                             ": expected a key name (image, resolution, origin, ...), got a " +
                             (kv.first.IsNull() ? "null" : kv.first.IsSequence() ? "list" : "mapping") + " as a key");
    const std::string k = kv.first.Scalar();
    bool known = false;
    for (const char* c : kKnown) known = known || k == c;
    if (!known)
      return core::makeError(yamlPath + ":" + std::to_string(kv.first.Mark().line + 1) + ": unknown key '" + k +
                             "' (expected image, resolution, origin, negate, occupied_thresh, free_thresh, mode)");
  }
  return core::Ok{};
}

//! What the YAML says beside the fields RosMap keeps itself.
struct MapKeys {
  std::string image;
  double resolution = 0.0;
  std::vector<double> origin;
  int negate = 0;
  std::optional<Nav2CostScale> nav2;  //!< a latnav Nav2 costmap: its pixels are codes, decoded with this scale
};

//! map_server's keys, in this order: image, resolution, origin, negate, the thresholds, mode.
core::Status readMapServerKeys(YAML::Node& root, const std::string& yamlPath, RosMap& map, MapKeys& keys) {
  auto image = get<std::string>(root, "image", yamlPath, "an image file name");
  if (!image) return image.error();
  keys.image = *image;
  auto res = get<double>(root, "resolution", yamlPath, "a resolution in m/cell > 0");
  if (!res) return res.error();
  if (!(*res > 0) || !std::isfinite(*res))
    return core::makeError(yamlPath + ": key 'resolution': expected > 0, got " + std::to_string(*res));
  keys.resolution = *res;
  auto origin = get<std::vector<double>>(root, "origin", yamlPath, "[x, y, yaw]");
  if (!origin) return origin.error();
  if (origin->size() != 3 || !std::isfinite((*origin)[0]) || !std::isfinite((*origin)[1]))
    return core::makeError(yamlPath + ": key 'origin': expected [x, y, yaw] with 3 finite numbers, got " +
                           std::to_string(origin->size()) + " values");
  if (!(std::fabs((*origin)[2]) <= 1e-9))  // NaN too (found by scripts/mutate-cli.py: it was taken as 0)
    return core::makeError(yamlPath + ": key 'origin': a rotated map (yaw " + std::to_string((*origin)[2]) +
                           ") is not supported; expected yaw 0");
  keys.origin = *origin;
  if (root["negate"]) {
    auto n = get<int>(root, "negate", yamlPath, "0 or 1");
    if (!n) return n.error();
    keys.negate = *n;
  }
  if (root["occupied_thresh"]) {
    auto v = get<double>(root, "occupied_thresh", yamlPath, "a number in [0, 1]");
    if (!v) return v.error();
    map.occupiedThreshold = *v;
  }
  if (root["free_thresh"]) {
    auto v = get<double>(root, "free_thresh", yamlPath, "a number in [0, 1]");
    if (!v) return v.error();
    map.freeThreshold = *v;
  }
  if (!(map.freeThreshold >= 0 && map.freeThreshold < map.occupiedThreshold && map.occupiedThreshold <= 1))
    return core::makeError(yamlPath + ": expected 0 <= free_thresh < occupied_thresh <= 1, got " +
                           std::to_string(map.freeThreshold) + " and " + std::to_string(map.occupiedThreshold));
  if (root["mode"]) {
    auto m = get<std::string>(root, "mode", yamlPath, "trinary, scale or raw");
    if (!m) return m.error();
    if (*m == "trinary") map.mode = RosMapMode::Trinary;
    else if (*m == "scale") map.mode = RosMapMode::Scale;
    else if (*m == "raw") map.mode = RosMapMode::Raw;
    else return core::makeError(yamlPath + ": key 'mode': expected trinary, scale or raw, got '" + *m + "'");
  }
  return core::Ok{};
}

//! A latnav Nav2 costmap (writeNav2Costmap, key latnav_costmap): raw, not negated, with the scale
//! its codes were written with.
core::Status readNav2Keys(YAML::Node& root, const std::string& yamlPath, const RosMap& map, MapKeys& keys) {
  if (!root["latnav_costmap"]) return core::Ok{};
  auto convention = get<std::string>(root, "latnav_costmap", yamlPath, kNav2CostmapConvention);
  if (!convention) return convention.error();
  if (*convention != kNav2CostmapConvention)
    return core::makeError(yamlPath + ": key 'latnav_costmap': expected " + kNav2CostmapConvention + ", got '" +
                           *convention + "'");
  if (map.mode != RosMapMode::Raw || keys.negate != 0) {
    const char* mode = map.mode == RosMapMode::Raw ? "raw" : (map.mode == RosMapMode::Scale ? "scale" : "trinary");
    return core::makeError(yamlPath +
                           ": a latnav Nav2 costmap (latnav_costmap) has mode: raw and negate: 0, got mode " + mode +
                           " and negate " + std::to_string(keys.negate));
  }
  auto perLevel = get<double>(root, "latnav_cost_per_level", yamlPath, "the cost of one level, a number > 0");
  if (!perLevel) return perLevel.error();
  if (!(*perLevel > 0) || !std::isfinite(*perLevel))
    return core::makeError(yamlPath + ": key 'latnav_cost_per_level': expected a finite number > 0, got " +
                           std::to_string(*perLevel));
  auto inscribed = get<double>(root, "latnav_inscribed_cost", yamlPath, "the cost of code 253, >= 0 (.inf: lethal)");
  if (!inscribed) return inscribed.error();
  if (!(*inscribed >= 0))
    return core::makeError(yamlPath + ": key 'latnav_inscribed_cost': expected >= 0 (.inf: lethal), got " +
                           std::to_string(*inscribed));
  keys.nav2 = Nav2CostScale{*perLevel, static_cast<float>(*inscribed)};
  return core::Ok{};
}

//! The image file `image` names: relative to the YAML's folder, else its file name in that
//! folder; a regular file. Sets map.imagePath.
core::Status findImage(const std::string& yamlPath, const std::string& image, RosMap& map) {
  fs::path img(image);
  const fs::path yamlDir = fs::path(yamlPath).parent_path();
  if (img.is_relative()) img = yamlDir / img;
  if (!fs::exists(img)) {
    const fs::path fallback = yamlDir / fs::path(image).filename();
    if (!fs::exists(fallback))
      return core::makeError(yamlPath + ": key 'image': '" + image + "' not found (also looked for " +
                             fallback.string() + ")");
    img = fallback;
  }
  // A folder (`image: maps/`, or a name whose fallback is the YAML's own folder) or a device: reading
  // it threw std::ios_base::failure out of the reader (found by fuzzing).
  if (std::error_code ec; !fs::is_regular_file(img, ec))
    return core::makeError(yamlPath + ": key 'image': '" + image + "' is " + img.string() +
                           ", which is not a file (expected a PGM or PNG image file)");
  map.imagePath = img.string();
  return core::Ok{};
}

//! One read of the image file: its bytes are checked against the YAML's CRC-32 (when given) and
//! decoded from memory.
core::Status readImageBytes(YAML::Node& root, const std::string& yamlPath, const RosMap& map,
                            std::vector<unsigned char>& bytes) {
  try {
    std::ifstream in(map.imagePath, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  } catch (const std::ios_base::failure& e) {
    return core::makeError(map.imagePath + ": cannot read the map image (" + e.what() + ")");
  }
  if (root[kCrcKey]) {
    auto recorded = get<std::uint32_t>(root, kCrcKey, yamlPath, "the image's CRC-32, an integer");
    if (!recorded) return recorded.error();
    const std::uint32_t actual = imageCrc32(bytes.data(), bytes.size());
    if (actual != *recorded)
      return core::makeError(yamlPath + ": key '" + kCrcKey + "': the image " + map.imagePath + " has CRC-32 " +
                             std::to_string(actual) + ", not the " + std::to_string(*recorded) +
                             " written with this YAML: the pair is inconsistent (written apart, or interrupted "
                             "between the image and the YAML); rebuild the map");
  }
  return core::Ok{};
}

//! The image's grey levels, within the grid size limit: checked before decoding when the header
//! says the size (PGM, PNG), after it otherwise.
core::Status decodeImage(YAML::Node& root, const std::string& yamlPath, const std::string& image,
                         const std::string& imagePath, const std::vector<unsigned char>& bytes, cv::Mat& pixels) {
  const auto tooBig = [&](double w, double h) -> std::optional<core::Error> {
    if (const std::string p = core::gridCellLimitProblem(w, h); !p.empty())
      return core::makeError(yamlPath + ":" + std::to_string(root["image"].Mark().line + 1) + ": image " + image +
                             " is " + p);
    return std::nullopt;
  };
  if (const auto size = io::imageHeaderSize(bytes)) {
    if (size->width < 0)
      return core::makeError(yamlPath + ":" + std::to_string(root["image"].Mark().line + 1) + ": image " + image +
                             ": malformed PGM header (expected the width and the height as whole numbers)");
    if (auto e = tooBig(size->width, size->height)) return *e;
  }
  try {
    if (!bytes.empty()) pixels = cv::imdecode(bytes, cv::IMREAD_GRAYSCALE);
  } catch (const cv::Exception& e) {
    return core::makeError(imagePath + ": cannot decode image: " + e.what());
  }
  if (pixels.empty()) return core::makeError(imagePath + ": cannot read the map image (missing, empty or not an image)");
  if (auto e = tooBig(pixels.cols, pixels.rows)) return *e;
  return core::Ok{};
}

//! The pixels as occupancy (map_server's rules for the mode, the first image row at the top of the
//! map), or as decoded Nav2 costs.
void convertPixels(const cv::Mat& pixels, const MapKeys& keys, RosMap& map) {
  core::GridGeometry geo{pixels.cols, pixels.rows, keys.resolution, {keys.origin[0], keys.origin[1]}};
  map.occupancy = core::Grid<float>(geo, 0.0f);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const auto& nav2 = keys.nav2;
  const int negate = keys.negate;
  if (nav2) map.nav2Costs = core::CostGrid(geo, 0.0f);
  for (int r = 0; r < pixels.rows; ++r) {
    const int y = pixels.rows - 1 - r;  // first image row = top of the map
    const unsigned char* row = pixels.ptr<unsigned char>(r);
    if (nav2) {
      for (int x = 0; x < pixels.cols; ++x) {
        (*map.nav2Costs)(x, y) = decodeNav2Cost(row[x], *nav2);
        map.occupancy(x, y) = row[x] == kNav2LethalObstacle ? 1.0f : (row[x] == kNav2NoInformation ? nan : 0.0f);
      }
      continue;
    }
    for (int x = 0; x < pixels.cols; ++x) {
      const double v = row[x];
      const double p = negate ? v / 255.0 : (255.0 - v) / 255.0;
      float out = static_cast<float>(p);
      if (map.mode == RosMapMode::Trinary) {
        out = p > map.occupiedThreshold ? 1.0f : (p < map.freeThreshold ? 0.0f : nan);
      } else if (map.mode == RosMapMode::Scale) {
        if (p > map.occupiedThreshold) out = 1.0f;
        else if (p < map.freeThreshold) out = 0.0f;
        else if (v == 205 && !negate) out = nan;  // map_server's unknown grey
      }
      map.occupancy(x, y) = out;
    }
  }
}

}  // namespace

core::Expected<RosMap> readRosMap(const std::string& yamlPath) {
  YAML::Node root;
  if (auto s = loadMapYaml(yamlPath, root); !s) return s.error();
  if (auto s = checkKeyNames(root, yamlPath); !s) return s.error();
  RosMap map;
  map.yamlPath = yamlPath;
  MapKeys keys;
  if (auto s = readMapServerKeys(root, yamlPath, map, keys); !s) return s.error();
  if (auto s = readNav2Keys(root, yamlPath, map, keys); !s) return s.error();
  if (auto s = findImage(yamlPath, keys.image, map); !s) return s.error();
  std::vector<unsigned char> bytes;
  if (auto s = readImageBytes(root, yamlPath, map, bytes); !s) return s.error();
  cv::Mat pixels;
  if (auto s = decodeImage(root, yamlPath, keys.image, map.imagePath, bytes, pixels); !s) return s.error();
  convertPixels(pixels, keys, map);
  return map;
}

core::CostGrid RosMap::toCostGrid(const CostParams& params) const {
  if (nav2Costs) {
    core::CostGrid out = *nav2Costs;
    for (float& c : out.values()) c = std::isnan(c) ? params.unknownCost : c;
    return out;
  }
  core::CostGrid out(occupancy.geometry(), 0.0f);
  const float inf = std::numeric_limits<float>::infinity();
  for (std::size_t i = 0; i < occupancy.size(); ++i) {
    const float p = occupancy[i];
    if (std::isnan(p)) {
      out[i] = params.unknownCost;
    } else if (p >= static_cast<float>(occupiedThreshold) || p >= 1.0f) {
      out[i] = inf;
    } else if (p <= static_cast<float>(freeThreshold)) {
      out[i] = 0.0f;
    } else {
      out[i] = params.scaleMaxCost * static_cast<float>((p - freeThreshold) / (occupiedThreshold - freeThreshold));
    }
  }
  return out;
}

core::Grid<std::uint8_t> RosMap::occupiedMask() const {
  core::Grid<std::uint8_t> mask(occupancy.geometry(), 0);
  for (std::size_t i = 0; i < mask.size(); ++i) mask[i] = occupancy[i] >= occupiedThreshold ? 1 : 0;
  return mask;
}

void RosMap::countTrinary(std::size_t& occupied, std::size_t& freeCells, std::size_t& unknown) const {
  occupied = freeCells = unknown = 0;
  for (std::size_t i = 0; i < occupancy.size(); ++i) {
    const float p = occupancy[i];
    if (std::isnan(p)) ++unknown;
    else if (p >= 1.0f || p > occupiedThreshold) ++occupied;
    else if (p < freeThreshold || p == 0.0f) ++freeCells;
    else ++unknown;
  }
}

core::Status writeRosMap(const core::Grid<float>& occupancy, const std::string& yamlPath) {
  core::Grid<std::uint8_t> pixels(occupancy.geometry(), 0);
  for (std::size_t i = 0; i < pixels.size(); ++i) {
    const float p = occupancy[i];
    pixels[i] = std::isnan(p) ? 205 : (p >= 0.65f ? 0 : 254);
  }
  return writeRosMapImage(pixels, yamlPath, RosMapMode::Trinary);
}

core::Status writeRosMapImage(const core::Grid<std::uint8_t>& pixels, const std::string& yamlPath, RosMapMode mode,
                              const std::string& extraYaml) {
  const auto& g = pixels.geometry();
  // What readRosMap would refuse is not written.
  if (const std::string p = core::gridCellLimitProblem(g.width, g.height); !p.empty())
    return core::makeError(yamlPath + ": the map is " + p);
  cv::Mat img(g.height, g.width, CV_8UC1);
  for (int y = 0; y < g.height; ++y)
    for (int x = 0; x < g.width; ++x) img.at<unsigned char>(g.height - 1 - y, x) = pixels(x, y);
  const fs::path pgm = fs::path(yamlPath).replace_extension(".pgm");
  std::vector<unsigned char> buf;
  if (!cv::imencode(".pgm", img, buf)) return core::makeError(pgm.string() + ": cannot encode PGM");
  // Two files, each written atomically, image first: a crash between the two renames leaves the old
  // YAML beside the new image. The YAML records the image's CRC-32 (a key ROS tools ignore) so that
  // readRosMap refuses such a pair instead of using it.
  const std::uint32_t crc = imageCrc32(buf.data(), buf.size());
  if (auto s = core::writeFileAtomic(pgm.string(), std::string(buf.begin(), buf.end())); !s) return s;
  const char* modeName = mode == RosMapMode::Raw ? "raw" : (mode == RosMapMode::Scale ? "scale" : "trinary");
  std::ostringstream y;
  y.precision(10);
  y << "# written by latnav " << kVersion << " (format_version " << kFormatVersion << ")\n"
    << "image: " << pgm.filename().string() << "\nmode: " << modeName << "\nresolution: " << g.resolution_m
    << "\norigin: [" << g.origin.x << ", " << g.origin.y
    << ", 0.0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n"
    << extraYaml << kCrcKey << ": " << crc << "\n";
  return core::writeFileAtomic(yamlPath, y.str());
}

core::CostGrid upsample(const core::CostGrid& grid, int factor) {
  const auto& g = grid.geometry();
  core::GridGeometry out{g.width * factor, g.height * factor, g.resolution_m / factor, g.origin};
  core::CostGrid up(out, 0.0f);
  for (int y = 0; y < out.height; ++y)
    for (int x = 0; x < out.width; ++x) up(x, y) = grid(x / factor, y / factor);
  return up;
}

}  // namespace latnav::io
