#include "geometry/mesh_io.h"

#include <assimp/Importer.hpp>
#include <assimp/config.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <vector>
#include <unordered_map>

#include "core/error.h"
#include "geometry/mesh_precheck.h"

namespace bigrasp {
namespace {

struct PosHash {
  size_t operator()(const Vec3& p) const {
    size_t h = 1469598103934665603ull;
    for (int k = 0; k < 3; ++k) {
      uint64_t bits;
      const double v = p[k] == 0.0 ? 0.0 : p[k];  // -0 == +0
      std::memcpy(&bits, &v, sizeof bits);
      h = (h ^ bits) * 1099511628211ull;
    }
    return h;
  }
};

void Collect(const aiScene* scene, const aiNode* node, const aiMatrix4x4& parent, std::vector<Vec3>& raw_vertices,
             std::vector<Eigen::Vector3i>& raw_triangles, MeshLoadStats& stats) {
  const aiMatrix4x4 T = parent * node->mTransformation;
  for (unsigned i = 0; i < node->mNumMeshes; ++i) {
    const aiMesh* mesh = scene->mMeshes[node->mMeshes[i]];
    ++stats.scene_meshes;
    const int base = static_cast<int>(raw_vertices.size());
    for (unsigned v = 0; v < mesh->mNumVertices; ++v) {
      const aiVector3D p = T * mesh->mVertices[v];
      raw_vertices.emplace_back(p.x, p.y, p.z);
    }
    for (unsigned f = 0; f < mesh->mNumFaces; ++f) {
      const aiFace& face = mesh->mFaces[f];
      if (face.mNumIndices != 3) {
        ++stats.dropped_non_triangles;
        continue;
      }
      raw_triangles.emplace_back(base + static_cast<int>(face.mIndices[0]), base + static_cast<int>(face.mIndices[1]),
                                 base + static_cast<int>(face.mIndices[2]));
    }
  }
  for (unsigned c = 0; c < node->mNumChildren; ++c) {
    Collect(scene, node->mChildren[c], T, raw_vertices, raw_triangles, stats);
  }
}

std::string Lower(std::string s) {
  for (auto& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

void FailOverTriangleCap(const std::string& what, int64_t triangles, bool lower_bound, uint64_t cap) {
  Fail(what, ": ", lower_bound ? "at least " : "", triangles, " triangles, over the limit of ", cap,
       " (--max-triangles, MeshLoadOptions::max_triangles); decimate the mesh (e.g. MeshLab's Quadric Edge "
       "Collapse Decimation or Blender's Decimate modifier; the medial axis samples 20000 points, so 100k "
       "triangles lose nothing) or raise --max-triangles (about 0.3 KB of memory and 1 us to load per "
       "triangle)");
}

}  // namespace

TriangleMesh LoadMesh(const std::string& path, const MeshLoadOptions& opts, MeshLoadStats* stats_out) {
  const std::string what = "load mesh '" + path + "'";
  if (!(opts.scale > 0) || !std::isfinite(opts.scale)) Fail(what, ": scale must be > 0, got ", opts.scale);
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) Fail(what, ": no such file");
  const uint64_t bytes = std::filesystem::file_size(path, ec);
  if (ec) Fail(what, ": cannot read file size (", ec.message(), ")");
  {
    std::ifstream probe(path, std::ios::binary);
    if (!probe) Fail(what, ": cannot open file for reading");
  }
  if (bytes > opts.max_bytes) {
    Fail(what, ": file is ", bytes, " bytes, over the memory cap of ", opts.max_bytes, " bytes (MeshLoadOptions::max_bytes)");
  }
  if (bytes == 0) Fail(what, ": file is empty; expected a triangle mesh");
  const std::string ext = Lower(std::filesystem::path(path).extension().string());
  static const char* kSupported[] = {".obj", ".stl", ".ply", ".off", ".dae", ".gltf", ".glb"};
  if (std::find_if(std::begin(kSupported), std::end(kSupported), [&](const char* s) { return ext == s; }) ==
      std::end(kSupported)) {
    Fail(what, ": unsupported extension '", ext, "'; supported: .obj .stl .ply .off .dae .gltf .glb");
  }

  // Before assimp builds its scene (which holds the whole file a few times over).
  const int64_t precount = CountTrianglesBeforeParsing(path, ext, bytes, what);
  if (precount >= 0 && static_cast<uint64_t>(precount) > opts.max_triangles) {
    FailOverTriangleCap(what, precount, ext != ".stl", opts.max_triangles);
  }

  CheckMeshFileBeforeParsing(path, ext, bytes, what);  // inputs known to hang or crash assimp
  Assimp::Importer importer;
  importer.SetPropertyBool(AI_CONFIG_IMPORT_COLLADA_IGNORE_UP_DIRECTION, true);
  importer.SetPropertyInteger(AI_CONFIG_PP_SBP_REMOVE, aiPrimitiveType_POINT | aiPrimitiveType_LINE);
  // assimp 5.2's readers (OFF, ASCII PLY) build faces with out-of-range, missing or no indices from
  // a header that declares more elements than the file holds, and its triangulation crashes on
  // them (tests/data/fuzz_regressions/mesh/). So the scene is read with only
  // aiProcess_ValidateDataStructure (out-of-range and missing indices), faces without an index are
  // refused here, and only then is it triangulated.
  const aiScene* scene = importer.ReadFile(path, aiProcess_ValidateDataStructure);
  if (scene != nullptr && scene->mRootNode != nullptr) {
    for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
      const aiMesh* mesh = scene->mMeshes[m];
      for (unsigned f = 0; mesh != nullptr && f < mesh->mNumFaces; ++f) {
        if (mesh->mFaces[f].mNumIndices == 0) {
          Fail(what, ": malformed ", ext, " file: face ", f, " of mesh ", m,
               " has no vertex indices (fewer elements than the header declares?)");
        }
      }
    }
    scene = importer.ApplyPostProcessing(aiProcess_Triangulate | aiProcess_SortByPType);
  }
  if (scene == nullptr || scene->mRootNode == nullptr) {
    std::string msg = importer.GetErrorString();
    while (!msg.empty() && std::isspace(static_cast<unsigned char>(msg.back()))) msg.pop_back();
    if (Lower(msg).find("no meshes") != std::string::npos || msg.find("mNumMeshes is 0") != std::string::npos ||
        msg.find("contains no faces") != std::string::npos) {
      Fail(what, ": 0 triangles; expected a triangle mesh (assimp: ", msg, ")");
    }
    if (msg.rfind("Validation failed", 0) == 0) {  // aiProcess_ValidateDataStructure
      Fail(what, ": malformed ", ext, " file, rejected by assimp's structure check (typically a face index out of "
           "range, or fewer elements than the header declares): ", msg);
    }
    Fail(what, ": cannot parse ", ext, " file (", msg.empty() ? "unknown assimp error" : msg, ")");
  }
  {
    uint64_t faces = 0;  // of every mesh, instanced or not
    for (unsigned i = 0; i < scene->mNumMeshes; ++i) faces += scene->mMeshes[i]->mNumFaces;
    if (faces > opts.max_triangles) FailOverTriangleCap(what, static_cast<int64_t>(faces), false, opts.max_triangles);
  }
  MeshLoadStats stats;
  std::vector<Vec3> raw_vertices;
  std::vector<Eigen::Vector3i> raw_triangles;
  Collect(scene, scene->mRootNode, aiMatrix4x4(), raw_vertices, raw_triangles, stats);
  if (raw_triangles.empty()) Fail(what, ": 0 triangles; expected a triangle mesh");
  if (raw_triangles.size() > opts.max_triangles) {  // instances of one mesh in several nodes
    FailOverTriangleCap(what, static_cast<int64_t>(raw_triangles.size()), false, opts.max_triangles);
  }

  TriangleMesh mesh;
  mesh.source = path;
  // Check, scale and weld.
  std::vector<int> remap(raw_vertices.size(), -1);
  std::unordered_map<Vec3, int, PosHash> index;
  index.reserve(raw_vertices.size());
  std::vector<char> used(raw_vertices.size(), 0);
  for (const auto& t : raw_triangles) {
    for (int k = 0; k < 3; ++k) {
      if (t[k] < 0 || t[k] >= static_cast<int>(raw_vertices.size())) Fail(what, ": face index out of range");
      used[t[k]] = 1;
    }
  }
  for (size_t i = 0; i < raw_vertices.size(); ++i) {
    if (!used[i]) continue;
    const Vec3 p = raw_vertices[i] * opts.scale;
    if (!p.allFinite()) {
      Fail(what, ": vertex ", i, " has a non-finite coordinate (", p.x(), " ", p.y(), " ", p.z(),
           "); expected finite coordinates");
    }
    if (!(p.cwiseAbs().maxCoeff() <= opts.max_coordinate)) {
      Eigen::AlignedBox3d box;
      for (size_t k = 0; k < raw_vertices.size(); ++k) {
        if (used[k]) box.extend(raw_vertices[k] * opts.scale);
      }
      const auto g = [](double v) {  // 4 digits: the file's floats printed as doubles are noise
        char buf[32];
        std::snprintf(buf, sizeof buf, "%.4g", v);
        return std::string(buf);
      };
      const Vec3 lo = box.min(), hi = box.max();
      Fail(what, ": vertex ", i, " at (", g(p.x()), " ", g(p.y()), " ", g(p.z()), "); the mesh spans (", g(lo.x()),
           " ", g(lo.y()), " ", g(lo.z()), ") to (", g(hi.x()), " ", g(hi.y()), " ", g(hi.z()), "), extent ",
           g((hi - lo).maxCoeff()), ", beyond the limit of +-", opts.max_coordinate,
           " (MeshLoadOptions::max_coordinate); bigrasp expects metres with the object near its origin: "
           "is the file in other units? (--scale converts, e.g. 0.001 for millimetres)");
    }
    auto [it, inserted] = index.emplace(p, static_cast<int>(mesh.vertices.size()));
    if (inserted) {
      mesh.vertices.push_back(p);
    } else {
      ++stats.welded_vertices;
    }
    remap[i] = it->second;
  }
  for (const auto& t : raw_triangles) {
    const Eigen::Vector3i w(remap[t[0]], remap[t[1]], remap[t[2]]);
    const bool repeated = w[0] == w[1] || w[1] == w[2] || w[0] == w[2];
    if (repeated || (mesh.vertices[w[1]] - mesh.vertices[w[0]]).cross(mesh.vertices[w[2]] - mesh.vertices[w[0]])
                            .squaredNorm() == 0.0) {
      ++stats.dropped_degenerate;
      continue;
    }
    mesh.triangles.push_back(w);
  }
  if (mesh.triangles.empty()) {
    Fail(what, ": 0 non-degenerate triangles (", stats.dropped_degenerate, " degenerate dropped); expected a triangle mesh");
  }
  if (stats_out != nullptr) *stats_out = stats;
  return mesh;
}

void WriteObj(const TriangleMesh& mesh, const std::string& path) {
  FILE* f = std::fopen(path.c_str(), "w");
  if (f == nullptr) Fail("write mesh '", path, "': cannot open for writing");
  std::fprintf(f, "# %s: %zu vertices, %zu triangles, metres\n", mesh.source.c_str(), mesh.vertices.size(),
               mesh.triangles.size());
  for (const auto& v : mesh.vertices) std::fprintf(f, "v %.9g %.9g %.9g\n", v.x(), v.y(), v.z());
  for (const auto& t : mesh.triangles) std::fprintf(f, "f %d %d %d\n", t[0] + 1, t[1] + 1, t[2] + 1);
  if (std::fclose(f) != 0) Fail("write mesh '", path, "': write failed");
}

void WriteStl(const TriangleMesh& mesh, const std::string& path) {
  std::ofstream out(path, std::ios::binary);
  if (!out) Fail("write mesh '", path, "': cannot open for writing");
  char header[80] = {};
  std::snprintf(header, sizeof header, "bigrasp %s", mesh.source.c_str());
  out.write(header, 80);
  const uint32_t n = static_cast<uint32_t>(mesh.triangles.size());
  out.write(reinterpret_cast<const char*>(&n), 4);
  for (size_t i = 0; i < mesh.triangles.size(); ++i) {
    float rec[12];
    const Vec3 nrm = mesh.FaceNormalScaled(i).normalized();
    for (int k = 0; k < 3; ++k) rec[k] = static_cast<float>(nrm[k]);
    for (int c = 0; c < 3; ++c) {
      for (int k = 0; k < 3; ++k) rec[3 + 3 * c + k] = static_cast<float>(mesh.Corner(i, c)[k]);
    }
    out.write(reinterpret_cast<const char*>(rec), sizeof rec);
    const uint16_t attr = 0;
    out.write(reinterpret_cast<const char*>(&attr), 2);
  }
  if (!out) Fail("write mesh '", path, "': write failed");
}

}  // namespace bigrasp
