#include "latnav/perception/MapBuild.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "latnav/core/AtomicFile.hpp"
#include "latnav/costlayers/CloudReturns.hpp"
#include "latnav/io/RosMap.hpp"
#include "latnav/perception/Annotations.hpp"

namespace latnav::perception {

namespace {

core::Status validate(const MapBuildParams& p) {
  if (!(p.resolution_m > 0) || !std::isfinite(p.resolution_m))
    return core::makeError("map build: resolution: expected a finite resolution in m/cell > 0, got " +
                           std::to_string(p.resolution_m));
  if (!(p.padding_m >= 0) || !std::isfinite(p.padding_m))
    return core::makeError("map build: padding: expected a finite margin in metres >= 0, got " + std::to_string(p.padding_m));
  if (!(p.freeLogOdds < 0) || !std::isfinite(p.freeLogOdds))
    return core::makeError("map build: free log-odds: expected a finite log-odds < 0, got " + std::to_string(p.freeLogOdds));
  if (auto s = p.layer.validate(); !s) return core::makeError("map build: " + s.error().message);
  return core::Ok{};
}

std::string scanName(const io::ScanLogData& log, std::size_t i) {
  return log.source + ": scan " + std::to_string(i + 1) + " of " + std::to_string(log.scans.size());
}

}  // namespace

core::Expected<core::GridGeometry> mapBounds(const io::ScanLogData& log, const MapBuildParams& params) {
  return mapBounds(log, {}, params);
}

core::Expected<core::GridGeometry> mapBounds(const io::ScanLogData& log, const std::vector<io::PcdCloud>& clouds,
                                             const MapBuildParams& params) {
  if (auto s = validate(params); !s) return s.error();
  if (log.scans.empty() && clouds.empty())
    return core::makeError(log.source + ": no laser scans (FLASER or ROBOTLASER1 lines) to build a map from");
  double minX = std::numeric_limits<double>::infinity(), minY = minX;
  double maxX = -minX, maxY = -minX;
  auto include = [&](double x, double y) {
    minX = std::min(minX, x);
    maxX = std::max(maxX, x);
    minY = std::min(minY, y);
    maxY = std::max(maxY, y);
  };
  for (std::size_t i = 0; i < log.scans.size(); ++i) {
    const io::LaserScan& s = log.scans[i];
    const core::Pose2& p = s.sensorPose;
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.theta) || !std::isfinite(s.angleMin_rad) ||
        !std::isfinite(s.angleIncrement_rad))
      return core::makeError(scanName(log, i) + ": expected a finite sensor pose and beam angles");
    include(p.x, p.y);
    // The same beam rules as LogOddsLayer::integrateScan.
    const double maxRange = std::min(s.rangeMax_m, params.layer.maxRange_m);
    if (!(maxRange > 0)) continue;
    const double clearLength = std::min(params.layer.clearingRange_m, maxRange);
    for (std::size_t b = 0; b < s.ranges_m.size(); ++b) {
      const float r = s.ranges_m[b];
      const bool isReturn = r < maxRange;
      if (isReturn && !(r > 0.0f)) continue;
      const double length = isReturn ? static_cast<double>(r) : clearLength;
      const double a = s.beamAngle(b);
      include(p.x + length * std::cos(a), p.y + length * std::sin(a));
    }
  }
  const costlayers::LogOddsLayer::Params& lp = params.layer;
  for (const io::PcdCloud& pc : clouds) {
    // The points LogOddsLayer::integratePointCloud integrates, and where their rays end.
    const io::PointCloud& cloud = pc.cloud;
    const core::Pose2& p = cloud.sensorPose;
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.theta) || !std::isfinite(cloud.sensorHeight_m))
      return core::makeError(pc.source + ": expected a finite sensor pose and height");
    include(p.x, p.y);
    const double clearLength = std::min(lp.clearingRange_m, lp.maxRange_m);
    costlayers::detail::forEachCloudReturn(cloud, lp, [&](double wx, double wy, double dx, double dy, double d) {
      if (d < lp.maxRange_m) include(wx, wy);
      else if (clearLength > 0.0) include(p.x + dx * clearLength / d, p.y + dy * clearLength / d);
    });
  }
  const std::string source = log.scans.empty() ? clouds.front().source : log.source;
  const double res = params.resolution_m;
  const double ox = std::floor((minX - params.padding_m) / res) * res;
  const double oy = std::floor((minY - params.padding_m) / res) * res;
  const double w = std::ceil((maxX + params.padding_m - ox) / res);
  const double h = std::ceil((maxY + params.padding_m - oy) / res);
  const double cells = std::max(1.0, w) * std::max(1.0, h);
  if (!(cells <= static_cast<double>(params.maxCells)))
    return core::makeError(source + ": the map would be " + std::to_string(static_cast<long long>(w)) + " x " +
                           std::to_string(static_cast<long long>(h)) + " cells at " + std::to_string(res) +
                           " m, more than the limit of " + std::to_string(params.maxCells) +
                           " (a coarser resolution, or check the poses)");
  return core::GridGeometry{std::max(1, static_cast<int>(w)), std::max(1, static_cast<int>(h)), res, {ox, oy}};
}

core::Expected<std::unique_ptr<costlayers::LogOddsLayer>> buildMap(const io::ScanLogData& log, const MapBuildParams& params,
                                                       core::StopCondition stop) {
  return buildMap(log, {}, params, stop);
}

core::Expected<std::unique_ptr<costlayers::LogOddsLayer>> buildMap(const io::ScanLogData& log, const std::vector<io::PcdCloud>& clouds,
                                                       const MapBuildParams& params, core::StopCondition stop) {
  auto geometry = mapBounds(log, clouds, params);
  if (!geometry) return geometry.error();
  auto layer = std::make_unique<costlayers::LogOddsLayer>("log_odds", params.layer);
  if (auto s = layer->configure(*geometry); !s) return core::makeError("map build: " + s.error().message);
  for (std::size_t i = 0; i < log.scans.size(); ++i) {
    if (stop.shouldStop(i))
      return core::makeError(log.source + ": map build stopped after " + std::to_string(i) + " of " +
                             std::to_string(log.scans.size()) + " scans");
    layer->integrateScan(log.scans[i]);
  }
  for (std::size_t i = 0; i < clouds.size(); ++i) {
    if (stop.shouldStop(log.scans.size() + i))
      return core::makeError(clouds[i].source + ": map build stopped after " + std::to_string(i) + " of " +
                             std::to_string(clouds.size()) + " point clouds");
    layer->integratePointCloud(clouds[i].cloud);
  }
  layer->update(core::CostGrid(), costlayers::CellWindow::all(*geometry));
  return layer;
}

core::Grid<float> trinaryOccupancy(const costlayers::LogOddsLayer& layer, float freeLogOdds) {
  core::Grid<float> out(layer.geometry(), std::numeric_limits<float>::quiet_NaN());
  const float occupied = layer.params().occupiedLogOdds;
  for (std::size_t i = 0; i < out.size(); ++i) {
    const costlayers::CellEvidence c = layer.cell(i);
    if (c.hits + c.passes == 0) continue;
    if (c.logOdds >= occupied) out[i] = 1.0f;
    else if (c.logOdds <= freeLogOdds) out[i] = 0.0f;
  }
  return out;
}

core::Status writeMapYaml(const costlayers::LogOddsLayer& layer, const std::string& yamlPath, const MapBuildParams& params) {
  return io::writeRosMap(trinaryOccupancy(layer, params.freeLogOdds), yamlPath);
}

core::Status writeMapPng(const costlayers::LogOddsLayer& layer, const std::string& pngPath, const MapBuildParams& /*params*/) {
  const core::GridGeometry& geometry = layer.geometry();
  const int w = geometry.width, h = geometry.height;
  cv::Mat img(h, w, CV_8UC3);
  const cv::Vec3b unknown(235, 206, 160);  // BGR pale blue
  for (int y = 0; y < h; ++y) {
    cv::Vec3b* row = img.ptr<cv::Vec3b>(h - 1 - y);  // first image row = top of the map
    for (int x = 0; x < w; ++x) {
      const costlayers::CellEvidence c = layer.cell(geometry.index(x, y));
      if (c.hits + c.passes == 0) {
        row[x] = unknown;
        continue;
      }
      const double p = 1.0 / (1.0 + std::exp(-static_cast<double>(c.logOdds)));
      const auto g = static_cast<unsigned char>(std::lround(255.0 * (1.0 - p)));
      row[x] = cv::Vec3b(g, g, g);
    }
  }
  // Small maps are magnified (whole pixels per cell) so the scale bar and its labels read.
  const int scale = std::clamp((600 + std::max(w, h) - 1) / std::max(w, h), 1, 16);
  if (scale > 1) cv::resize(cv::Mat(img), img, cv::Size(w * scale, h * scale), 0, 0, cv::INTER_NEAREST);
  const PictureView view{img.cols, img.rows, img.ptr<std::uint8_t>(0), img.step[0]};
  std::vector<Bgr> ramp;
  for (int i = 255; i >= 0; --i) ramp.push_back({static_cast<std::uint8_t>(i), static_cast<std::uint8_t>(i), static_cast<std::uint8_t>(i)});
  const Annotation bar = drawColourBar(view, {ramp, "0", "1", "P(occupied)"});
  drawLegend(view, {{"never observed", unknown[0], unknown[1], unknown[2], Swatch::Patch}},
             {Corner::TopRight, 0, bar.box.empty() ? 0 : bar.box.height + 2});
  drawScaleBar(view, scale / geometry.resolution_m);
  std::vector<unsigned char> buf;
  try {
    if (!cv::imencode(".png", img, buf)) return core::makeError(pngPath + ": cannot encode PNG");
  } catch (const cv::Exception& e) {
    return core::makeError(pngPath + ": cannot encode PNG: " + e.what());
  }
  return core::writeFileAtomic(pngPath, std::string(buf.begin(), buf.end()));
}

double MapStats::occupiedFraction() const {
  return occupied + free == 0 ? 0.0 : static_cast<double>(occupied) / static_cast<double>(occupied + free);
}
double MapStats::contradictedFraction() const {
  return hitCells == 0 ? 0.0 : static_cast<double>(contradictedHitCells) / static_cast<double>(hitCells);
}
double MapStats::largestFreeComponentFraction() const {
  return free == 0 ? 0.0 : static_cast<double>(largestFreeComponent) / static_cast<double>(free);
}

MapStats computeMapStats(const costlayers::LogOddsLayer& layer, float freeLogOdds, std::uint32_t contradictionPasses) {
  MapStats s;
  const core::Grid<float> tri = trinaryOccupancy(layer, freeLogOdds);
  for (std::size_t i = 0; i < tri.size(); ++i) {
    const float v = tri[i];
    if (v != v) ++s.unknown;
    else if (v >= 1.0f) ++s.occupied;
    else ++s.free;
    const costlayers::CellEvidence c = layer.cell(i);
    if (c.hits > 0) {
      ++s.hitCells;
      if (c.passes >= contradictionPasses && c.passes > c.hits) ++s.contradictedHitCells;
    }
  }
  // Largest 8-connected free component, by flood fill with an explicit stack.
  const int w = tri.width(), h = tri.height();
  std::vector<std::uint8_t> seen(tri.size(), 0);
  std::vector<std::size_t> stack;
  for (std::size_t start = 0; start < tri.size(); ++start) {
    if (seen[start] || tri[start] != 0.0f) continue;
    std::size_t size = 0;
    seen[start] = 1;
    stack.push_back(start);
    while (!stack.empty()) {
      const std::size_t i = stack.back();
      stack.pop_back();
      ++size;
      const int x = static_cast<int>(i % static_cast<std::size_t>(w)), y = static_cast<int>(i / static_cast<std::size_t>(w));
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const int nx = x + dx, ny = y + dy;
          if ((dx == 0 && dy == 0) || nx < 0 || ny < 0 || nx >= w || ny >= h) continue;
          const std::size_t j = tri.geometry().index(nx, ny);
          if (seen[j] || tri[j] != 0.0f) continue;
          seen[j] = 1;
          stack.push_back(j);
        }
    }
    s.largestFreeComponent = std::max(s.largestFreeComponent, size);
  }
  return s;
}

}  // namespace latnav::perception
