#pragma once
//! What makes a latnav picture explain itself: a scale bar, a legend, a colour bar with its range
//! and units, and titles that stay readable on dark and light maps (each on a dark translucent
//! box, text white with a black outline). One drawing helper for every picture latnav writes
//! (plans, cost and feature maps, worlds, the experiments' figures); the OpenCV code stays in
//! Annotations.cpp, so this header only needs latnav's own types.
//!
//!   PictureView view{width, height, bgr.data()};
//!   drawScaleBar(view, pixelsPerMeter);                        // "5 m", bottom-left
//!   drawColourBar(view, {ramp, "0", "12.5", "cost per cell"}); // top-right
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "latnav/perception/FeatureStack.hpp"

namespace latnav::perception {

//! A BGR picture drawn into in place, not owned: 3 bytes per pixel, row 0 at the top.
struct PictureView {
  int width = 0, height = 0;
  std::uint8_t* bgr = nullptr;
  std::size_t rowBytes = 0;  //!< bytes from one row to the next; 0: width * 3
};

//! The colours latnav's pictures share, so a colour means one thing in every figure (BGR).
namespace palette {
inline constexpr Bgr kGroundTruth{255, 255, 255};  //!< white, always over a black outline
inline constexpr Bgr kOutline{0, 0, 0};
inline constexpr Bgr kBaseline{40, 40, 230};       //!< red
inline constexpr Bgr kIoc{230, 120, 20};           //!< blue
inline constexpr Bgr kZone{150, 20, 110};          //!< purple: zones of danger (hatched)
inline constexpr Bgr kDemonstration{0, 220, 255};  //!< yellow
inline constexpr Bgr kPlan{255, 255, 0};           //!< cyan
inline constexpr Bgr kTrainingArea{180, 130, 255};  //!< pink outline (apart from the yellow demonstrations)
}  // namespace palette

//! A pixel rectangle; empty (width 0) when nothing was drawn.
struct Box {
  int x = 0, y = 0, width = 0, height = 0;
  bool empty() const { return width <= 0 || height <= 0; }
};

//! Where an annotation goes: a corner of the picture, moved inwards by the offsets [px].
enum class Corner { TopLeft, TopRight, BottomLeft, BottomRight };
struct Placement {
  Corner corner = Corner::TopLeft;
  int inset_x_px = 0, inset_y_px = 0;
};

//! What an annotation drew: its whole box, and its marks (the scale bar's bar, the colour bar's
//! ramp, or one swatch per legend entry, in order).
struct Annotation {
  Box box;
  std::vector<Box> marks;
};

//! A scale bar's length: a round 1, 2 or 5 x 10^k metres, the longest that is at most a fifth of
//! the picture's width; its label ("5 m", "0.2 m", "2 km").
struct ScaleBar {
  double length_m = 0.0;
  int length_px = 0;
  std::string label;
};
//! Errors are impossible: width_px < 1 or pixelsPerMeter not finite and > 0 give a zero bar.
ScaleBar chooseScaleBar(int width_px, double pixelsPerMeter);
//! Draws the scale bar (bottom-left by default); nothing on pictures under 100 x 40 px.
Annotation drawScaleBar(PictureView picture, double pixelsPerMeter, Placement where = {Corner::BottomLeft});

//! How a legend entry shows its colour: a line, a line over a black outline (the ground truth),
//! or a filled, outlined patch (zones, areas).
enum class Swatch { Line, OutlinedLine, Patch };
//! One line of a legend: its label and colour (BGR).
struct LegendEntry {
  std::string label;
  std::uint8_t b = 0, g = 0, r = 0;
  Swatch swatch = Swatch::Line;
};
//! Draws a legend (top-left by default): per entry its swatch and label; nothing without entries
//! or on pictures under 8 x 8 px.
Annotation drawLegend(PictureView picture, const std::vector<LegendEntry>& entries, Placement where = {});

//! A colour bar: the picture's colours from the lowest value (ramp.front(), drawn at the bottom)
//! to the highest (ramp.back(), at the top), labelled with both ends and the units.
struct ColourBar {
  std::vector<Bgr> ramp;
  std::string minLabel, maxLabel, units;
};
//! Draws the colour bar (top-right by default); nothing for an empty ramp or a picture under
//! 100 x 60 px. The box fits its content: the ramp, its end labels and the units beside it,
//! wrapped between the end labels (above the ramp only where the picture is too low for that).
Annotation drawColourBar(PictureView picture, const ColourBar& bar, Placement where = {Corner::TopRight});

//! Draws a one-line title (top-left by default) on a dark box.
Annotation drawTitle(PictureView picture, const std::string& text, Placement where = {});

//! A value for a label: three significant digits ("0.0123", "12.5", "1.2e+04").
std::string formatLabelValue(double value);

}  // namespace latnav::perception
