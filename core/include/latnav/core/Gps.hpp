#pragma once
//! GPS trajectories and waypoints: WGS84 latitude / longitude [degrees] converted to UTM metres
//! (x = easting, y = northing) through GeographicLib (UTMUPS), as the paper's field data was.
//! GeographicLib stays an implementation detail: no GeographicLib header is included here.
//!
//!   GpsOptions opt;  opt.origin = GpsOptions::Origin::FirstPoint;      // small local metres
//!   Expected<Trajectory> demo = readGpsTrajectoryCsv("demo_gps.csv", opt);
//!   Expected<Trajectory> any = readTrajectoryCsvAuto("gt.csv", opt);     // x,y or lat,lon
//!   UtmFrame f = makeUtmFrame({40.4433, -79.9436}, opt).value();
//!   Point2 p = latLonToLocal({40.4440, -79.9430}, f).value();          // metres from the origin
//!
//! One frame per trajectory: every point is projected into ONE UTM zone and hemisphere (the
//! frame's: the given zone, else the zone of the reference point — the origin when one is given
//! as latitude / longitude, otherwise the first point), so a trajectory that crosses a zone
//! border stays continuous (points of the neighbouring zone are projected with the frame's
//! central meridian; GeographicLib accepts up to about 3.5 degrees of longitude beyond a zone's
//! edge and the error then names the point). A point in the other hemisphere is given in the
//! frame's hemisphere (northings continue across the equator). The local origin [m] is then
//! subtracted: none (absolute UTM), the first point, a given latitude / longitude, or a given
//! easting / northing. Polar points (beyond UTM's 84 N / 80 S) use UPS (zone 0).
//!
//! CSV: a header naming `lat` / `latitude` and `lon` / `lng` / `long` / `longitude` (any case),
//! `t` optional; extra columns ignored; `#` comment and blank lines skipped. Errors name file, line
//! and column: not a number, NaN / inf, latitude outside [-90, 90], longitude outside
//! [-180, 180], a point too far from the frame's zone. Headings come from the direction of travel
//! (the grid's x / y axes, as for x,y trajectories without theta).
#include <optional>
#include <string>

#include "latnav/core/Expected.hpp"
#include "latnav/core/Pose2.hpp"
#include "latnav/core/Trajectory.hpp"

namespace latnav::core {

struct LatLon {
  double lat_deg = 0.0;  //!< [-90, 90]
  double lon_deg = 0.0;  //!< [-180, 180]
};

struct GpsOptions {
  std::optional<int> zone;         //!< UTM zone 1..60 (0: UPS); unset: the reference point's
  std::optional<bool> northp;      //!< hemisphere with `zone`; unset: the reference point's
  enum class Origin { None, FirstPoint, LatLon, Utm };
  Origin origin = Origin::None;    //!< what is subtracted from every point
  LatLon originLatLon{};           //!< Origin::LatLon (also the frame's reference point)
  Point2 originUtm{};              //!< Origin::Utm: easting, northing [m] in the frame's zone
};

//! The projection every point of one trajectory goes through.
struct UtmFrame {
  int zone = 0;        //!< 1..60 UTM, 0 UPS
  bool northp = true;  //!< hemisphere
  Point2 origin{};     //!< subtracted easting / northing [m]
};

//! Checks a latitude / longitude; the message names `what` (e.g. "file.csv:3: column 'lat'").
Status checkLatLon(const LatLon& p, const std::string& what);
//! The frame for a trajectory whose first point is `reference` (ignored when the options give a
//! latitude / longitude origin). Errors: bad reference, zone outside 0..60, northp without zone.
Expected<UtmFrame> makeUtmFrame(const LatLon& reference, const GpsOptions& options);
//! UTM (easting, northing) of a point in the frame's zone and hemisphere, minus its origin [m].
Expected<Point2> latLonToLocal(const LatLon& p, const UtmFrame& frame);
//! The inverse (for pictures and logs).
Expected<LatLon> localToLatLon(const Point2& p, const UtmFrame& frame);

//! `t?,lat,lon` CSV into metres; `frameOut` receives the frame used.
Expected<Trajectory> parseGpsTrajectoryCsv(const std::string& text, const std::string& sourceName,
                                           const GpsOptions& options, UtmFrame* frameOut = nullptr);
Expected<Trajectory> readGpsTrajectoryCsv(const std::string& path, const GpsOptions& options,
                                          UtmFrame* frameOut = nullptr);
//! True when the first non-comment line names latitude and longitude columns (and no x, y).
bool isGpsTrajectoryCsv(const std::string& text);
//! readTrajectoryCsv for `x,y` files, readGpsTrajectoryCsv for `lat,lon` ones (what the
//! `latnav evaluate mhd` and `latnav train --demos` commands read).
Expected<Trajectory> readTrajectoryCsvAuto(const std::string& path, const GpsOptions& options = {});
//! "lat,lon" in degrees (the --gps-origin option); the message names `what`.
Expected<LatLon> parseLatLon(const std::string& text, const std::string& what);

}  // namespace latnav::core
