#include "geometry/distance_bound.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/rng.h"
#include "geometry/mesh_io.h"
#include "geometry/primitives.h"

namespace bigrasp {
namespace {

// Stored values are exact distances minus 1e-6 m, rounded down to a 16-bit step (B / 65535 ~ 0.15 um
// for B = 1 cm); float rounding adds ~1e-9. A node value may sit below the truth by at most this much.
constexpr double kNodeTolerance = 1e-6 + 2e-7 + 1e-8;
// Rounding allowance when comparing a float bound with a double reference: none. The bound must never
// exceed the truth, so violations are counted with no tolerance at all.

// ---- Reference: exact distance, written independently of the implementation (projection onto the
// plane + barycentric inside test, else the nearest of the three edges).
double SegmentDistance(const Vec3& p, const Vec3& a, const Vec3& b) {
  const Vec3 ab = b - a;
  const double len2 = ab.squaredNorm();
  const double t = len2 > 0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return (p - a - t * ab).norm();
}

double TriangleDistance(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 n = (b - a).cross(c - a);
  const double nn = n.squaredNorm();
  if (nn > 0) {
    const Vec3 q = p - n * (n.dot(p - a) / nn);  // projection onto the plane
    const double wa = (b - q).cross(c - q).dot(n), wb = (c - q).cross(a - q).dot(n),
                 wc = (a - q).cross(b - q).dot(n);
    if (wa >= 0 && wb >= 0 && wc >= 0) return std::abs(n.dot(p - a)) / std::sqrt(nn);
  }
  return std::min({SegmentDistance(p, a, b), SegmentDistance(p, b, c), SegmentDistance(p, c, a)});
}

// Exact nearest-triangle search over a uniform bucket grid (triangles registered in every cell their
// box overlaps; rings searched until the unsearched region is farther than the best so far). Points
// outside the bucket grid fall back to a linear scan with a box-distance prune; both are exact.
class ReferenceDistance {
 public:
  static constexpr size_t kLinearBelow = 500;  // triangles; small meshes use the linear scan only

  explicit ReferenceDistance(const TriangleMesh& m, double margin = 0.2, double cell = 0.015) : m_(m), s_(cell) {
    const Eigen::AlignedBox3d b = m.Bounds();
    lo_ = b.min().array() - margin;
    n_ = (((b.max() - b.min()).array() + 2 * margin) / s_).ceil().cast<int>().max(1);
    cells_.resize(static_cast<size_t>(n_.prod()));
    for (size_t t = 0; t < m.NumTriangles(); ++t) {
      const Vec3 tlo = m.Corner(t, 0).cwiseMin(m.Corner(t, 1)).cwiseMin(m.Corner(t, 2));
      const Vec3 thi = m.Corner(t, 0).cwiseMax(m.Corner(t, 1)).cwiseMax(m.Corner(t, 2));
      boxes_.emplace_back(tlo, thi);
      const Eigen::Vector3i c0 = Cell(tlo), c1 = Cell(thi);
      for (int z = c0.z(); z <= c1.z(); ++z)
        for (int y = c0.y(); y <= c1.y(); ++y)
          for (int x = c0.x(); x <= c1.x(); ++x) cells_[Index(x, y, z)].push_back(static_cast<int>(t));
    }
    stamp_.assign(m.NumTriangles(), -1);
  }

  double operator()(const Vec3& p) {
    ++query_;
    if (boxes_.size() < kLinearBelow) return Linear(p);
    const Vec3 u = (p - lo_) / s_;
    if (!((u.array() >= 0).all() && (u.array() < n_.cast<double>().array()).all())) return Linear(p);
    const Eigen::Vector3i c = u.cast<int>();
    double best = std::numeric_limits<double>::infinity();
    const int kmax = n_.maxCoeff();
    for (int k = 0; k <= kmax; ++k) {
      for (int z = c.z() - k; z <= c.z() + k; ++z) {
        for (int y = c.y() - k; y <= c.y() + k; ++y) {
          for (int x = c.x() - k; x <= c.x() + k; ++x) {
            if (std::max({std::abs(x - c.x()), std::abs(y - c.y()), std::abs(z - c.z())}) != k) continue;
            if (x < 0 || y < 0 || z < 0 || x >= n_.x() || y >= n_.y() || z >= n_.z()) continue;
            for (int t : cells_[Index(x, y, z)]) {
              if (stamp_[t] == query_) continue;
              stamp_[t] = query_;
              best = std::min(best, Tri(p, t));
            }
          }
        }
      }
      if (best <= k * s_) return best;
    }
    return best;
  }

 private:
  Eigen::Vector3i Cell(const Vec3& p) const {
    return ((p - lo_) / s_).cast<int>().cwiseMax(0).cwiseMin(n_ - Eigen::Vector3i::Ones());
  }
  size_t Index(int x, int y, int z) const { return (static_cast<size_t>(z) * n_.y() + y) * n_.x() + x; }
  double Tri(const Vec3& p, int t) const { return TriangleDistance(p, m_.Corner(t, 0), m_.Corner(t, 1), m_.Corner(t, 2)); }
  double Linear(const Vec3& p) const {
    double best = std::numeric_limits<double>::infinity();
    for (size_t t = 0; t < boxes_.size(); ++t) {
      if (boxes_[t].exteriorDistance(p) >= best) continue;
      best = std::min(best, Tri(p, static_cast<int>(t)));
    }
    return best;
  }

  const TriangleMesh& m_;
  double s_;
  Vec3 lo_;
  Eigen::Vector3i n_;
  std::vector<std::vector<int>> cells_;
  std::vector<Eigen::AlignedBox3d> boxes_;
  std::vector<int> stamp_;
  int query_ = 0;
};

// Random points: near the surface (a surface point plus a random offset up to 4 cm), in the mesh box
// grown by 12 cm, and far away (up to 1.5 m).
Vec3 RandomPoint(const TriangleMesh& m, const Eigen::AlignedBox3d& b, Rng& rng) {
  const double kind = rng.Uniform();
  if (kind < 0.5) {
    const size_t t = rng.UniformInt(m.NumTriangles());
    double u = rng.Uniform(), w = rng.Uniform();
    if (u + w > 1) u = 1 - u, w = 1 - w;
    const Vec3 s = m.Corner(t, 0) + u * (m.Corner(t, 1) - m.Corner(t, 0)) + w * (m.Corner(t, 2) - m.Corner(t, 0));
    const Vec3 dir = Vec3(rng.Normal(), rng.Normal(), rng.Normal()).normalized();
    const double r = kind < 0.35 ? rng.Uniform(0, 0.012) : rng.Uniform(0, 0.04);
    return s + r * dir;
  }
  const double grow = kind < 0.92 ? 0.12 : 1.5;
  return Vec3(rng.Uniform(b.min().x() - grow, b.max().x() + grow), rng.Uniform(b.min().y() - grow, b.max().y() + grow),
              rng.Uniform(b.min().z() - grow, b.max().z() + grow));
}

struct Stats {
  int violations = 0;
  double worst_violation = 0;
  double max_fine_slack = 0;    // truth <= B - h sqrt(3)/2
  double max_coarse_slack = 0;  // B <= truth <= Bc - 2 v sqrt(3)
  double mean_l_at_5cm = 0;     // mean L for truth in [4.5, 5.5] cm
  int n_5cm = 0;
};

Stats CheckRandomPoints(const TriangleMesh& m, const DistanceBoundGrid& g, int n, uint64_t seed) {
  ReferenceDistance ref(m);
  const DistanceBoundOptions& o = g.options();
  const Eigen::AlignedBox3d b = m.Bounds();
  Stats s;
  for (int i = 0; i < n; ++i) {
    Rng rng = Rng::ForStream(seed, i);
    const Vec3 p = RandomPoint(m, b, rng);
    const double d = ref(p);
    const double l = g.LowerBound(p);
    if (!(l >= 0 && l <= d)) {
      ++s.violations;
      s.worst_violation = std::max(s.worst_violation, l - d);
      if (s.violations <= 5) ADD_FAILURE() << "L " << l << " > truth " << d << " at " << p.transpose();
    }
    if (d <= o.fine_band - 0.5 * std::sqrt(3.0) * o.fine_cell) s.max_fine_slack = std::max(s.max_fine_slack, d - l);
    if (d >= o.fine_band && d <= o.coarse_band - 2 * std::sqrt(3.0) * o.coarse_cell) {
      s.max_coarse_slack = std::max(s.max_coarse_slack, d - l);
    }
    if (d >= 0.045 && d <= 0.055) s.mean_l_at_5cm += l, ++s.n_5cm;
  }
  if (s.n_5cm) s.mean_l_at_5cm /= s.n_5cm;
  return s;
}

void ExpectRigorousAndTight(const TriangleMesh& m, int n, uint64_t seed) {
  const DistanceBoundGrid g(m);
  const Stats s = CheckRandomPoints(m, g, n, seed);
  EXPECT_EQ(s.violations, 0) << "worst L - truth " << s.worst_violation;
  EXPECT_LE(s.max_fine_slack, g.WorstCaseSlackNearSurface());
  const double coarse_slack = 2 * std::sqrt(3.0) * g.options().coarse_cell + 1e-6;
  EXPECT_LE(s.max_coarse_slack, coarse_slack);
  std::cout << m.source << ": " << m.NumTriangles() << " triangles, " << g.NumFineBlocks() << " fine blocks, "
            << g.MemoryBytes() / 1e6 << " MB; max slack fine " << s.max_fine_slack * 1e3 << " mm (bound "
            << g.WorstCaseSlackNearSurface() * 1e3 << "), coarse " << s.max_coarse_slack * 1e3 << " mm (bound "
            << coarse_slack * 1e3 << "); mean L at 5 cm: " << s.mean_l_at_5cm * 1e3 << " mm (" << s.n_5cm << " pts)\n";
}

TriangleMesh VaseLike() {
  TriangleMesh m = MakeRevolution({{0.0, 0.0}, {0.06, 0.0}, {0.09, 0.08}, {0.05, 0.18}, {0.04, 0.24}, {0.06, 0.3}},
                                  48);
  m.source = "revolution";
  return m;
}

TEST(DistanceBound, RigorousAndTightOnSphere) {
  TriangleMesh m = MakeSphere(0.1, 3);
  m.source = "sphere";
  ExpectRigorousAndTight(m, 100000, 1);
}

TEST(DistanceBound, RigorousAndTightOnBoxWithLargeTriangles) {
  TriangleMesh m = MakeBox(Vec3(0.3, 0.12, 0.05));
  m.source = "box";
  ExpectRigorousAndTight(m, 100000, 2);
}

TEST(DistanceBound, RigorousAndTightOnRevolution) { ExpectRigorousAndTight(VaseLike(), 100000, 3); }

TEST(DistanceBound, RigorousAndTightOnSharedObjects) {
  const std::string dir = std::string(BIGRASP_SHARED_DATA) + "/objects/";
  for (const char* name : {"ycb_003_cracker_box.obj", "vase_aws.dae"}) {
    const std::string path = dir + name;
    if (!std::ifstream(path)) GTEST_SKIP() << "missing " << path;
    ExpectRigorousAndTight(LoadMesh(path), 100000, 4);
  }
}

// A soup of awkward triangles: sizes from 0.05 mm to 30 cm, slivers (one vertex almost on the opposite
// edge), needles, exactly degenerate ones, at random orientations - the numerics of the fast kernel.
TriangleMesh TriangleSoup() {
  TriangleMesh m;
  m.source = "soup";
  Rng rng(11);
  for (int i = 0; i < 300; ++i) {
    const Vec3 c(rng.Uniform(-0.15, 0.15), rng.Uniform(-0.15, 0.15), rng.Uniform(-0.15, 0.15));
    const double size = std::pow(10.0, rng.Uniform(-4.3, -0.5));
    const Vec3 a = c + size * Vec3(rng.Normal(), rng.Normal(), rng.Normal());
    const Vec3 b = c + size * Vec3(rng.Normal(), rng.Normal(), rng.Normal());
    Vec3 d = c + size * Vec3(rng.Normal(), rng.Normal(), rng.Normal());
    const int kind = i % 4;
    if (kind == 1) d = a + rng.Uniform() * (b - a) + 1e-9 * size * Vec3(rng.Normal(), rng.Normal(), rng.Normal());
    if (kind == 2) d = a + rng.Uniform() * (b - a);  // collinear: zero area
    if (kind == 3) d = a + 1e-7 * (d - a);           // needle
    const int base = static_cast<int>(m.vertices.size());
    m.vertices.insert(m.vertices.end(), {a, b, d});
    m.triangles.emplace_back(base, base + 1, base + 2);
  }
  return m;
}

TEST(DistanceBound, RigorousOnTriangleSoup) {
  const TriangleMesh m = TriangleSoup();
  const DistanceBoundGrid g(m);
  const Stats s = CheckRandomPoints(m, g, 100000, 12);
  EXPECT_EQ(s.violations, 0) << "worst L - truth " << s.worst_violation;
  EXPECT_LE(s.max_fine_slack, g.WorstCaseSlackNearSurface());
}

// Fine node values: the exact distance within kNodeTolerance below it, or ">= B" beyond the band.
void ExpectNodeValuesExact(const TriangleMesh& m, int samples, int min_in_band) {
  const DistanceBoundGrid g(m);
  ReferenceDistance ref(m);
  const Eigen::Vector3i n = g.FineNodeCount();
  const double band = g.options().fine_band;
  int in_band = 0;
  for (int i = 0; i < samples; ++i) {
    Rng rng = Rng::ForStream(5, i);
    // Half the samples at nodes next to a surface point, half anywhere in the lattice.
    Eigen::Vector3i ijk;
    if (i % 2 == 0) {
      const size_t t = rng.UniformInt(m.NumTriangles());
      const Vec3 u = (m.Corner(t, 0) - g.FineNodePosition(Eigen::Vector3i::Zero())) / g.options().fine_cell;
      ijk = (u.array() + Eigen::Array3d(rng.Uniform(-4, 4), rng.Uniform(-4, 4), rng.Uniform(-4, 4))).floor().cast<int>();
      ijk = ijk.cwiseMax(0).cwiseMin(n - Eigen::Vector3i::Ones());
    } else {
      for (int k = 0; k < 3; ++k) ijk[k] = static_cast<int>(rng.UniformInt(n[k]));
    }
    const double d = ref(g.FineNodePosition(ijk));
    const double value = g.FineNodeValue(ijk);
    ASSERT_LE(value, d) << m.source << " " << ijk.transpose();
    if (d < band) {
      in_band += d < band - kNodeTolerance;
      ASSERT_GE(value, d - kNodeTolerance) << m.source << " " << ijk.transpose();
    } else {
      ASSERT_GE(value, band - kNodeTolerance) << m.source << " " << ijk.transpose();  // ">= B"
    }
  }
  EXPECT_GT(in_band, min_in_band) << m.source;
}

TEST(DistanceBound, NodeValuesEqualExactDistances) {
  ExpectNodeValuesExact(VaseLike(), 20000, 5000);
  ExpectNodeValuesExact(TriangleSoup(), 20000, 2000);
}

TEST(DistanceBound, SameResultForAnyThreadCount) {
  const TriangleMesh m = VaseLike();
  DistanceBoundOptions one, two;
  one.num_threads = 1;
  two.num_threads = 2;
  const DistanceBoundGrid a(m, one), b(m, two);
  EXPECT_EQ(a.NumFineBlocks(), b.NumFineBlocks());
  EXPECT_EQ(a.MemoryBytes(), b.MemoryBytes());
  for (int i = 0; i < 20000; ++i) {
    Rng rng = Rng::ForStream(6, i);
    const Vec3 p = RandomPoint(m, m.Bounds(), rng);
    ASSERT_EQ(a.LowerBound(p), b.LowerBound(p)) << p.transpose();
  }
}

TEST(DistanceBound, IsFartherThanAgreesWithLowerBound) {
  const TriangleMesh m = VaseLike();
  const DistanceBoundGrid g(m);
  int farther = 0;
  for (int i = 0; i < 50000; ++i) {
    Rng rng = Rng::ForStream(8, i);
    const Vec3 p = RandomPoint(m, m.Bounds(), rng);
    const float threshold = static_cast<float>(rng.Uniform(0, 0.1));
    const bool expected = g.LowerBound(p) > threshold;
    ASSERT_EQ(g.IsFartherThan(p, threshold), expected) << p.transpose() << " " << threshold;
    farther += expected;
  }
  EXPECT_GT(farther, 10000);
  EXPECT_LT(farther, 40000);
}

TEST(DistanceBound, FarAndDegenerateInputs) {
  TriangleMesh m = MakeSphere(0.05, 2);
  // A zero-area triangle (collinear corners) far from the sphere: its edges still count.
  const int base = static_cast<int>(m.vertices.size());
  m.vertices.push_back(Vec3(0.3, 0, 0));
  m.vertices.push_back(Vec3(0.32, 0, 0));
  m.vertices.push_back(Vec3(0.34, 0, 0));
  m.triangles.emplace_back(base, base + 1, base + 2);
  const DistanceBoundGrid g(m);
  ReferenceDistance ref(m);
  for (const Vec3& p : {Vec3(0.32, 0.004, 0), Vec3(0.31, 0, 0.0), Vec3(5, -3, 2), Vec3(0, 0, 0), Vec3(0.2, 0, 0)}) {
    const double d = ref(p);
    EXPECT_LE(g.LowerBound(p), d) << p.transpose();
    EXPECT_GE(g.LowerBound(p), 0.0f);
  }
  EXPECT_NEAR(g.LowerBound(Vec3(0.32, 0.004, 0)), 0.004, g.WorstCaseSlackNearSurface());
  // Far outside every grid: the box distance, exactly (up to float rounding down).
  EXPECT_NEAR(g.LowerBound(Vec3(0, 0, 10)), 10 - 0.05, 1e-5);
  EXPECT_EQ(g.LowerBound(Vec3(std::nan(""), 0, 0)), 0.0f);
}

std::string ErrorOf(const TriangleMesh& m, const DistanceBoundOptions& o = {}) {
  try {
    DistanceBoundGrid g(m, o);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(DistanceBound, BadInputGivesOneClearMessage) {
  TriangleMesh empty;
  empty.source = "empty.obj";
  EXPECT_EQ(ErrorOf(empty), "distance bound grid for 'empty.obj': 0 triangles; expected a non-empty triangle mesh");
  TriangleMesh s = MakeSphere(0.1, 1);
  s.source = "sphere";
  DistanceBoundOptions bad;
  bad.fine_cell = 0;
  EXPECT_NE(ErrorOf(s, bad).find("expected 0 < fine_cell <= fine_band"), std::string::npos);
  DistanceBoundOptions tiny;
  tiny.max_bytes = 100000;
  const std::string msg = ErrorOf(s, tiny);
  EXPECT_NE(msg.find("distance bound grid for 'sphere'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("raise fine_cell"), std::string::npos) << msg;
  TriangleMesh huge = MakeBox(Vec3(20, 20, 20));
  huge.source = "huge";
  EXPECT_NE(ErrorOf(huge).find("MB (limit 256 MB)"), std::string::npos) << ErrorOf(huge);
  s.vertices[0].x() = std::numeric_limits<double>::infinity();
  EXPECT_NE(ErrorOf(s).find("non-finite vertex"), std::string::npos);
}

}  // namespace
}  // namespace bigrasp
