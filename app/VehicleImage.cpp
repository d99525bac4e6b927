#include "VehicleImage.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "latnav/perception/Annotations.hpp"

namespace latnav::app {

core::Status writeVehicleImage(const std::string& path, const primitives::Vehicle& v, int side_px) {
  if (side_px < 64) return core::makeError("vehicle picture: side_px: expected >= 64, got " + std::to_string(side_px));
  // Extent: footprint, origin and sensors, with a margin.
  double x0 = 0, x1 = 0, y0 = 0, y1 = 0;
  for (const auto& p : v.footprint.vertices()) {
    x0 = std::min(x0, p.x), x1 = std::max(x1, p.x), y0 = std::min(y0, p.y), y1 = std::max(y1, p.y);
  }
  for (const auto& s : v.sensors) {
    x0 = std::min(x0, s.pose.x), x1 = std::max(x1, s.pose.x), y0 = std::min(y0, s.pose.y), y1 = std::max(y1, s.pose.y);
  }
  const double margin = 0.15 * std::max({x1 - x0, y1 - y0, 0.1});
  x0 -= margin, x1 += margin, y0 -= margin, y1 += margin;
  const double scale = side_px / std::max(x1 - x0, y1 - y0);  // [px/m]
  const int w = std::max(1, static_cast<int>(std::lround((x1 - x0) * scale)));
  const int h = std::max(1, static_cast<int>(std::lround((y1 - y0) * scale)));
  cv::Mat img(h, w, CV_8UC3, cv::Scalar(255, 255, 255));
  auto px = [&](double x, double y) {
    return cv::Point(static_cast<int>(std::lround((x - x0) * scale)), static_cast<int>(std::lround((y1 - y) * scale)));
  };
  for (double g = std::ceil(x0 / 0.1) * 0.1; g <= x1; g += 0.1)
    cv::line(img, px(g, y0), px(g, y1), cv::Scalar(235, 235, 235), 1);
  for (double g = std::ceil(y0 / 0.1) * 0.1; g <= y1; g += 0.1)
    cv::line(img, px(x0, g), px(x1, g), cv::Scalar(235, 235, 235), 1);
  std::vector<cv::Point> poly;
  for (const auto& p : v.footprint.vertices()) poly.push_back(px(p.x, p.y));
  if (poly.size() >= 3) {
    cv::fillPoly(img, std::vector<std::vector<cv::Point>>{poly}, cv::Scalar(200, 225, 245), cv::LINE_AA);
    cv::polylines(img, poly, true, cv::Scalar(40, 90, 160), 2, cv::LINE_AA);
  }
  for (const auto& wh : v.wheels) {
    const double r = wh.radius_m > 0 ? wh.radius_m : 0.02;
    cv::rectangle(img, px(wh.position.x - r, wh.position.y + 0.02), px(wh.position.x + r, wh.position.y - 0.02),
                  wh.steered ? cv::Scalar(0, 120, 230) : cv::Scalar(60, 60, 60), -1, cv::LINE_AA);
  }
  const double axis = 0.2 * std::min(x1 - x0, y1 - y0);
  cv::arrowedLine(img, px(0, 0), px(axis, 0), cv::Scalar(0, 0, 220), 2, cv::LINE_AA, 0, 0.2);
  cv::arrowedLine(img, px(0, 0), px(0, axis), cv::Scalar(0, 170, 0), 2, cv::LINE_AA, 0, 0.2);
  for (const auto& s : v.sensors) {
    const cv::Scalar c = s.type == primitives::SensorType::Lidar ? cv::Scalar(200, 80, 0) : cv::Scalar(160, 30, 160);
    cv::circle(img, px(s.pose.x, s.pose.y), 5, c, -1, cv::LINE_AA);
    cv::arrowedLine(img, px(s.pose.x, s.pose.y),
                    px(s.pose.x + 0.5 * axis * std::cos(s.pose.yaw), s.pose.y + 0.5 * axis * std::sin(s.pose.yaw)), c, 2,
                    cv::LINE_AA, 0, 0.3);
    cv::putText(img, s.name, px(s.pose.x, s.pose.y) + cv::Point(6, -6), cv::FONT_HERSHEY_SIMPLEX, 0.4, c, 1, cv::LINE_AA);
  }
  const perception::PictureView view{img.cols, img.rows, img.ptr<std::uint8_t>(0), img.step[0]};
  const perception::Annotation title = perception::drawTitle(view, v.name + " (" + primitives::toString(v.drive) + ")");
  std::vector<perception::LegendEntry> legend{{"x forward", 0, 0, 220}, {"y left", 0, 170, 0}, {"footprint", 40, 90, 160}};
  if (std::any_of(v.wheels.begin(), v.wheels.end(), [](const auto& wheel) { return !wheel.steered; }))
    legend.push_back({"wheel", 60, 60, 60, perception::Swatch::Patch});
  if (std::any_of(v.wheels.begin(), v.wheels.end(), [](const auto& wheel) { return wheel.steered; }))
    legend.push_back({"steered wheel", 0, 120, 230, perception::Swatch::Patch});
  if (std::any_of(v.sensors.begin(), v.sensors.end(), [](const auto& s) { return s.type == primitives::SensorType::Lidar; }))
    legend.push_back({"lidar", 200, 80, 0, perception::Swatch::Patch});
  if (std::any_of(v.sensors.begin(), v.sensors.end(), [](const auto& s) { return s.type != primitives::SensorType::Lidar; }))
    legend.push_back({"camera", 160, 30, 160, perception::Swatch::Patch});
  perception::drawLegend(view, legend, {perception::Corner::TopLeft, 0, title.box.empty() ? 0 : title.box.height + 2});
  perception::drawScaleBar(view, scale);
  try {
    if (const auto dir = std::filesystem::path(path).parent_path(); !dir.empty()) {
      std::error_code ec;
      std::filesystem::create_directories(dir, ec);
      if (ec) return core::makeError(path + ": cannot create the folder '" + dir.string() + "': " + ec.message());
    }
    if (!cv::imwrite(path, img)) return core::makeError(path + ": cannot write PNG");
  } catch (const cv::Exception& e) {
    return core::makeError(path + ": cannot write PNG: " + e.what());
  }
  return core::Ok{};
}

}  // namespace latnav::app
