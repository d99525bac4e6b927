#include "latnav/io/PcdFile.hpp"

#include <array>
#include <bit>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <system_error>
#include <vector>

#include "latnav/core/AtomicFile.hpp"
#include "TextLines.hpp"
#include "latnav/core/Format.hpp"

namespace latnav::io {

namespace {

constexpr std::uint64_t kMaxDimension = 4'294'967'295ull;  // PCL's WIDTH, HEIGHT and POINTS are uint32
constexpr std::uint64_t kMaxCount = 1'000'000;              // values per field: more is a corrupt header

std::string quoted(std::string_view s) { return detail::quoted(s, 60); }

using detail::splitWhitespace;

using core::parseNumber;


// The values after the key, as the file has them (for "found '...'").
std::string joined(const std::vector<std::string_view>& values) {
  std::string out;
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (i > 0) out += ' ';
    out += values[i];
  }
  return out;
}

enum Key { kVersion, kFields, kSize, kType, kCount, kWidth, kHeight, kViewpoint, kPoints, kData, kKeyCount };
constexpr const char* kKeyNames[kKeyCount] = {"VERSION", "FIELDS", "SIZE", "TYPE", "COUNT",
                                               "WIDTH", "HEIGHT", "VIEWPOINT", "POINTS", "DATA"};
constexpr bool kRequired[kKeyCount] = {true, true, true, true, false, true, true, false, true, true};
constexpr const char* kKeyList = "VERSION FIELDS SIZE TYPE COUNT WIDTH HEIGHT VIEWPOINT POINTS DATA";

struct HeaderLine {
  std::size_t line = 0;  // 0: absent
  std::vector<std::string_view> values;
};

struct Field {
  std::string_view name;
  char type = 'F';
  std::size_t size = 4;
  std::size_t count = 1;
  std::size_t offset = 0;      // binary: bytes from the start of the point
  std::size_t firstValue = 0;  // ascii: index of its first value on the line
};

// Reads a little-endian float32 or float64 at p.
double loadFloat(const char* p, std::size_t size) {
  std::array<unsigned char, 8> b{};
  std::memcpy(b.data(), p, size);
  if constexpr (std::endian::native == std::endian::big)
    for (std::size_t i = 0; i < size / 2; ++i) std::swap(b[i], b[size - 1 - i]);
  if (size == 4) {
    float f;
    std::memcpy(&f, b.data(), 4);
    return f;
  }
  double d;
  std::memcpy(&d, b.data(), 8);
  return d;
}

void appendFloatLe(std::string& out, float v) {
  std::array<unsigned char, 4> b{};
  std::memcpy(b.data(), &v, 4);
  if constexpr (std::endian::native == std::endian::big) std::swap(b[0], b[3]), std::swap(b[1], b[2]);
  out.append(reinterpret_cast<const char*>(b.data()), 4);
}

// The sensor pose and the part of the rotation that is not yaw (row-major 3x3, applied to the
// points when the quaternion has roll or pitch).
struct Viewpoint {
  double tx = 0, ty = 0, tz = 0, yaw = 0;
  bool level = true;
  std::array<double, 9> rest{1, 0, 0, 0, 1, 0, 0, 0, 1};
};

class HeaderParser {
 public:
  explicit HeaderParser(const std::string& source) : source_(source) {}

  std::string at(Key k) const { return source_ + ":" + std::to_string(lines_[k].line) + ": " + kKeyNames[k] + ": "; }
  core::Error error(Key k, const std::string& what) const { return core::makeError(at(k) + what); }

  // Splits the header off `bytes`; dataStart_ is where the points begin.
  core::Status read(std::string_view bytes) {
    if (bytes.empty())
      return core::makeError(source_ + ": empty file: expected a PCD header (" + std::string(kKeyList) + ")");
    std::vector<std::string_view> tokens;
    std::size_t pos = 0, lineNo = 0;
    std::string_view line;
    while (detail::nextLine(bytes, pos, lineNo, line)) {
      splitWhitespace(line, tokens);
      if (tokens.empty() || tokens[0][0] == '#') continue;
      int key = 0;
      while (key < kKeyCount && tokens[0] != kKeyNames[key]) ++key;
      const std::string here = source_ + ":" + std::to_string(lineNo) + ": ";
      if (key == kKeyCount)
        return core::makeError(here + "expected a header key (" + std::string(kKeyList) + "), got " + quoted(tokens[0]) +
                               (lineNo == 1 ? " (not a PCD file?)" : ""));
      HeaderLine& h = lines_[key];
      if (h.line != 0)
        return core::makeError(here + kKeyNames[key] + ": expected once, but it was already given on line " +
                               std::to_string(h.line));
      h.line = lineNo;
      h.values.assign(tokens.begin() + 1, tokens.end());
      if (key == kData) {
        dataStart_ = pos;
        dataLine_ = lineNo;
        return core::Ok{};
      }
    }
    for (int k = 0; k < kKeyCount; ++k)
      if (kRequired[k] && lines_[k].line == 0)
        return core::makeError(source_ + ": header: expected the key " + kKeyNames[k] + " (required: VERSION FIELDS SIZE "
                               "TYPE WIDTH HEIGHT POINTS DATA), got the end of the file after line " +
                               std::to_string(lineNo));
    return core::makeError(source_ + ": header: expected DATA, got the end of the file after line " + std::to_string(lineNo));
  }

  core::Status validate() {
    for (int k = 0; k < kKeyCount; ++k)
      if (kRequired[k] && lines_[k].line == 0)
        return core::makeError(source_ + ": header: expected the key " + kKeyNames[k] +
                               " (required: VERSION FIELDS SIZE TYPE WIDTH HEIGHT POINTS DATA), not found before DATA (line " +
                               std::to_string(dataLine_) + ")");
    const auto& version = lines_[kVersion].values;
    if (version.size() != 1 || (version[0] != "0.7" && version[0] != ".7"))
      return error(kVersion, "expected 0.7, got " + quoted(joined(version)));
    if (auto s = fields(); !s) return s;
    if (auto s = dimensions(); !s) return s;
    if (auto s = viewpoint(); !s) return s;
    const auto& data = lines_[kData].values;
    if (data.size() == 1 && data[0] == "binary_compressed")
      return error(kData, "expected ascii or binary, got 'binary_compressed' (not supported: convert the file, e.g. "
                          "pcl_convert_pcd_ascii_binary in.pcd out.pcd 1)");
    if (data.size() != 1 || (data[0] != "ascii" && data[0] != "binary"))
      return error(kData, "expected ascii or binary, got " + quoted(joined(data)));
    binary_ = data[0] == "binary";
    return core::Ok{};
  }

  const std::vector<Field>& layout() const { return fields_; }
  const Field& x() const { return fields_[xyz_[0]]; }
  const Field& y() const { return fields_[xyz_[1]]; }
  const Field& z() const { return fields_[xyz_[2]]; }
  std::size_t pointSize() const { return pointSize_; }
  std::size_t valueCount() const { return valueCount_; }
  std::uint64_t points() const { return points_; }
  bool binary() const { return binary_; }
  std::size_t dataStart() const { return dataStart_; }
  std::size_t dataLine() const { return dataLine_; }
  const Viewpoint& pose() const { return pose_; }
  std::string fieldList() const { return joined(lines_[kFields].values); }

 private:
  // One value per field of a SIZE, TYPE or COUNT line.
  core::Status perField(Key k) const {
    const std::size_t n = lines_[k].values.size();
    if (n != fields_.size())
      return error(k, "expected " + std::to_string(fields_.size()) + " values (one per field: " + fieldList() + "), got " +
                          std::to_string(n));
    return core::Ok{};
  }

  core::Status fields() {
    const auto& names = lines_[kFields].values;
    static constexpr std::string_view kAxes[3] = {"x", "y", "z"};
    int seen[3] = {0, 0, 0};
    for (std::size_t i = 0; i < names.size(); ++i)
      for (int a = 0; a < 3; ++a)
        if (names[i] == kAxes[a]) {
          ++seen[a];
          xyz_[a] = i;
        }
    if (seen[0] == 0 || seen[1] == 0 || seen[2] == 0)
      return error(kFields, "expected x y z among the fields, found " + quoted(joined(names)));
    if (seen[0] > 1 || seen[1] > 1 || seen[2] > 1)
      return error(kFields, "expected each of x y z once, found " + quoted(joined(names)));
    fields_.resize(names.size());
    for (std::size_t i = 0; i < names.size(); ++i) fields_[i].name = names[i];
    if (auto s = perField(kSize); !s) return s;
    if (auto s = perField(kType); !s) return s;
    if (lines_[kCount].line != 0)
      if (auto s = perField(kCount); !s) return s;
    for (std::size_t i = 0; i < fields_.size(); ++i) {
      Field& f = fields_[i];
      const std::string name = "field '" + std::string(f.name) + "': ";
      const std::string_view size = lines_[kSize].values[i];
      if (!parseNumber(size, f.size) || (f.size != 1 && f.size != 2 && f.size != 4 && f.size != 8))
        return error(kSize, name + "expected 1, 2, 4 or 8 (bytes), got " + quoted(size));
      const std::string_view type = lines_[kType].values[i];
      if (type != "I" && type != "U" && type != "F") return error(kType, name + "expected I, U or F, got " + quoted(type));
      f.type = type[0];
      if (f.type == 'F' && f.size != 4 && f.size != 8)
        return error(kType, name + "expected SIZE 4 or 8 for TYPE F, got SIZE " + std::to_string(f.size));
      if (lines_[kCount].line != 0) {
        const std::string_view count = lines_[kCount].values[i];
        if (!parseNumber(count, f.count) || f.count < 1 || f.count > kMaxCount)
          return error(kCount, name + "expected a count in [1, " + std::to_string(kMaxCount) + "], got " + quoted(count));
      }
      f.offset = pointSize_;
      f.firstValue = valueCount_;
      pointSize_ += f.size * f.count;
      valueCount_ += f.count;
    }
    for (int a = 0; a < 3; ++a) {
      const Field& f = fields_[xyz_[a]];
      const std::string name = "field '" + std::string(f.name) + "': ";
      if (f.type != 'F')
        return error(kType, name + "expected F (float32 or float64) for x y z, got " + std::string(1, f.type));
      if (f.count != 1) return error(kCount, name + "expected 1 for x y z, got " + std::to_string(f.count));
    }
    return core::Ok{};
  }

  core::Status dimension(Key k, std::uint64_t& out) const {
    const auto& v = lines_[k].values;
    if (v.size() != 1 || !parseNumber(v[0], out) || out > kMaxDimension)
      return error(k, "expected an integer in [0, " + std::to_string(kMaxDimension) + "], got " + quoted(joined(v)));
    return core::Ok{};
  }

  core::Status dimensions() {
    std::uint64_t width = 0, height = 0;
    if (auto s = dimension(kWidth, width); !s) return s;
    if (auto s = dimension(kHeight, height); !s) return s;
    if (auto s = dimension(kPoints, points_); !s) return s;
    if (width * height != points_)
      return error(kPoints, "expected WIDTH * HEIGHT = " + std::to_string(width) + " * " + std::to_string(height) + " = " +
                                std::to_string(width * height) + " points, got " + std::to_string(points_));
    return core::Ok{};
  }

  core::Status viewpoint() {
    if (lines_[kViewpoint].line == 0) return core::Ok{};
    const auto& v = lines_[kViewpoint].values;
    static const char* const kNames[7] = {"tx", "ty", "tz", "qw", "qx", "qy", "qz"};
    if (v.size() != 7)
      return error(kViewpoint, "expected 7 numbers (tx ty tz qw qx qy qz), got " + std::to_string(v.size()) + ": " +
                                   quoted(joined(v)));
    double n[7];
    for (int i = 0; i < 7; ++i)
      if (!parseNumber(v[i], n[i]) || !std::isfinite(n[i]) || (i < 3 && std::fabs(n[i]) > 1e7))
        return error(kViewpoint, std::string(kNames[i]) + " (value " + std::to_string(i + 1) + "): expected " +
                                     (i < 3 ? "a position in metres within +-1e7" : "a finite number") + ", got " +
                                     quoted(v[i]));
    const double norm = std::sqrt(n[3] * n[3] + n[4] * n[4] + n[5] * n[5] + n[6] * n[6]);
    if (!(std::fabs(norm - 1.0) <= 1e-3))
      return error(kViewpoint, "expected a unit quaternion qw qx qy qz (length 1 within 1e-3), got length " +
                                   std::to_string(norm) + " from " + quoted(joined(v)));
    const double w = n[3] / norm, x = n[4] / norm, y = n[5] / norm, z = n[6] / norm;
    pose_.tx = n[0];
    pose_.ty = n[1];
    pose_.tz = n[2];
    const std::array<double, 9> r{1 - 2 * (y * y + z * z), 2 * (x * y - w * z),     2 * (x * z + w * y),
                                  2 * (x * y + w * z),     1 - 2 * (x * x + z * z), 2 * (y * z - w * x),
                                  2 * (x * z - w * y),     2 * (y * z + w * x),     1 - 2 * (x * x + y * y)};
    pose_.yaw = std::atan2(r[3], r[0]);
    pose_.level = x == 0.0 && y == 0.0;
    if (!pose_.level) {  // Rz(-yaw) * R: what remains after the yaw
      const double c = std::cos(pose_.yaw), s = std::sin(pose_.yaw);
      for (int j = 0; j < 3; ++j) {
        pose_.rest[j] = c * r[j] + s * r[3 + j];
        pose_.rest[3 + j] = -s * r[j] + c * r[3 + j];
        pose_.rest[6 + j] = r[6 + j];
      }
    }
    return core::Ok{};
  }

  const std::string& source_;
  HeaderLine lines_[kKeyCount];
  std::vector<Field> fields_;
  std::size_t xyz_[3] = {0, 0, 0};
  std::size_t pointSize_ = 0, valueCount_ = 0;
  std::uint64_t points_ = 0;
  bool binary_ = false;
  std::size_t dataStart_ = 0, dataLine_ = 0;
  Viewpoint pose_;
};

// Adds a point unless a coordinate is not finite or beyond 1e7 m from the sensor (a corrupted
// number: no sensor sees that far), counting what it skips; applies the non-yaw rotation.
void addPoint(PcdCloud& out, const Viewpoint& v, double x, double y, double z) {
  if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z) || std::fabs(x) > 1e7 || std::fabs(y) > 1e7 ||
      std::fabs(z) > 1e7) {
    ++out.skippedPoints;
    return;
  }
  if (!v.level) {
    const auto& m = v.rest;
    const double rx = m[0] * x + m[1] * y + m[2] * z, ry = m[3] * x + m[4] * y + m[5] * z;
    z = m[6] * x + m[7] * y + m[8] * z;
    x = rx;
    y = ry;
  }
  out.cloud.points.push_back({static_cast<float>(x), static_cast<float>(y), static_cast<float>(z)});
}

core::Status readBinary(std::string_view bytes, const HeaderParser& h, const std::string& source, PcdCloud& out) {
  const std::size_t start = h.dataStart();
  const std::uint64_t available = bytes.size() - start;
  const std::uint64_t size = h.pointSize(), points = h.points();
  const std::string layout = std::to_string(points) + " points (POINTS) of " + std::to_string(size) + " bytes (" +
                             h.fieldList() + ")";
  // Divides instead of multiplying: POINTS * size may not fit.
  const std::uint64_t whole = available / size;
  if (whole < points)
    return core::makeError(source + ": DATA binary: expected " + layout + " after the header, found " +
                           std::to_string(available) + " bytes: the data ends in point " + std::to_string(whole + 1) +
                           " of " + std::to_string(points));
  if (available != points * size)
    return core::makeError(source + ": DATA binary: expected " + layout + " = " + std::to_string(points * size) +
                           " bytes after the header, found " + std::to_string(available) + " bytes");
  out.cloud.points.reserve(points);
  const char* p = bytes.data() + start;
  const Field &fx = h.x(), &fy = h.y(), &fz = h.z();
  for (std::uint64_t i = 0; i < points; ++i, p += size)
    addPoint(out, h.pose(), loadFloat(p + fx.offset, fx.size), loadFloat(p + fy.offset, fy.size),
             loadFloat(p + fz.offset, fz.size));
  return core::Ok{};
}

bool parseCoordinate(std::string_view s, std::size_t size, double& out) {
  if (size == 4) {  // as float: the nearest float, like the writer's shortest text reads back
    float f = 0;
    if (!parseNumber(s, f)) return false;
    out = f;
    return true;
  }
  return parseNumber(s, out);
}

core::Status readAscii(std::string_view bytes, const HeaderParser& h, const std::string& source, PcdCloud& out) {
  const std::uint64_t points = h.points();
  // Each value takes at least two bytes (a digit and a separator): no reservation beyond the data.
  out.cloud.points.reserve(std::min<std::uint64_t>(points, (bytes.size() - h.dataStart()) / (2 * h.valueCount()) + 1));
  const Field* xyz[3] = {&h.x(), &h.y(), &h.z()};
  std::vector<std::string_view> tokens;
  std::size_t pos = h.dataStart(), lineNo = h.dataLine();
  std::uint64_t read = 0;
  std::string_view line;
  while (detail::nextLine(bytes, pos, lineNo, line)) {
    splitWhitespace(line, tokens);
    if (tokens.empty()) continue;
    const std::string at = source + ":" + std::to_string(lineNo) + ": ";
    if (read == points)
      return core::makeError(at + "expected " + std::to_string(points) + " points (POINTS), found more data: " +
                             quoted(line));
    const std::string point = "point " + std::to_string(read + 1) + " of " + std::to_string(points);
    if (tokens.size() != h.valueCount())
      return core::makeError(at + point + ": expected " + std::to_string(h.valueCount()) + " values (" + h.fieldList() +
                             "), got " + std::to_string(tokens.size()));
    double v[3];
    for (int a = 0; a < 3; ++a) {
      const std::string_view t = tokens[xyz[a]->firstValue];
      if (!parseCoordinate(t, xyz[a]->size, v[a]))
        return core::makeError(at + point + ", field '" + std::string(xyz[a]->name) + "': expected a number, got " +
                               quoted(t));
    }
    addPoint(out, h.pose(), v[0], v[1], v[2]);
    ++read;
  }
  if (read < points)
    return core::makeError(source + ": DATA ascii: expected " + std::to_string(points) +
                           " points (POINTS), the file ends after " + std::to_string(read) + " (line " +
                           std::to_string(lineNo) + ")");
  return core::Ok{};
}

}  // namespace

core::Expected<PcdCloud> parsePcd(std::string_view bytes, const std::string& source) {
  HeaderParser h(source);
  if (auto s = h.read(bytes); !s) return s.error();
  if (auto s = h.validate(); !s) return s.error();
  PcdCloud out;
  out.source = source;
  out.points = static_cast<std::size_t>(h.points());
  out.cloud.frame = PointCloud::Frame::Sensor;
  out.cloud.sensorPose = {h.pose().tx, h.pose().ty, h.pose().yaw};
  out.cloud.sensorHeight_m = h.pose().tz;
  if (auto s = h.binary() ? readBinary(bytes, h, source, out) : readAscii(bytes, h, source, out); !s) return s.error();
  return out;
}

core::Expected<PcdCloud> readPcd(const std::string& path) {
  auto bytes = readMaybeCompressedFile(path);
  if (!bytes) return bytes.error();
  return parsePcd(*bytes, path);
}

std::string formatPcd(const PointCloud& cloud, PcdData data) {
  const core::Pose2& p = cloud.sensorPose;
  const bool world = cloud.frame == PointCloud::Frame::World;
  const double c = std::cos(p.theta), s = std::sin(p.theta);
  const std::size_t n = cloud.points.size();
  std::string out;
  out.reserve(256 + n * (data == PcdData::Binary ? 12 : 40));
  out += kPcdCommentLine;
  out += "\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH ";
  out += std::to_string(n);
  out += "\nHEIGHT 1\nVIEWPOINT";
  for (double v : {p.x, p.y, cloud.sensorHeight_m, std::cos(0.5 * p.theta), 0.0, 0.0, std::sin(0.5 * p.theta)}) {
    out += ' ';
    core::appendExact(out, v);
  }
  out += "\nPOINTS ";
  out += std::to_string(n);
  out += data == PcdData::Binary ? "\nDATA binary\n" : "\nDATA ascii\n";
  for (const Point3f& q : cloud.points) {
    float v[3] = {q.x, q.y, q.z};
    if (world) {  // into the sensor frame: shift, then rotate by -theta
      const double dx = q.x - p.x, dy = q.y - p.y;
      v[0] = static_cast<float>(c * dx + s * dy);
      v[1] = static_cast<float>(-s * dx + c * dy);
      v[2] = static_cast<float>(q.z - cloud.sensorHeight_m);
    }
    if (data == PcdData::Binary) {
      for (float f : v) appendFloatLe(out, f);
    } else {
      core::appendExact(out, v[0]);
      out += ' ';
      core::appendExact(out, v[1]);
      out += ' ';
      core::appendExact(out, v[2]);
      out += '\n';
    }
  }
  return out;
}

core::Status writePcd(const PointCloud& cloud, const std::string& path, PcdData data) {
  const core::Pose2& p = cloud.sensorPose;
  if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.theta) || !std::isfinite(cloud.sensorHeight_m))
    return core::makeError(path + ": expected a finite sensor pose and height, got x " + std::to_string(p.x) + ", y " +
                           std::to_string(p.y) + ", theta " + std::to_string(p.theta) + ", height " +
                           std::to_string(cloud.sensorHeight_m));
  return core::writeFileAtomic(path, formatPcd(cloud, data));
}

}  // namespace latnav::io
