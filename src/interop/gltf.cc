#include "interop/gltf.h"

#include <nlohmann/json.hpp>

#include <cstring>
#include <fstream>

#include "core/error.h"

namespace bigrasp::interop {
namespace {

void Pad4(std::string* s, char c) {
  while (s->size() % 4 != 0) s->push_back(c);
}

void Put32(std::string* o, uint32_t v) {
  for (int k = 0; k < 4; ++k) o->push_back(static_cast<char>((v >> (8 * k)) & 0xFF));
}

}  // namespace

GltfScene::GltfScene() {
  Node root;
  root.name = "bigrasp (z-up frames; this node turns them to glTF's y-up)";
  root.X = Pose(Eigen::AngleAxisd(-M_PI / 2, Vec3::UnitX()));
  nodes_.push_back(root);
}

int GltfScene::AddMesh(const std::string& name, const TriangleMesh& mesh, const Vec3& rgb, double alpha) {
  Mesh m;
  m.name = name;
  m.material = -1;
  for (size_t i = 0; i < materials_.size(); ++i) {
    if (materials_[i].first == rgb && materials_[i].second == alpha) m.material = static_cast<int>(i);
  }
  if (m.material < 0) {
    m.material = static_cast<int>(materials_.size());
    materials_.push_back({rgb, alpha});
  }
  std::vector<float> pos, nrm;
  pos.reserve(9 * mesh.NumTriangles());
  nrm.reserve(9 * mesh.NumTriangles());
  bool first = true;
  for (size_t t = 0; t < mesh.NumTriangles(); ++t) {
    const Vec3 n_scaled = mesh.FaceNormalScaled(t);
    const double len = n_scaled.norm();
    if (!(len > 0)) continue;  // degenerate: no normal, nothing to see
    const Vec3 n = n_scaled / len;
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3f v = mesh.Corner(t, k).cast<float>();
      if (first) m.min = m.max = v;
      first = false;
      m.min = m.min.cwiseMin(v);
      m.max = m.max.cwiseMax(v);
      pos.insert(pos.end(), {v.x(), v.y(), v.z()});
      nrm.insert(nrm.end(), {static_cast<float>(n.x()), static_cast<float>(n.y()), static_cast<float>(n.z())});
    }
  }
  m.vertices = static_cast<uint32_t>(pos.size() / 3);
  for (const std::vector<float>* data : {&pos, &nrm}) {
    View v;
    v.offset = bin_.size();
    v.length = data->size() * sizeof(float);
    bin_.append(reinterpret_cast<const char*>(data->data()), v.length);
    Pad4(&bin_, '\0');
    (data == &pos ? m.position_view : m.normal_view) = views_.size();
    views_.push_back(v);
  }
  meshes_.push_back(m);
  return static_cast<int>(meshes_.size()) - 1;
}

int GltfScene::AddNode(const std::string& name, int parent, const Pose& X, int mesh, const std::string& extras) {
  BIGRASP_CHECK(parent >= 0 && parent < num_nodes(), "glTF node parent ", parent);
  BIGRASP_CHECK(mesh >= -1 && mesh < static_cast<int>(meshes_.size()), "glTF mesh ", mesh);
  Node n;
  n.name = name;
  n.mesh = mesh;
  n.X = X;
  n.extras = extras;
  nodes_.push_back(n);
  const int index = num_nodes() - 1;
  nodes_[parent].children.push_back(index);
  return index;
}

std::string GltfScene::Glb() const {
  using Json = nlohmann::ordered_json;
  Json j;
  j["asset"] = {{"version", "2.0"}, {"generator", "bigrasp"}};
  j["scene"] = 0;
  j["scenes"] = Json::array({{{"nodes", {0}}}});
  Json nodes = Json::array();
  for (const Node& n : nodes_) {
    Json o{{"name", n.name}};
    if (n.mesh >= 0 && meshes_[n.mesh].vertices > 0) o["mesh"] = n.mesh;
    if (!n.children.empty()) o["children"] = n.children;
    if (!n.X.isApprox(Pose::Identity(), 0)) {
      const Eigen::Matrix4d M = n.X.matrix();
      std::vector<double> cm;  // column-major
      for (int c = 0; c < 4; ++c)
        for (int r = 0; r < 4; ++r) cm.push_back(M(r, c));
      o["matrix"] = cm;
    }
    if (!n.extras.empty()) o["extras"] = Json::parse(n.extras);
    nodes.push_back(o);
  }
  j["nodes"] = nodes;
  Json meshes = Json::array(), accessors = Json::array(), views = Json::array();
  for (const View& v : views_) views.push_back({{"buffer", 0}, {"byteOffset", v.offset}, {"byteLength", v.length}, {"target", 34962}});
  for (const Mesh& m : meshes_) {
    Json mesh{{"name", m.name}, {"primitives", Json::array()}};
    if (m.vertices > 0) {
      const size_t pos = accessors.size();
      accessors.push_back({{"bufferView", m.position_view}, {"componentType", 5126}, {"count", m.vertices},
                           {"type", "VEC3"}, {"min", {m.min.x(), m.min.y(), m.min.z()}},
                           {"max", {m.max.x(), m.max.y(), m.max.z()}}});
      accessors.push_back({{"bufferView", m.normal_view}, {"componentType", 5126}, {"count", m.vertices}, {"type", "VEC3"}});
      mesh["primitives"].push_back({{"attributes", {{"POSITION", pos}, {"NORMAL", pos + 1}}}, {"material", m.material}, {"mode", 4}});
    }
    meshes.push_back(mesh);
  }
  // glTF needs at least one primitive per mesh: meshes without triangles are left out, and the nodes
  // that named one get no mesh (above).
  Json kept = Json::array();
  std::vector<int> remap(meshes_.size(), -1);
  for (size_t i = 0; i < meshes_.size(); ++i) {
    if (meshes_[i].vertices == 0) continue;
    remap[i] = static_cast<int>(kept.size());
    kept.push_back(meshes[i]);
  }
  for (auto& n : j["nodes"]) {
    if (n.contains("mesh")) n["mesh"] = remap[n["mesh"].get<int>()];
  }
  if (!kept.empty()) j["meshes"] = kept;
  if (!accessors.empty()) j["accessors"] = accessors;
  if (!views.empty()) j["bufferViews"] = views;
  Json materials = Json::array();
  for (const auto& [rgb, alpha] : materials_) {
    Json m{{"pbrMetallicRoughness", {{"baseColorFactor", {rgb.x(), rgb.y(), rgb.z(), alpha}}, {"metallicFactor", 0.0},
                                     {"roughnessFactor", 0.8}}},
           {"doubleSided", true}};
    if (alpha < 1) m["alphaMode"] = "BLEND";
    materials.push_back(m);
  }
  if (!materials.empty()) j["materials"] = materials;
  if (!bin_.empty()) j["buffers"] = Json::array({{{"byteLength", bin_.size()}}});
  std::string json = j.dump();
  Pad4(&json, ' ');
  std::string bin = bin_;
  Pad4(&bin, '\0');
  std::string out;
  const uint32_t total = 12 + 8 + static_cast<uint32_t>(json.size()) + (bin.empty() ? 0 : 8 + static_cast<uint32_t>(bin.size()));
  Put32(&out, 0x46546C67);  // "glTF"
  Put32(&out, 2);
  Put32(&out, total);
  Put32(&out, static_cast<uint32_t>(json.size()));
  Put32(&out, 0x4E4F534A);  // "JSON"
  out += json;
  if (!bin.empty()) {
    Put32(&out, static_cast<uint32_t>(bin.size()));
    Put32(&out, 0x004E4942);  // "BIN\0"
    out += bin;
  }
  return out;
}

void GltfScene::WriteGlb(const std::string& path) const {
  const std::string bytes = Glb();
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  if (!f) Fail("write glb '", path, "': cannot open for writing");
  f.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  f.close();
  if (!f) Fail("write glb '", path, "': write failed (disk full?)");
}

}  // namespace bigrasp::interop
