#include "render/colormap.h"

#include <algorithm>
#include <array>
#include <cmath>

namespace bigrasp::render {
namespace {

double Clamp01(double t) { return std::clamp(t, 0.0, 1.0); }

// Piecewise-linear interpolation between equally spaced stops.
template <size_t N>
Vec3 Stops(const std::array<std::array<double, 3>, N>& stops, double t) {
  const double s = Clamp01(t) * (N - 1);
  const size_t i = std::min(static_cast<size_t>(s), N - 2);
  const double f = s - i;
  return (1.0 - f) * Vec3(stops[i][0], stops[i][1], stops[i][2]) +
         f * Vec3(stops[i + 1][0], stops[i + 1][1], stops[i + 1][2]);
}

}  // namespace

Vec3 ColorMapJet(double t) {
  if (std::isnan(t)) return Vec3(0.5, 0.5, 0.5);
  t = Clamp01(t);
  return Vec3(Clamp01(1.5 - std::abs(4.0 * t - 3.0)), Clamp01(1.5 - std::abs(4.0 * t - 2.0)),
              Clamp01(1.5 - std::abs(4.0 * t - 1.0)));
}

Vec3 ColorMapRedToBlue(double t) {
  if (std::isnan(t)) return Vec3(0.5, 0.5, 0.5);
  return ColorMapJet(1.0 - Clamp01(t));
}

Vec3 ColorMapHeat(double t) {
  if (std::isnan(t)) return Vec3(0.5, 0.5, 0.5);
  // Stops sampled from matplotlib's inferno (sRGB / 255).
  static const std::array<std::array<double, 3>, 8> kStops = {{{0.0 / 255, 0.0 / 255, 4.0 / 255},
                                                               {40.0 / 255, 11.0 / 255, 84.0 / 255},
                                                               {101.0 / 255, 21.0 / 255, 110.0 / 255},
                                                               {159.0 / 255, 42.0 / 255, 99.0 / 255},
                                                               {212.0 / 255, 72.0 / 255, 66.0 / 255},
                                                               {245.0 / 255, 125.0 / 255, 21.0 / 255},
                                                               {250.0 / 255, 193.0 / 255, 39.0 / 255},
                                                               {252.0 / 255, 255.0 / 255, 164.0 / 255}}};
  return Stops(kStops, t);
}

Vec3 ColorMapViridis(double t) {
  if (std::isnan(t)) return Vec3(0.5, 0.5, 0.5);
  t = Clamp01(t);
  // Degree-6 polynomial fit of matplotlib's viridis.
  const Vec3 c0(0.2777273272234177, 0.005407344544966578, 0.3340998053353061);
  const Vec3 c1(0.1050930431085774, 1.404613529898575, 1.384590162594685);
  const Vec3 c2(-0.3308618287255563, 0.214847559468213, 0.09509516302823659);
  const Vec3 c3(-4.634230498983486, -5.799100973351585, -19.33244095627987);
  const Vec3 c4(6.228269936347081, 14.17993336680509, 56.69055260068105);
  const Vec3 c5(4.776384997670288, -13.74514537774601, -65.35303263337234);
  const Vec3 c6(-5.435455855934631, 4.645852612178535, 26.3124352495832);
  const Vec3 c = c0 + t * (c1 + t * (c2 + t * (c3 + t * (c4 + t * (c5 + t * c6)))));
  return c.cwiseMax(0.0).cwiseMin(1.0);
}

Vec3 ColorMapGrey(double t) {
  if (std::isnan(t)) return Vec3(0.5, 0.5, 0.5);
  return Vec3::Constant(Clamp01(t));
}

double Normalize(double value, double vmin, double vmax) {
  if (!(vmax > vmin)) return 0.5;
  return Clamp01((value - vmin) / (vmax - vmin));
}

Vec3 CategoryColor(int index) {
  static const std::array<std::array<int, 3>, 10> kTableau = {{{31, 119, 180},
                                                               {255, 127, 14},
                                                               {44, 160, 44},
                                                               {214, 39, 40},
                                                               {148, 103, 189},
                                                               {140, 86, 75},
                                                               {227, 119, 194},
                                                               {127, 127, 127},
                                                               {188, 189, 34},
                                                               {23, 190, 207}}};
  const int n = static_cast<int>(kTableau.size());
  const auto& c = kTableau[((index % n) + n) % n];
  return Vec3(c[0], c[1], c[2]) / 255.0;
}

}  // namespace bigrasp::render
