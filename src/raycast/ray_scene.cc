#include "raycast/ray_scene.h"

#include <embree3/rtcore.h>

#include <cmath>
#include <limits>

#include "core/error.h"

namespace bigrasp {

struct RayScene::Impl {
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
  TriangleMesh mesh;
  std::vector<Vec3> unit_normals;
  double crossing_step = 0.0;  // CountCrossings' step past a hit: 1e-6 x max(1 m, the mesh's largest side)
  ~Impl() {
    if (scene != nullptr) rtcReleaseScene(scene);
    if (device != nullptr) rtcReleaseDevice(device);
  }
};

RayScene::RayScene(const TriangleMesh& mesh) : impl_(std::make_unique<Impl>()) {
  if (mesh.triangles.empty() || mesh.vertices.empty()) Fail("build ray scene for '", mesh.source, "': 0 triangles");
  Impl& m = *impl_;
  m.mesh = mesh;
  m.crossing_step = 1e-6 * std::max(1.0, mesh.Bounds().sizes().maxCoeff());
  m.device = rtcNewDevice(nullptr);
  BIGRASP_CHECK(m.device != nullptr, "rtcNewDevice failed: ", static_cast<int>(rtcGetDeviceError(nullptr)));
  m.scene = rtcNewScene(m.device);
  rtcSetSceneBuildQuality(m.scene, RTC_BUILD_QUALITY_HIGH);
  RTCGeometry geom = rtcNewGeometry(m.device, RTC_GEOMETRY_TYPE_TRIANGLE);
  auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                        3 * sizeof(float), mesh.vertices.size()));
  for (size_t i = 0; i < mesh.vertices.size(); ++i) {
    for (int k = 0; k < 3; ++k) v[3 * i + k] = static_cast<float>(mesh.vertices[i][k]);
  }
  auto* idx = static_cast<unsigned*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                                             3 * sizeof(unsigned), mesh.triangles.size()));
  for (size_t i = 0; i < mesh.triangles.size(); ++i) {
    for (int k = 0; k < 3; ++k) idx[3 * i + k] = static_cast<unsigned>(mesh.triangles[i][k]);
  }
  rtcCommitGeometry(geom);
  rtcAttachGeometry(m.scene, geom);
  rtcReleaseGeometry(geom);
  rtcCommitScene(m.scene);
  m.unit_normals.resize(mesh.triangles.size());
  for (size_t i = 0; i < mesh.triangles.size(); ++i) {
    const Vec3 n = mesh.FaceNormalScaled(i);
    m.unit_normals[i] = n.norm() > 0 ? Vec3(n.normalized()) : Vec3::UnitZ();
  }
}

RayScene::~RayScene() = default;
RayScene::RayScene(RayScene&&) noexcept = default;
RayScene& RayScene::operator=(RayScene&&) noexcept = default;

const TriangleMesh& RayScene::mesh() const { return impl_->mesh; }

namespace {
RTCRayHit MakeRay(const Vec3& o, const Vec3& d, double tmin, double tmax) {
  RTCRayHit rh;
  rh.ray.org_x = static_cast<float>(o.x());
  rh.ray.org_y = static_cast<float>(o.y());
  rh.ray.org_z = static_cast<float>(o.z());
  rh.ray.dir_x = static_cast<float>(d.x());
  rh.ray.dir_y = static_cast<float>(d.y());
  rh.ray.dir_z = static_cast<float>(d.z());
  rh.ray.tnear = static_cast<float>(tmin);
  rh.ray.tfar = tmax >= std::numeric_limits<float>::max() ? std::numeric_limits<float>::infinity()
                                                           : static_cast<float>(tmax);
  rh.ray.time = 0.0f;
  rh.ray.mask = 0xFFFFFFFFu;
  rh.ray.id = 0;
  rh.ray.flags = 0;
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  return rh;
}
}  // namespace

std::optional<RayHit> RayScene::Intersect(const Vec3& origin, const Vec3& dir_in, double tmax, double tmin) const {
  const double len = dir_in.norm();
  if (!(len > 0)) return std::nullopt;
  const Vec3 dir = dir_in / len;
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  RTCRayHit rh = MakeRay(origin, dir, tmin, tmax);
  rtcIntersect1(impl_->scene, &ctx, &rh);
  if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return std::nullopt;
  RayHit hit;
  hit.t = rh.ray.tfar;
  hit.point = origin + hit.t * dir;
  hit.triangle = static_cast<int>(rh.hit.primID);
  hit.normal = impl_->unit_normals[hit.triangle];
  return hit;
}

bool RayScene::Occluded(const Vec3& origin, const Vec3& dir_in, double tmax, double tmin) const {
  const double len = dir_in.norm();
  if (!(len > 0)) return false;
  const Vec3 dir = dir_in / len;
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  RTCRayHit rh = MakeRay(origin, dir, tmin, tmax);
  rtcOccluded1(impl_->scene, &ctx, &rh.ray);
  return rh.ray.tfar < 0.0f;  // Embree sets tfar = -inf on occlusion
}

int RayScene::CountCrossings(const Vec3& origin, const Vec3& dir_in, double tmax) const {
  const double len = dir_in.norm();
  if (!(len > 0)) return 0;
  const Vec3 dir = dir_in / len;
  const double eps = impl_->crossing_step;
  int n = 0;
  double t = 0.0;
  while (n < 100000) {
    auto hit = Intersect(origin, dir, tmax, t);
    if (!hit) break;
    ++n;
    t = hit->t + eps;
  }
  return n;
}

}  // namespace bigrasp
