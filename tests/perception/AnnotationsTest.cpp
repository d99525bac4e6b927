// The pictures' annotations: scale bar lengths, colour bar ends, legend swatches, titles.
#include "latnav/perception/Annotations.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <set>
#include <utility>
#include <vector>

namespace latnav::perception {
namespace {

struct Canvas {
  int width, height;
  std::vector<std::uint8_t> bgr;
  Canvas(int w, int h, std::uint8_t fill) : width(w), height(h), bgr(static_cast<std::size_t>(w) * h * 3, fill) {}
  PictureView view() { return {width, height, bgr.data()}; }
  Bgr at(int x, int y) const {
    const std::size_t i = (static_cast<std::size_t>(y) * width + x) * 3;
    return {bgr[i], bgr[i + 1], bgr[i + 2]};
  }
};

TEST(Annotations, ScaleBarIsTheLongestRoundLengthWithinAFifthOfTheWidth) {
  // 600 px at 6 px/m: 100 m wide, a fifth is 20 m.
  ScaleBar b = chooseScaleBar(600, 6.0);
  EXPECT_DOUBLE_EQ(b.length_m, 20.0);
  EXPECT_EQ(b.length_px, 120);
  EXPECT_EQ(b.label, "20 m");
  // 160 px at 8 px/m (2 px per 0.25 m cell): 20 m wide, a fifth is 4 m -> 2 m.
  b = chooseScaleBar(160, 8.0);
  EXPECT_DOUBLE_EQ(b.length_m, 2.0);
  EXPECT_EQ(b.length_px, 16);
  // 1600 px at 32 px/m: 50 m wide, a fifth is 10 m exactly.
  b = chooseScaleBar(1600, 32.0);
  EXPECT_DOUBLE_EQ(b.length_m, 10.0);
  EXPECT_EQ(b.length_px, 320);
  // 700 px at 1 px/m: a fifth is 140 m -> 100 m; 6400 px at 0.1 px/m: 12.8 km -> 10 km.
  EXPECT_DOUBLE_EQ(chooseScaleBar(700, 1.0).length_m, 100.0);
  b = chooseScaleBar(6400, 0.1);
  EXPECT_DOUBLE_EQ(b.length_m, 10000.0);
  EXPECT_EQ(b.label, "10 km");
  EXPECT_EQ(b.length_px, 1000);
  // A vehicle picture: 600 px for 1.2 m, a fifth is 0.24 m -> 0.2 m.
  b = chooseScaleBar(600, 500.0);
  EXPECT_NEAR(b.length_m, 0.2, 1e-12);
  EXPECT_EQ(b.length_px, 100);
  EXPECT_EQ(b.label, "0.2 m");
  // 5 x 10^k: a fifth of 250 px at 1 px/m is 50 m.
  EXPECT_DOUBLE_EQ(chooseScaleBar(250, 1.0).length_m, 50.0);
  // Nothing sensible: a zero bar.
  EXPECT_EQ(chooseScaleBar(0, 6.0).length_px, 0);
  EXPECT_EQ(chooseScaleBar(600, 0.0).length_px, 0);
}

TEST(Annotations, ScaleBarDrawsItsLengthInABoxInTheCorner) {
  Canvas c(600, 400, 255);
  const Annotation a = drawScaleBar(c.view(), 6.0);
  ASSERT_FALSE(a.box.empty());
  ASSERT_EQ(a.marks.size(), 1u);
  EXPECT_EQ(a.marks[0].width, 120);
  // Bottom-left, inside the picture.
  EXPECT_LT(a.box.x, 10);
  EXPECT_EQ(a.box.y + a.box.height, 400 - 5);
  // The bar: white left half, black right half; the box darkens the white picture.
  const Box& bar = a.marks[0];
  EXPECT_EQ(c.at(bar.x + 10, bar.y + bar.height / 2), (Bgr{255, 255, 255}));
  EXPECT_EQ(c.at(bar.x + bar.width - 10, bar.y + bar.height / 2), (Bgr{0, 0, 0}));
  EXPECT_LT(c.at(a.box.x + 2, a.box.y + 2).g, 100);
  EXPECT_EQ(c.at(599, 0), (Bgr{255, 255, 255}));  // the rest untouched
  // Too small a picture: nothing drawn.
  Canvas tiny(12, 8, 255);
  EXPECT_TRUE(drawScaleBar(tiny.view(), 2.0).box.empty());
  EXPECT_EQ(tiny.bgr, std::vector<std::uint8_t>(12 * 8 * 3, 255));
}

TEST(Annotations, ColourBarEndsAreThePalettesMinimumAndMaximum) {
  std::vector<Bgr> ramp;
  for (int i = 0; i < 256; ++i) ramp.push_back({static_cast<std::uint8_t>(i), 0, static_cast<std::uint8_t>(255 - i)});
  for (std::uint8_t fill : {0, 255}) {
    Canvas c(640, 480, fill);
    const Annotation a = drawColourBar(c.view(), {ramp, "0.01", "10", "cost per cell"});
    ASSERT_EQ(a.marks.size(), 1u);
    const Box& r = a.marks[0];
    ASSERT_GT(r.height, 20);
    EXPECT_EQ(c.at(r.x + r.width / 2, r.y), ramp.back()) << "top: the highest value";
    EXPECT_EQ(c.at(r.x + r.width / 2, r.y + r.height - 1), ramp.front()) << "bottom: the lowest value";
    EXPECT_EQ(c.at(r.x, r.y + r.height / 2), c.at(r.x + r.width - 1, r.y + r.height / 2)) << "rows are one colour";
    // Top-right, on a dark box: darker than white, and (with the white text) brighter than black.
    EXPECT_EQ(a.box.x + a.box.width, 640 - 5);
    EXPECT_EQ(a.box.y, 5);
    if (fill == 255) {
      EXPECT_LT(c.at(a.box.x + 1, a.box.y + 1).g, 100);
    }
  }
  Canvas c(300, 200, 128);
  EXPECT_TRUE(drawColourBar(c.view(), {}).box.empty());
}

TEST(Annotations, ColourBarBoxFitsItsContent) {
  // A plan picture's long units ("cost per cell (black: lethal)") used to set the box's width on
  // one line above a 14 px ramp, leaving most of the box empty beside the ramp. Now the units sit
  // beside the ramp: in the ramp's rows, text reaches the box's right padding, and nothing is
  // above the ramp but the padding.
  const std::vector<Bgr> ramp{{255, 255, 255}, {0, 0, 0}};
  for (const auto& [w, h] : {std::pair{1600, 813}, std::pair{640, 480}, std::pair{300, 200}}) {
    Canvas c(w, h, 0);
    const Annotation a = drawColourBar(c.view(), {ramp, "0", "50", "cost per cell (black: lethal)"});
    ASSERT_EQ(a.marks.size(), 1u);
    const Box& r = a.marks[0];
    EXPECT_LE(r.y - a.box.y, 6) << w << " x " << h << ": only the padding above the ramp";
    EXPECT_LE(a.box.y + a.box.height - (r.y + r.height), 6) << w << " x " << h;
    int rightmost = -1;  // the rightmost bright (text) pixel in the ramp's rows, right of the ramp
    for (int y = r.y; y < r.y + r.height; ++y)
      for (int x = r.x + r.width + 2; x < a.box.x + a.box.width; ++x)
        if (c.at(x, y).g > 150) rightmost = std::max(rightmost, x);
    EXPECT_GE(rightmost, a.box.x + a.box.width - 1 - 8) << w << " x " << h << ": no empty band on the right";
    EXPECT_LE(a.box.width, w * 2 / 5) << w << " x " << h;
  }
}

TEST(Annotations, LegendHasOneSwatchPerEntryInItsColour) {
  Canvas c(800, 600, 255);
  const std::vector<LegendEntry> entries{{"ground truth", 255, 255, 255, Swatch::OutlinedLine},
                                         {"ioc", 230, 120, 20},
                                         {"baseline", 40, 40, 230},
                                         {"zone of danger", 200, 40, 160, Swatch::Patch}};
  const Annotation a = drawLegend(c.view(), entries);
  ASSERT_EQ(a.marks.size(), entries.size());
  std::set<int> rows;
  for (std::size_t i = 0; i < entries.size(); ++i) {
    const Box& s = a.marks[i];
    ASSERT_FALSE(s.empty()) << i;
    EXPECT_GE(s.x, a.box.x);
    EXPECT_LE(s.y + s.height, a.box.y + a.box.height);
    const Bgr centre = c.at(s.x + s.width / 2, s.y + s.height / 2);
    EXPECT_EQ(centre, (Bgr{entries[i].b, entries[i].g, entries[i].r})) << entries[i].label;
    rows.insert(s.y);
  }
  EXPECT_EQ(rows.size(), entries.size()) << "one line per entry";
  // The ground truth's white line has a black outline above and below it.
  const Box& gt = a.marks[0];
  EXPECT_EQ(c.at(gt.x + gt.width / 2, gt.y - 1), palette::kOutline);
  EXPECT_EQ(c.at(gt.x + gt.width / 2, gt.y + gt.height), palette::kOutline);
  // More entries, a taller box.
  Canvas d(800, 600, 255);
  EXPECT_GT(drawLegend(d.view(), {entries[0], entries[1], entries[2], entries[3], entries[1]}).box.height, a.box.height);
  EXPECT_TRUE(drawLegend(d.view(), {}).box.empty());
}

TEST(Annotations, PlacementsAndTitlesStayInsideThePicture) {
  Canvas c(300, 200, 255);
  const Annotation t = drawTitle(c.view(), "a title much longer than the picture is wide, clipped");
  EXPECT_GE(t.box.x, 0);
  EXPECT_LE(t.box.x + t.box.width, 300);
  const Annotation below = drawLegend(c.view(), {{"x", 0, 0, 255}}, {Corner::TopLeft, 0, t.box.y + t.box.height});
  EXPECT_GE(below.box.y, t.box.y + t.box.height);
  const Annotation br = drawScaleBar(c.view(), 10.0, {Corner::BottomRight});
  EXPECT_EQ(br.box.x + br.box.width, 300 - 5);
  EXPECT_EQ(formatLabelValue(0.012345), "0.0123");
  EXPECT_EQ(formatLabelValue(12.5), "12.5");
}

}  // namespace
}  // namespace latnav::perception
