#include "latnav/io/LayerStack.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <atomic>
#include <cerrno>
#include <charconv>
#include <climits>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <optional>
#include <set>
#include <string_view>
#include <utility>

#include "latnav/core/GridLimits.hpp"
#include "latnav/core/Log.hpp"
#include "latnav/core/Version.hpp"
#include "latnav/core/YamlParams.hpp"
#include "latnav/io/RosMap.hpp"

namespace latnav::io {

namespace fs = std::filesystem;

namespace {

constexpr const char* kFormatName = "latnav_layer_stack";
constexpr const char* kIndexName = "index.yaml";
constexpr const char* kLayerExtension = ".tiff";
//! Longest layer-file stem taken from a layer name; the rest is cut (uniqueness is kept).
constexpr std::size_t kMaxFileStem = 64;
//! A reader that finds the folder swapped under it starts again this many times at most.
constexpr int kReadAttempts = 3;
//! The most cells a stack may have, read or written (core::kMaxGridCells, as every grid from a
//! file): a corrupted width or height must not make the reader allocate gigabytes (OpenCV
//! allocates a whole image before reading it).
constexpr std::size_t kMaxCells = core::kMaxGridCells;

std::string osError(const std::string& what, const std::string& path) {
  return what + " '" + path + "': " + std::strerror(errno);
}

//! Shortest text that reads back as the same double ("0.05", not "0.050000000000000003").
std::string exactDouble(double v) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof(buf), v);
  return std::string(buf, r.ptr);
}

std::string describe(const core::GridGeometry& g) {
  return std::to_string(g.width) + " x " + std::to_string(g.height) + " cells at " + exactDouble(g.resolution_m) +
         " m/cell, origin (" + exactDouble(g.origin.x) + ", " + exactDouble(g.origin.y) + ")";
}

std::string geometryProblem(const core::GridGeometry& g) {
  if (g.width < 1 || g.height < 1) return "expected at least 1 x 1 cells, got " + describe(g);
  if (!(g.resolution_m > 0) || !std::isfinite(g.resolution_m))
    return "expected a finite resolution > 0 m/cell, got " + describe(g);
  if (!std::isfinite(g.origin.x) || !std::isfinite(g.origin.y)) return "expected a finite origin, got " + describe(g);
  if (g.resolution_m > 1000.0 || std::abs(g.origin.x) > 1e7 || std::abs(g.origin.y) > 1e7)
    return "expected a resolution <= 1000 m/cell and an origin within +-1e7 m, got " + describe(g);
  return "";
}

std::string matType(int type) {
  static const std::pair<int, const char*> kDepths[] = {
      {CV_8U, "8-bit unsigned"}, {CV_8S, "8-bit signed"},  {CV_16U, "16-bit unsigned"}, {CV_16S, "16-bit signed"},
      {CV_32S, "32-bit signed"}, {CV_32F, "32-bit float"}, {CV_64F, "64-bit float"},    {CV_16F, "16-bit float"}};
  const char* depth = "unknown depth";
  for (const auto& [d, name] : kDepths)
    if (d == CV_MAT_DEPTH(type)) depth = name;
  const int channels = CV_MAT_CN(type);
  return std::string(depth) + ", " + std::to_string(channels) + (channels == 1 ? " channel" : " channels");
}

std::string lower(std::string s) {
  for (char& c : s)
    if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
  return s;
}

// ---------------------------------------------------------------------------------------------
// Durable file-system steps.

core::Status writeSynced(const fs::path& path, const void* bytes, std::size_t size) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
  if (fd < 0) return core::makeError(osError("cannot create", path.string()));
  const char* p = static_cast<const char*>(bytes);
  std::size_t written = 0;
  while (written < size) {
    const ssize_t n = ::write(fd, p + written, size - written);
    if (n < 0) {
      if (errno == EINTR) continue;
      const std::string msg = osError("cannot write", path.string());
      ::close(fd);
      return core::makeError(msg);
    }
    written += static_cast<std::size_t>(n);
  }
  if (::fsync(fd) != 0) {
    const std::string msg = osError("cannot fsync", path.string());
    ::close(fd);
    return core::makeError(msg);
  }
  if (::close(fd) != 0) return core::makeError(osError("cannot close", path.string()));
  return core::Ok{};
}

core::Status syncFolder(const fs::path& folder) {
  const int fd = ::open(folder.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return core::makeError(osError("cannot open folder", folder.string()));
  const bool ok = ::fsync(fd) == 0;
  const std::string msg = ok ? "" : osError("cannot fsync folder", folder.string());
  ::close(fd);
  if (!ok) return core::makeError(msg);
  return core::Ok{};
}

//! A fresh sibling of `target` named ".<target>.<tag>-<pid>-<n>"; created when `create`.
core::Expected<fs::path> uniqueSibling(const fs::path& target, const char* tag, bool create) {
  static std::atomic<unsigned> counter{0};  // unique names across threads of this process
  const fs::path parent = target.parent_path();
  for (int attempt = 0; attempt < 1000; ++attempt) {
    const fs::path p = parent / ("." + target.filename().string() + "." + tag + "-" + std::to_string(::getpid()) + "-" +
                                 std::to_string(counter.fetch_add(1)));
    if (create) {
      if (::mkdir(p.c_str(), 0777) == 0) return p;
      if (errno != EEXIST) return core::makeError(osError("cannot create temporary folder", p.string()));
    } else {
      struct stat st {};
      if (::lstat(p.c_str(), &st) != 0 && errno == ENOENT) return p;
    }
  }
  return core::makeError(target.string() + ": cannot find a free temporary name beside it");
}

//! Removes the temporary folder unless the write got through.
struct RemoveOnFailure {
  fs::path path;
  bool keep = false;
  ~RemoveOnFailure() {
    if (keep || path.empty()) return;
    std::error_code ec;
    fs::remove_all(path, ec);
  }
};

//! Puts the complete folder `fresh` at `target`. Where the file system can exchange two names
//! atomically (Linux renameat2), readers see the old stack or the new one and nothing between;
//! elsewhere the old folder is renamed away first, leaving a moment with no folder at all.
core::Status swapIntoPlace(const fs::path& fresh, const fs::path& target, bool targetExists) {
  if (!targetExists) {
    if (::rename(fresh.c_str(), target.c_str()) != 0)
      return core::makeError(osError("cannot rename " + fresh.string() + " to", target.string()));
    return core::Ok{};
  }
  fs::path old;
#ifdef RENAME_EXCHANGE
  if (::renameat2(AT_FDCWD, fresh.c_str(), AT_FDCWD, target.c_str(), RENAME_EXCHANGE) == 0) {
    old = fresh;  // the exchange left the previous stack under the temporary name
  } else if (errno != EINVAL && errno != ENOSYS && errno != ENOTSUP) {
    return core::makeError(osError("cannot exchange " + fresh.string() + " with", target.string()));
  }
#endif
  if (old.empty()) {
    auto away = uniqueSibling(target, "old", false);
    if (!away) return away.error();
    if (::rename(target.c_str(), away->c_str()) != 0)
      return core::makeError(osError("cannot rename the old stack away from", target.string()));
    if (::rename(fresh.c_str(), target.c_str()) != 0) {
      const std::string msg = osError("cannot rename " + fresh.string() + " to", target.string());
      ::rename(away->c_str(), target.c_str());  // put the old stack back
      return core::makeError(msg);
    }
    old = *away;
  }
  std::error_code ec;
  fs::remove_all(old, ec);
  // The write itself succeeded; a leftover is untidy, not an error for the caller.
  if (ec)
    core::logWarn(target.string() + ": new stack in place, but cannot remove the old one at " + old.string() + ": " +
                  ec.message());
  return core::Ok{};
}

// ---------------------------------------------------------------------------------------------
// Index text.

std::string indexText(const LayerStack& stack, const std::vector<std::string>& files) {
  const core::GridGeometry& g = stack.geometry();
  YAML::Emitter e;
  e << YAML::BeginMap;
  e << YAML::Key << "format" << YAML::Value << kFormatName;
  e << YAML::Key << "format_version" << YAML::Value << kFormatVersion;
  e << YAML::Key << "latnav_version" << YAML::Value << kVersion;
  e << YAML::Key << "geometry" << YAML::Value << YAML::BeginMap;
  e << YAML::Key << "width" << YAML::Value << g.width;
  e << YAML::Key << "height" << YAML::Value << g.height;
  e << YAML::Key << "resolution" << YAML::Value << exactDouble(g.resolution_m);
  e << YAML::Key << "origin" << YAML::Value << YAML::Flow << YAML::BeginSeq << exactDouble(g.origin.x)
    << exactDouble(g.origin.y) << YAML::EndSeq;
  e << YAML::EndMap;
  e << YAML::Key << "layers" << YAML::Value << YAML::BeginSeq;
  for (std::size_t i = 0; i < stack.size(); ++i) {
    const LayerInfo& l = stack.layers()[i];
    e << YAML::BeginMap;
    e << YAML::Key << "name" << YAML::Value << l.name;
    e << YAML::Key << "type" << YAML::Value << l.type;
    e << YAML::Key << "units" << YAML::Value << l.units;
    e << YAML::Key << "file" << YAML::Value << files[i];
    e << YAML::EndMap;
  }
  e << YAML::EndSeq;
  e << YAML::Key << "metadata" << YAML::Value << YAML::BeginMap;
  for (const auto& [k, v] : stack.metadata) e << YAML::Key << k << YAML::Value << v;
  e << YAML::EndMap;
  e << YAML::EndMap;
  if (!e.good()) return "";
  return std::string("# latnav layer stack: one 32-bit float single-channel TIFF per layer, row 0 = top of the map\n") +
         e.c_str() + "\n";
}

// ---------------------------------------------------------------------------------------------
// Reading.

//! An open stack folder: files are read relative to this descriptor, so a reader keeps reading
//! the folder it started with even when a writer swaps a new one into its place.
class FolderHandle {
 public:
  explicit FolderHandle(const fs::path& folder) : folder_(folder) {
    fd_ = ::open(folder.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  }
  ~FolderHandle() {
    if (fd_ >= 0) ::close(fd_);
  }
  FolderHandle(const FolderHandle&) = delete;
  FolderHandle& operator=(const FolderHandle&) = delete;
  bool ok() const { return fd_ >= 0; }

  //! The whole file; std::nullopt with errno set when it cannot be opened or read.
  std::optional<std::string> read(const std::string& name) const {
    const int fd = ::openat(fd_, name.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) return std::nullopt;
    std::string out;
    char buf[1 << 16];
    while (true) {
      const ssize_t n = ::read(fd, buf, sizeof(buf));
      if (n < 0) {
        if (errno == EINTR) continue;
        const int saved = errno;
        ::close(fd);
        errno = saved;
        return std::nullopt;
      }
      if (n == 0) break;
      out.append(buf, static_cast<std::size_t>(n));
    }
    ::close(fd);
    return out;
  }
  //! True when the path now names another folder than the one opened (a writer swapped it).
  bool replaced() const {
    struct stat mine {
    }, now{};
    if (::fstat(fd_, &mine) != 0) return false;
    if (::stat(folder_.c_str(), &now) != 0) return true;
    return mine.st_ino != now.st_ino || mine.st_dev != now.st_dev;
  }

 private:
  fs::path folder_;
  int fd_ = -1;
};

struct IndexLayer {
  LayerInfo info;
  std::string file;
};

struct Index {
  core::GridGeometry geometry;
  std::vector<IndexLayer> layers;
  std::map<std::string, std::string> metadata;
};

bool isPlainFileName(const std::string& f) {
  return !f.empty() && f != "." && f != ".." && f.find('/') == std::string::npos && f.find('\0') == std::string::npos;
}

//! yaml-cpp keeps both copies of a repeated key, and a lookup silently takes the first.
core::Status noRepeatedKeys(const YAML::Node& map, const std::string& file, const std::string& path) {
  std::set<std::string> seen;
  for (const auto& kv : map) {
    const std::string key = kv.first.Scalar();
    if (!seen.insert(key).second)
      return core::makeError(file + ":" + std::to_string(kv.first.Mark().line + 1) + ": key '" +
                             (path.empty() ? key : path + "." + key) + "' appears twice");
  }
  return core::Ok{};
}

//! Validates the parsed index; every error names the file, line and key path.
core::Expected<Index> parseIndex(const YAML::Node& root, const std::string& file) {
  if (!root.IsMap())
    return core::makeError(file +
                           ": expected a YAML mapping with format, format_version, latnav_version, geometry, "
                           "layers, metadata; got '" +
                           core::ParamReader::text(root) + "'");
  if (auto s = noRepeatedKeys(root, file, ""); !s) return s.error();
  static const std::pair<const char*, const char*> kRequired[] = {
      {"format", "'latnav_layer_stack'"},
      {"format_version", "an integer >= 1"},
      {"latnav_version", "the latnav version that wrote the stack"},
      {"geometry", "{width, height, resolution, origin}"},
      {"layers", "a list of {name, type, units, file}"}};
  for (const auto& [key, expected] : kRequired)
    if (!root[key]) return core::makeError(file + ": missing key '" + key + "' (expected " + expected + ")");
  core::ParamReader top(root, file, "");
  std::string format;
  top.require("format", format, "'latnav_layer_stack'", [](const std::string& f) { return f == kFormatName; });
  int formatVersion = 0;
  top.require("format_version", formatVersion, "an integer >= 1", [](int v) { return v >= 1; });
  if (!top.ok()) return top.finish().error();
  // Before unknown keys: a newer format may have added keys; say what really went wrong.
  if (formatVersion > kFormatVersion)
    return core::makeError(top.where(root["format_version"], "format_version") + ": version " +
                           std::to_string(formatVersion) + " is newer than this latnav supports (" +
                           std::to_string(kFormatVersion) + ", latnav " + kVersion + "): upgrade latnav");
  std::string latnavVersion;
  top.require("latnav_version", latnavVersion, "the latnav version that wrote the stack");
  top.allow("geometry").allow("layers").allow("metadata");
  if (auto s = top.finish(); !s) return s.error();

  Index index;
  const YAML::Node geo = root["geometry"];
  if (!geo.IsMap())
    return core::makeError(top.where(geo, "geometry") + ": expected {width, height, resolution, origin}, got '" +
                           core::ParamReader::text(geo) + "'");
  if (auto s = noRepeatedKeys(geo, file, "geometry"); !s) return s.error();
  core::ParamReader g(geo, file, "geometry");
  std::vector<double> origin;
  g.require("width", index.geometry.width, "an integer number of cells >= 1", [](int v) { return v >= 1; })
      .require("height", index.geometry.height, "an integer number of cells >= 1", [](int v) { return v >= 1; })
      .require("resolution", index.geometry.resolution_m, "a resolution in m/cell in (0, 1000]",
               [](double v) { return std::isfinite(v) && v > 0 && v <= 1000.0; })
      .require("origin", origin, "[x, y] in metres, 2 finite numbers within +-1e7", [](const std::vector<double>& o) {
        return o.size() == 2 && std::isfinite(o[0]) && std::isfinite(o[1]) && std::abs(o[0]) <= 1e7 &&
               std::abs(o[1]) <= 1e7;
      });
  if (auto s = g.finish(); !s) return s.error();
  index.geometry.origin = {origin[0], origin[1]};
  if (index.geometry.cellCount() > kMaxCells)
    return core::makeError(top.where(geo, "geometry") + ": " + std::to_string(index.geometry.width) + " x " +
                           std::to_string(index.geometry.height) + " cells, more than the limit of " +
                           std::to_string(kMaxCells) + " (" + std::to_string(kMaxCells * sizeof(float) >> 20) +
                           " MiB per layer)");

  const YAML::Node layers = root["layers"];
  if (!layers.IsSequence())
    return core::makeError(top.where(layers, "layers") + ": expected a list of {name, type, units, file}, got '" +
                           core::ParamReader::text(layers) + "'");
  std::set<std::string> names, files;
  for (std::size_t i = 0; i < layers.size(); ++i) {
    const YAML::Node l = layers[i];
    const std::string path = "layers[" + std::to_string(i) + "]";
    if (!l.IsMap())
      return core::makeError(top.where(l, path) + ": expected {name, type, units, file}, got '" +
                             core::ParamReader::text(l) + "'");
    if (auto s = noRepeatedKeys(l, file, path); !s) return s.error();
    core::ParamReader r(l, file, path);
    IndexLayer out;
    r.require("name", out.info.name, "a layer name, not empty", [](const std::string& s) { return !s.empty(); })
        .require("type", out.info.type, "a layer type (cost, binary, feature, occupancy, label, ...), not empty",
                 [](const std::string& s) { return !s.empty(); })
        .require("units", out.info.units, "the units of the values (e.g. cost/m, 1, m)")
        .require("file", out.file, "a file name inside the stack folder", isPlainFileName);
    if (auto s = r.finish(); !s) return s.error();
    if (!names.insert(out.info.name).second)
      return core::makeError(r.where(l["name"], "name") + ": layer '" + out.info.name + "' appears twice");
    if (!files.insert(out.file).second || out.file == kIndexName)
      return core::makeError(r.where(l["file"], "file") + ": layer '" + out.info.name + "': file '" + out.file +
                             "' is already used by another layer or the index");
    index.layers.push_back(std::move(out));
  }

  const YAML::Node meta = root["metadata"];
  if (meta && !meta.IsNull()) {
    if (!meta.IsMap())
      return core::makeError(top.where(meta, "metadata") + ": expected a mapping of keys to text values, got '" +
                             core::ParamReader::text(meta) + "'");
    if (auto s = noRepeatedKeys(meta, file, "metadata"); !s) return s.error();
    for (const auto& kv : meta) {
      if (!kv.first.IsScalar() || !kv.second.IsScalar())
        return core::makeError(top.where(kv.first, "metadata") + ": expected text keys and values, got '" +
                               core::ParamReader::text(kv.first) + ": " + core::ParamReader::text(kv.second) + "'");
      index.metadata.emplace(kv.first.Scalar(), kv.second.Scalar());
    }
  }
  return index;
}

bool looksLikeTiff(const std::string& bytes) {
  if (bytes.size() < 4) return false;
  const auto b = [&](std::size_t i) { return static_cast<unsigned char>(bytes[i]); };
  // "II" little-endian or "MM" big-endian, then 42 (TIFF) or 43 (BigTIFF).
  return (b(0) == 'I' && b(1) == 'I' && (b(2) == 42 || b(2) == 43) && b(3) == 0) ||
         (b(0) == 'M' && b(1) == 'M' && b(2) == 0 && (b(3) == 42 || b(3) == 43));
}

//! The first page's width and height from a TIFF's header (classic or BigTIFF; looksLikeTiff
//! holds), read before decoding so that a header claiming a huge image is refused without
//! allocating it (OpenCV allocates the whole image before it reads a pixel). std::nullopt when the
//! header is truncated or the first directory gives no ImageWidth or ImageLength.
std::optional<std::pair<std::uint64_t, std::uint64_t>> tiffSize(const std::string& bytes) {
  const bool little = bytes[0] == 'I';
  const auto read = [&](std::uint64_t at, std::size_t n) -> std::optional<std::uint64_t> {
    if (at > bytes.size() || bytes.size() - at < n) return std::nullopt;
    std::uint64_t v = 0;
    for (std::size_t i = 0; i < n; ++i) v = (v << 8) | static_cast<unsigned char>(bytes[at + (little ? n - 1 - i : i)]);
    return v;
  };
  const bool big = read(2, 2) == 43u;
  const std::size_t offsetSize = big ? 8 : 4, countSize = big ? 8 : 2, entrySize = big ? 20 : 12;
  const std::optional<std::uint64_t> ifd = read(big ? 8 : 4, offsetSize);
  const std::optional<std::uint64_t> entries = ifd ? read(*ifd, countSize) : std::nullopt;
  if (!entries || *entries > bytes.size() / entrySize) return std::nullopt;
  std::optional<std::uint64_t> width, height;
  for (std::uint64_t i = 0; i < *entries; ++i) {
    const std::uint64_t entry = *ifd + countSize + i * entrySize;
    const std::optional<std::uint64_t> tag = read(entry, 2), type = read(entry + 2, 2);
    if (!tag || !type) return std::nullopt;
    if (*tag != 256 && *tag != 257) continue;  // ImageWidth, ImageLength
    const std::uint64_t value = entry + 4 + (big ? 8 : 4);
    const std::optional<std::uint64_t> v = *type == 3    ? read(value, 2)  // SHORT
                                           : *type == 4  ? read(value, 4)  // LONG
                                           : *type == 16 ? read(value, 8)  // LONG8 (BigTIFF)
                                                         : std::nullopt;
    (*tag == 256 ? width : height) = v;
  }
  if (!width || !height) return std::nullopt;
  return std::make_pair(*width, *height);
}

enum class Outcome { Done, FolderSwapped };

Outcome readOnce(const fs::path& folder, const std::string& indexName, core::Expected<LayerStack>& result) {
  const std::string indexPath = (folder / indexName).string();
  FolderHandle handle(folder);
  if (!handle.ok()) {
    result = core::makeError(osError("cannot open layer stack folder", folder.string()));
    return Outcome::Done;
  }
  const std::optional<std::string> text = handle.read(indexName);
  if (!text) {
    const int saved = errno;
    // The folder opened was swapped out (and is being removed) before its index could be read.
    if (handle.replaced()) return Outcome::FolderSwapped;
    errno = saved;
    result = core::makeError(osError("cannot read layer stack index", indexPath));
    return Outcome::Done;
  }
  auto parsed = core::parseYaml(*text, indexPath);
  if (!parsed) {
    result = parsed.error();
    return Outcome::Done;
  }
  const YAML::Node root = *parsed;
  core::Expected<Index> index = core::makeError("");
  try {
    index = parseIndex(root, indexPath);
  } catch (const YAML::Exception& e) {  // ParamReader catches conversions; this is the backstop
    result = core::makeError(indexPath + ":" + std::to_string(e.mark.line + 1) + ": " + e.msg);
    return Outcome::Done;
  }
  if (!index) {
    result = index.error();
    return Outcome::Done;
  }

  const core::GridGeometry& geo = index->geometry;
  LayerStack stack(geo);
  stack.metadata = index->metadata;
  for (const IndexLayer& l : index->layers) {
    const std::string where = indexPath + ": layer '" + l.info.name + "': file " + l.file;
    const std::optional<std::string> bytes = handle.read(l.file);
    if (!bytes) {
      const int saved = errno;
      if (handle.replaced()) return Outcome::FolderSwapped;
      errno = saved;
      result = core::makeError(saved == ENOENT ? where + " is missing (looked in " + folder.string() + ")"
                                               : osError(where + ": cannot read", (folder / l.file).string()));
      return Outcome::Done;
    }
    if (!looksLikeTiff(*bytes)) {
      result = core::makeError(where + " is not a TIFF (expected a 32-bit float, 1 channel TIFF)");
      return Outcome::Done;
    }
    if (bytes->size() > static_cast<std::size_t>(INT_MAX)) {
      result =
          core::makeError(where + " is larger than OpenCV can decode (" + std::to_string(bytes->size()) + " bytes)");
      return Outcome::Done;
    }
    const auto sizeInHeader = tiffSize(*bytes);
    if (!sizeInHeader) {
      result = core::makeError(where +
                               ": cannot decode the TIFF (its header is truncated or gives no ImageWidth and "
                               "ImageLength)");
      return Outcome::Done;
    }
    if (sizeInHeader->first != static_cast<std::uint64_t>(geo.width) ||
        sizeInHeader->second != static_cast<std::uint64_t>(geo.height)) {
      result = core::makeError(where + " is " + std::to_string(sizeInHeader->first) + " x " +
                               std::to_string(sizeInHeader->second) + ", the index says " + std::to_string(geo.width) +
                               " x " + std::to_string(geo.height));
      return Outcome::Done;
    }
    cv::Mat image;
    try {
      const cv::_InputArray raw(reinterpret_cast<const unsigned char*>(bytes->data()), static_cast<int>(bytes->size()));
      image = cv::imdecode(raw, cv::IMREAD_UNCHANGED);
    } catch (const cv::Exception& e) {
      result = core::makeError(where + ": cannot decode the TIFF: " + e.what());
      return Outcome::Done;
    }
    if (image.empty()) {
      result = core::makeError(where + ": cannot decode the TIFF (corrupt or unsupported)");
      return Outcome::Done;
    }
    if (image.type() != CV_32FC1) {
      result = core::makeError(where + " holds " + matType(image.type()) + "; expected " + matType(CV_32FC1));
      return Outcome::Done;
    }
    if (image.cols != geo.width || image.rows != geo.height) {
      result = core::makeError(where + " is " + std::to_string(image.cols) + " x " + std::to_string(image.rows) +
                               ", the index says " + std::to_string(geo.width) + " x " + std::to_string(geo.height));
      return Outcome::Done;
    }
    core::Grid<float> grid(geo, 0.0f);
    for (int row = 0; row < geo.height; ++row) {
      const int y = geo.height - 1 - row;  // first image row = top of the map
      std::memcpy(grid.data() + geo.index(0, y), image.ptr<float>(row), sizeof(float) * geo.width);
    }
    if (auto s = stack.add(l.info, std::move(grid)); !s) {
      result = core::makeError(indexPath + ": " + s.error().message);
      return Outcome::Done;
    }
  }
  result = std::move(stack);
  return Outcome::Done;
}

}  // namespace

// ---------------------------------------------------------------------------------------------

LayerStack::LayerStack(core::GridGeometry geometry) : geometry_(geometry) {}

core::Expected<LayerStack> LayerStack::fromGrid(std::string name, std::string type, std::string units,
                                                core::Grid<float> values) {
  LayerStack s(values.geometry());
  if (auto ok = s.add({std::move(name), std::move(type), std::move(units)}, std::move(values)); !ok) return ok.error();
  return s;
}

core::Status LayerStack::add(LayerInfo info, core::Grid<float> values) {
  if (info.name.empty()) return core::makeError("layer stack: a layer needs a name (got an empty one)");
  if (info.type.empty())
    return core::makeError("layer '" + info.name +
                           "': a layer needs a type (cost, binary, feature, occupancy, label, ...), got an empty one");
  if (byName_.count(info.name)) {
    std::string names;
    for (const auto& l : layers_) names += (names.empty() ? "" : ", ") + l.name;
    return core::makeError("layer '" + info.name + "' is already in the stack (layers: " + names + ")");
  }
  if (!(values.geometry() == geometry_))
    return core::makeError("layer '" + info.name + "': values are " + describe(values.geometry()) + "; the stack is " +
                           describe(geometry_));
  if (values.size() != geometry_.cellCount())
    return core::makeError("layer '" + info.name + "': " + std::to_string(values.size()) + " values for " +
                           describe(geometry_));
  byName_.emplace(info.name, layers_.size());
  layers_.push_back(std::move(info));
  grids_.push_back(std::move(values));
  return core::Ok{};
}

bool LayerStack::has(const std::string& name) const { return byName_.count(name) != 0; }

const core::Grid<float>* LayerStack::find(const std::string& name) const {
  const auto it = byName_.find(name);
  return it == byName_.end() ? nullptr : &grids_[it->second];
}

core::Grid<float>* LayerStack::find(const std::string& name) {
  const auto it = byName_.find(name);
  return it == byName_.end() ? nullptr : &grids_[it->second];
}

std::vector<std::string> layerFileNames(const LayerStack& stack) {
  std::vector<std::string> out;
  std::set<std::string> used;  // lower case: stacks get copied to case-insensitive file systems
  for (const LayerInfo& l : stack.layers()) {
    std::string stem;
    for (const char c : l.name) {
      const bool keep =
          (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '-' || c == '_';
      stem += keep ? c : '_';
    }
    if (stem.size() > kMaxFileStem) stem.resize(kMaxFileStem);
    if (stem.empty()) stem = "layer";
    std::string candidate = stem;
    for (int n = 2; used.count(lower(candidate)); ++n) candidate = stem + "_" + std::to_string(n);
    used.insert(lower(candidate));
    out.push_back(candidate + kLayerExtension);
  }
  return out;
}

core::Status writeLayerStack(const LayerStack& stack, const std::string& folder) {
  if (folder.empty()) return core::makeError("writeLayerStack: the folder name is empty");
  std::error_code ec;
  fs::path target = fs::absolute(folder, ec).lexically_normal();
  if (ec) return core::makeError(folder + ": cannot make the path absolute: " + ec.message());
  if (target.filename().empty()) target = target.parent_path();  // "maps/site_a/"
  if (target.filename().empty() || target == target.root_path())
    return core::makeError(folder + ": cannot write a layer stack at the file-system root");
  // A symlinked stack folder stays a symlink: write where it points.
  if (fs::is_symlink(fs::symlink_status(target, ec))) {
    target = fs::canonical(target, ec);
    if (ec) return core::makeError(folder + ": cannot resolve the symbolic link: " + ec.message());
  }
  if (const std::string p = geometryProblem(stack.geometry()); !p.empty())
    return core::makeError(target.string() + ": stack geometry: " + p);
  // What readLayerStack would refuse is not written.
  if (const std::string p = core::gridCellLimitProblem(stack.geometry().width, stack.geometry().height); !p.empty())
    return core::makeError(target.string() + ": stack geometry: " + p + " (" +
                           std::to_string(kMaxCells * sizeof(float) >> 20) + " MiB per layer)");
  for (const LayerInfo& l : stack.layers()) {
    const core::Grid<float>& grid = *stack.find(l.name);
    if (!(grid.geometry() == stack.geometry()) || grid.size() != stack.geometry().cellCount())
      return core::makeError(target.string() + ": layer '" + l.name + "': values are " + describe(grid.geometry()) +
                             " (" + std::to_string(grid.size()) + " values); the stack is " +
                             describe(stack.geometry()));
  }

  const fs::file_status st = fs::status(target, ec);
  const bool exists = fs::exists(st);
  if (exists) {
    if (!fs::is_directory(st))
      return core::makeError(target.string() + ": exists and is not a folder; not replacing it");
    if (!fs::exists(target / kIndexName, ec) && !fs::is_empty(target, ec))
      return core::makeError(target.string() + ": exists, is not empty and has no " + kIndexName +
                             ", so it is not a layer stack; not replacing it");
  } else if (target.has_parent_path()) {
    fs::create_directories(target.parent_path(), ec);
    if (ec) return core::makeError(target.parent_path().string() + ": cannot create folder: " + ec.message());
  }

  const std::vector<std::string> files = layerFileNames(stack);
  const std::string index = indexText(stack, files);
  if (index.empty())
    return core::makeError(target.string() +
                           ": cannot write the index (a layer name, unit or metadata text that "
                           "YAML cannot hold?)");

  auto tmp = uniqueSibling(target, "tmp", true);
  if (!tmp) return tmp.error();
  RemoveOnFailure cleanup{*tmp};

  const core::GridGeometry& g = stack.geometry();
  cv::Mat image(g.height, g.width, CV_32FC1);
  std::vector<unsigned char> encoded;
  for (std::size_t i = 0; i < stack.size(); ++i) {
    const LayerInfo& l = stack.layers()[i];
    const core::Grid<float>& grid = *stack.find(l.name);
    for (int y = 0; y < g.height; ++y)  // first image row = top of the map
      std::memcpy(image.ptr<float>(g.height - 1 - y), grid.data() + g.index(0, y), sizeof(float) * g.width);
    try {
      // Uncompressed: float bits are stored as they are, never through a lossy codec.
      if (!cv::imencode(kLayerExtension, image, encoded, {cv::IMWRITE_TIFF_COMPRESSION, 1}))
        return core::makeError(target.string() + ": layer '" + l.name + "': OpenCV cannot encode a float TIFF");
    } catch (const cv::Exception& e) {
      return core::makeError(target.string() + ": layer '" + l.name + "': cannot encode the TIFF: " + e.what());
    }
    if (auto s = writeSynced(*tmp / files[i], encoded.data(), encoded.size()); !s) return s;
  }
  // The index last: a temporary folder that has one is complete.
  if (auto s = writeSynced(*tmp / kIndexName, index.data(), index.size()); !s) return s;
  if (auto s = syncFolder(*tmp); !s) return s;

  if (auto s = swapIntoPlace(*tmp, target, exists); !s) return s;
  cleanup.keep = true;
  return syncFolder(target.parent_path());
}

core::Expected<LayerStack> readLayerStack(const std::string& folderOrIndex) {
  const fs::path p(folderOrIndex);
  std::error_code ec;
  const fs::file_status st = fs::status(p, ec);
  fs::path folder;
  std::string indexName = kIndexName;
  if (fs::is_directory(st)) {
    folder = p;
  } else if (fs::is_regular_file(st)) {
    folder = p.has_parent_path() ? p.parent_path() : fs::path(".");
    indexName = p.filename().string();
  } else {
    return core::makeError(folderOrIndex + ": no such layer stack (expected a folder with " + kIndexName +
                           ", or the index.yaml itself)");
  }
  core::Expected<LayerStack> result = core::makeError("");
  for (int attempt = 0; attempt < kReadAttempts; ++attempt)
    if (readOnce(folder, indexName, result) == Outcome::Done) return result;
  return core::makeError(folder.string() + ": the stack was replaced " + std::to_string(kReadAttempts) +
                         " times while reading it; try again");
}

core::Expected<LayerStack> layerStackFromRosMap(const RosMap& map) {
  auto s = LayerStack::fromGrid("occupancy", "occupancy", "1", map.occupancy);
  if (!s) return s.error();
  const char* mode = map.mode == RosMapMode::Trinary ? "trinary" : map.mode == RosMapMode::Scale ? "scale" : "raw";
  s->metadata["source"] = map.yamlPath;
  s->metadata["source_image"] = map.imagePath;
  s->metadata["ros_mode"] = mode;
  s->metadata["occupied_thresh"] = exactDouble(map.occupiedThreshold);
  s->metadata["free_thresh"] = exactDouble(map.freeThreshold);
  return s;
}

}  // namespace latnav::io
