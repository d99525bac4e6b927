#include "latnav/perception/Annotations.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <string>
#include <vector>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

namespace latnav::perception {

namespace {

constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;
constexpr int kPad = 5;  //!< [px] inside a box, and between a box and the picture's edge

cv::Mat asMat(const PictureView& p) {
  return cv::Mat(p.height, p.width, CV_8UC3, p.bgr, p.rowBytes > 0 ? p.rowBytes : static_cast<std::size_t>(p.width) * 3);
}

bool usable(const PictureView& p, int minWidth, int minHeight) {
  return p.bgr != nullptr && p.width >= minWidth && p.height >= minHeight;
}

//! Text grows with the picture, within what stays legible and small.
double fontScaleFor(const PictureView& p) { return std::clamp(std::min(p.width, p.height) / 900.0, 0.35, 0.7); }

cv::Scalar scalar(Bgr c) { return {static_cast<double>(c.b), static_cast<double>(c.g), static_cast<double>(c.r)}; }

cv::Size textSize(const std::string& text, double fontScale, int* baseline = nullptr) {
  int b = 0;
  const cv::Size s = cv::getTextSize(text, kFont, fontScale, 1, &b);
  if (baseline) *baseline = b;
  return s;
}

//! White text over a black outline: readable on any background. `origin` is the baseline's left end.
void outlinedText(cv::Mat& m, const std::string& text, cv::Point origin, double fontScale) {
  cv::putText(m, text, origin, kFont, fontScale, cv::Scalar(0, 0, 0), 3, cv::LINE_AA);
  cv::putText(m, text, origin, kFont, fontScale, cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
}

//! The box's rectangle in the picture for a placement, kept inside the picture.
cv::Rect place(const PictureView& p, cv::Size size, const Placement& where) {
  size.width = std::min(size.width, p.width);
  size.height = std::min(size.height, p.height);
  const bool right = where.corner == Corner::TopRight || where.corner == Corner::BottomRight;
  const bool bottom = where.corner == Corner::BottomLeft || where.corner == Corner::BottomRight;
  const int margin = std::min(kPad, std::min(p.width - size.width, p.height - size.height) / 2);
  int x = right ? p.width - size.width - margin - where.inset_x_px : margin + where.inset_x_px;
  int y = bottom ? p.height - size.height - margin - where.inset_y_px : margin + where.inset_y_px;
  x = std::clamp(x, 0, p.width - size.width);
  y = std::clamp(y, 0, p.height - size.height);
  return {x, y, size.width, size.height};
}

//! A dark translucent box: white text on it reads on white maps and on black ones.
void darkBox(cv::Mat& m, const cv::Rect& r) {
  const cv::Rect clipped = r & cv::Rect(0, 0, m.cols, m.rows);
  if (clipped.empty()) return;
  cv::Mat roi = m(clipped);
  const cv::Mat dark(roi.size(), roi.type(), cv::Scalar(30, 30, 30));
  cv::addWeighted(dark, 0.75, roi, 0.25, 0.0, roi);
}

Box toBox(const cv::Rect& r) { return {r.x, r.y, r.width, r.height}; }

}  // namespace

std::string formatLabelValue(double value) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", value);
  return buf;
}

ScaleBar chooseScaleBar(int width_px, double pixelsPerMeter) {
  ScaleBar bar;
  if (width_px < 1 || !std::isfinite(pixelsPerMeter) || !(pixelsPerMeter > 0.0)) return bar;
  const double target_m = width_px / 5.0 / pixelsPerMeter;
  // The longest 1, 2 or 5 x 10^k not above the target: 10^k <= target < 10^(k+1).
  const double decade = std::pow(10.0, std::floor(std::log10(target_m)));
  double length = decade;
  for (double step : {2.0, 5.0, 10.0})
    if (step * decade <= target_m * (1.0 + 1e-9)) length = step * decade;
  bar.length_m = length;
  bar.length_px = static_cast<int>(std::lround(length * pixelsPerMeter));
  bar.label = length >= 1000.0 ? formatLabelValue(length / 1000.0) + " km" : formatLabelValue(length) + " m";
  return bar;
}

Annotation drawScaleBar(PictureView picture, double pixelsPerMeter, Placement where) {
  Annotation out;
  if (!usable(picture, 100, 40)) return out;
  const ScaleBar bar = chooseScaleBar(picture.width, pixelsPerMeter);
  if (bar.length_px < 4) return out;
  cv::Mat m = asMat(picture);
  const double fs = fontScaleFor(picture);
  int baseline = 0;
  const cv::Size text = textSize(bar.label, fs, &baseline);
  const int barHeight = 6;
  const cv::Size size(kPad + std::max(bar.length_px, text.width) + kPad,
                      kPad + text.height + baseline + 2 + barHeight + kPad);
  const cv::Rect box = place(picture, size, where);
  darkBox(m, box);
  outlinedText(m, bar.label, {box.x + kPad, box.y + kPad + text.height}, fs);
  // Black and white halves with a black frame: visible whatever is under the box.
  const cv::Rect barRect(box.x + kPad, box.y + box.height - kPad - barHeight, bar.length_px, barHeight);
  const int half = bar.length_px / 2;
  cv::rectangle(m, cv::Rect(barRect.x, barRect.y, half, barHeight), cv::Scalar(255, 255, 255), cv::FILLED);
  cv::rectangle(m, cv::Rect(barRect.x + half, barRect.y, bar.length_px - half, barHeight), cv::Scalar(0, 0, 0), cv::FILLED);
  cv::rectangle(m, barRect, cv::Scalar(255, 255, 255), 1);
  out.box = toBox(box);
  out.marks.push_back(toBox(barRect));
  return out;
}

Annotation drawLegend(PictureView picture, const std::vector<LegendEntry>& entries, Placement where) {
  Annotation out;
  if (entries.empty() || !usable(picture, 8, 8)) return out;
  cv::Mat m = asMat(picture);
  const double fs = fontScaleFor(picture);
  int baseline = 0, textWidth = 0;
  const int lineHeight = textSize("Ag", fs, &baseline).height + baseline + 6;
  for (const auto& e : entries) textWidth = std::max(textWidth, textSize(e.label, fs).width);
  const int swatch = 22;
  const cv::Rect box = place(
      picture, {kPad + swatch + kPad + textWidth + kPad, kPad + lineHeight * static_cast<int>(entries.size()) + 1}, where);
  darkBox(m, box);
  for (std::size_t i = 0; i < entries.size(); ++i) {
    const auto& e = entries[i];
    const int y = box.y + kPad + lineHeight * static_cast<int>(i) + lineHeight / 2;
    const int x = box.x + kPad;
    const cv::Scalar colour(e.b, e.g, e.r);
    // Swatches as exact rectangles: a 3 px line, the same inside a 1 px black outline, or a patch.
    cv::Rect mark(x, y - 1, swatch, 3);
    switch (e.swatch) {
      case Swatch::Line:
        break;
      case Swatch::OutlinedLine:
        cv::rectangle(m, cv::Rect(x, y - 2, swatch, 5), scalar(palette::kOutline), cv::FILLED);
        mark = {x + 1, y - 1, swatch - 2, 3};
        break;
      case Swatch::Patch:
        mark = {x, y - lineHeight / 3, swatch, std::max(3, 2 * (lineHeight / 3))};
        // A grey frame, so a black or dark patch still shows on the dark box.
        cv::rectangle(m, cv::Rect(mark.x - 1, mark.y - 1, mark.width + 2, mark.height + 2), cv::Scalar(170, 170, 170), 1);
        break;
    }
    cv::rectangle(m, mark, colour, cv::FILLED);
    cv::putText(m, e.label, {x + swatch + kPad, y + lineHeight / 3}, kFont, fs, cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
    out.marks.push_back(toBox(mark & box));
  }
  out.box = toBox(box);
  return out;
}

namespace {

//! Greedy word wrap: lines no wider than `maxWidth` px where the words allow (a longer word is a
//! line of its own).
std::vector<std::string> wrapWords(const std::string& text, int maxWidth, double fs) {
  std::vector<std::string> lines;
  std::string word;
  std::istringstream in(text);
  while (in >> word) {
    if (!lines.empty() && textSize(lines.back() + " " + word, fs).width <= maxWidth) lines.back() += " " + word;
    else lines.push_back(word);
  }
  return lines;
}

}  // namespace

Annotation drawColourBar(PictureView picture, const ColourBar& bar, Placement where) {
  Annotation out;
  if (bar.ramp.empty() || !usable(picture, 100, 60)) return out;
  cv::Mat m = asMat(picture);
  const double fs = fontScaleFor(picture);
  int baseline = 0;
  const int textHeight = textSize("Ag", fs, &baseline).height + baseline;
  const int labelWidth = std::max(textSize(bar.minLabel, fs).width, textSize(bar.maxLabel, fs).width);
  const int rampWidth = 14;
  int rampHeight = std::clamp(picture.height / 4, 20, 160);
  // The units go beside the ramp, between its end labels, in two balanced lines (at least as wide
  // as the end labels and the widest word), so the box is as wide as its content: one long
  // line of units above a narrow ramp left most of the box empty.
  std::vector<std::string> lines;
  int widestWord = 0;
  {
    std::istringstream words(bar.units);
    for (std::string w; words >> w;) widestWord = std::max(widestWord, textSize(w, fs).width);
  }
  const int lineStep = textHeight + 2;
  if (!bar.units.empty()) {
    // The most balanced split into two lines ("cost per cell" / "(black: lethal)").
    std::vector<std::string> words;
    std::istringstream in(bar.units);
    for (std::string w; in >> w;) words.push_back(w);
    int twoLines = textSize(bar.units, fs).width;
    for (std::size_t k = 1; k < words.size(); ++k) {
      std::string a = words[0], b = words[k];
      for (std::size_t i = 1; i < k; ++i) a += " " + words[i];
      for (std::size_t i = k + 1; i < words.size(); ++i) b += " " + words[i];
      twoLines = std::min(twoLines, std::max(textSize(a, fs).width, textSize(b, fs).width));
    }
    // Short units ("cost per cell") stay on one line.
    const int oneLine = std::max(labelWidth, textSize("cost per cell", fs).width);
    lines = textSize(bar.units, fs).width <= oneLine ? std::vector<std::string>{bar.units}
                                                     : wrapWords(bar.units, std::max({labelWidth, widestWord, twoLines}), fs);
  }
  const int besideHeight = 2 * textHeight + 2 * kPad + static_cast<int>(lines.size()) * lineStep;
  const bool beside = lines.empty() || besideHeight <= std::max(rampHeight, picture.height - 4 * kPad);
  if (!beside) lines = {bar.units};  // no room beside: one line above the ramp
  int textWidth = labelWidth;
  for (const auto& l : lines) textWidth = std::max(textWidth, textSize(l, fs).width);
  if (beside) rampHeight = std::max(rampHeight, lines.empty() ? 0 : besideHeight);
  const int width = beside ? kPad + rampWidth + kPad + textWidth + kPad
                           : kPad + std::max(rampWidth + kPad + labelWidth, textWidth) + kPad;
  const int height = kPad + (beside ? 0 : textHeight + kPad) + rampHeight + kPad;
  const cv::Rect box = place(picture, {width, height}, where);
  darkBox(m, box);
  if (!beside) outlinedText(m, bar.units, {box.x + kPad, box.y + kPad + textHeight - baseline}, fs);
  const cv::Rect ramp(box.x + kPad, box.y + box.height - kPad - rampHeight, rampWidth, rampHeight);
  const cv::Rect shown = ramp & cv::Rect(0, 0, m.cols, m.rows);
  const std::size_t n = bar.ramp.size();
  for (int row = shown.y; row < shown.y + shown.height; ++row) {
    // Top row the highest value, bottom row the lowest.
    const double t = rampHeight > 1 ? static_cast<double>(ramp.y + rampHeight - 1 - row) / (rampHeight - 1) : 1.0;
    const auto i = std::min(n - 1, static_cast<std::size_t>(std::lround(t * static_cast<double>(n - 1))));
    const Bgr c = bar.ramp[i];
    auto* px = m.ptr<cv::Vec3b>(row);
    for (int col = shown.x; col < shown.x + shown.width; ++col) px[col] = cv::Vec3b(c.b, c.g, c.r);
  }
  // A thin frame around the ramp (not over it, so its end colours stay exact).
  cv::rectangle(m, cv::Rect(ramp.x - 1, ramp.y - 1, ramp.width + 2, ramp.height + 2), cv::Scalar(255, 255, 255), 1);
  const int labelX = ramp.x + rampWidth + kPad;
  outlinedText(m, bar.maxLabel, {labelX, ramp.y + textHeight - baseline}, fs);
  outlinedText(m, bar.minLabel, {labelX, ramp.y + rampHeight}, fs);
  if (beside && !lines.empty()) {  // the units, centred between the end labels
    const int block = static_cast<int>(lines.size()) * lineStep;
    const int top = ramp.y + (rampHeight - block) / 2;
    for (std::size_t i = 0; i < lines.size(); ++i)
      outlinedText(m, lines[i], {labelX, top + static_cast<int>(i + 1) * lineStep - baseline - 1}, fs);
  }
  out.box = toBox(box);
  out.marks.push_back(toBox(shown));
  return out;
}

Annotation drawTitle(PictureView picture, const std::string& text, Placement where) {
  Annotation out;
  if (text.empty() || !usable(picture, 8, 8)) return out;
  cv::Mat m = asMat(picture);
  const double fs = std::clamp(fontScaleFor(picture) * 1.15, 0.4, 0.8);
  int baseline = 0;
  const cv::Size s = textSize(text, fs, &baseline);
  const cv::Rect box = place(picture, {kPad + s.width + kPad, kPad + s.height + baseline + kPad}, where);
  darkBox(m, box);
  outlinedText(m, text, {box.x + kPad, box.y + kPad + s.height}, fs);
  out.box = toBox(box);
  return out;
}

}  // namespace latnav::perception
