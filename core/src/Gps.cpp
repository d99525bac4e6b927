#include "latnav/core/Gps.hpp"

#include <GeographicLib/Constants.hpp>
#include <GeographicLib/UTMUPS.hpp>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <sstream>
#include <vector>

#include "CsvCells.hpp"
#include "latnav/core/AtomicFile.hpp"
#include "latnav/core/Format.hpp"

namespace latnav::core {

namespace {

constexpr double kFalseNorthingSouth_m = 10'000'000.0;  // UTM's southern-hemisphere false northing

using detail::splitCsv;

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

bool isLatName(const std::string& h) { return h == "lat" || h == "latitude"; }
bool isLonName(const std::string& h) { return h == "lon" || h == "lng" || h == "long" || h == "longitude"; }

bool skipLine(const std::string& line) {
  return line.find_first_not_of(" \t\r") == std::string::npos || line[0] == '#';
}

}  // namespace

Status checkLatLon(const LatLon& p, const std::string& what) {
  if (!std::isfinite(p.lat_deg) || p.lat_deg < -90.0 || p.lat_deg > 90.0)
    return makeError(what + ": latitude must be a finite number of degrees in [-90, 90], got " + formatG(p.lat_deg, 12));
  if (!std::isfinite(p.lon_deg) || p.lon_deg < -180.0 || p.lon_deg > 180.0)
    return makeError(what + ": longitude must be a finite number of degrees in [-180, 180], got " + formatG(p.lon_deg, 12));
  return Ok{};
}

Expected<UtmFrame> makeUtmFrame(const LatLon& reference, const GpsOptions& options) {
  const LatLon ref = options.origin == GpsOptions::Origin::LatLon ? options.originLatLon : reference;
  if (auto s = checkLatLon(ref, options.origin == GpsOptions::Origin::LatLon ? "GPS origin" : "GPS reference point");
      !s)
    return s.error();
  if (options.zone && (*options.zone < 0 || *options.zone > 60))
    return makeError("GPS zone: expected a UTM zone in 1..60 (0: UPS), got " + std::to_string(*options.zone));
  if (options.northp && !options.zone) return makeError("GPS hemisphere: give it together with a zone");
  UtmFrame frame;
  try {
    int zone = 0;
    bool northp = true;
    double x = 0, y = 0;
    GeographicLib::UTMUPS::Forward(ref.lat_deg, ref.lon_deg, zone, northp, x, y,
                                   options.zone ? *options.zone : GeographicLib::UTMUPS::STANDARD);
    frame.zone = zone;
    frame.northp = options.northp ? *options.northp : northp;
  } catch (const GeographicLib::GeographicErr& e) {
    return makeError("GPS reference point " + formatG(ref.lat_deg, 12) + ", " + formatG(ref.lon_deg, 12) + ": " + e.what());
  }
  switch (options.origin) {
    case GpsOptions::Origin::None:
    case GpsOptions::Origin::FirstPoint: break;  // FirstPoint: set by the reader from the first point
    case GpsOptions::Origin::Utm:
      if (!std::isfinite(options.originUtm.x) || !std::isfinite(options.originUtm.y))
        return makeError("GPS origin: easting and northing must be finite, got " + formatG(options.originUtm.x, 12) + ", " +
                         formatG(options.originUtm.y, 12));
      frame.origin = options.originUtm;
      break;
    case GpsOptions::Origin::LatLon: {
      auto o = latLonToLocal(ref, frame);
      if (!o) return o.error();
      frame.origin = *o;
      break;
    }
  }
  return frame;
}

Expected<Point2> latLonToLocal(const LatLon& p, const UtmFrame& frame) {
  if (auto s = checkLatLon(p, "GPS point"); !s) return s.error();
  try {
    int zone = 0;
    bool northp = true;
    double x = 0, y = 0;
    GeographicLib::UTMUPS::Forward(p.lat_deg, p.lon_deg, zone, northp, x, y, frame.zone);
    if (northp != frame.northp) {
      if (frame.zone == GeographicLib::UTMUPS::UPS)
        return makeError("GPS point " + formatG(p.lat_deg, 12) + ", " + formatG(p.lon_deg, 12) + ": in the other polar (UPS) region");
      // Northings continue across the equator in the frame's hemisphere.
      y += (northp ? 0.0 : -kFalseNorthingSouth_m) + (frame.northp ? 0.0 : kFalseNorthingSouth_m);
    }
    return Point2{x - frame.origin.x, y - frame.origin.y};
  } catch (const GeographicLib::GeographicErr& e) {
    return makeError("GPS point " + formatG(p.lat_deg, 12) + ", " + formatG(p.lon_deg, 12) + " in zone " + std::to_string(frame.zone) +
                     ": " + e.what());
  }
}

Expected<LatLon> localToLatLon(const Point2& p, const UtmFrame& frame) {
  if (!std::isfinite(p.x) || !std::isfinite(p.y))
    return makeError("local point: x and y must be finite, got " + formatG(p.x, 12) + ", " + formatG(p.y, 12));
  double x = p.x + frame.origin.x, y = p.y + frame.origin.y;
  bool northp = frame.northp;
  if (frame.zone != GeographicLib::UTMUPS::UPS) {
    if (northp && y < 0.0) {
      northp = false;
      y += kFalseNorthingSouth_m;
    } else if (!northp && y >= kFalseNorthingSouth_m) {
      northp = true;
      y -= kFalseNorthingSouth_m;
    }
  }
  try {
    LatLon out;
    GeographicLib::UTMUPS::Reverse(frame.zone, northp, x, y, out.lat_deg, out.lon_deg);
    return out;
  } catch (const GeographicLib::GeographicErr& e) {
    return makeError("UTM point " + formatG(x, 12) + ", " + formatG(y, 12) + " in zone " + std::to_string(frame.zone) + ": " + e.what());
  }
}

bool isGpsTrajectoryCsv(const std::string& text) {
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    if (skipLine(line)) continue;
    bool lat = false, lon = false, xy = false;
    for (const std::string& h : splitCsv(line)) {
      const std::string l = lower(h);
      lat = lat || isLatName(l);
      lon = lon || isLonName(l);
      xy = xy || h == "x" || h == "y";
    }
    return lat && lon && !xy;
  }
  return false;
}

Expected<Trajectory> parseGpsTrajectoryCsv(const std::string& text, const std::string& source,
                                           const GpsOptions& options, UtmFrame* frameOut) {
  std::istringstream in(text);
  std::string line;
  int lineNo = 0;
  std::vector<std::string> header;
  while (std::getline(in, line)) {
    ++lineNo;
    if (skipLine(line)) continue;
    header = splitCsv(line);
    break;
  }
  if (header.empty()) return makeError(source + ": empty GPS trajectory file (expected a header such as 't,lat,lon')");
  int ilat = -1, ilon = -1, it = -1;
  for (int i = 0; i < static_cast<int>(header.size()); ++i) {
    const std::string h = lower(header[i]);
    if (isLatName(h) && ilat < 0) ilat = i;
    if (isLonName(h) && ilon < 0) ilon = i;
    if (h == "t" && it < 0) it = i;
  }
  if (ilat < 0 || ilon < 0)
    return makeError(source + ":" + std::to_string(lineNo) +
                     ": header must name a latitude column ('lat') and a longitude column ('lon'), got '" + line + "'");
  Trajectory traj;
  std::optional<UtmFrame> frame;
  while (std::getline(in, line)) {
    ++lineNo;
    if (skipLine(line)) continue;
    const auto cells = splitCsv(line);
    const std::string where = source + ":" + std::to_string(lineNo);
    if (cells.size() < header.size())
      return makeError(where + ": expected " + std::to_string(header.size()) + " columns, got " +
                       std::to_string(cells.size()));
    double v[3] = {0, 0, 0};
    const int cols[3] = {ilat, ilon, it};
    for (int k = 0; k < 3; ++k) {
      if (cols[k] < 0) continue;
      const std::string& s = cells[static_cast<std::size_t>(cols[k])];
      if (!parseNumber(s, v[k]) || !std::isfinite(v[k]))
        return makeError(where + ": column '" + header[static_cast<std::size_t>(cols[k])] +
                         "': expected a finite number, got '" + s + "'");
    }
    const LatLon ll{v[0], v[1]};
    if (!(ll.lat_deg >= -90.0 && ll.lat_deg <= 90.0))
      return makeError(where + ": column '" + header[static_cast<std::size_t>(ilat)] +
                       "': latitude must be in [-90, 90] degrees, got " + cells[static_cast<std::size_t>(ilat)]);
    if (!(ll.lon_deg >= -180.0 && ll.lon_deg <= 180.0))
      return makeError(where + ": column '" + header[static_cast<std::size_t>(ilon)] +
                       "': longitude must be in [-180, 180] degrees, got " + cells[static_cast<std::size_t>(ilon)]);
    if (!frame) {
      auto f = makeUtmFrame(ll, options);
      if (!f) return makeError(where + ": " + f.error().message);
      frame = *f;
      if (options.origin == GpsOptions::Origin::FirstPoint) {
        auto o = latLonToLocal(ll, *frame);
        if (!o) return makeError(where + ": " + o.error().message);
        frame->origin = *o;
      }
    }
    auto p = latLonToLocal(ll, *frame);
    if (!p) return makeError(where + ": " + p.error().message);
    traj.poses.push_back({p->x, p->y, 0.0});
    if (it >= 0) traj.times.push_back(v[2]);
  }
  if (traj.poses.empty()) return makeError(source + ": GPS trajectory has a header but no points");
  if (traj.poses.size() > 1) {
    for (std::size_t i = 0; i < traj.poses.size(); ++i) {
      const std::size_t a = i + 1 < traj.poses.size() ? i : i - 1;
      traj.poses[i].theta = std::atan2(traj.poses[a + 1].y - traj.poses[a].y, traj.poses[a + 1].x - traj.poses[a].x);
    }
  }
  if (frameOut) *frameOut = *frame;
  return traj;
}

Expected<Trajectory> readGpsTrajectoryCsv(const std::string& path, const GpsOptions& options, UtmFrame* frameOut) {
  auto text = readFile(path);
  if (!text) return text.error();
  return parseGpsTrajectoryCsv(*text, path, options, frameOut);
}

Expected<Trajectory> readTrajectoryCsvAuto(const std::string& path, const GpsOptions& options) {
  auto text = readFile(path);
  if (!text) return text.error();
  if (isGpsTrajectoryCsv(*text)) return parseGpsTrajectoryCsv(*text, path, options);
  return parseTrajectoryCsv(*text, path);
}

Expected<LatLon> parseLatLon(const std::string& text, const std::string& what) {
  const auto cells = splitCsv(text);
  LatLon p;
  if (cells.size() != 2 || !parseNumber(cells[0], p.lat_deg) || !parseNumber(cells[1], p.lon_deg))
    return makeError(what + ": expected 'lat,lon' in degrees, got '" + text + "'");
  if (auto s = checkLatLon(p, what); !s) return s.error();
  return p;
}

}  // namespace latnav::core
