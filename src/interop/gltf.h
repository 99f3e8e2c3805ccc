// glTF 2.0 binary (.glb) scenes (docs/exports.md): triangle meshes with one flat colour each, nodes
// with poses arranged in a tree, written as one GLB (12-byte header, a JSON chunk, a BIN chunk). Any
// glTF viewer (Blender, three.js, the Khronos validator) reads it. Metres; glTF's +Y-up convention is
// NOT applied: the root node carries the rotation from bigrasp's z-up frames to glTF's y-up (a
// viewer shows the object upright), and its name says so.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/types.h"
#include "geometry/mesh.h"

namespace bigrasp::interop {

class GltfScene {
 public:
  /// The root node ("z-up to y-up": a rotation of -90 deg about x) is node 0.
  GltfScene();
  /// A mesh (flat normals: every triangle gets its own 3 vertices) of one colour (linear RGB in
  /// [0, 1], alpha in [0, 1]). Returns the mesh index. Empty meshes are allowed (no primitive).
  int AddMesh(const std::string& name, const TriangleMesh& mesh, const Vec3& rgb, double alpha = 1.0);
  /// A node under `parent` (0 = the root) with pose X_parent_node and optional mesh (-1: none, a group).
  /// `extras` (a JSON object text, may be empty) is stored as the node's "extras" (e.g. grasp ids).
  int AddNode(const std::string& name, int parent, const Pose& X_parent_node, int mesh = -1,
              const std::string& extras = "");
  int num_nodes() const { return static_cast<int>(nodes_.size()); }
  /// The GLB bytes.
  std::string Glb() const;
  /// Writes Glb() to `path`; throws Error "write glb '<path>': ..." on failure.
  void WriteGlb(const std::string& path) const;

 private:
  struct Mesh {
    std::string name;
    size_t position_view = 0, normal_view = 0;  // buffer views
    uint32_t vertices = 0;
    Eigen::Vector3f min = Eigen::Vector3f::Zero(), max = Eigen::Vector3f::Zero();
    int material = 0;
  };
  struct Node {
    std::string name;
    int mesh = -1;
    Pose X = Pose::Identity();
    std::vector<int> children;
    std::string extras;
  };
  struct View {
    size_t offset = 0, length = 0;
  };
  std::vector<Mesh> meshes_;
  std::vector<Node> nodes_;
  std::vector<View> views_;
  std::vector<std::pair<Vec3, double>> materials_;
  std::string bin_;
};

}  // namespace bigrasp::interop
