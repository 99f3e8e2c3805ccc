// Primitive triangle meshes: watertight (every edge shared by exactly two triangles), triangles
// counter-clockwise seen from outside (outward normals), vertices in metres in the primitive's own
// frame. Used to mesh URDF primitives (box, cylinder, sphere, capsule) and to build bundled objects.
#pragma once

#include <vector>

#include "core/types.h"
#include "geometry/mesh.h"

namespace bigrasp {

/// Axis-aligned box centred at the origin with edge lengths size (x, y, z) > 0. 8 vertices, 12 triangles.
TriangleMesh MakeBox(const Vec3& size);

/// Closed cylinder of radius r > 0 and length len > 0, axis z, centred at the origin (z in
/// [-len/2, len/2], like a URDF <cylinder>), with `segments` >= 3 sides and flat caps.
TriangleMesh MakeCylinder(double r, double len, int segments = 32);

/// Icosphere of radius r > 0 centred at the origin; subdiv >= 0 loop subdivisions of an icosahedron
/// (20 * 4^subdiv triangles; vertices exactly on the sphere).
TriangleMesh MakeSphere(double r, int subdiv = 3);

/// Capsule: cylinder of radius r and length len >= 0 along z (centred) with hemispherical ends, as URDF
/// <capsule> (total length len + 2 r). `segments` >= 3 around, `rings` >= 1 latitude steps per hemisphere.
TriangleMesh MakeCapsule(double r, double len, int segments = 32, int rings = 8);

/// Torus around the z axis: centre-line radius R, tube radius r, 0 < r < R. major_segments and
/// minor_segments >= 3.
TriangleMesh MakeTorus(double R, double r, int major_segments = 48, int minor_segments = 16);

/// Surface of revolution about z. profile: points (radius >= 0, z) of a polyline in the x-z half plane.
/// A point with radius 0 becomes a single pole vertex. The polyline is closed to the axis: if the first
/// (last) point has radius > 0, a flat cap joins it to the axis at its z. The mesh is watertight when
/// the profile does not cross itself; the orientation is fixed so that normals point outward (signed
/// volume > 0) whichever way the profile runs. segments >= 3 steps around. Needs >= 2 points.
TriangleMesh MakeRevolution(const std::vector<Eigen::Vector2d>& profile, int segments = 64);

/// Cylinder of radius r from point a to point b (a != b), e.g. a frame tube; as MakeCylinder, moved.
TriangleMesh MakeTube(const Vec3& a, const Vec3& b, double r, int segments = 24);

/// Signed volume enclosed by the mesh (divergence theorem); > 0 for a closed, outward-oriented mesh.
double SignedVolume(const TriangleMesh& mesh);

}  // namespace bigrasp
