// A scene to ray trace: triangle meshes, spheres, cylinders (line segments), arrows and ellipsoids,
// all given in world frame W (metres). The scene only stores plain data (floats, in W); the ray
// tracing structures are built by RenderScene (renderer.h). Colours are rgb in [0, 1].
#pragma once

#include <cstdint>
#include <vector>

#include "core/types.h"
#include "geometry/mesh.h"

namespace bigrasp::render {

/// One triangle soup in W with per-corner shading normals (3 per triangle).
struct SceneMesh {
  std::vector<Eigen::Vector3f> vertices_W;
  std::vector<Eigen::Vector3i> triangles;
  std::vector<Eigen::Vector3f> corner_normals_W;  // 3 * triangles.size(); unit, outward if known
  std::vector<Eigen::Vector3f> vertex_rgb;        // empty: uniform `rgb`; else one per vertex
  Vec3 rgb{0.7, 0.7, 0.7};
  double opacity = 1.0;
};

class Scene {
 public:
  /// Adds `mesh` (vertices in its frame M) placed at X_WM. Shading normals are averaged over the
  /// faces around a vertex whose normals are within `crease_angle` (radians) of each other, so
  /// curved surfaces look smooth and boxes keep sharp edges (crease_angle = 0: flat shading).
  /// Degenerate triangles are kept (they are invisible). opacity in (0, 1]; < 1 is drawn
  /// translucent. Meshes need not be closed or consistently oriented (shading is two-sided).
  void AddMesh(const TriangleMesh& mesh, const Pose& X_WM, const Vec3& rgb, double opacity = 1.0,
               double crease_angle = 0.7);
  /// As AddMesh, with one colour per mesh vertex (interpolated across triangles), e.g. a scalar
  /// field mapped through a ColorMap. vertex_rgb.size() must equal mesh.vertices.size() (Error).
  void AddMeshColored(const TriangleMesh& mesh, const Pose& X_WM, const std::vector<Vec3>& vertex_rgb,
                      double opacity = 1.0, double crease_angle = 0.7);
  /// A sphere of `radius` (> 0) centred at p_W. Stored compactly (16 + 12 bytes); 100k+ are fine.
  void AddSphere(const Vec3& p_W, double radius, const Vec3& rgb);
  /// A cylinder of `radius` from a_W to b_W with rounded (spherical) ends: use for line segments,
  /// approach vectors, edges. Many are fine (one Embree curve geometry for all of them).
  void AddCylinder(const Vec3& a_W, const Vec3& b_W, double radius, const Vec3& rgb);
  /// An arrow from origin_W along dir_W (normalised; zero dir is an Error) of total `length`: a
  /// shaft of `radius` and a cone head of radius 2.5 * radius and length min(0.3 * length,
  /// 8 * radius).
  void AddArrow(const Vec3& origin_W, const Vec3& dir_W, double length, double radius, const Vec3& rgb);
  /// An ellipsoid with semi-axes `radii` (> 0) along the x, y, z axes of frame E placed at X_WE
  /// (e.g. a manipulability ellipsoid: E's axes = eigenvectors, radii = singular values).
  /// opacity < 1 draws it translucent (denser towards its rim, glass-like).
  void AddEllipsoid(const Pose& X_WE, const Vec3& radii, const Vec3& rgb, double opacity = 1.0);
  /// A coordinate triad at X_WF: x red, y green, z blue arrows of `length`.
  void AddFrame(const Pose& X_WF, double length, double radius);

  /// Axis-aligned bounds in W of everything added (empty box for an empty scene).
  Eigen::AlignedBox3d Bounds() const;
  bool Empty() const;

  // Read access for the renderer (and tests).
  const std::vector<SceneMesh>& meshes() const { return meshes_; }
  /// 4 floats per sphere: x, y, z, radius (W, metres).
  const std::vector<float>& spheres() const { return spheres_; }
  const std::vector<Eigen::Vector3f>& sphere_rgb() const { return sphere_rgb_; }
  /// 8 floats per cylinder: a (x, y, z, radius), b (x, y, z, radius).
  const std::vector<float>& cylinders() const { return cylinders_; }
  const std::vector<Eigen::Vector3f>& cylinder_rgb() const { return cylinder_rgb_; }

 private:
  void AddMeshImpl(const TriangleMesh& mesh, const Pose& X_WM, const Vec3& rgb,
                   const std::vector<Vec3>* vertex_rgb, double opacity, double crease_angle);

  std::vector<SceneMesh> meshes_;
  std::vector<float> spheres_;
  std::vector<Eigen::Vector3f> sphere_rgb_;
  std::vector<float> cylinders_;
  std::vector<Eigen::Vector3f> cylinder_rgb_;
  int arrow_heads_ = -1;  // index in meshes_ of the shared arrow-head mesh
};

}  // namespace bigrasp::render
