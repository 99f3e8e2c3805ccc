// Colour maps: t in [0, 1] (clamped; NaN gives mid grey) -> rgb in [0, 1].
#pragma once

#include <functional>

#include "core/types.h"

namespace bigrasp::render {

using ColorMap = std::function<Vec3(double)>;

/// Classic jet: t = 0 dark blue, 0.5 green-yellow, t = 1 dark red.
Vec3 ColorMapJet(double t);
/// Jet reversed: t = 0 red (small) .. t = 1 blue (large). The paper's Fig. 3 colours medial
/// spheres this way (small radius red, large radius blue).
Vec3 ColorMapRedToBlue(double t);
/// Heat (inferno-like, 8 stops, piecewise linear): t = 0 near black, purple, red, orange,
/// t = 1 pale yellow. Monotone in brightness; good for reachability / base-placement maps.
Vec3 ColorMapHeat(double t);
/// Viridis (polynomial fit): t = 0 dark purple .. t = 1 yellow. Perceptually uniform.
Vec3 ColorMapViridis(double t);
/// Grey ramp: t = 0 black .. t = 1 white.
Vec3 ColorMapGrey(double t);

/// Maps value in [vmin, vmax] to t in [0, 1] (clamped); vmin == vmax gives 0.5.
double Normalize(double value, double vmin, double vmax);

/// A few distinct, print-friendly colours (Tableau 10) for categories, e.g. clusters; index wraps.
Vec3 CategoryColor(int index);

}  // namespace bigrasp::render
