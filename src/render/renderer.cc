#include "render/renderer.h"

#include <embree3/rtcore.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>

#include "core/error.h"

namespace bigrasp::render {
namespace {

constexpr uint32_t kMiss = RTC_INVALID_GEOMETRY_ID;
constexpr uint32_t kOutside = RTC_INVALID_GEOMETRY_ID - 1;  // sample row outside the image

// One Embree device for the process (thread-safe to share; Embree uses TBB's arena).
RTCDevice Device() {
  static RTCDevice device = [] {
    RTCDevice d = rtcNewDevice(nullptr);
    BIGRASP_CHECK(d != nullptr, "rtcNewDevice failed: error ", static_cast<int>(rtcGetDeviceError(nullptr)));
    return d;
  }();
  return device;
}

enum class Kind { kMesh, kSpheres, kCylinders };
struct GeomInfo {
  Kind kind;
  const SceneMesh* mesh = nullptr;
};

// The Embree scene built from a Scene, released on destruction.
class Built {
 public:
  explicit Built(const Scene& scene) : scene_(scene) {
    RTCDevice dev = Device();
    rtc_ = rtcNewScene(dev);
    rtcSetSceneFlags(rtc_, RTC_SCENE_FLAG_ROBUST);
    for (const SceneMesh& m : scene.meshes()) {
      if (m.triangles.empty()) continue;
      RTCGeometry g = rtcNewGeometry(dev, RTC_GEOMETRY_TYPE_TRIANGLE);
      auto* vb = static_cast<float*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                             3 * sizeof(float), m.vertices_W.size()));
      for (size_t i = 0; i < m.vertices_W.size(); ++i) {
        for (int k = 0; k < 3; ++k) vb[3 * i + k] = m.vertices_W[i][k];
      }
      auto* ib = static_cast<unsigned*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                                                3 * sizeof(unsigned), m.triangles.size()));
      for (size_t i = 0; i < m.triangles.size(); ++i) {
        for (int k = 0; k < 3; ++k) ib[3 * i + k] = static_cast<unsigned>(m.triangles[i][k]);
      }
      Attach(g, GeomInfo{Kind::kMesh, &m});
      translucent_ |= m.opacity < 1.0;
    }
    if (!scene.spheres().empty()) {
      const size_t n = scene.spheres().size() / 4;
      RTCGeometry g = rtcNewGeometry(dev, RTC_GEOMETRY_TYPE_SPHERE_POINT);
      auto* vb = static_cast<float*>(
          rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT4, 4 * sizeof(float), n));
      std::copy(scene.spheres().begin(), scene.spheres().end(), vb);
      Attach(g, GeomInfo{Kind::kSpheres});
    }
    if (!scene.cylinders().empty()) {
      const size_t n = scene.cylinders().size() / 8;
      RTCGeometry g = rtcNewGeometry(dev, RTC_GEOMETRY_TYPE_ROUND_LINEAR_CURVE);
      auto* vb = static_cast<float*>(
          rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT4, 4 * sizeof(float), 2 * n));
      std::copy(scene.cylinders().begin(), scene.cylinders().end(), vb);
      auto* ib = static_cast<unsigned*>(
          rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT, sizeof(unsigned), n));
      for (size_t i = 0; i < n; ++i) ib[i] = static_cast<unsigned>(2 * i);
      Attach(g, GeomInfo{Kind::kCylinders});
    }
    rtcCommitScene(rtc_);
    const RTCError err = rtcGetDeviceError(dev);
    BIGRASP_CHECK(err == RTC_ERROR_NONE, "embree scene build failed: error ", static_cast<int>(err));
  }
  ~Built() { rtcReleaseScene(rtc_); }
  Built(const Built&) = delete;
  Built& operator=(const Built&) = delete;

  RTCScene rtc() const { return rtc_; }
  const GeomInfo& info(unsigned geom_id) const { return infos_[geom_id]; }
  const Scene& scene() const { return scene_; }
  bool translucent() const { return translucent_; }

 private:
  void Attach(RTCGeometry g, GeomInfo info) {
    rtcCommitGeometry(g);
    const unsigned id = rtcAttachGeometry(rtc_, g);
    rtcReleaseGeometry(g);
    if (infos_.size() <= id) infos_.resize(id + 1);
    infos_[id] = info;
  }

  const Scene& scene_;
  RTCScene rtc_ = nullptr;
  std::vector<GeomInfo> infos_;
  bool translucent_ = false;
};

struct Surface {
  Vec3 rgb;
  double opacity;
  Vec3 n_shade;  // unit, facing the viewer
  Vec3 n_geom;   // unit, facing the viewer
};

Surface SurfaceAt(const Built& built, const RTCHit& hit, const Vec3& dir_W) {
  const GeomInfo& info = built.info(hit.geomID);
  Surface s;
  s.opacity = 1.0;
  Vec3 ng(hit.Ng_x, hit.Ng_y, hit.Ng_z);
  ng = ng.norm() > 0 ? Vec3(ng.normalized()) : Vec3(-dir_W);
  Vec3 ns = ng;
  const Scene& scene = built.scene();
  switch (info.kind) {
    case Kind::kMesh: {
      const SceneMesh& m = *info.mesh;
      const double u = hit.u, v = hit.v, w = 1.0 - u - v;
      const size_t t = hit.primID;
      const Vec3 n = w * m.corner_normals_W[3 * t].cast<double>() + u * m.corner_normals_W[3 * t + 1].cast<double>() +
                     v * m.corner_normals_W[3 * t + 2].cast<double>();
      if (n.norm() > 1e-12) ns = n.normalized();
      if (ns.dot(ng) < 0) ns = -ns;  // corner normals follow the winding; Ng too, but be safe
      if (m.vertex_rgb.empty()) {
        s.rgb = m.rgb;
      } else {
        const auto& tri = m.triangles[t];
        s.rgb = w * m.vertex_rgb[tri[0]].cast<double>() + u * m.vertex_rgb[tri[1]].cast<double>() +
                v * m.vertex_rgb[tri[2]].cast<double>();
      }
      s.opacity = m.opacity;
      break;
    }
    case Kind::kSpheres:
      s.rgb = scene.sphere_rgb()[hit.primID].cast<double>();
      break;
    case Kind::kCylinders:
      s.rgb = scene.cylinder_rgb()[hit.primID].cast<double>();
      break;
  }
  // Two-sided shading: turn both normals towards the viewer; keep the shading normal on the
  // viewer's side of the geometric one.
  if (ng.dot(dir_W) > 0) {
    ng = -ng;
    ns = -ns;
  }
  if (ns.dot(dir_W) > 0) ns = (ns - 1.01 * ns.dot(dir_W) * dir_W).normalized();
  s.n_shade = ns;
  s.n_geom = ng;
  return s;
}

void InitRay(RTCRayHit* rh, const Vec3& org, const Vec3& dir, float tnear) {
  rh->ray.org_x = static_cast<float>(org.x());
  rh->ray.org_y = static_cast<float>(org.y());
  rh->ray.org_z = static_cast<float>(org.z());
  rh->ray.dir_x = static_cast<float>(dir.x());
  rh->ray.dir_y = static_cast<float>(dir.y());
  rh->ray.dir_z = static_cast<float>(dir.z());
  rh->ray.tnear = tnear;
  rh->ray.tfar = std::numeric_limits<float>::infinity();
  rh->ray.time = 0.0f;
  rh->ray.mask = 0xFFFFFFFFu;
  rh->ray.id = 0;
  rh->ray.flags = 0;
  rh->hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh->hit.primID = RTC_INVALID_GEOMETRY_ID;
  rh->hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
}

// Effective opacity of a translucent surface: denser at grazing angles (glass-like rims).
double EffectiveOpacity(double opacity, const Vec3& n, const Vec3& dir) {
  if (opacity >= 1.0) return 1.0;
  const double c = std::max(std::abs(n.dot(dir)), 0.15);
  return 1.0 - std::pow(1.0 - opacity, 1.0 / c);
}

struct Sample {
  float rgb[3];
  float depth;
  float n[3];
  uint32_t key;
};

class Tracer {
 public:
  Tracer(const Built& built, const Camera& cam, const RenderOptions& opt)
      : built_(built), cam_(cam), opt_(opt) {
    const Eigen::AlignedBox3d b = built.scene().Bounds();
    const double diag = b.isEmpty() ? 1.0 : std::max(b.diagonal().norm(), 1e-6);
    eps_ = 1e-5 * diag + 1e-5 * (cam.Eye() - (b.isEmpty() ? cam.Eye() : b.center())).norm();
    light_W_ = (cam.X_WV.linear() * opt.key_light_dir_V).normalized();
    up_W_ = -cam.X_WV.linear().col(1);
  }

  Sample Trace(double px, double py) const {
    const Vec3 org = cam_.RayOrigin(px, py);
    const Vec3 dir = cam_.RayDirection(px, py);
    Sample out;
    out.key = kMiss;
    out.depth = std::numeric_limits<float>::infinity();
    out.n[0] = out.n[1] = out.n[2] = 0.0f;
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    Vec3 acc = Vec3::Zero();
    double transmit = 1.0;
    float tnear = 0.0f;
    bool first = true;
    for (int layer = 0; layer < std::max(opt_.max_layers, 1); ++layer) {
      RTCRayHit rh;
      InitRay(&rh, org, dir, tnear);
      rtcIntersect1(built_.rtc(), &ctx, &rh);
      if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) break;
      const Surface s = SurfaceAt(built_, rh.hit, dir);
      const Vec3 p = org + static_cast<double>(rh.ray.tfar) * dir;
      if (first) {
        first = false;
        out.key = rh.hit.geomID;
        out.depth = rh.ray.tfar;
        for (int k = 0; k < 3; ++k) out.n[k] = static_cast<float>(s.n_shade[k]);
      }
      const double a = EffectiveOpacity(s.opacity, s.n_shade, dir);
      acc += transmit * a * Shade(s, p, dir);
      transmit *= 1.0 - a;
      if (transmit < 2e-3) {
        transmit = 0.0;
        break;
      }
      tnear = rh.ray.tfar + static_cast<float>(eps_);
    }
    acc += transmit * opt_.background;
    for (int k = 0; k < 3; ++k) out.rgb[k] = static_cast<float>(acc[k]);
    return out;
  }

 private:
  Vec3 Shade(const Surface& s, const Vec3& p, const Vec3& dir) const {
    const Vec3& n = s.n_shade;
    const Vec3 view = -dir;
    const double ambient = opt_.ambient * (0.8 + 0.2 * n.dot(up_W_));
    double key = std::max(0.0, n.dot(light_W_));
    if (key > 0.0 && opt_.shadows && s.n_geom.dot(light_W_) > -0.05) {
      key *= Transmission(p + s.n_geom * (4.0 * eps_), light_W_);
    } else if (s.n_geom.dot(light_W_) <= -0.05) {
      key = 0.0;
    }
    const double head = std::max(0.0, n.dot(view));
    const Vec3 h = (light_W_ + view).normalized();
    const double spec = key > 0.0 ? opt_.specular * std::pow(std::max(0.0, n.dot(h)), 48.0) : 0.0;
    const Vec3 c = s.rgb * (ambient + opt_.key_light * key + opt_.headlight * head) + Vec3::Constant(spec);
    return c.cwiseMin(1.0);
  }

  // Fraction of light reaching p along `to_light` (translucent blockers pass some light).
  double Transmission(const Vec3& p, const Vec3& to_light) const {
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    if (!built_.translucent()) {  // all opaque: one occlusion query is enough
      RTCRayHit rh;
      InitRay(&rh, p, to_light, 0.0f);
      rtcOccluded1(built_.rtc(), &ctx, &rh.ray);
      return rh.ray.tfar < 0.0f ? 0.0 : 1.0;  // Embree sets tfar = -inf when occluded
    }
    double t = 1.0;
    float tnear = 0.0f;
    for (int layer = 0; layer < 6; ++layer) {
      RTCRayHit rh;
      InitRay(&rh, p, to_light, tnear);
      rtcIntersect1(built_.rtc(), &ctx, &rh);
      if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return t;
      const GeomInfo& info = built_.info(rh.hit.geomID);
      const double opacity = info.kind == Kind::kMesh ? info.mesh->opacity : 1.0;
      t *= 1.0 - opacity;
      if (t < 1e-2) return 0.0;
      tnear = rh.ray.tfar + static_cast<float>(eps_);
    }
    return t;
  }

  const Built& built_;
  const Camera& cam_;
  const RenderOptions& opt_;
  double eps_;
  Vec3 light_W_;
  Vec3 up_W_;
};

// Whether sample c should carry outline ink given neighbour o (same scanline or column).
bool EdgeBetween(const Sample& c, const Sample& o, float depth_lap) {
  if (o.key == kOutside || c.key == kMiss) return false;
  if (o.key != c.key) return o.key == kMiss || c.depth <= o.depth;  // ink on the nearer side
  const float dot = c.n[0] * o.n[0] + c.n[1] * o.n[1] + c.n[2] * o.n[2];
  if (dot < 0.72f) return true;   // crease (about 44 degrees)
  return depth_lap > 0.0f;        // depth discontinuity, flagged by the caller
}

}  // namespace

struct SceneRenderer::Impl {
  explicit Impl(const Scene& s) : scene(s) {
    if (!scene.Empty()) built = std::make_unique<Built>(scene);
  }
  const Scene& scene;
  std::unique_ptr<Built> built;  // null for an empty scene
};

SceneRenderer::SceneRenderer(const Scene& scene) : impl_(std::make_unique<Impl>(scene)) {}
SceneRenderer::~SceneRenderer() = default;

Image SceneRenderer::Render(const Camera& camera, const RenderOptions& options) const {
  if (camera.width <= 0 || camera.height <= 0) {
    Fail("render: image size ", camera.width, " x ", camera.height, "; expected positive");
  }
  if (options.supersample < 1 || options.supersample > 4) {
    Fail("render: supersample ", options.supersample, "; expected 1..4");
  }
  Image image(camera.width, camera.height, options.background);
  if (!impl_->built) return image;
  const Built& built = *impl_->built;
  const Tracer tracer(built, camera, options);
  const int S = options.supersample;
  const int sw = camera.width * S;
  const int sh = camera.height * S;
  const float outline = static_cast<float>(std::clamp(options.outline, 0.0, 1.0));
  constexpr float kDepthJump = 0.012f;  // relative depth second difference counted as an edge

  tbb::parallel_for(tbb::blocked_range<int>(0, camera.height, 8), [&](const tbb::blocked_range<int>& rows) {
    const int sy0 = rows.begin() * S - 1;            // one extra sample row above ...
    const int nrows = (rows.end() - rows.begin()) * S + 2;  // ... and below, for the outlines
    std::vector<Sample> buf(static_cast<size_t>(nrows) * sw);
    const Sample outside{{0, 0, 0}, 0.0f, {0, 0, 0}, kOutside};
    if (S == 1 || !options.adaptive) {
      for (int r = 0; r < nrows; ++r) {
        const int sy = sy0 + r;
        for (int sx = 0; sx < sw; ++sx) {
          buf[static_cast<size_t>(r) * sw + sx] =
              (sy < 0 || sy >= sh) ? outside : tracer.Trace((sx + 0.5) / S, (sy + 0.5) / S);
        }
      }
    } else {
      // Adaptive: one ray per pixel centre; pixels whose 8 neighbours all look alike (same surface,
      // similar normal, depth and colour) reuse it for every sub-sample, the others get S x S rays.
      const int W = camera.width;
      const int py0 = rows.begin() - 2;  // pixel rows py0 .. rows.end() + 1
      const int npy = rows.end() - rows.begin() + 4;
      std::vector<Sample> centre(static_cast<size_t>(npy) * W);
      for (int pr = 0; pr < npy; ++pr) {
        const int py = py0 + pr;
        for (int x = 0; x < W; ++x) {
          centre[static_cast<size_t>(pr) * W + x] =
              (py < 0 || py >= camera.height) ? outside : tracer.Trace(x + 0.5, py + 0.5);
        }
      }
      auto c_at = [&](int pr, int x) -> const Sample& { return centre[static_cast<size_t>(pr) * W + x]; };
      auto similar = [](const Sample& a, const Sample& b) {
        if (b.key == kOutside) return true;
        if (a.key != b.key) return false;
        for (int k = 0; k < 3; ++k) {
          if (std::abs(a.rgb[k] - b.rgb[k]) > 0.03f) return false;
        }
        if (a.key == kMiss) return true;
        const float dot = a.n[0] * b.n[0] + a.n[1] * b.n[1] + a.n[2] * b.n[2];
        return dot > 0.97f && std::abs(a.depth - b.depth) <= 0.01f * std::min(a.depth, b.depth);
      };
      std::vector<char> refine(static_cast<size_t>(npy) * W, 0);
      for (int pr = 1; pr + 1 < npy; ++pr) {
        for (int x = 0; x < W; ++x) {
          const Sample& c = c_at(pr, x);
          if (c.key == kOutside) continue;
          bool r = false;
          for (int dy = -1; dy <= 1 && !r; ++dy) {
            for (int dx = -1; dx <= 1 && !r; ++dx) {
              if (x + dx < 0 || x + dx >= W) continue;
              r = !similar(c, c_at(pr + dy, x + dx));
            }
          }
          refine[static_cast<size_t>(pr) * W + x] = r;
        }
      }
      for (int r = 0; r < nrows; ++r) {
        const int sy = sy0 + r;
        const int py = sy >= 0 ? sy / S : -1;
        const int pr = py - py0;
        for (int sx = 0; sx < sw; ++sx) {
          Sample& s = buf[static_cast<size_t>(r) * sw + sx];
          const int x = sx / S;
          if (sy < 0 || sy >= sh) {
            s = outside;
          } else if (refine[static_cast<size_t>(pr) * W + x]) {
            s = tracer.Trace((sx + 0.5) / S, (sy + 0.5) / S);
          } else {
            s = c_at(pr, x);
          }
        }
      }
    }
    auto at = [&](int r, int sx) -> const Sample& { return buf[static_cast<size_t>(r) * sw + sx]; };
    for (int y = rows.begin(); y < rows.end(); ++y) {
      for (int x = 0; x < camera.width; ++x) {
        Vec3 sum = Vec3::Zero();
        for (int j = 0; j < S; ++j) {
          const int r = (y - rows.begin()) * S + j + 1;
          for (int i = 0; i < S; ++i) {
            const int sx = x * S + i;
            const Sample& c = at(r, sx);
            Vec3 rgb(c.rgb[0], c.rgb[1], c.rgb[2]);
            if (outline > 0.0f && c.key != kMiss) {
              const Sample& l = sx > 0 ? at(r, sx - 1) : outside;
              const Sample& rr = sx + 1 < sw ? at(r, sx + 1) : outside;
              const Sample& u = at(r - 1, sx);
              const Sample& d = at(r + 1, sx);
              auto lap = [&](const Sample& a, const Sample& b) {
                if (a.key != c.key || b.key != c.key) return 0.0f;
                const float second = a.depth + b.depth - 2.0f * c.depth;
                return second > kDepthJump * c.depth ? 1.0f : 0.0f;  // c in front of its neighbours
              };
              const float lx = lap(l, rr), ly = lap(u, d);
              const bool edge = EdgeBetween(c, l, lx) || EdgeBetween(c, rr, lx) || EdgeBetween(c, u, ly) ||
                                EdgeBetween(c, d, ly);
              if (edge) rgb = (1.0f - outline) * rgb + outline * (0.2 * rgb + Vec3::Constant(0.04));
            }
            sum += rgb;
          }
        }
        image.Set(x, y, sum / (S * S));
      }
    }
  });
  return image;
}

Image RenderScene(const Scene& scene, const Camera& camera, const RenderOptions& options) {
  return SceneRenderer(scene).Render(camera, options);
}

}  // namespace bigrasp::render
