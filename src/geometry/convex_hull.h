// The triangulated 3D convex hull of a point set (qhull "Qt").
#pragma once

#include <string>
#include <vector>

#include "core/types.h"
#include "geometry/mesh.h"

namespace bigrasp {

/// Hull triangles with outward windings; its vertices are the input points on the hull (in qhull's
/// order of first use). Throws Error naming `what` (and qhull's message) when the points span no
/// volume.
TriangleMesh ConvexHullMesh(const std::vector<Vec3>& points, const std::string& what);

}  // namespace bigrasp
