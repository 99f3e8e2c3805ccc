// The GLB writer (src/interop/gltf.h): the binary container (header, 4-byte aligned JSON and BIN
// chunks), accessors that fit their buffer views with the data's min / max, the node tree with
// matrices (column-major), shared meshes and materials, extras, and empty meshes left out. (The
// Khronos validator runs on real scenes in tests/python/test_gltf_report.py.)
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cstring>
#include <string>

#include "geometry/primitives.h"
#include "interop/gltf.h"
#include "interop/le_bytes.h"

namespace bigrasp::interop {
namespace {

using testing::U32;

TEST(Gltf, GlbContainerAccessorsNodesAndSharedMeshes) {
  GltfScene scene;
  const int box = scene.AddMesh("box", MakeBox(Vec3(0.1, 0.2, 0.3)), Vec3(0.5, 0.5, 0.5));
  const int empty = scene.AddMesh("nothing", TriangleMesh{}, Vec3(0.5, 0.5, 0.5));
  const int red = scene.AddMesh("red box", MakeBox(Vec3(0.1, 0.1, 0.1)), Vec3(1, 0, 0), 0.5);
  Pose X = Pose::Identity();
  X.translation() = Vec3(1, 2, 3);
  const int group = scene.AddNode("grasp 7", 0, Pose::Identity(), -1, R"({"grasp_id": 7})");
  scene.AddNode("a", group, X, box);
  scene.AddNode("b", group, Pose::Identity(), box);  // the same mesh again
  scene.AddNode("c", group, Pose::Identity(), empty);
  scene.AddNode("d", 0, Pose::Identity(), red);
  const std::string glb = scene.Glb();
  ASSERT_EQ(U32(glb, 0), 0x46546C67u);
  EXPECT_EQ(U32(glb, 4), 2u);
  EXPECT_EQ(U32(glb, 8), glb.size());
  const uint32_t jlen = U32(glb, 12);
  EXPECT_EQ(U32(glb, 16), 0x4E4F534Au);
  EXPECT_EQ(jlen % 4, 0u);
  const nlohmann::json j = nlohmann::json::parse(glb.substr(20, jlen));
  const size_t bin_at = 20 + jlen;
  const uint32_t blen = U32(glb, bin_at);
  EXPECT_EQ(U32(glb, bin_at + 4), 0x004E4942u);
  EXPECT_EQ(bin_at + 8 + blen, glb.size());
  EXPECT_EQ(blen % 4, 0u);
  EXPECT_EQ(j["asset"]["version"], "2.0");
  ASSERT_EQ(j["meshes"].size(), 2u);  // the empty mesh is left out
  EXPECT_EQ(j["materials"].size(), 2u);
  EXPECT_EQ(j["materials"][1]["alphaMode"], "BLEND");
  const auto& nodes = j["nodes"];
  ASSERT_EQ(nodes.size(), 6u);
  EXPECT_EQ(nodes[0]["children"], nlohmann::json({1, 5}));
  EXPECT_EQ(nodes[1]["extras"]["grasp_id"], 7);
  EXPECT_EQ(nodes[2]["mesh"], nodes[3]["mesh"]);  // shared
  EXPECT_FALSE(nodes[4].contains("mesh"));        // it named the empty mesh
  EXPECT_EQ(nodes[5]["mesh"], 1);
  const auto& m = nodes[2]["matrix"];
  EXPECT_EQ(m[12], 1.0);  // column-major: the translation is entries 12-14
  EXPECT_EQ(m[13], 2.0);
  EXPECT_EQ(m[14], 3.0);
  // The root turns z-up into y-up: -90 deg about x, whose R(2, 1) (column-major entry 6) is -1.
  EXPECT_DOUBLE_EQ(nodes[0]["matrix"][6].get<double>(), -1.0);
  // Accessors: 12 triangles x 3 flat vertices, inside their views, min / max of the positions.
  for (const auto& acc : j["accessors"]) {
    const auto& view = j["bufferViews"][acc["bufferView"].get<int>()];
    EXPECT_LE(acc["count"].get<size_t>() * 12, view["byteLength"].get<size_t>());
    EXPECT_LE(view["byteOffset"].get<size_t>() + view["byteLength"].get<size_t>(), blen);
  }
  const auto& pos = j["accessors"][0];
  EXPECT_EQ(pos["count"], 36);
  EXPECT_FLOAT_EQ(pos["max"][2].get<float>(), 0.15f);
  EXPECT_FLOAT_EQ(pos["min"][1].get<float>(), -0.1f);
}

TEST(Gltf, AnEmptySceneIsStillAValidContainer) {
  const std::string glb = GltfScene().Glb();
  EXPECT_EQ(U32(glb, 8), glb.size());
  const nlohmann::json j = nlohmann::json::parse(glb.substr(20, U32(glb, 12)));
  EXPECT_EQ(j["nodes"].size(), 1u);
  EXPECT_FALSE(j.contains("buffers"));
}

}  // namespace
}  // namespace bigrasp::interop
