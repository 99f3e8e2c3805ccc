#include "geometry/mesh_io.h"

#include <assimp/Exporter.hpp>
#include <assimp/Importer.hpp>
#include <assimp/scene.h>
#include <gtest/gtest.h>

#include "shared_data.h"

#include <filesystem>
#include <fstream>

#include "core/error.h"
#include "geometry/mesh_analysis.h"
#include "geometry/primitives.h"

namespace bigrasp {
namespace {

const std::string kObjects = std::string(BIGRASP_SHARED_DATA) + "/objects/";

std::string TempPath(const std::string& name) {
  const std::filesystem::path dir = ::testing::TempDir() + "bigrasp_mesh_io_test";
  std::filesystem::create_directories(dir);
  return (dir / name).string();
}

std::string WriteText(const std::string& name, const std::string& text) {
  const std::string path = TempPath(name);
  std::ofstream(path, std::ios::binary) << text;
  return path;
}

std::string LoadError(const std::string& path, MeshLoadOptions opts = {}) {
  try {
    LoadMesh(path, opts);
  } catch (const Error& e) {
    return e.what();
  }
  return "no error";
}

TEST(MeshIo, ObjAndStlRoundTrip) {
  const TriangleMesh box = MakeBox(Vec3(0.1, 0.2, 0.3));
  const std::string obj = TempPath("box.obj"), stl = TempPath("box.stl");
  WriteObj(box, obj);
  WriteStl(box, stl);
  for (const auto& path : {obj, stl}) {
    MeshLoadStats stats;
    const TriangleMesh m = LoadMesh(path, {}, &stats);
    EXPECT_EQ(m.NumTriangles(), 12u) << path;
    EXPECT_EQ(m.vertices.size(), 8u) << path;  // STL corners are welded back together
    const MeshReport r = AnalyzeMesh(m);
    EXPECT_TRUE(r.closed) << path;
    EXPECT_TRUE(r.outward) << path;
    EXPECT_NEAR(r.volume, 0.006, 1e-8) << path;
  }
  MeshLoadOptions half;
  half.scale = 0.5;
  EXPECT_NEAR(AnalyzeMesh(LoadMesh(obj, half)).volume, 0.006 / 8, 1e-9);
}

TEST(MeshIo, ColladaUnitsAndUpAxis) {
  BIGRASP_NEEDS_SHARED_DATA();
  // cardboard_box.dae is authored in millimetres: 0.40 m cube after the unit is applied.
  const TriangleMesh box = LoadMesh(kObjects + "cardboard_box.dae");
  const Vec3 size = box.Bounds().sizes();
  EXPECT_NEAR(size.x(), 0.40, 0.02);
  EXPECT_NEAR(size.y(), 0.40, 0.02);
  EXPECT_NEAR(size.z(), 0.40, 0.02);
  // The vase is tall along z (Z-up kept, not rotated to Y-up).
  const Vec3 vase = LoadMesh(kObjects + "vase_aws.dae").Bounds().sizes();
  EXPECT_NEAR(vase.z(), 0.30, 0.02);
  EXPECT_LT(vase.y(), 0.2);
}

TEST(MeshIo, RealFilesLoadAndReport) {
  BIGRASP_NEEDS_SHARED_DATA();
  const MeshReport bike = AnalyzeMesh(LoadMesh(kObjects + "bicycle_pybullet.stl"));
  EXPECT_GE(bike.parts, 4);
  EXPECT_NEAR(bike.bounds.sizes().maxCoeff(), 2.77, 0.05);
  const MeshReport vase = AnalyzeMesh(LoadMesh(kObjects + "vase_aws.dae"));
  EXPECT_FALSE(vase.closed);
  EXPECT_GT(vase.open_edges, 0);
  const MeshReport cracker = AnalyzeMesh(LoadMesh(kObjects + "ycb_003_cracker_box.obj"));
  EXPECT_GT(cracker.num_triangles, 10000u);
  EXPECT_TRUE(cracker.closed);
  EXPECT_GT(cracker.volume, 0.5 * 0.07 * 0.16 * 0.21);
}

TEST(MeshIo, MalformedFilesGiveOneClearMessage) {
  EXPECT_NE(LoadError(TempPath("does_not_exist.obj")).find("no such file"), std::string::npos);
  EXPECT_NE(LoadError(WriteText("empty.obj", "")).find("file is empty"), std::string::npos);
  EXPECT_NE(LoadError(WriteText("no_faces.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\n")).find("0 triangles"),
            std::string::npos);
  EXPECT_NE(LoadError(WriteText("nan.obj", "v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n")).find("non-finite"),
            std::string::npos);
  EXPECT_NE(LoadError(WriteText("inf.obj", "v 0 0 0\nv 1 0 0\nv 0 inf 0\nf 1 2 3\n")).find("non-finite"),
            std::string::npos);
  EXPECT_NE(LoadError(WriteText("mesh.xyz", "1 2 3\n")).find("unsupported extension '.xyz'"), std::string::npos);
  // A binary STL cut in the middle of its triangle records.
  const TriangleMesh sphere = MakeSphere(0.1, 2);
  const std::string full = TempPath("sphere.stl");
  WriteStl(sphere, full);
  std::string bytes;
  {
    std::ifstream in(full, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), {});
  }
  const std::string cut = LoadError(WriteText("truncated.stl", bytes.substr(0, bytes.size() / 2)));
  // Refused from its header before assimp parses it: the count says 84 + 50 N bytes.
  EXPECT_NE(cut.find("binary STL header says " + std::to_string(sphere.triangles.size()) + " triangles"),
            std::string::npos)
      << cut;
  EXPECT_NE(cut.find("but the file has " + std::to_string(bytes.size() / 2) + " bytes (truncated"), std::string::npos)
      << cut;
  // Binary STL bytes under an .obj name: wrong content for the extension.
  const std::string wrong = LoadError(WriteText("binary_as.obj", bytes));
  EXPECT_TRUE(wrong.find("cannot parse .obj") != std::string::npos || wrong.find("0 triangles") != std::string::npos ||
              wrong.find("non-finite") != std::string::npos)
      << wrong;
  MeshLoadOptions tiny;
  tiny.max_bytes = 100;
  EXPECT_NE(LoadError(full, tiny).find("over the memory cap"), std::string::npos);
  MeshLoadOptions bad_scale;
  bad_scale.scale = -1;
  EXPECT_NE(LoadError(full, bad_scale).find("scale must be > 0"), std::string::npos);
  // Every message names the operation and the file.
  EXPECT_EQ(cut.rfind("load mesh '", 0), 0u);
}

TEST(MeshIo, DegenerateTrianglesAreDroppedAndCounted) {
  const std::string path =
      WriteText("degenerate.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 2 0 0\nf 1 2 3\nf 1 2 4\nf 1 1 3\n");
  MeshLoadStats stats;
  const TriangleMesh m = LoadMesh(path, {}, &stats);
  EXPECT_EQ(m.NumTriangles(), 1u);
  EXPECT_EQ(stats.dropped_degenerate, 2);
  const MeshReport r = AnalyzeMesh(m);
  EXPECT_EQ(r.open_edges, 3);
  EXPECT_FALSE(r.closed);
  EXPECT_TRUE(std::isnan(r.volume));
}

}  // namespace
}  // namespace bigrasp

namespace bigrasp {
namespace {

// The bundled objects: every part closed and outward, sizes as documented in docs/objects.md.
TEST(BundledObjects, PartsAreClosedAndSizesAsDocumented) {
  const std::string dir = std::string(BIGRASP_SOURCE_DIR) + "/data/objects/";
  struct Expect {
    const char* file;
    double height;
  };
  for (const Expect& e : {Expect{"vase.obj", 0.55}, Expect{"bicycle.obj", 0.89}, Expect{"box.obj", 0.30},
                          Expect{"bowl.obj", 0.13}}) {
    const TriangleMesh m = LoadMesh(dir + e.file);
    const MeshReport r = AnalyzeMesh(m);
    EXPECT_TRUE(r.closed) << e.file;
    EXPECT_TRUE(r.outward) << e.file;
    EXPECT_NEAR(r.bounds.sizes().z(), e.height, 0.005) << e.file;
    EXPECT_LT(std::filesystem::file_size(dir + e.file), 1u << 20) << e.file;
  }
}

}  // namespace
}  // namespace bigrasp


namespace bigrasp {
namespace {

// The other formats assimp reads: OFF and PLY written by hand, glTF 2 binary exported by assimp.
TEST(MeshIo, OffPlyAndGlbLoad) {
  const std::string tet_off = WriteText("tet.off", "OFF\n4 4 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n");
  const std::string tet_ply = WriteText(
      "tet.ply",
      "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\n"
      "element face 4\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n"
      "3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n");
  for (const auto& path : {tet_off, tet_ply}) {
    const MeshReport r = AnalyzeMesh(LoadMesh(path));
    EXPECT_EQ(r.num_triangles, 4u) << path;
    EXPECT_TRUE(r.closed) << path;
    EXPECT_NEAR(r.volume, 1.0 / 6.0, 1e-6) << path;
  }
  const std::string obj = TempPath("for_glb.obj");
  WriteObj(MakeBox(Vec3(0.1, 0.2, 0.3)), obj);
  Assimp::Importer importer;
  const aiScene* scene = importer.ReadFile(obj, 0);
  ASSERT_NE(scene, nullptr);
  Assimp::Exporter exporter;
  const std::string glb = TempPath("box.glb");
  ASSERT_EQ(exporter.Export(scene, "glb2", glb), AI_SUCCESS) << exporter.GetErrorString();
  const MeshReport r = AnalyzeMesh(LoadMesh(glb));
  EXPECT_EQ(r.num_triangles, 12u);
  EXPECT_NEAR(r.volume, 0.006, 1e-6);
}

// Fuzzer findings (tests/fuzz/fuzz_mesh.cc): minimised inputs under tests/data/fuzz_regressions/mesh/.
const std::string kFuzzRegressions = std::string(BIGRASP_SOURCE_DIR) + "/tests/data/fuzz_regressions/mesh/";

TEST(MeshIo, FuzzPlyWithoutEndHeaderIsRejectedNotAHang) {
  // assimp 5.2's PLY reader loops forever on a header without 'end_header' (ASCII or binary).
  for (const char* name : {"ply_ascii_no_end_header.ply", "ply_binary_no_end_header.ply"}) {
    const std::string path = kFuzzRegressions + name;
    EXPECT_EQ(LoadError(path), "load mesh '" + path + "': PLY header has no 'end_header' line (truncated or not a PLY file)");
  }
  EXPECT_EQ(LoadError(WriteText("not_ply.ply", "solid x\nendsolid x\n")),
            "load mesh '" + TempPath("not_ply.ply") + "': not a PLY file (the first line is not 'ply')");
  // A header line ending in CR LF still counts.
  const MeshReport r = AnalyzeMesh(LoadMesh(WriteText(
      "crlf.ply", "ply\r\nformat ascii 1.0\r\nelement vertex 3\r\nproperty float x\r\nproperty float y\r\n"
                  "property float z\r\nelement face 1\r\nproperty list uchar int vertex_indices\r\nend_header\r\n"
                  "0 0 0\r\n1 0 0\r\n0 1 0\r\n3 0 1 2\r\n")));
  EXPECT_EQ(r.num_triangles, 1u);
}

TEST(MeshIo, FuzzColladaIndexListWithALetterIsRejectedNotAnOom) {
  // assimp 5.2 appends zeros to a <p> list without end (until memory runs out) at a non-digit.
  const std::string path = kFuzzRegressions + "collada_letter_in_index_list.dae";
  EXPECT_EQ(LoadError(path), "load mesh '" + path +
                                 "': COLLADA <p> index list holds byte 116 at offset 849; expected only digits and "
                                 "spaces (malformed file)");
  // The same file with the letter replaced loads; a <p> inside a comment is not checked.
  std::string text;
  {
    std::ifstream in(path, std::ios::binary);
    text.assign(std::istreambuf_iterator<char>(in), {});
  }
  const std::string good = text.replace(text.find("2 t</p>"), 7, "2 3</p>");
  const std::string commented = good.substr(0, good.find("<library_geometries>")) + "<!-- <p>not an index</p> -->" +
                                good.substr(good.find("<library_geometries>"));
  for (const auto& [name, content] : {std::pair{"good.dae", good}, std::pair{"commented.dae", commented}}) {
    EXPECT_EQ(AnalyzeMesh(LoadMesh(WriteText(name, content))).num_triangles, 8u) << name;
  }
}

TEST(MeshIo, FuzzGlbChunkLongerThanTheFileIsRejectedBeforeAllocating) {
  // assimp 5.2 allocated a GLB chunk's declared length (here 3.8 GB) before reading it.
  const std::string path = kFuzzRegressions + "glb_chunk_length_4gb.glb";
  EXPECT_EQ(LoadError(path), "load mesh '" + path +
                                 "': GLB chunk 0 at offset 12 declares 4127194640 bytes, past the end of the "
                                 "2252-byte file (truncated or damaged)");
  EXPECT_EQ(LoadError(WriteText("short.glb", "glTF")),
            "load mesh '" + TempPath("short.glb") + "': not a binary glTF file (no 12-byte header starting with 'glTF')");
}

TEST(MeshIo, FuzzFacesThatDoNotMatchTheVerticesAreRejectedNotACrash) {
  // assimp 5.2's OFF and ASCII PLY readers build faces with missing or out-of-range indices when a
  // header declares more elements than the file holds (or fewer vertices than it gives); its
  // triangulation step then crashed. aiProcess_ValidateDataStructure now rejects the scene first.
  for (const char* name :
       {"off_more_faces_than_given.off", "ply_ascii_fewer_vertices_declared.ply", "ply_ascii_mutated_body.ply"}) {
    const std::string path = kFuzzRegressions + name;
    const std::string ext = std::filesystem::path(path).extension().string();
    const std::string prefix = "load mesh '" + path + "': malformed " + ext +
                               " file, rejected by assimp's structure check (typically a face index out of range, "
                               "or fewer elements than the header declares): Validation failed: ";
    const std::string error = LoadError(path);
    EXPECT_EQ(error.substr(0, prefix.size()), prefix) << error;
  }
  // Faces without an index pass assimp's structure check and failed an assertion (abort) in its
  // triangulation: refused before it.
  const std::string empty_face = kFuzzRegressions + "ply_ascii_face_without_indices.ply";
  EXPECT_EQ(LoadError(empty_face), "load mesh '" + empty_face +
                                       "': malformed .ply file: face 0 of mesh 0 has no vertex indices (fewer "
                                       "elements than the header declares?)");
  // The same OFF file with its true face count and its fourth vertex loads: the check rejects only the inconsistency.
  std::string text;
  {
    std::ifstream in(kFuzzRegressions + "off_more_faces_than_given.off", std::ios::binary);
    text.assign(std::istreambuf_iterator<char>(in), {});
  }
  ASSERT_NE(text.find("4 40 0\n"), std::string::npos);  // and it gives 3 of its 4 vertices
  const std::string good = text.replace(text.find("4 40 0\n"), 7, "4 4 0\n0 0 0\n");
  EXPECT_EQ(AnalyzeMesh(LoadMesh(WriteText("good.off", good))).num_triangles, 4u);
}

}  // namespace
}  // namespace bigrasp
