#include "render/colormap.h"

#include <gtest/gtest.h>

#include <cmath>

namespace bigrasp::render {
namespace {

double Luminance(const Vec3& c) { return 0.2126 * c.x() + 0.7152 * c.y() + 0.0722 * c.z(); }

TEST(ColorMap, JetAndRedToBlueEnds) {
  EXPECT_GT(ColorMapJet(0.0).z(), 0.4);
  EXPECT_LT(ColorMapJet(0.0).x(), 0.1);
  EXPECT_GT(ColorMapJet(1.0).x(), 0.4);
  EXPECT_LT(ColorMapJet(1.0).z(), 0.1);
  // Small = red, large = blue (the paper's Fig. 3).
  EXPECT_GT(ColorMapRedToBlue(0.0).x(), 0.4);
  EXPECT_LT(ColorMapRedToBlue(0.0).z(), 0.1);
  EXPECT_GT(ColorMapRedToBlue(1.0).z(), 0.4);
  for (double t = 0; t <= 1.0; t += 0.05) EXPECT_EQ(ColorMapRedToBlue(t), ColorMapJet(1.0 - t));
  // Clamped outside [0, 1]; NaN is grey.
  EXPECT_EQ(ColorMapJet(-3.0), ColorMapJet(0.0));
  EXPECT_EQ(ColorMapJet(7.0), ColorMapJet(1.0));
  EXPECT_EQ(ColorMapJet(NAN), Vec3(0.5, 0.5, 0.5));
}

TEST(ColorMap, HeatAndViridisAreMonotoneInBrightness) {
  double prev_heat = -1.0, prev_viridis = -1.0;
  for (int i = 0; i <= 100; ++i) {
    const double t = i / 100.0;
    const double h = Luminance(ColorMapHeat(t)), v = Luminance(ColorMapViridis(t));
    EXPECT_GT(h, prev_heat - 1e-9) << t;
    EXPECT_GT(v, prev_viridis - 0.01) << t;  // the polynomial fit wiggles by < 1%
    prev_heat = h;
    prev_viridis = v;
    for (int k = 0; k < 3; ++k) {
      EXPECT_GE(ColorMapViridis(t)[k], 0.0);
      EXPECT_LE(ColorMapViridis(t)[k], 1.0);
    }
  }
  // matplotlib's viridis ends: (0.267, 0.005, 0.329) and (0.993, 0.906, 0.144).
  EXPECT_LT((ColorMapViridis(0.0) - Vec3(0.267, 0.005, 0.329)).norm(), 0.03);
  EXPECT_LT((ColorMapViridis(1.0) - Vec3(0.993, 0.906, 0.144)).norm(), 0.03);
}

TEST(ColorMap, NormalizeAndCategories) {
  EXPECT_DOUBLE_EQ(Normalize(2.0, 1.0, 3.0), 0.5);
  EXPECT_DOUBLE_EQ(Normalize(5.0, 1.0, 3.0), 1.0);
  EXPECT_DOUBLE_EQ(Normalize(0.0, 1.0, 3.0), 0.0);
  EXPECT_DOUBLE_EQ(Normalize(7.0, 2.0, 2.0), 0.5);
  EXPECT_EQ(CategoryColor(0), CategoryColor(10));
  EXPECT_EQ(CategoryColor(-1), CategoryColor(9));
  EXPECT_NE(CategoryColor(0), CategoryColor(1));
}

}  // namespace
}  // namespace bigrasp::render
