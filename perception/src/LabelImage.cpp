#include "latnav/perception/LabelImage.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <charconv>
#include <filesystem>
#include <fstream>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <set>
#include <sstream>
#include <unordered_map>
#include <utility>

#include "latnav/core/AtomicFile.hpp"
#include "latnav/core/YamlParams.hpp"
#include "latnav/io/ImageHeader.hpp"

namespace latnav::perception {

namespace {

constexpr std::size_t kLookupSize = 65536;

std::uint32_t packRgb(std::uint8_t r, std::uint8_t g, std::uint8_t b) {
  return (static_cast<std::uint32_t>(r) << 16) | (static_cast<std::uint32_t>(g) << 8) | b;
}

std::string rgbText(std::uint32_t rgb) {
  return std::to_string((rgb >> 16) & 0xFF) + " " + std::to_string((rgb >> 8) & 0xFF) + " " +
         std::to_string(rgb & 0xFF);
}

//! Whole-token unsigned integer in [0, maxValue].
bool parseUnsigned(const std::string& token, unsigned maxValue, unsigned& out) {
  if (token.empty()) return false;
  unsigned v = 0;
  const auto r = std::from_chars(token.data(), token.data() + token.size(), v);
  if (r.ec != std::errc() || r.ptr != token.data() + token.size() || v > maxValue) return false;
  out = v;
  return true;
}

std::string matType(const cv::Mat& m) {
  static const std::pair<int, const char*> kDepths[] = {
      {CV_8U, "8-bit unsigned"}, {CV_8S, "8-bit signed"},  {CV_16U, "16-bit unsigned"}, {CV_16S, "16-bit signed"},
      {CV_32S, "32-bit signed"}, {CV_32F, "32-bit float"}, {CV_64F, "64-bit float"},    {CV_16F, "16-bit float"}};
  const char* depth = "unknown depth";
  for (const auto& [d, name] : kDepths)
    if (d == m.depth()) depth = name;
  return std::string(depth) + ", " + std::to_string(m.channels()) + (m.channels() == 1 ? " channel" : " channels");
}

core::Expected<cv::Mat> readImage(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    return core::makeError(path + ": cannot read the image (no such file)");
  if (auto s = io::checkImageFileSize(path); !s) return s.error();
  cv::Mat m;
  try {
    m = cv::imread(path, cv::IMREAD_UNCHANGED);
  } catch (const cv::Exception& e) {
    return core::makeError(path + ": cannot read the image: " + e.what());
  }
  if (m.empty()) return core::makeError(path + ": cannot read the image (missing, or not an image OpenCV decodes)");
  return m;
}

//! yaml-cpp keeps the last of repeated keys silently; a repeated key in a table is a mistake.
core::Status noRepeatedKeys(const YAML::Node& map, const core::ParamReader& where, const std::string& path) {
  if (!map.IsMap()) return core::Ok{};
  std::set<std::string> keys;
  for (const auto& kv : map)
    if (!keys.insert(kv.first.Scalar()).second)
      return core::makeError(where.where(kv.first, path.empty() ? kv.first.Scalar() : path + "." + kv.first.Scalar()) +
                             ": key '" + kv.first.Scalar() + "' appears twice");
  return core::Ok{};
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Colour tables

const ColourLabel* ColourTable::findName(const std::string& name) const {
  for (const auto& l : labels)
    if (l.name == name) return &l;
  return nullptr;
}

const ColourLabel* ColourTable::findId(std::uint16_t id) const {
  for (const auto& l : labels)
    if (l.id == id) return &l;
  return nullptr;
}

core::Expected<ColourTable> parseColourTable(const std::string& text, const std::string& source) {
  ColourTable table;
  std::istringstream in(text);
  std::string line;
  int lineNo = 0;
  std::unordered_map<std::uint32_t, std::string> byColour;
  std::set<std::string> names;
  std::set<unsigned> ids;
  while (std::getline(in, line)) {
    ++lineNo;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::istringstream tokens(line);
    std::vector<std::string> t;
    for (std::string s; tokens >> s;) t.push_back(s);
    if (t.empty() || t[0][0] == '#') continue;
    const std::string where = source + ":" + std::to_string(lineNo) + ": ";
    if (t.size() != 5)
      return core::makeError(where + "expected 'id name R G B' (5 fields), got " + std::to_string(t.size()) +
                             " fields: '" + line + "'");
    unsigned id = 0, rgb[3] = {0, 0, 0};
    if (!parseUnsigned(t[0], LabelImage::kUnlabelled - 1u, id))
      return core::makeError(where + "expected a label id in [0, 65534], got '" + t[0] + "'");
    for (int c = 0; c < 3; ++c)
      if (!parseUnsigned(t[2 + c], 255, rgb[c]))
        return core::makeError(where + "expected the " +
                               std::string(c == 0   ? "red"
                                           : c == 1 ? "green"
                                                    : "blue") +
                               " value of '" + t[1] + "' in [0, 255], got '" + t[2 + c] + "'");
    if (!ids.insert(id).second) return core::makeError(where + "label id " + t[0] + " appears twice");
    if (!names.insert(t[1]).second) return core::makeError(where + "label name '" + t[1] + "' appears twice");
    const std::uint32_t key = packRgb(static_cast<std::uint8_t>(rgb[0]), static_cast<std::uint8_t>(rgb[1]),
                                      static_cast<std::uint8_t>(rgb[2]));
    if (auto [it, fresh] = byColour.emplace(key, t[1]); !fresh)
      return core::makeError(where + "colour " + rgbText(key) + " of '" + t[1] + "' is already the colour of '" +
                             it->second + "'");
    table.labels.push_back({static_cast<std::uint16_t>(id), t[1], static_cast<std::uint8_t>(rgb[0]),
                            static_cast<std::uint8_t>(rgb[1]), static_cast<std::uint8_t>(rgb[2])});
  }
  if (table.labels.empty()) return core::makeError(source + ": expected 'id name R G B' lines, found none");
  return table;
}

core::Expected<ColourTable> readColourTable(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) return core::makeError(path + ": cannot open the colour table");
  std::ostringstream ss;
  ss << f.rdbuf();
  return parseColourTable(ss.str(), path);
}

// ---------------------------------------------------------------------------------------------
// Label images

LabelImageRead decodeColourLabels(const std::uint8_t* pixels, int width, int height, int channels,
                                  std::size_t rowStride, const ColourTable& colours) {
  LabelImageRead out;
  out.image = LabelImage(width, height);
  std::unordered_map<std::uint32_t, std::uint16_t> byColour;
  byColour.reserve(colours.labels.size() * 2);
  for (const auto& l : colours.labels) byColour.emplace(packRgb(l.red, l.green, l.blue), l.id);
  std::set<std::uint32_t> unknown;
  // Label images are piecewise constant: the previous pixel's colour is the usual answer.
  std::uint32_t lastRgb = 0xFFFFFFFFu;
  std::uint16_t lastId = LabelImage::kUnlabelled;
  for (int v = 0; v < height; ++v) {
    const std::uint8_t* row = pixels + static_cast<std::size_t>(v) * rowStride;
    std::uint16_t* ids = out.image.ids.data() + static_cast<std::size_t>(v) * static_cast<std::size_t>(width);
    for (int u = 0; u < width; ++u) {
      const std::uint8_t* p = row + static_cast<std::size_t>(u) * static_cast<std::size_t>(channels);
      const std::uint32_t rgb = packRgb(p[0], p[1], p[2]);
      if (rgb != lastRgb) {
        lastRgb = rgb;
        const auto it = byColour.find(rgb);
        lastId = it == byColour.end() ? LabelImage::kUnlabelled : it->second;
        if (it == byColour.end()) unknown.insert(rgb);
      }
      ids[u] = lastId;
      if (lastId == LabelImage::kUnlabelled) ++out.unknownPixels;
    }
  }
  out.unknownColours = unknown.size();
  return out;
}

core::Expected<LabelImageRead> readClassIdImage(const std::string& path) {
  auto m = readImage(path);
  if (!m) return m.error();
  if (m->channels() != 1)
    return core::makeError(path + ": expected a class-id image (8- or 16-bit, 1 channel), got " + matType(*m) +
                           ": a colour label image needs a colour table (readColourLabelImage)");
  if (m->depth() != CV_8U && m->depth() != CV_16U)
    return core::makeError(path + ": expected a class-id image (8- or 16-bit unsigned, 1 channel), got " + matType(*m));
  LabelImageRead out;
  out.image = LabelImage(m->cols, m->rows);
  for (int v = 0; v < m->rows; ++v) {
    std::uint16_t* ids = out.image.ids.data() + static_cast<std::size_t>(v) * static_cast<std::size_t>(m->cols);
    if (m->depth() == CV_8U) {
      const std::uint8_t* row = m->ptr<std::uint8_t>(v);
      std::copy(row, row + m->cols, ids);
    } else {
      const std::uint16_t* row = m->ptr<std::uint16_t>(v);
      std::copy(row, row + m->cols, ids);
    }
  }
  return out;
}

core::Status writeClassIdImage(const LabelImage& image, const std::string& path) {
  if (image.width < 1 || image.height < 1 ||
      image.ids.size() != static_cast<std::size_t>(image.width) * static_cast<std::size_t>(image.height))
    return core::makeError(path + ": expected a label image of at least 1 x 1 px with width * height ids, got " +
                           std::to_string(image.width) + " x " + std::to_string(image.height) + " px and " +
                           std::to_string(image.ids.size()) + " ids");
  // The Mat views the ids (row-major, 16-bit): no copy.
  const cv::Mat m(image.height, image.width, CV_16UC1, const_cast<std::uint16_t*>(image.ids.data()));
  std::vector<std::uint8_t> png;
  try {
    if (!cv::imencode(".png", m, png)) return core::makeError(path + ": cannot encode the label image as PNG");
  } catch (const cv::Exception& e) {
    return core::makeError(path + ": cannot encode the label image as PNG: " + e.what());
  }
  return core::writeFileAtomic(path, std::string_view(reinterpret_cast<const char*>(png.data()), png.size()));
}

core::Expected<LabelImageRead> readColourLabelImage(const std::string& path, const ColourTable& colours) {
  auto m = readImage(path);
  if (!m) return m.error();
  if (m->depth() != CV_8U || (m->channels() != 3 && m->channels() != 4))
    return core::makeError(path + ": expected a colour label image (8-bit RGB or RGBA), got " + matType(*m) +
                           (m->channels() == 1 ? ": a class-id image needs no colour table (readClassIdImage)" : ""));
  // OpenCV decodes to BGR(A); the decoder wants R first.
  cv::Mat rgb;
  cv::Mat channels[4];
  cv::split(*m, channels);
  std::swap(channels[0], channels[2]);
  cv::merge(channels, static_cast<std::size_t>(m->channels()), rgb);
  return decodeColourLabels(rgb.data, rgb.cols, rgb.rows, rgb.channels(), rgb.step[0], colours);
}

// ---------------------------------------------------------------------------------------------
// Terrain class tables

TerrainClassTable::TerrainClassTable() : lookup_(kLookupSize, kNoClass), ignored_(kLookupSize, false) {}

int TerrainClassTable::classIndex(const std::string& name) const {
  for (std::size_t i = 0; i < names_.size(); ++i)
    if (names_[i] == name) return static_cast<int>(i);
  return -1;
}

core::Expected<TerrainClassTable> TerrainClassTable::create(
    std::vector<std::string> names, const std::vector<std::pair<std::uint16_t, int>>& idToClass,
    const std::vector<std::uint16_t>& ignored) {
  if (names.empty()) return core::makeError("terrain classes: expected at least one class, got none");
  if (names.size() > static_cast<std::size_t>(kMaxClasses))
    return core::makeError("terrain classes: expected at most " + std::to_string(kMaxClasses) + " classes, got " +
                           std::to_string(names.size()));
  std::set<std::string> seen;
  for (const auto& n : names) {
    if (n.empty()) return core::makeError("terrain classes: expected class names, not empty, got an empty name");
    if (!seen.insert(n).second) return core::makeError("terrain classes: class '" + n + "' appears twice");
  }
  TerrainClassTable t;
  t.names_ = std::move(names);
  for (const auto& [id, cls] : idToClass) {
    if (id == LabelImage::kUnlabelled)
      return core::makeError("terrain classes: label id 65535 is kUnlabelled and cannot vote for a class");
    if (cls < 0 || cls >= t.classCount())
      return core::makeError("terrain classes: label id " + std::to_string(id) + ": expected a class index in [0, " +
                             std::to_string(t.classCount()) + "), got " + std::to_string(cls));
    if (t.lookup_[id] != kNoClass)
      return core::makeError("terrain classes: label id " + std::to_string(id) + " is mapped to both '" +
                             t.names_[t.lookup_[id]] + "' and '" + t.names_[static_cast<std::size_t>(cls)] + "'");
    t.lookup_[id] = static_cast<std::uint8_t>(cls);
  }
  for (const std::uint16_t id : ignored) {
    if (t.lookup_[id] != kNoClass)
      return core::makeError("terrain classes: label id " + std::to_string(id) + " is both in class '" +
                             t.names_[t.lookup_[id]] + "' and ignored");
    t.ignored_[id] = true;
  }
  return t;
}

core::Expected<TerrainClassTable> TerrainClassTable::identity(std::vector<std::string> names) {
  std::vector<std::pair<std::uint16_t, int>> pairs;
  for (std::size_t i = 0; i < names.size(); ++i) pairs.emplace_back(static_cast<std::uint16_t>(i), static_cast<int>(i));
  return create(std::move(names), pairs);
}

namespace {

//! A label in a class table: a vocabulary name, or an id.
core::Expected<std::uint16_t> resolveLabel(const YAML::Node& node, const std::string& keyPath,
                                           const core::ParamReader& where, const ColourTable* vocabulary) {
  if (!node.IsScalar())
    return core::makeError(where.where(node, keyPath) + ": expected a segmenter label name or id, got '" +
                           core::ParamReader::text(node) + "'");
  const std::string s = node.Scalar();
  if (vocabulary)
    if (const ColourLabel* l = vocabulary->findName(s)) return l->id;
  unsigned id = 0;
  if (parseUnsigned(s, LabelImage::kUnlabelled - 1u, id)) {
    if (vocabulary && !vocabulary->findId(static_cast<std::uint16_t>(id)))
      return core::makeError(where.where(node, keyPath) + ": label id " + s + " is not in the colour table");
    return static_cast<std::uint16_t>(id);
  }
  std::string known;
  if (vocabulary)
    for (const auto& l : vocabulary->labels) known += (known.empty() ? "" : ", ") + l.name;
  return core::makeError(where.where(node, keyPath) + ": expected " +
                         (vocabulary ? "a label of the colour table (" + known + ") or its id"
                                     : std::string("a label id in [0, 65534] (no colour table gives names)")) +
                         ", got '" + s + "'");
}

core::Expected<TerrainClassTable> parseClassTableNode(const YAML::Node& root, const std::string& source,
                                                      const ColourTable* vocabulary) {
  if (!root.IsMap())
    return core::makeError(source + ": expected a mapping with classes (and optional ignore, unlisted), got '" +
                           core::ParamReader::text(root) + "'");
  core::ParamReader top(root, source, "");
  if (auto s = noRepeatedKeys(root, top, ""); !s) return s.error();
  std::string unlisted = "error";
  top.allow("classes").allow("ignore").get("unlisted", unlisted, "'error' or 'ignore'",
                                           [](const std::string& v) { return v == "error" || v == "ignore"; });
  if (auto s = top.finish(); !s) return s.error();
  const YAML::Node classes = root["classes"];
  if (!classes) return core::makeError(top.where(root) + ": missing key 'classes' (expected a list of {name, labels})");
  if (!classes.IsSequence() || classes.size() == 0)
    return core::makeError(top.where(classes, "classes") + ": expected a non-empty list of {name, labels}, got '" +
                           core::ParamReader::text(classes) + "'");

  std::vector<std::string> names;
  std::vector<std::pair<std::uint16_t, int>> pairs;
  std::vector<std::uint16_t> ignored;
  std::unordered_map<std::uint16_t, std::string> claimedBy;  // id -> where it was claimed
  auto claim = [&](std::uint16_t id, const std::string& by, const YAML::Node& n,
                   const std::string& keyPath) -> core::Status {
    if (auto [it, fresh] = claimedBy.emplace(id, by); !fresh)
      return core::makeError(top.where(n, keyPath) + ": label '" + core::ParamReader::text(n) + "' is already in " +
                             it->second);
    return core::Ok{};
  };
  for (std::size_t i = 0; i < classes.size(); ++i) {
    const std::string path = "classes[" + std::to_string(i) + "]";
    const YAML::Node c = classes[i];
    if (!c.IsMap())
      return core::makeError(top.where(c, path) + ": expected {name, labels}, got '" + core::ParamReader::text(c) +
                             "'");
    core::ParamReader r(c, source, path);
    if (auto s = noRepeatedKeys(c, r, ""); !s) return s.error();
    std::string name;
    r.require("name", name, "a terrain class name (a layer name, not empty)", [](const std::string& n) {
       return !n.empty();
     }).allow("labels");
    if (auto s = r.finish(); !s) return s.error();
    const YAML::Node labels = c["labels"];
    if (!labels) return core::makeError(r.where(c) + ": missing key 'labels' (expected a list of segmenter labels)");
    if (!labels.IsSequence() || labels.size() == 0)
      return core::makeError(r.where(labels, "labels") + ": expected a non-empty list of segmenter labels, got '" +
                             core::ParamReader::text(labels) + "'");
    if (std::find(names.begin(), names.end(), name) != names.end())
      return core::makeError(r.where(c["name"], "name") + ": class '" + name + "' appears twice");
    for (std::size_t j = 0; j < labels.size(); ++j) {
      const std::string keyPath = "labels[" + std::to_string(j) + "]";
      auto id = resolveLabel(labels[j], keyPath, r, vocabulary);
      if (!id) return id.error();
      if (auto s = claim(*id, "class '" + name + "'", labels[j], path + "." + keyPath); !s) return s.error();
      pairs.emplace_back(*id, static_cast<int>(names.size()));
    }
    names.push_back(name);
  }
  if (const YAML::Node ignore = root["ignore"]) {
    if (!ignore.IsSequence())
      return core::makeError(top.where(ignore, "ignore") + ": expected a list of segmenter labels, got '" +
                             core::ParamReader::text(ignore) + "'");
    for (std::size_t j = 0; j < ignore.size(); ++j) {
      const std::string keyPath = "ignore[" + std::to_string(j) + "]";
      auto id = resolveLabel(ignore[j], keyPath, top, vocabulary);
      if (!id) return id.error();
      if (auto s = claim(*id, "'ignore'", ignore[j], keyPath); !s) return s.error();
      ignored.push_back(*id);
    }
  }
  if (unlisted == "error" && vocabulary) {
    std::string missing;
    for (const auto& l : vocabulary->labels)
      if (!claimedBy.count(l.id)) missing += (missing.empty() ? "" : ", ") + l.name;
    if (!missing.empty())
      return core::makeError(top.where(classes, "classes") +
                             ": every label of the colour table must be in a class or in 'ignore' (or set "
                             "'unlisted: ignore'); not listed: " +
                             missing);
  }
  auto table = TerrainClassTable::create(std::move(names), pairs, ignored);
  if (!table) return core::makeError(source + ": " + table.error().message);
  table->setUnlistedIgnored(unlisted == "ignore");
  table->setSource(source);
  return table;
}

}  // namespace

core::Expected<TerrainClassTable> parseTerrainClassTable(const std::string& yamlText, const std::string& source,
                                                         const ColourTable* vocabulary) {
  auto parsed = core::parseYaml(yamlText, source);
  if (!parsed) return parsed.error();
  const YAML::Node root = *parsed;
  return parseClassTableNode(root, source, vocabulary);
}

core::Expected<TerrainClassTable> readTerrainClassTable(const std::string& path, const ColourTable* vocabulary) {
  auto root = core::loadYamlFile(path);
  if (!root) return root.error();
  return parseClassTableNode(*root, path, vocabulary);
}

std::string formatTerrainClassTable(const TerrainClassTable& table, const std::string& comment) {
  std::string out;
  std::istringstream in(comment);
  for (std::string line; std::getline(in, line);) out += "# " + line + "\n";
  std::vector<std::vector<unsigned>> ids(static_cast<std::size_t>(table.classCount()));
  std::vector<unsigned> ignored;
  for (unsigned id = 0; id < LabelImage::kUnlabelled; ++id) {
    const std::uint8_t c = table.classOf(static_cast<std::uint16_t>(id));
    if (c != TerrainClassTable::kNoClass)
      ids[c].push_back(id);
    else if (table.listed(static_cast<std::uint16_t>(id)))
      ignored.push_back(id);
  }
  const auto list = [](const std::vector<unsigned>& v) {
    std::string s = "[";
    for (std::size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + std::to_string(v[i]);
    return s + "]";
  };
  out += "classes:\n";
  for (int i = 0; i < table.classCount(); ++i)
    out += "  - name: " + table.classNames()[static_cast<std::size_t>(i)] + "\n    labels: " +
           list(ids[static_cast<std::size_t>(i)]) + "\n";
  if (!ignored.empty()) out += "ignore: " + list(ignored) + "\n";
  out += std::string("unlisted: ") + (table.unlistedIgnored() ? "ignore" : "error") + "\n";
  return out;
}

}  // namespace latnav::perception
