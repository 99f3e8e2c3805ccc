#include "render/draw2d.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/error.h"

namespace bigrasp::render {
namespace {

const Vec3 kWhite(1, 1, 1), kBlack(0, 0, 0);

bool Inked(const Image& im, int x, int y) { return im.Get(x, y) != kWhite; }

int CountInk(const Image& im) {
  int n = 0;
  for (int y = 0; y < im.height; ++y) {
    for (int x = 0; x < im.width; ++x) n += Inked(im, x, y);
  }
  return n;
}

TEST(DrawText, GlyphInkWhereExpected) {
  Image im(40, 30);
  DrawText(&im, 10, 5, "I", kBlack, 2);
  // 'I': column 2 full height, columns 1 and 3 only the top and bottom rows, columns 0 and 4 empty.
  for (int row = 0; row < 7; ++row) {
    EXPECT_TRUE(Inked(im, 10 + 2 * 2, 5 + 2 * row)) << row;
    EXPECT_TRUE(Inked(im, 10 + 2 * 2 + 1, 5 + 2 * row + 1)) << row;
    EXPECT_FALSE(Inked(im, 10, 5 + 2 * row));
    EXPECT_FALSE(Inked(im, 10 + 2 * 4 + 1, 5 + 2 * row));
  }
  EXPECT_TRUE(Inked(im, 10 + 2 * 1, 5));
  EXPECT_TRUE(Inked(im, 10 + 2 * 1, 5 + 2 * 6));
  EXPECT_FALSE(Inked(im, 10 + 2 * 1, 5 + 2 * 3));
  EXPECT_EQ(CountInk(im), (7 + 2 + 2) * 4);
  EXPECT_EQ(im.Get(14, 5), kBlack);
}

TEST(DrawText, InkStaysInsideTheTextBox) {
  const std::string text = "Grasp 42: qy,j!\nline two";
  const int scale = 3, x = 7, y = 4;
  Image im(TextWidth(text, scale) + 20, TextHeight(text, scale) + 20);
  DrawText(&im, x, y, text, kBlack, scale);
  int min_x = im.width, max_x = -1, min_y = im.height, max_y = -1;
  for (int j = 0; j < im.height; ++j) {
    for (int i = 0; i < im.width; ++i) {
      if (!Inked(im, i, j)) continue;
      min_x = std::min(min_x, i), max_x = std::max(max_x, i);
      min_y = std::min(min_y, j), max_y = std::max(max_y, j);
    }
  }
  EXPECT_EQ(min_x, x);
  EXPECT_EQ(min_y, y);
  EXPECT_LE(max_x, x + TextWidth(text, scale) - 1);
  EXPECT_LE(max_y, y + TextHeight(text, scale) - 1);
  EXPECT_GT(max_y, y + 9 * scale);  // the second line is drawn lower
  EXPECT_EQ(TextWidth("", 2), 0);
  EXPECT_EQ(TextWidth("ab\nabcd", 1), 23);
}

TEST(Tile, LaysOutCellsWithGaps) {
  const Image red(10, 10, Vec3(1, 0, 0)), blue(20, 5, Vec3(0, 0, 1));
  const Image t = Tile({red, blue, red}, 2, 2, kWhite);
  EXPECT_EQ(t.width, 2 * 20 + 3 * 2);
  EXPECT_EQ(t.height, 2 * 10 + 3 * 2);
  EXPECT_EQ(t.Get(0, 0), kWhite);
  EXPECT_EQ(t.Get(2 + 5, 2), Vec3(1, 0, 0));        // red centred in cell 0: x in [7, 17)
  EXPECT_EQ(t.Get(2 + 4, 2), kWhite);
  EXPECT_EQ(t.Get(24, 2 + 3), Vec3(0, 0, 1));       // blue centred vertically: y in [4, 9)
  EXPECT_EQ(t.Get(24, 2), kWhite);
  EXPECT_EQ(t.Get(2 + 5, 2 + 10 + 2), Vec3(1, 0, 0));  // third image in row 2
  EXPECT_TRUE(Tile({}, 3).rgb.empty());
  EXPECT_THROW(Tile({red}, 0), Error);
}

TEST(HeatMap, RowZeroAtTheBottomAndNanGrey) {
  const Vec3 nan_rgb(0.5, 0.5, 0.5);
  const Image h = HeatMap({0.0, 1.0, NAN, 0.5}, 2, 2, ColorMapGrey, 0.0, 1.0, 3, nan_rgb);
  ASSERT_EQ(h.width, 6);
  ASSERT_EQ(h.height, 6);
  EXPECT_EQ(h.Get(0, 5), kBlack);  // (ix 0, iy 0) bottom left
  EXPECT_EQ(h.Get(5, 3), kWhite);  // (ix 1, iy 0) bottom right
  EXPECT_EQ(h.Get(0, 0), h.Get(2, 2));
  EXPECT_NEAR(h.Get(0, 0).x(), 0.5, 1.0 / 255);  // NaN
  EXPECT_NEAR(h.Get(4, 1).x(), 0.5, 1.0 / 255);  // 0.5
  // Automatic range.
  const Image a = HeatMap({2.0, 4.0}, 2, 1, ColorMapGrey, 0.0, 0.0, 1);
  EXPECT_EQ(a.Get(0, 0), kBlack);
  EXPECT_EQ(a.Get(1, 0), kWhite);
  EXPECT_THROW(HeatMap({1.0, 2.0, 3.0}, 2, 2, ColorMapGrey), Error);
}

TEST(Draw, LinesCirclesRectangles) {
  Image im(60, 40);
  DrawLine(&im, 5.0, 10.5, 30.0, 10.5, kBlack, 3.0);
  EXPECT_EQ(im.Get(15, 10), kBlack);
  EXPECT_EQ(im.Get(15, 9), kBlack);
  EXPECT_EQ(im.Get(15, 11), kBlack);
  EXPECT_EQ(im.Get(15, 13), kWhite);
  EXPECT_EQ(im.Get(33, 10), kWhite);
  Image c(60, 60);
  const double r = 12.0;
  DrawCircle(&c, 30, 30, r, kBlack, true);
  double ink = 0;  // antialiased coverage sums to the area
  for (int y = 0; y < 60; ++y) {
    for (int x = 0; x < 60; ++x) ink += 1.0 - c.Get(x, y).x();
  }
  EXPECT_NEAR(ink, M_PI * r * r, 0.02 * M_PI * r * r);
  EXPECT_EQ(c.Get(30, 30), kBlack);
  EXPECT_EQ(c.Get(30, 30 + 14), kWhite);
  Image rect(10, 10);
  FillRect(&rect, -5, 8, 100, 100, kBlack);  // clipped
  EXPECT_EQ(CountInk(rect), 20);
  Image outline(10, 10);
  DrawRect(&outline, 1, 1, 8, 8, kBlack, 1);
  EXPECT_EQ(CountInk(outline), 28);
}

TEST(DrawColorBar, ColoursRunFromMinToMax) {
  Image im(120, 260);
  DrawColorBar(&im, 10, 30, 20, 200, ColorMapGrey, 0.0, 1.0, "label");
  EXPECT_LT(im.Get(20, 228).x(), 0.02);  // bottom: min
  EXPECT_GT(im.Get(20, 31).x(), 0.98);   // top: max
  EXPECT_NEAR(im.Get(20, 130).x(), 0.5, 0.02);
  // Tick labels right of the bar and the label above it.
  int ink_right = 0, ink_above = 0;
  for (int y = 0; y < im.height; ++y) {
    for (int x = 0; x < im.width; ++x) {
      if (!Inked(im, x, y)) continue;
      ink_right += x > 34 && y >= 20;
      ink_above += y < 28;
    }
  }
  EXPECT_GT(ink_right, 50);
  EXPECT_GT(ink_above, 30);
}

}  // namespace
}  // namespace bigrasp::render
