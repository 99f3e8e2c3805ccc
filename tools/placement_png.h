// The picture of `query --base-placement --png`: the placement heat map, drawn by the renderer's
// 2D layer. In the CLI layer so that the query library does not depend on the renderer.
#pragma once

#include <string>

#include "query/query.h"

namespace bigrasp::tools {

/// Writes the placement heat map (count of reachable grasps per platform x, y, best over yaws; the
/// object marked; the best ranked placement circled, with its yaw as a line) as a PNG. Throws
/// Error "write png ..." on failure.
void WritePlacementPng(const query::PlacementResult& result, const std::string& png_path);

}  // namespace bigrasp::tools
